"""The app on the sim vehicle with its control loop on a fake clock that the test steps, and a
camera that delivers a frame only when the test pushes one: for tests that must say exactly which
ticks saw which frames, never by sleeping."""

from __future__ import annotations

import queue
import threading
from pathlib import Path

import numpy as np

from app_support import SpyBackend, wait_until
from fault_support import ScriptedPerson
from pose2drone.config import Config
from pose2drone.control.commander import Phase
from pose2drone.control.modes import Mode
from pose2drone.flight.flight import Flight, FlightOptions, FlightResult
from pose2drone.sim.wall_clock import WallClockSim
from pose2drone.types import Frame
from pose2drone.video.source import DEFAULT_READ_TIMEOUT_S, FrameSource, SourceStats

# How long the test waits for a thread to reach a state before it fails (never a sleep that syncs).
WAIT_S = 10.0


class FakeClock:
    def __init__(self, t: float = 5000.0) -> None:
        self.t = t

    def now(self) -> float:
        return self.t


class TickGate:
    """The control loop's sleep on a fake clock: each sleep moves the clock on by the period and
    parks the loop until the test lets another tick run, or opens the gate for good."""

    def __init__(self, clock: FakeClock) -> None:
        self._clock = clock
        self._cond = threading.Condition()
        self._parked = 0  # sleeps entered: ticks done
        self._allowed = 0
        self._open = False

    def sleep(self, seconds: float) -> None:
        with self._cond:
            self._clock.t += max(seconds, 0.0)
            self._parked += 1
            self._cond.notify_all()
            self._cond.wait_for(lambda: self._open or self._allowed >= self._parked, WAIT_S)

    def wait_parked(self, ticks: int = 1) -> None:
        with self._cond:
            assert self._cond.wait_for(lambda: self._parked >= ticks, WAIT_S), "the control loop never ticked"

    @property
    def ticks(self) -> int:
        with self._cond:
            return self._parked

    def step(self) -> None:
        """One more tick, then parked again."""
        with self._cond:
            self._allowed = self._parked
            self._cond.notify_all()
            target = self._parked + 1
            assert self._cond.wait_for(lambda: self._parked >= target, WAIT_S), "the tick did not come"

    def open(self) -> None:
        with self._cond:
            self._open = True
            self._cond.notify_all()


class HandCamera(FrameSource):
    """A live camera that delivers a frame when the test pushes one, captured at the fake now."""

    live = True

    def __init__(self, clock: FakeClock) -> None:
        self._clock = clock
        self._frames: queue.Queue[Frame] = queue.Queue()
        self._closed = threading.Event()
        self._index = 0

    def push(self) -> None:
        self._index += 1
        self._frames.put(Frame(np.zeros((48, 64, 3), np.uint8), self._clock.now(), self._index))

    def read(self, timeout: float = DEFAULT_READ_TIMEOUT_S) -> Frame | None:
        try:
            return self._frames.get(timeout=timeout)
        except queue.Empty:
            return None

    @property
    def ended(self) -> bool:
        return self._closed.is_set()

    def stats(self) -> SourceStats:
        return SourceStats(frames_delivered=self._index, ended=self.ended)

    def close(self) -> None:
        self._closed.set()


class GatedFlight:
    """The app on the sim vehicle, headless, its control loop on a fake clock the test steps."""

    def __init__(self, tmp_path: Path, config: Config, vehicle: type[WallClockSim] = WallClockSim,
                 mode: Mode = Mode.MANUAL) -> None:
        self.clock = FakeClock()
        self.gate = TickGate(self.clock)
        self.camera = HandCamera(self.clock)
        self.sim = vehicle(config, clock=self.clock.now)
        self.vehicle = SpyBackend(self.sim)
        self.person = ScriptedPerson()
        options = FlightOptions(backend="sim", source="hand", out_dir=tmp_path, mode=mode, hud=False)
        self.flight = Flight(config, options, backend=self.vehicle, source=self.camera,  # type: ignore[arg-type]
                             process=self.person, clock=self.clock.now, sleep=self.gate.sleep)
        self._results: list[FlightResult] = []
        self._thread = threading.Thread(target=lambda: self._results.append(self.flight.run()), daemon=True)
        self._thread.start()
        self.gate.wait_parked()

    def press_and_tick(self, key: str) -> None:
        assert self.flight.press(key)
        self.gate.step()

    def show_a_frame(self) -> None:
        self.camera.push()
        assert wait_until(lambda: self.flight.worker.newest() is not None, WAIT_S), "no frame was perceived"

    def perceive(self, gesture: str | None = None) -> None:
        """One frame through perception, `gesture` recognised on it; the control loop reads nothing."""
        self.person.gesture = gesture
        done = self.flight.worker.frames + 1
        self.camera.push()
        assert wait_until(lambda: self.flight.worker.frames >= done, WAIT_S), "the frame was not perceived"

    def climb(self) -> None:
        """Takes off and ticks through the simulated climb on the fake clock, a fresh frame each tick."""
        self.show_a_frame()
        self.press_and_tick("t")
        for _ in range(400):
            if self.flight.loop.commander.phase is Phase.AIR and self.sim.telemetry().in_air:
                break
            self.perceive()
            self.gate.step()
        assert self.flight.loop.commander.phase is Phase.AIR and self.sim.telemetry().in_air

    def finish(self) -> FlightResult:
        assert self.flight.press("esc")
        self.gate.open()
        self._thread.join(WAIT_S)
        assert self._results, "the flight did not end"
        return self._results[0]
