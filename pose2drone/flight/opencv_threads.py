"""OpenCV's thread pool for a flight: one setting for the whole process, applied when the flight
starts (and by the benchmarks that measure what a flight spends)."""

from __future__ import annotations

import cv2

from pose2drone.config import AppConfig


def share_the_cores(app: AppConfig) -> None:
    """OpenCV's pool as app.opencv_threads says; 0 leaves OpenCV's own default."""
    if app.opencv_threads:
        cv2.setNumThreads(app.opencv_threads)
