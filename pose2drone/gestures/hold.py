"""Is the pose held? An arm sweeping through a gesture's shape on its way elsewhere is no gesture."""

from __future__ import annotations

import math
from collections import deque

from pose2drone.gestures.geometry import Point, norm, sub
from pose2drone.types import Joint, Skeleton

ARM_ENDS = (Joint.R_ELBOW, Joint.R_WRIST, Joint.L_ELBOW, Joint.L_WRIST)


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
    """Held when every elbow and wrist seen now was seen `window_s` ago too and moved no more
    than `max_motion` body sizes since then (None: always held). The window is in seconds, not
    frames: a slow sweep shows against pose noise only over a few tenths of a second."""

    def __init__(self, window_s: float, max_motion: float | None) -> None:
        self.window_s = window_s
        self.max_motion = max_motion
        self._history: deque[tuple[float, list[Point]]] = deque()

    def reset(self) -> None:
        self._history.clear()

    def update(self, skeleton: Skeleton | None, t: float) -> bool:
        if self.max_motion is None:
            return True
        if skeleton is None:
            self._history.clear()
            return False
        points: list[Point] = [tuple(p) for p in skeleton.xy.tolist()]  # type: ignore[misc]
        self._history.append((t, [points[j] for j in ARM_ENDS]))
        while len(self._history) > 1 and self._history[1][0] <= t - self.window_s:
            self._history.popleft()
        moved = []
        for now, then in zip(self._history[-1][1], self._history[0][1]):
            if math.isnan(now[0]):
                continue
            if math.isnan(then[0]):
                return False  # it came into view within the window: not yet seen still for it
            moved.append(norm(sub(now, then)))
        size = body_size_px(points)
        if not moved or math.isnan(size):
            return True  # nothing to judge by
        return max(moved) <= self.max_motion * size
