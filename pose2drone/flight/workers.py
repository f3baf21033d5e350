"""The app's perception worker: perception on the newest frame, on a thread of its own, so that
the control loop never waits on the camera. It records why it stopped. (The vehicle commands
that block have theirs in runtime/command_runner.py, shared with the simulator.)"""

from __future__ import annotations

import dataclasses
import logging
import threading
from collections.abc import Callable

from pose2drone.runtime.records import FrameRecord
from pose2drone.types import Frame, Telemetry
from pose2drone.video.source import FrameSource

log = logging.getLogger(__name__)

READ_TIMEOUT_S = 0.2


class PerceptionWorker(threading.Thread):
    """Reads the source, runs `process(frame, telemetry)` and keeps only the newest result, except
    that a gesture is an event, not a state: one the control loop has not read yet rides on the
    results after it until it is read (a slow frame's gesture followed at once by a quick frame
    would otherwise be overwritten between two ticks and never flown).
    `on_result(frame, record)` sees every result as perceived (the log, the HUD). A raised
    exception ends the thread with `failure` set; the control loop sees it and stops the vehicle."""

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
        self._newest_read = True
        self._stopping = threading.Event()
        self.failure: str | None = None
        self.frames = 0

    def newest(self) -> tuple[Frame, FrameRecord] | None:
        with self._lock:
            self._newest_read = True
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
                    self._newest = (frame, self._with_unread_gesture(record))
                    self._newest_read = False
                self.frames += 1
                self._on_result(frame, record)
        except Exception as exc:  # noqa: BLE001 - any fault here must stop the vehicle, not the process
            self.failure = f"perception worker crashed: {type(exc).__name__}: {exc}"
            log.exception("perception worker crashed")

    def _with_unread_gesture(self, record: FrameRecord) -> FrameRecord:
        """The record, carrying the gesture of the one it replaces if the loop never read that one."""
        if self._newest_read or self._newest is None:
            return record
        observation = record.observation.carrying_gesture_of(self._newest[1].observation)
        return record if observation is record.observation else dataclasses.replace(record, observation=observation)

    def stop(self, timeout: float = 2.0) -> None:
        self._stopping.set()
        self._source.close()
        self.join(timeout)
