"""Cheese and the P key: the current full-resolution frame, saved with a timestamped name."""

from __future__ import annotations

import logging
import time
from pathlib import Path

import cv2
import numpy as np

log = logging.getLogger(__name__)


def save_photo(folder: Path, image: np.ndarray, wall_time: float | None = None) -> Path | None:
    """The path written, or None (logged) when the image could not be written."""
    stamp = time.time() if wall_time is None else wall_time
    name = time.strftime("photo-%Y%m%d-%H%M%S", time.localtime(stamp)) + f"-{int(stamp * 1000) % 1000:03d}.jpg"
    path = folder / name
    try:
        ok, data = cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, 95])
        if not ok:
            raise OSError("JPEG encoding failed")
        path.write_bytes(data.tobytes())
    except (OSError, cv2.error) as exc:
        log.warning("photo not saved to %s: %s", path, exc)
        return None
    return path
