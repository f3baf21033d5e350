"""Still photos: one image file, or every image under a folder (sorted by relative path)."""

from __future__ import annotations

import logging
import time
from pathlib import Path

import cv2
import numpy as np

from pose2drone.types import Frame
from pose2drone.video.source import DEFAULT_READ_TIMEOUT_S, FrameSource, SourceError, SourceStats

log = logging.getLogger(__name__)

IMAGE_SUFFIXES = frozenset({".jpg", ".jpeg", ".png", ".bmp", ".webp", ".tif", ".tiff"})


def is_image_path(path: Path) -> bool:
    return path.suffix.lower() in IMAGE_SUFFIXES


class ImageSource(FrameSource):
    """Frame.index is the position in `paths`, so `paths[frame.index]` names the photo; an
    unreadable file is skipped (a gap in the indices) and counted."""

    independent_frames = True

    def __init__(self, path: str | Path) -> None:
        root = Path(path)
        if root.is_dir():
            found = (p for p in root.rglob("*") if p.is_file() and is_image_path(p))
            self.paths: list[Path] = sorted(found, key=lambda p: p.relative_to(root).parts)
        elif root.is_file() and is_image_path(root):
            self.paths = [root]
        else:
            raise SourceError(f"{root} is neither a folder nor an image file")
        self._next = 0
        self._delivered = 0
        self._unreadable = 0

    def read(self, timeout: float = DEFAULT_READ_TIMEOUT_S) -> Frame | None:
        """The next readable photo, or None at the end; nothing waits, so `timeout` is unused."""
        while self._next < len(self.paths):
            index = self._next
            self._next += 1
            image = _load(self.paths[index])
            if image is None:
                self._unreadable += 1
                log.warning("skipping unreadable image %s", self.paths[index])
                continue
            self._delivered += 1
            return Frame(image=image, t=time.monotonic(), index=index)
        return None

    @property
    def ended(self) -> bool:
        return self._next >= len(self.paths)

    def stats(self) -> SourceStats:
        return SourceStats(
            frames_decoded=self._delivered,
            frames_delivered=self._delivered,
            files_unreadable=self._unreadable,
            ended=self.ended,
        )

    def close(self) -> None:
        self._next = len(self.paths)


def _load(path: Path) -> np.ndarray | None:
    """H×W×3 uint8 BGR (grey, alpha and 16-bit files converted), or None when unreadable."""
    try:
        data = np.frombuffer(path.read_bytes(), dtype=np.uint8)
    except OSError:
        return None
    if data.size == 0:
        return None
    try:
        # imdecode of the bytes, not imread: imread cannot open non-ASCII paths on Windows.
        image = cv2.imdecode(data, cv2.IMREAD_COLOR)
    except cv2.error:
        return None
    return image if image is not None and image.size else None
