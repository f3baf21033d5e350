"""The simulator as a backend: the same contract as the real bridges, on simulated time.

takeoff() and land() block, as a real bridge's do, until the simulated vehicle is up or down:
simulated time moves only when advance() moves it, from the thread that drives the closed loop,
while the call waits on `changed`. `parked` says a call is waiting for time to move (nothing
else will happen until it does), so the closed loop waits by that event, never by a sleep, until
the command runner has done all it can before it advances time. cancel() and emergency() cut a
waiting call short (CommandInterrupted). WallClockSim starts them without waiting instead
(start_takeoff, start_land), and the caller waits for telemetry().in_air.
"""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable

from bridges.base import BackendBase, CommandInterrupted, NotConnected, safe_setpoint
from pose2drone.sim.drone import FlightPhase, SimDrone
from pose2drone.types import HOVER, Setpoint, Telemetry

log = logging.getLogger(__name__)

# Battery drain in flight (a Tello lasts about 13 minutes).
DRAIN_PCT_PER_S = 100.0 / (13 * 60)


class SimBackend(BackendBase):
    def __init__(self, drone: SimDrone, t: float = 0.0) -> None:
        self.drone = drone
        self.t = t
        self.battery_pct = 100.0
        self.rejected_setpoints = 0
        self._connected = False
        self.changed = threading.Condition()
        self._wakes = 0  # bumped whenever a waiting call must look again: time moved, a cancel, the emergency
        self._parked_at: int | None = None  # the wake a waiting call has seen
        self._cancels = 0
        self._emergency = False

    @property
    def parked(self) -> bool:
        """A takeoff or land waits for simulated time to move, and has seen every wake so far."""
        with self.changed:
            return self._parked_at == self._wakes

    def _wake(self) -> None:
        self._wakes += 1
        self.changed.notify_all()

    def connect(self) -> None:
        with self.changed:
            self._connected = True

    def _require_link(self, action: str) -> None:
        if not self._connected:
            raise NotConnected(f"simulator backend: {action} before connect()")

    def start_takeoff(self) -> None:
        with self.changed:
            self._require_link("takeoff")
            if self._emergency:
                raise CommandInterrupted("simulator backend: takeoff after the emergency stop")
            if self.drone.phase is FlightPhase.GROUNDED:
                self.drone.command = HOVER
                self.drone.phase = FlightPhase.TAKING_OFF

    def start_land(self) -> None:
        with self.changed:
            self._require_link("land")
            if self._emergency:
                raise CommandInterrupted("simulator backend: land after the emergency stop")
            if self.drone.phase in (FlightPhase.TAKING_OFF, FlightPhase.FLYING):
                self.drone.command = HOVER
                self.drone.phase = FlightPhase.LANDING

    def takeoff(self) -> None:
        with self.changed:
            self.start_takeoff()
            self._await(lambda: self.drone.phase is not FlightPhase.TAKING_OFF, "takeoff")

    def land(self) -> None:
        with self.changed:
            self.start_land()
            self._await(lambda: self.drone.phase is not FlightPhase.LANDING, "land")

    def _await(self, done: Callable[[], bool], what: str) -> None:
        """Until done() on simulated time, or a cancel, the emergency or close() cuts it short."""
        cancels = self._cancels
        try:
            while True:
                if self._cancels != cancels or self._emergency:  # first: the emergency ends a climb too
                    raise CommandInterrupted(f"simulator backend: {what} cut short")
                if done():
                    return
                self._require_link(what)
                self._parked_at = self._wakes
                self.changed.notify_all()
                self.changed.wait()
        finally:
            self._parked_at = None

    def cancel(self) -> None:
        with self.changed:
            self._cancels += 1
            self._wake()

    def emergency(self) -> None:
        with self.changed:
            self._emergency = True
            self.drone.command = HOVER
            if self.drone.phase is not FlightPhase.GROUNDED:
                self.drone.phase = FlightPhase.OFF
            self._wake()
        log.warning("sim: emergency, motors off")

    def send(self, setpoint: Setpoint) -> None:
        with self.changed:
            self._require_link("send")
            flyable = safe_setpoint(setpoint)
            if flyable is None:
                self.rejected_setpoints += 1
                flyable = HOVER
            # Only a flying vehicle takes velocities; on the ground, climbing or landing they are dropped.
            self.drone.command = flyable if self.drone.phase is FlightPhase.FLYING else HOVER

    def telemetry(self) -> Telemetry:
        with self.changed:
            phase, state = self.drone.phase, self.drone.state
            return Telemetry(
                battery_pct=self.battery_pct,
                height_m=state.z,
                armed=phase in (FlightPhase.TAKING_OFF, FlightPhase.FLYING, FlightPhase.LANDING),
                in_air=phase in (FlightPhase.FLYING, FlightPhase.LANDING),
                link_alive=self._connected,
                vehicle="sim",
                t=self.t,
                extra={"phase": phase.value},
            )

    def drops(self) -> dict[str, int]:
        return {"rejected_setpoints": self.rejected_setpoints}

    def advance(self, dt: float) -> None:
        """Move simulated time on by dt: the vehicle flies its newest setpoint meanwhile."""
        if dt <= 0:
            return
        with self.changed:
            if self.drone.phase is FlightPhase.FLYING or self.drone.phase is FlightPhase.TAKING_OFF:
                self.battery_pct = max(0.0, self.battery_pct - DRAIN_PCT_PER_S * dt)
            self.drone.step(dt)
            self.t += dt
            self._wake()

    def close(self) -> None:
        with self.changed:
            if self._connected and self.drone.phase is FlightPhase.FLYING:
                self.drone.command = HOVER
            self._connected = False
            self._wake()
