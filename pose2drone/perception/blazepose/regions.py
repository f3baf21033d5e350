"""Where the detector looks: the whole frame, and overlapping square tiles for people far away.

Letterboxed to 224 px, a person 4 m from a 640×480 camera is about 40 px tall and the detector
misses them; a tile of 0.6 of the frame height sees them 1.7 times larger.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Region:
    x0: int
    y0: int
    x1: int
    y1: int


def _starts(length: int, side: int, overlap: float) -> list[int]:
    if side >= length:
        return [0]
    count = math.ceil((length - side) / (side * (1.0 - overlap))) + 1
    step = (length - side) / (count - 1)
    return [round(i * step) for i in range(count)]


def detection_tiles(width: int, height: int, fraction: float, overlap: float) -> list[Region]:
    """Square tiles of side fraction·min(width, height) covering the frame with the given overlap."""
    if fraction <= 0 or fraction >= 1:
        return []
    side = max(1, round(min(width, height) * fraction))
    return [Region(x, y, x + side, y + side)
            for y in _starts(height, side, overlap) for x in _starts(width, side, overlap)]
