"""Plane geometry on plain float pairs: recognising one skeleton must cost well under 0.2 ms,
and numpy's per-call overhead on 2-vectors alone would spend that (NaN in, NaN out)."""

from __future__ import annotations

import math

import numpy as np

from pose2drone.types import Joint, Skeleton

Point = tuple[float, float]
Point3 = tuple[float, float, float]  # image x, y and the pose step's depth, all in pixels
IMAGE_DOWN: Point = (0.0, 1.0)
IMAGE_UP: Point = (0.0, -1.0)


def trusted_points(skeleton: Skeleton, min_confidence: float) -> list[Point]:
    """The 18 joints as (x, y), NaN where unseen or below the confidence threshold."""
    xy = np.where((skeleton.confidence > min_confidence)[:, None], skeleton.xy, np.nan)
    return [tuple(p) for p in xy.tolist()]  # type: ignore[misc]


def trusted_points_3d(skeleton: Skeleton, min_confidence: float) -> list[Point3] | None:
    """The 18 joints as (x, y, depth), NaN where unseen or too weak; None without depth."""
    if skeleton.depth is None:
        return None
    xyz = np.column_stack([skeleton.xy, skeleton.depth])
    xyz = np.where((skeleton.confidence > min_confidence)[:, None], xyz, np.nan)
    return [tuple(p) for p in xyz.tolist()]  # type: ignore[misc]


def sub(a: Point, b: Point) -> Point:
    return a[0] - b[0], a[1] - b[1]


def norm(v: Point) -> float:
    return math.hypot(v[0], v[1])


def angle_deg(u: Point, v: Point) -> float:
    """Unsigned angle between two vectors (0..180), NaN for a zero or NaN vector."""
    nu, nv = norm(u), norm(v)
    if not (nu > 0 and nv > 0):
        return math.nan
    cos = (u[0] * v[0] + u[1] * v[1]) / (nu * nv)
    return math.degrees(math.acos(max(-1.0, min(1.0, cos))))


def torso_down(points: list[Point]) -> Point | None:
    """Neck to the mid-hip (or to the one hip seen); None without a neck or a hip."""
    hips = [p for p in (points[Joint.R_HIP], points[Joint.L_HIP]) if not math.isnan(p[0])]
    neck = points[Joint.NECK]
    if not hips or math.isnan(neck[0]):
        return None
    return sum(p[0] for p in hips) / len(hips) - neck[0], sum(p[1] for p in hips) / len(hips) - neck[1]
