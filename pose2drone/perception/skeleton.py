"""Geometry on COCO-18 skeletons: distances, angles, the head joints. NaN in, NaN out."""

from __future__ import annotations

import numpy as np

from pose2drone.types import Joint, Skeleton

HEAD_JOINTS = (Joint.NOSE, Joint.NECK, Joint.R_EYE, Joint.L_EYE, Joint.R_EAR, Joint.L_EAR)


def distance(skeleton: Skeleton, i: int, k: int) -> float:
    """d(i, k): pixel distance between two joints, NaN if either is unseen."""
    return float(np.hypot(*(skeleton.xy[i] - skeleton.xy[k])))


def angle_between(u: np.ndarray, v: np.ndarray) -> float:
    """Unsigned angle between two vectors in degrees (0..180), NaN for a zero or NaN vector."""
    nu, nv = float(np.hypot(*u)), float(np.hypot(*v))
    if not (nu > 0 and nv > 0):
        return float("nan")
    cos = float(np.dot(u, v)) / (nu * nv)
    return float(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))))


def joint_angle(skeleton: Skeleton, a: int, vertex: int, b: int) -> float:
    """Angle at `vertex` between the rays to `a` and `b`, in degrees (0..180)."""
    p = skeleton.xy
    return angle_between(p[a] - p[vertex], p[b] - p[vertex])


def head_points(skeleton: Skeleton) -> np.ndarray:
    """The seen head joints (nose, neck, eyes, ears) as an (n, 2) array."""
    idx = [j for j in HEAD_JOINTS if skeleton.seen(j)]
    return skeleton.xy[idx]
