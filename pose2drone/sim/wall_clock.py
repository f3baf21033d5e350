"""The simulated drone on the wall clock, for `fly --backend sim`: the commands layer hands it to
the app as its vehicle (the app itself never imports the simulator). Its takeoff and land start
the climb or the descent and return at once (the wall clock moves only as the app calls in); the
commander sees the vehicle up or down in the telemetry."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

from bridges.base import BackendBase
from pose2drone.config import Config
from pose2drone.geometry.camera import Intrinsics
from pose2drone.sim.backend import SimBackend
from pose2drone.sim.drone import SimDrone
from pose2drone.types import Setpoint, Telemetry

# The simulated vehicle is integrated in steps no longer than this.
SIM_STEP_S = 1.0 / 120.0


class WallClockSim(BackendBase):
    """The simulator backend on real time: before every call the simulated vehicle catches up
    with the wall clock, so it flies between the control loop's ticks as a real one would."""

    def __init__(self, config: Config, clock: Callable[[], float] = time.monotonic) -> None:
        self._clock = clock
        self._lock = threading.Lock()
        self._last = clock()
        drone = SimDrone(config.sim, intrinsics=Intrinsics.of(config.camera.for_source("sim")))
        self.sim = SimBackend(drone, t=self._last)

    def _catch_up(self) -> None:
        now = self._clock()
        while now - self._last > 1e-9:
            dt = min(SIM_STEP_S, now - self._last)
            self.sim.advance(dt)
            self._last += dt

    def _call(self, method: Callable[..., object], *args: object) -> object:
        with self._lock:
            self._catch_up()
            return method(*args)

    def connect(self) -> None:
        self._call(self.sim.connect)

    def takeoff(self) -> None:
        self._call(self.sim.start_takeoff)  # returns at once: the loop sees the climb in the telemetry

    def land(self) -> None:
        self._call(self.sim.start_land)

    def emergency(self) -> None:
        self._call(self.sim.emergency)

    def cancel(self) -> None:
        self._call(self.sim.cancel)

    def send(self, setpoint: Setpoint) -> None:
        self._call(self.sim.send, setpoint)

    def telemetry(self) -> Telemetry:
        return self._call(self.sim.telemetry)  # type: ignore[return-value]

    def pose(self) -> tuple[float, float, float, float]:
        """Where the simulated vehicle is: x, y, z (m, world, z up), yaw (deg CCW from +x)."""
        with self._lock:
            s = self.sim.drone.state
            return s.x, s.y, s.z, s.yaw_deg

    def drops(self) -> dict[str, int]:
        return self._call(self.sim.drops)  # type: ignore[return-value]

    def close(self) -> None:
        self._call(self.sim.close)
