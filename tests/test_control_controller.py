"""The loop's whole control step: gestures to maneuvers, keyboard override, emergency, supervisor last."""

from __future__ import annotations

import pytest

from pose2drone.config import Config
from pose2drone.flightlog.replay import LoggedVehicle
from pose2drone.runtime.command_runner import CommandRunner
from pose2drone.runtime.loop import Loop
from pose2drone.control.modes import Command, Key, Mode
from pose2drone.control.safety import Action
from pose2drone.types import GestureEvent, Observation, Telemetry

DT = 1 / 30
FLYING = Telemetry(battery_pct=80.0, height_m=1.5, armed=True, in_air=True, link_alive=True, vehicle="fake")
GROUNDED = Telemetry(battery_pct=80.0, height_m=0.0, armed=False, in_air=False, link_alive=True, vehicle="fake")


def loop_in(mode: Mode) -> Loop:
    vehicle = LoggedVehicle()
    return Loop(Config(), vehicle, CommandRunner(vehicle), mode)  # decide() only: the runner is never asked


class Driver:
    """Drives the loop at 30 Hz with a user standing centred at 2 m, frames at 15 FPS."""

    def __init__(self, mode: Mode) -> None:
        self.loop = loop_in(mode)
        self.k = 0
        self.outputs = []  # type: ignore[var-annotated]

    def run(self, seconds: float, gestures: dict[int, str] | None = None, keys: dict[int, Key] | None = None,
            telemetry: Telemetry = FLYING, reading: str | None = None, frames: bool = True,
            gesture_age_s: float = 0.0) -> None:
        """reading: what every frame's arms form meanwhile (the gestures dict holds the events);
        frames=False: the camera delivers nothing meanwhile; gesture_age_s: each event was seen on a
        frame that much older than the one it comes with (an unread event carried on)."""
        for _ in range(int(round(seconds / DT))):
            t = self.k * DT
            name = (gestures or {}).get(self.k)
            obs = Observation(t, 0.0, 0.0, 200.0, GestureEvent(name, t - gesture_age_s) if name else None,
                              name or reading) if frames and self.k % 2 == 0 else None
            key = (keys or {}).get(self.k)
            self.outputs.append(self.loop.decide(t, obs, [key] if key else [], telemetry))
            self.k += 1

    @property
    def started(self) -> list[str]:
        return [o.started for o in self.outputs if o.started]

    @property
    def climbed_m(self) -> float:
        return sum(o.setpoint.up for o in self.outputs) * DT


def test_a_gesture_starts_its_maneuver_and_a_held_gesture_counts_once() -> None:
    loop = Driver(Mode.GESTURE)
    loop.run(1.0)
    held = {k: "Up" for k in range(30, 80, 19)}  # the recognizer repeats while the arms stay up
    loop.run(4.0, gestures=held)
    assert loop.started == ["Up"]
    assert max(o.setpoint.up for o in loop.outputs) > 0.2


def test_a_hover_on_stale_perception_pauses_a_maneuver_and_it_still_flies_its_whole_amount() -> None:
    """A camera that stalls mid-climb (a loaded machine): the supervisor hovers, and the profile
    waits for it rather than running on unflown."""
    steady, stalled = Driver(Mode.GESTURE), Driver(Mode.GESTURE)
    for loop in (steady, stalled):
        loop.run(1.0)
        loop.run(0.5, gestures={30: "Up"})  # the 1.4 s climb is under way
    steady.run(6.0)
    stalled.run(1.0, frames=False)
    hovered = [o for o in stalled.outputs if o.action is Action.HOVER]
    stalled.run(5.0)
    assert len(hovered) > 15 and all(o.setpoint.is_zero for o in hovered)
    assert stalled.started == steady.started == ["Up"]
    assert steady.climbed_m == pytest.approx(Config().maneuvers.move_cm / 100.0, rel=0.02)
    assert stalled.climbed_m == pytest.approx(steady.climbed_m, rel=0.02)


def test_a_gesture_carried_on_to_a_newer_frame_counts_unless_it_was_seen_too_long_ago() -> None:
    max_age_s = Config().safety.gesture_max_age_s
    recent, stale = Driver(Mode.GESTURE), Driver(Mode.GESTURE)
    for loop, age_s in ((recent, 2 * DT), (stale, max_age_s + DT)):
        loop.run(1.0)
        loop.run(2.0, gestures={30: "Up"}, gesture_age_s=age_s)
    assert recent.started == ["Up"] and stale.started == []
    assert stale.climbed_m == 0.0


def test_a_gesture_seen_late_still_flies_its_whole_amount() -> None:
    """Perceived 0.35 s after its frame (a loaded machine; the face check of a 2-core box under
    load): it still counts, and the profile starts at its first tick, not 0.35 s into its ramp."""
    prompt, late = Driver(Mode.GESTURE), Driver(Mode.GESTURE)
    for loop, age_s in ((prompt, 0.0), (late, 0.35)):
        loop.run(1.0)
        loop.run(4.0, gestures={30: "Up"}, gesture_age_s=age_s)
    assert late.started == prompt.started == ["Up"]
    assert late.climbed_m == pytest.approx(Config().maneuvers.move_cm / 100.0, rel=0.02)
    assert late.climbed_m == pytest.approx(prompt.climbed_m, rel=0.01)



