"""Whether a Tello flies, from what really tells it: the range sensor, the motor time and the
bridge's own takeoff and land confirmations; never the barometric `h` alone.

A real Tello's recording (../shared/data/tello/, docs/tello.md) shows why: `h` drifts by tens of
cm within one flight (40 while the range sensor reads 100-120, -10 while still 70 cm up on the
way down, -70 on the ground afterwards), so `h > 0` reads "landed" in mid-air. The range sensor
`tof` reads 10 cm on the ground and the height above whatever is below while flying, so it alone
would call a drone over a table landed; `time`, the seconds the motors have run, counts only
while they run. The rule:

- `tof` above AIRBORNE_TOF_CM: in the air;
- while our own land is under way, the range sensor decides: down once `tof` reaches
  GROUND_TOF_CM (touchdown), even though the motors spin on for a second;
- otherwise (low `tof`: over furniture, or the first centimetres of a climb): in the air only
  if our takeoff was confirmed and the motor time still counts.

Pure: fed each state with its arrival time, told of the bridge's confirmations; no I/O.
"""

from __future__ import annotations

from dataclasses import dataclass

# Ten times the 10 cm the sensor reads on the ground would be a hover; four times is clearly off
# it (the recording passes 40 cm 0.3 s into the climb and again 0.8 s before touchdown).
AIRBORNE_TOF_CM = 40.0
# The recorded descent reads 20, 17, 13, then 10 at rest (a sample each 0.1 s): touchdown is the
# ground reading, with 2 cm for a sensor that rests a little higher.
GROUND_TOF_CM = 12.0
# `time` counts whole seconds, so a running motor ticks it once a second (the recording: 49 -> 70
# over 21 s of motors); a second and a half without a tick means the motors stopped.
MOTOR_TICK_WINDOW_S = 1.5

State = dict[str, int | float | str]


def range_cm(state: State) -> float:
    return float(state["tof"])


def shows_airborne(state: State) -> bool:
    """A state that shows the drone off the ground (the takeoff's confirmation)."""
    return range_cm(state) > AIRBORNE_TOF_CM


def shows_down(state: State) -> bool:
    """A state that shows the drone on the ground (the land's confirmation)."""
    return range_cm(state) <= GROUND_TOF_CM


@dataclass
class AirJudge:
    """Not thread-safe: the bridge calls it under its own lock."""

    took_off: bool = False  # our takeoff confirmed, no landing since
    landing: bool = False  # our land sent, not yet confirmed
    _motor_s: float | None = None  # the last `time` seen
    _ticked_t: float = -float("inf")  # when it last changed

    def observe(self, state: State, t: float) -> None:
        motor_s = state.get("time")
        if not isinstance(motor_s, (int, float)):
            return
        if self._motor_s is not None and motor_s != self._motor_s:
            self._ticked_t = t
        self._motor_s = motor_s

    def motors_running(self, t: float) -> bool:
        return t - self._ticked_t <= MOTOR_TICK_WINDOW_S

    def in_air(self, state: State, t: float) -> bool:
        if shows_airborne(state):
            return True
        if self.landing:
            return not shows_down(state)
        return self.took_off and self.motors_running(t)

    def takeoff_confirmed(self) -> None:
        self.took_off, self.landing = True, False

    def land_started(self) -> None:
        self.landing = True

    def land_ended(self, confirmed: bool) -> None:
        """confirmed: the state showed touchdown; else the land failed and we may still fly."""
        self.landing = False
        if confirmed:
            self.took_off = False

    def motors_stopped(self) -> None:
        """emergency(): the motors are off, whatever the state shows next."""
        self.took_off = self.landing = False
