"""Base of the live sources: one reader thread owned by the source feeds a newest-frame slot."""

from __future__ import annotations

import logging
import threading
import time
from abc import abstractmethod
from dataclasses import replace

from pose2drone.types import Frame
from pose2drone.video.latest import LatestFrameSlot
from pose2drone.video.source import DEFAULT_READ_TIMEOUT_S, FrameSource, SourceStats

log = logging.getLogger(__name__)

# How long close() waits for the reader; readers poll their stop flag far more often than this.
_JOIN_TIMEOUT_S = 2.0


class LiveSource(FrameSource):
    live = True

    def __init__(self, thread_name: str, stall_timeout_s: float) -> None:
        self._slot = LatestFrameSlot()
        self._stop = threading.Event()
        self._stall_timeout_s = stall_timeout_s
        self._opened_t = time.monotonic()
        self._failure = ""
        self._thread = threading.Thread(target=self._reader, name=thread_name, daemon=True)

    def _start(self) -> None:
        """Called by a subclass once its device is open."""
        self._thread.start()

    @abstractmethod
    def _read_loop(self, stop: threading.Event) -> None:
        """Publish frames with self._slot.put() until `stop` is set or the device ends; poll
        `stop` at least every few hundred milliseconds."""

    @abstractmethod
    def _release(self) -> None:
        """Free the device; runs on the reader thread once its loop is over."""

    @abstractmethod
    def _own_stats(self) -> SourceStats:
        """The subclass's counters; the frame counts of the slot are filled in here."""

    def _reader(self) -> None:
        try:
            self._read_loop(self._stop)
        except Exception as exc:  # a fault in the reader itself: surface it, do not die silently
            log.exception("%s: reader stopped", self._thread.name)
            self._failure = f"{type(exc).__name__}: {exc}"
        finally:
            self._release()
            self._slot.close()

    def read(self, timeout: float = DEFAULT_READ_TIMEOUT_S) -> Frame | None:
        return self._slot.take(timeout)

    @property
    def ended(self) -> bool:
        return self._slot.exhausted

    def stats(self) -> SourceStats:
        published, delivered, dropped = self._slot.counts()
        since = self._slot.seconds_since_put()
        if since is None:
            since = time.monotonic() - self._opened_t
        return replace(
            self._own_stats(),
            frames_decoded=published,
            frames_delivered=delivered,
            frames_dropped_stale=dropped,
            stalled=since > self._stall_timeout_s,
            ended=self.ended,
            failure=self._failure,
        )

    def close(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(_JOIN_TIMEOUT_S)
        self._slot.close()
