"""A camera through OpenCV: a webcam index, or any stream URL OpenCV opens."""

from __future__ import annotations

import threading
import time

import cv2

from pose2drone.config import VideoConfig
from pose2drone.video.live import LiveSource
from pose2drone.video.source import SourceError, SourceStats


class CameraSource(LiveSource):
    def __init__(
        self, device: int | str, *, stall_timeout_s: float = VideoConfig.stall_timeout_s
    ) -> None:
        super().__init__(f"camera:{device}", stall_timeout_s)
        self._capture = cv2.VideoCapture(device)
        if not self._capture.isOpened():
            self._capture.release()
            raise SourceError(f"cannot open camera {device!r}")
        self._start()

    def _read_loop(self, stop: threading.Event) -> None:
        # The reader grabs continuously, so OpenCV's own buffer never holds old frames; a read
        # blocks one frame interval at most, which is how often `stop` is looked at.
        while not stop.is_set():
            ok, image = self._capture.read()
            if not ok:
                return  # unplugged, or the end of a stream
            # Driver timestamps differ by backend; the time the frame reached us is uniform.
            self._slot.put(image, time.monotonic())

    def _release(self) -> None:
        self._capture.release()

    def _own_stats(self) -> SourceStats:
        return SourceStats()
