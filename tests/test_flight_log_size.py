"""The log's size (issue 22): with the camera as H.264, a minute of 960×720 video at 30 FPS of a
moving scene stays under 15 MB (one JPEG a frame made about 90 MB a minute). Two seconds written
through the real FlightLog, every picture waited for (none left out), the file measured."""

from __future__ import annotations

import threading

import cv2
import numpy as np

from pose2drone.config import Config
from pose2drone.flightlog.writer import FlightLog
from pose2drone.runtime.records import FrameRecord
from pose2drone.types import Observation

WIDTH, HEIGHT, FPS, SECONDS = 960, 720, 30, 2
HANG_GUARD_S = 60.0  # a bound on a hang only: each picture is waited for by its event


def moving_scene(i: int) -> np.ndarray:
    """Gradients and discs, sliding 3 px right and 1 px down a frame: detail that moves."""
    y, x = np.mgrid[0:HEIGHT, 0:WIDTH]
    image = np.stack([x * 255 // WIDTH, y * 255 // HEIGHT, (x + y) % 256], axis=-1).astype(np.uint8)
    rng = np.random.default_rng(1)
    for _ in range(40):
        centre, radius = (int(rng.integers(0, WIDTH)), int(rng.integers(0, HEIGHT))), int(rng.integers(10, 80))
        cv2.circle(image, centre, radius, tuple(int(c) for c in rng.integers(0, 255, 3)), -1)
    return np.roll(image, (i, 3 * i), axis=(0, 1))


def test_a_minute_of_moving_camera_is_under_15_mb(tmp_path) -> None:
    stored = threading.Semaphore(0)
    units: list[bytes] = []

    def tap(t: float, unit: bytes) -> None:
        units.append(unit)
        stored.release()

    log = FlightLog(tmp_path / "flight.mcap", Config(), {"backend": "sim"}, video_tap=tap)
    for i in range(FPS * SECONDS):
        t = 100.0 + i / FPS
        log.frame(FrameRecord(i, t, t + 0.04, WIDTH, HEIGHT, (), None, "Front", None, None, None, None,
                              Observation(t)), moving_scene(i))
        assert stored.acquire(timeout=HANG_GUARD_S)
    log.close()
    assert len(units) == FPS * SECONDS and log.images_dropped == 0
    mb_per_min = (tmp_path / "flight.mcap").stat().st_size / 1e6 * 60 / SECONDS
    assert mb_per_min <= 15, mb_per_min
