"""The rotated square region of interest around a person, and the affine maps in and out of it."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

# The alignment vector (hip centre -> scale point) is turned to point straight up in the crop.
TARGET_ANGLE_RAD = math.pi / 2


@dataclass(frozen=True)
class Roi:
    cx: float
    cy: float
    size: float  # side of the square, pixels
    rotation: float  # radians; positive turns the crop's "up" clockwise in the image

    @classmethod
    def from_alignment(cls, center: np.ndarray, scale_point: np.ndarray, enlarge: float) -> Roi:
        """BlazePose's ROI: centred on the hip centre, side = 2·|scale point − centre|·enlarge."""
        dx, dy = float(scale_point[0] - center[0]), float(scale_point[1] - center[1])
        rotation = TARGET_ANGLE_RAD - math.atan2(-dy, dx)
        rotation = (rotation + math.pi) % (2 * math.pi) - math.pi
        size = 2.0 * math.hypot(dx, dy) * enlarge
        return cls(float(center[0]), float(center[1]), size, rotation)

    def crop_to_image(self, crop_size: int) -> np.ndarray:
        """2×3 affine matrix taking crop pixel coordinates to image pixel coordinates."""
        c, s = math.cos(self.rotation), math.sin(self.rotation)
        k = self.size / crop_size
        linear = np.array([[c * k, -s * k], [s * k, c * k]])
        origin = np.array([self.cx, self.cy]) - linear @ np.array([crop_size / 2.0, crop_size / 2.0])
        return np.hstack([linear, origin[:, None]])

    def axis_aligned_box(self) -> tuple[float, float, float, float]:
        half = self.size / 2.0
        return (self.cx - half, self.cy - half, self.cx + half, self.cy + half)

    @property
    def usable(self) -> bool:
        return math.isfinite(self.size) and self.size >= 8.0 and math.isfinite(self.cx) and math.isfinite(self.cy)
