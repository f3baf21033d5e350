"""The app's worker threads: perception on the newest frame, and the vehicle commands that block
(takeoff, land) so that the control loop never does. Each records why it stopped."""

from __future__ import annotations

import logging
import queue
import threading
import time
from collections.abc import Callable

from pose2drone.runtime.records import FrameRecord
from pose2drone.types import Frame, Telemetry
from pose2drone.video.source import FrameSource

log = logging.getLogger(__name__)

READ_TIMEOUT_S = 0.2


class PerceptionWorker(threading.Thread):
    """Reads the source, runs `process(frame, telemetry)` and keeps only the newest result.
    `on_result(frame, record)` sees every result (the log, the HUD). A raised exception ends the
    thread with `failure` set; the control loop sees it and stops the vehicle."""

    def __init__(self, source: FrameSource, process: Callable[[Frame, Telemetry | None], FrameRecord],
                 telemetry: Callable[[], Telemetry | None],
                 on_result: Callable[[Frame, FrameRecord], None]) -> None:
        super().__init__(name="pose2drone-perception", daemon=True)
        self._source = source
        self._process = process
        self._telemetry = telemetry
        self._on_result = on_result
        self._lock = threading.Lock()
        self._newest: tuple[Frame, FrameRecord] | None = None
        self._stopping = threading.Event()
        self.failure: str | None = None
        self.frames = 0

    def newest(self) -> tuple[Frame, FrameRecord] | None:
        with self._lock:
            return self._newest

    @property
    def source_ended(self) -> bool:
        return self._source.ended

    def run(self) -> None:
        try:
            while not self._stopping.is_set() and not self._source.ended:
                frame = self._source.read(READ_TIMEOUT_S)
                if frame is None or self._stopping.is_set():
                    continue
                record = self._process(frame, self._telemetry())
                with self._lock:
                    self._newest = (frame, record)
                self.frames += 1
                self._on_result(frame, record)
        except Exception as exc:  # noqa: BLE001 - any fault here must stop the vehicle, not the process
            self.failure = f"perception worker crashed: {type(exc).__name__}: {exc}"
            log.exception("perception worker crashed")

    def stop(self, timeout: float = 2.0) -> None:
        self._stopping.set()
        self._source.close()
        self.join(timeout)


class CommandRunner(threading.Thread):
    """Runs blocking vehicle calls one after another; a failure is reported, never raised."""

    def __init__(self, on_error: Callable[[str], None]) -> None:
        super().__init__(name="pose2drone-commands", daemon=True)
        self._jobs: queue.Queue[tuple[str, Callable[[], object]] | None] = queue.Queue()
        self._on_error = on_error
        self._idle = threading.Event()
        self._idle.set()

    def submit(self, name: str, job: Callable[[], object]) -> None:
        self._idle.clear()
        self._jobs.put((name, job))

    def wait_idle(self, timeout: float) -> bool:
        return self._idle.wait(timeout)

    def run(self) -> None:
        while True:
            item = self._jobs.get()
            if item is None:
                return
            name, job = item
            started = time.monotonic()
            try:
                job()
            except Exception as exc:  # noqa: BLE001 - a refused or failed command is reported, the loop goes on
                self._on_error(f"{name} failed after {time.monotonic() - started:.1f} s: {type(exc).__name__}: {exc}")
            if self._jobs.empty():
                self._idle.set()

    def stop(self, timeout: float = 2.0) -> None:
        self._jobs.put(None)
        self.join(timeout)
