"""For the fault-injection tests (tests/test_faults_*.py): a camera and a perception stand-in that
the test controls, faults injected from a thread at the right moment, and the app wired to them."""

from __future__ import annotations

import dataclasses
import threading
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from app_support import SpyBackend
from pose2drone.flight.flight import Flight, FlightOptions, FlightResult
from pose2drone.runtime.records import FrameRecord
from pose2drone.config import Config
from pose2drone.control.modes import Mode
from pose2drone.types import Frame, GestureEvent, Observation, Setpoint, Telemetry
from pose2drone.video.source import DEFAULT_READ_TIMEOUT_S, FrameSource, SourceStats

FRAME_SIZE = (48, 64)  # height, width: the stand-in perception never looks at the pixels
# Slack for a loaded two-core machine on top of what a timing limit allows by design.
SCHEDULING_SLACK_S = 0.15


def fault_config() -> Config:
    """The defaults, with the simulated drone climbing fast so the flights spend their time flying."""
    config = Config()
    return dataclasses.replace(config, sim=dataclasses.replace(config.sim, climb_mps=4.0))


class ScriptedCamera(FrameSource):
    """A live camera at `fps` whose faults the test sets: `lag_s` (each frame's capture time lies
    that far in the past), stall() (no more frames, but not ended: a hung camera), fail(why)
    (ended with a failure: a camera unplugged)."""

    live = True

    def __init__(self, fps: float = 30.0, lag_s: float = 0.0, size: tuple[int, int] = FRAME_SIZE) -> None:
        self.fps = fps
        self.size = size
        self.lag_s = lag_s
        self._closed = threading.Event()
        self._stalled = threading.Event()
        self._failure = ""
        self._start: float | None = None
        self._next = 0
        self.delivered: list[float] = []  # capture times handed out

    def stall(self) -> None:
        self._stalled.set()

    def fail(self, why: str) -> None:
        self._failure = why
        self._closed.set()

    def read(self, timeout: float = DEFAULT_READ_TIMEOUT_S) -> Frame | None:
        now = time.monotonic()
        if self._start is None:
            self._start = now
        if self._stalled.is_set():
            self._closed.wait(timeout)
            return None
        due = self._start + self._next / self.fps
        if due - now > timeout or self._closed.wait(max(0.0, due - now)):
            return None
        self._next = max(self._next + 1, int((time.monotonic() - self._start) * self.fps))  # newest only
        captured = time.monotonic() - self.lag_s
        self.delivered.append(captured)
        return Frame(np.zeros((*self.size, 3), np.uint8), captured, self._next)

    @property
    def ended(self) -> bool:
        return self._closed.is_set()

    def stats(self) -> SourceStats:
        return SourceStats(frames_delivered=len(self.delivered), ended=self.ended, failure=self._failure)

    def close(self) -> None:
        self._closed.set()


@dataclasses.dataclass
class ScriptedPerson:
    """Stands in for the perception pipeline: the user seen at `offset_x` (fraction of the width
    right of centre) and `distance_cm`, or nobody when `visible` is False; `gesture` is reported on
    every frame while set; each frame takes `work_s` to perceive."""

    offset_x: float = 0.15
    distance_cm: float = 260.0
    visible: bool = True
    gesture: str | None = None
    work_s: float = 0.0

    def __call__(self, frame: Frame, telemetry: Telemetry | None) -> FrameRecord:
        if self.work_s:
            time.sleep(self.work_s)
        event = GestureEvent(self.gesture, frame.t) if self.gesture else None
        if self.visible:
            observation = Observation(frame.t, self.offset_x, 0.0, self.distance_cm, event)
        else:
            observation = Observation(frame.t, gesture=event)
        return FrameRecord(frame.index, frame.t, time.monotonic(), frame.width, frame.height, (), None, "Front",
                           None, None, self.gesture, None, observation)


class Injection(threading.Thread):
    """Runs `fault()` once `ready()` holds (polled every 10 ms, for at most timeout_s); `t` is when."""

    def __init__(self, ready: Callable[[], bool], fault: Callable[[], object], timeout_s: float = 15.0) -> None:
        super().__init__(name="fault-injection", daemon=True)
        self._ready, self._fault, self._timeout_s = ready, fault, timeout_s
        self.t: float | None = None

    def run(self) -> None:
        deadline = time.monotonic() + self._timeout_s
        while not self._ready():
            if time.monotonic() > deadline:
                return
            time.sleep(0.01)
        self.t = time.monotonic()
        self._fault()


def moving_for(spy: SpyBackend, seconds: float) -> Callable[[], bool]:
    """Ready once the app has been sending motion for `seconds`."""
    def ready() -> bool:
        moving = [t for t, _, s in spy.named("send") if not s.is_zero]  # type: ignore[union-attr]
        return bool(moving) and time.monotonic() - moving[0] >= seconds
    return ready


def make_flight(tmp_path: Path, config: Config, spy: SpyBackend, source: FrameSource, process: Callable, *,
                duration_s: float, mode: Mode = Mode.FOLLOW, backend: str = "sim") -> Flight:
    """The app, headless, taking off at once."""
    options = FlightOptions(backend=backend, source="scripted", out_dir=tmp_path / "flight", mode=mode,
                            takeoff=True, hud=False, duration_s=duration_s)
    return Flight(config, options, backend=spy, source=source, process=process)  # type: ignore[arg-type]


def fly(tmp_path: Path, config: Config, spy: SpyBackend, source: FrameSource, process: Callable, *,
        duration_s: float, mode: Mode = Mode.FOLLOW, backend: str = "sim",
        faults: tuple[Injection, ...] = ()) -> FlightResult:
    """make_flight's flight, run with the faults injected while it flies."""
    return run(make_flight(tmp_path, config, spy, source, process, duration_s=duration_s, mode=mode,
                           backend=backend), faults)


def run(flight: Flight, faults: tuple[Injection, ...] = (), limit_s: float = 60.0) -> FlightResult:
    """flight.run() with the faults injected; a flight that has not returned after limit_s (a
    deadlock) fails the test instead of hanging it."""
    results: list[FlightResult] = []
    runner = threading.Thread(target=lambda: results.append(flight.run()), name="flight", daemon=True)
    for fault in faults:
        fault.start()
    runner.start()
    runner.join(limit_s)
    for fault in faults:
        fault.join(1.0)
    assert results, f"the flight did not return within {limit_s} s"
    return results[0]


def sends(spy: SpyBackend, after: float = -np.inf) -> list[tuple[float, Setpoint]]:
    """Every setpoint the app gave the backend after `after`, a hold() as the zero it is."""
    calls = sorted(spy.named("send") + spy.named("hold"), key=lambda call: call[0])
    return [(t, arg if name == "send" else Setpoint()) for t, name, arg in calls if t > after]  # type: ignore[misc]


def zero_from(spy: SpyBackend, after: float) -> float | None:
    """When the app began giving only zero setpoints, after `after`; None if it never did."""
    start = None
    for t, setpoint in sends(spy, after):
        if not setpoint.is_zero:
            start = None
        elif start is None:
            start = t
    return start
