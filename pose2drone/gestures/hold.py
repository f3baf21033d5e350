"""Is the pose held? An arm sweeping through a gesture's shape on its way elsewhere is no gesture."""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from pose2drone.gestures.geometry import Point, norm, sub
from pose2drone.gestures.temporal import TIME_EPSILON_S
from pose2drone.types import Joint, Skeleton

ARM_ENDS = (Joint.R_ELBOW, Joint.R_WRIST, Joint.L_ELBOW, Joint.L_WRIST)
# Arms are judged from the shoulders: the drone yawing, climbing or drifting moves the whole
# person in the image, which is no arm motion.
SHOULDER_LINE = (Joint.NECK, Joint.R_SHOULDER, Joint.L_SHOULDER)


def body_size_px(points: list[Point]) -> float:
    """A size that survives any heading: the longest of the shoulder width, the neck-to-hip
    length and twice the nose-to-neck length (all about a quarter of the height); NaN if none."""
    neck = points[Joint.NECK]
    hips = [p for p in (points[Joint.R_HIP], points[Joint.L_HIP]) if not math.isnan(p[0])]
    mid_hip = (sum(p[0] for p in hips) / len(hips), sum(p[1] for p in hips) / len(hips)) if hips else (math.nan, math.nan)
    spans = [norm(sub(points[Joint.R_SHOULDER], points[Joint.L_SHOULDER])), norm(sub(mid_hip, neck)),
             2.0 * norm(sub(points[Joint.NOSE], neck))]
    return max((s for s in spans if not math.isnan(s)), default=math.nan)


class HoldCheck:
    """Held when every elbow and wrist seen now was seen `window_s` ago too and, over that window,
    kept within a box whose diagonal is at most `max_speed` × `window_s` body sizes of the
    shoulders (None: always held). Each position is first averaged over the last `smoothing_s`,
    which pose noise does not survive but an arm waving at 0.5-2 Hz does. The whole path counts,
    not only its ends: an arm compared across a turnaround of its wave looks still."""

    def __init__(self, window_s: float, smoothing_s: float, max_speed: float | None) -> None:
        self.window_s = window_s
        self.smoothing_s = smoothing_s
        self.max_speed = max_speed
        self._raw: deque[tuple[float, np.ndarray]] = deque()
        self._smoothed: deque[tuple[float, np.ndarray]] = deque()

    def reset(self) -> None:
        self._raw.clear()
        self._smoothed.clear()

    def update(self, skeleton: Skeleton | None, t: float) -> bool:
        if self.max_speed is None:
            return True
        if skeleton is None:
            self.reset()
            return False
        line = skeleton.xy[list(SHOULDER_LINE)]
        seen_line = ~np.isnan(line[:, 0])
        # No shoulder line seen: NaN (without nanmean's warning, whose filter is process-wide).
        shoulders = line[seen_line].mean(axis=0) if seen_line.any() else np.full(2, np.nan)
        arms = skeleton.xy[list(ARM_ENDS)] - shoulders  # NaN where unseen
        self._raw.append((t, arms))
        while len(self._raw) > 1 and self._raw[0][0] <= t - self.smoothing_s + TIME_EPSILON_S:
            self._raw.popleft()
        raw = np.stack([p for _, p in self._raw])
        with np.errstate(invalid="ignore"):  # a joint unseen throughout: NaN
            mean = np.nansum(raw, axis=0) / (~np.isnan(raw)).sum(axis=0)
        self._smoothed.append((t, mean))
        while len(self._smoothed) > 1 and self._smoothed[1][0] <= t - self.window_s + TIME_EPSILON_S:
            self._smoothed.popleft()
        if self._smoothed[0][0] > t - self.window_s + TIME_EPSILON_S:
            return False  # not yet watched for a whole window
        path = np.stack([p for _, p in self._smoothed])
        seen = ~np.isnan(arms[:, 0])
        if np.isnan(path[0, seen, 0]).any():
            return False  # it came into view within the window: not yet seen still for it
        size = body_size_px([tuple(p) for p in skeleton.xy.tolist()])  # type: ignore[misc]
        if not seen.any() or math.isnan(size):
            return True  # nothing to judge by
        extent = np.linalg.norm(np.nanmax(path[:, seen], axis=0) - np.nanmin(path[:, seen], axis=0), axis=1)
        return float(extent.max()) <= self.max_speed * self.window_s * size
