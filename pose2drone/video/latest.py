"""A one-slot holder between a reader thread and its consumer: the newest frame wins.

A queue would hand a slow consumer ever older frames (users of Tello libraries report seconds of
lag from exactly that); here a frame the consumer did not take in time is replaced and counted.
"""

from __future__ import annotations

import threading
import time

import numpy as np

from pose2drone.types import Frame


class LatestFrameSlot:
    def __init__(self) -> None:
        self._cond = threading.Condition()
        self._frame: Frame | None = None
        self._closed = False
        self._published = 0
        self._delivered = 0
        self._dropped = 0
        self._last_put_t: float | None = None

    def put(self, image: np.ndarray, t: float) -> None:
        """Publish a frame; its index counts every frame published, so gaps show the drops."""
        with self._cond:
            if self._frame is not None:
                self._dropped += 1
            self._frame = Frame(image=image, t=t, index=self._published)
            self._published += 1
            self._last_put_t = time.monotonic()
            self._cond.notify_all()

    def take(self, timeout: float) -> Frame | None:
        """The newest frame not yet taken, waiting at most `timeout` seconds for one."""
        deadline = time.monotonic() + max(0.0, timeout)
        with self._cond:
            while self._frame is None and not self._closed:
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    return None
                self._cond.wait(remaining)
            frame, self._frame = self._frame, None
            if frame is not None:
                self._delivered += 1
            return frame

    def close(self) -> None:
        """No more frames will come; wakes a waiting consumer. A frame still held can be taken."""
        with self._cond:
            self._closed = True
            self._cond.notify_all()

    @property
    def exhausted(self) -> bool:
        with self._cond:
            return self._closed and self._frame is None

    def seconds_since_put(self) -> float | None:
        with self._cond:
            return None if self._last_put_t is None else time.monotonic() - self._last_put_t

    def counts(self) -> tuple[int, int, int]:
        """(published, delivered, dropped as stale)."""
        with self._cond:
            return self._published, self._delivered, self._dropped