@pytest.mark.parametrize("late_s", [0.12, 0.2, 0.3])
def test_a_climb_ticked_unevenly_still_flies_its_whole_amount(late_s: float) -> None:
    """A loaded machine's control loop: every fourth tick comes late_s after the one before. The
    vehicle holds each rate until the next tick, so the climb is each rate times that time."""
    loop, t, times, outputs = loop_in(Mode.GESTURE), 0.0, [], []
    for k in range(150):
        t += late_s if k % 4 == 3 else DT
        gesture = GestureEvent("Up", t) if k == 30 else None
        outputs.append(loop.decide(t, Observation(t, 0.0, 0.0, 200.0, gesture, gesture and "Up"), [], FLYING))
        times.append(t)
    assert [o.started for o in outputs if o.started] == ["Up"]
    climbed = sum(o.setpoint.up * (b - a) for o, a, b in zip(outputs, times, times[1:]))
    assert climbed == pytest.approx(Config().maneuvers.move_cm / 100.0, rel=0.03)

def test_a_gesture_held_on_counts_once_however_far_apart_a_slow_camera_spaces_its_events() -> None:
    loop = Driver(Mode.GESTURE)
    loop.run(1.0)
    loop.run(6.0, gestures={30: "Up", 110: "Up", 190: "Up"}, reading="Up")  # events 2.7 s apart, arms up throughout
    assert loop.started == ["Up"]


def test_the_same_gesture_shown_again_after_the_arms_came_down_counts_again() -> None:
    loop = Driver(Mode.GESTURE)
    loop.run(1.0)
    loop.run(6.0, gestures={30: "Up", 190: "Up"})  # nothing read in between: the arms came down
    assert loop.started == ["Up", "Up"]


def test_a_new_gesture_does_not_interrupt_a_maneuver_but_cheese_does() -> None:
    loop = Driver(Mode.GESTURE)
    loop.run(1.0)
    loop.run(0.5, gestures={30: "Cw", 40: "Left"})
    assert loop.started == ["Cw"] and loop.outputs[-1].maneuver == "Cw"
    loop.run(0.2, gestures={46: "Cheese"})
    cheese = [o for o in loop.outputs if o.photo]
    assert len(cheese) == 1 and cheese[0].maneuver is None
    loop.run(1.0)
    assert abs(loop.outputs[-1].setpoint.yaw_rate_dps) < 5.0  # stopped turning, smoothly


def test_gestures_are_ignored_unless_the_mode_takes_them() -> None:
    for mode in (Mode.MANUAL, Mode.FOLLOW):
        loop = Driver(mode)
        loop.run(2.0, gestures={30: "Up"})
        assert loop.started == []


def test_the_keyboard_takes_over_a_maneuver_at_once() -> None:
    loop = Driver(Mode.FOLLOW_GESTURE)
    loop.run(1.0)
    loop.run(0.5, gestures={30: "Forward"})
    assert loop.outputs[-1].maneuver == "Forward"
    loop.run(0.5, keys={45: Key.BACKWARD})
    out = loop.outputs[45]
    assert out.mode is Mode.MANUAL and out.maneuver is None
    assert loop.outputs[-1].setpoint.forward < 0


def test_emergency_key_from_every_mode_stops_everything() -> None:
    for mode in Mode:
        loop = Driver(mode)
        loop.run(1.0, gestures={10: "Up"})
        loop.run(0.5, keys={30: Key.EMERGENCY})
        assert loop.outputs[30].command is Command.EMERGENCY
        assert all(o.action is Action.EMERGENCY and o.setpoint.is_zero for o in loop.outputs[30:])


def test_nothing_moves_before_takeoff_and_takeoff_is_a_command() -> None:
    loop = Driver(Mode.MANUAL)
    loop.run(0.5, keys={0: Key.TAKEOFF, 3: Key.FORWARD}, telemetry=GROUNDED)
    assert loop.outputs[0].command is Command.TAKEOFF
    assert all(o.setpoint.is_zero for o in loop.outputs)


def test_a_supervisor_landing_is_sent_once() -> None:
    loop = loop_in(Mode.FOLLOW)
    # Frames keep coming, the user is in none of them.
    outs = [loop.decide(k * DT, Observation(k * DT), [], FLYING) for k in range(int(25 / DT))]
    lands = [o for o in outs if o.command is Command.LAND]
    assert len(lands) == 1 and "user lost" in lands[0].reason


def test_perception_dead_for_good_lands_too() -> None:
    loop = loop_in(Mode.FOLLOW)
    outs = [loop.decide(k * DT, Observation(0.0, 0.0, 0.0, 200.0), [], FLYING) for k in range(int(25 / DT))]
    assert outs[int(1 / DT)].action is Action.HOVER
    assert [o.command for o in outs].count(Command.LAND) == 1


def test_a_camera_that_stays_two_seconds_late_hovers_then_lands() -> None:
    """Every frame shows the user, but 2 s late: nothing is acted on, and it ends as a lost user."""
    loop = loop_in(Mode.FOLLOW_GESTURE)
    outs = [loop.decide(k * DT, Observation(k * DT - 2.0, 0.0, 0.0, 200.0, GestureEvent("Up", k * DT - 2.0)),
                            [], FLYING) for k in range(int(2.0 / DT), int(25 / DT))]
    assert all(o.action is not Action.FLY and o.setpoint.is_zero for o in outs)
    assert not [o.started for o in outs if o.started]
    lands = [k for k, o in enumerate(outs) if o.command is Command.LAND]
    assert len(lands) == 1 and "user lost" in outs[lands[0]].reason


def test_started_autonomous_on_a_late_clock_the_user_has_time_to_appear() -> None:
    """The app's clock is the monotonic one (hours in): autonomy counts from the first step."""
    loop = loop_in(Mode.FOLLOW)
    start = 10_000.0
    outs = [loop.decide(start + k * DT, Observation(start + k * DT), [], FLYING) for k in range(int(5 / DT))]
    assert all(o.command is not Command.LAND for o in outs)
    assert outs[-1].action is Action.HOVER and "user lost" in outs[-1].reason
