"""A skeleton as a learned classifier reads it: the upper body's joints centred on the neck and
scaled by the body size (hold.py's: it survives any heading), each with a seen flag; the view
as a one-hot beside them (a side gesture means nothing from the front). The learned profile
reads each joint's depth beside them (with_depth); a user's taught gestures, the image alone."""

from __future__ import annotations

import numpy as np

from pose2drone.gestures.classifier import with_shoulder_line
from pose2drone.gestures.geometry import trusted_points, trusted_points_3d
from pose2drone.gestures.hold import body_size_px
from pose2drone.types import Joint, Skeleton, View

# The joints a gesture is made of (legs say nothing about arms, and are often cropped).
UPPER_BODY = (Joint.NOSE, Joint.NECK, Joint.R_SHOULDER, Joint.R_ELBOW, Joint.R_WRIST, Joint.L_SHOULDER,
              Joint.L_ELBOW, Joint.L_WRIST, Joint.R_HIP, Joint.L_HIP)
VIEWS = (View.FRONT, View.SIDE, View.BACK, View.AMBIGUOUS)
FEATURES = 3 * len(UPPER_BODY) + len(VIEWS)
# The depth block: each joint's depth from the neck's in body sizes, then a flag that the skeleton has depth.
DEPTH_FEATURES = len(UPPER_BODY) + 1
# Without the neck and both shoulders and one arm nothing is read.
NEEDED = (Joint.NECK, Joint.R_SHOULDER, Joint.L_SHOULDER)


def _upper_body(skeleton: Skeleton, min_confidence: float, complete: bool = False) -> tuple[np.ndarray, float] | None:
    """The trusted points and the body size, or None where the joints a gesture needs are unseen;
    complete: a missing neck or shoulder put back from the other two (an arm across the body hides
    a shoulder)."""
    trusted = trusted_points(skeleton, min_confidence)
    points = np.asarray(with_shoulder_line(trusted) if complete else trusted, dtype=np.float64)
    if np.isnan(points[list(NEEDED)]).any():
        return None
    size = body_size_px([tuple(p) for p in points.tolist()])  # type: ignore[misc]
    return (points, size) if size > 0 else None


def _row(points: np.ndarray, size: float, view: View) -> np.ndarray:
    upper = (points[list(UPPER_BODY)] - points[Joint.NECK]) / size
    seen = np.isfinite(upper).all(axis=1)
    row = np.zeros(FEATURES, dtype=np.float32)
    row[: 2 * len(UPPER_BODY)] = np.where(seen[:, None], upper, 0.0).ravel()
    row[2 * len(UPPER_BODY): 3 * len(UPPER_BODY)] = seen
    row[3 * len(UPPER_BODY) + VIEWS.index(view)] = 1.0
    return row


def features(skeleton: Skeleton, view: View, min_confidence: float) -> np.ndarray | None:
    """The feature row, or None where the joints a gesture needs are unseen."""
    body = _upper_body(skeleton, min_confidence)
    return None if body is None else _row(*body, view)


def depth_block(depth: np.ndarray | None, size: float) -> np.ndarray:
    """Zero where the pose step estimates no depth (OpenPose) or the neck has none: the image alone
    then decides, as the model was also trained to."""
    block = np.zeros(DEPTH_FEATURES, dtype=np.float32)
    if depth is None or not np.isfinite(depth[Joint.NECK]):
        return block
    z = (depth[list(UPPER_BODY)] - depth[Joint.NECK]) / size
    block[:-1] = np.where(np.isfinite(z), z, 0.0)
    block[-1] = 1.0
    return block


def with_depth(skeleton: Skeleton, view: View, min_confidence: float) -> np.ndarray | None:
    """features() of the skeleton with its shoulder line completed (in depth too), and the depth
    block after it (FEATURES + DEPTH_FEATURES); None as features()."""
    body = _upper_body(skeleton, min_confidence, complete=True)
    if body is None:
        return None
    points_3d = trusted_points_3d(skeleton, min_confidence)
    depth = None if points_3d is None else np.asarray(with_shoulder_line(points_3d), dtype=np.float64)[:, 2]
    return np.concatenate([_row(*body, view), depth_block(depth, body[1])])


def mirrored(rows: np.ndarray) -> np.ndarray:
    """The same poses seen from behind: image x flipped, each joint keeping its own side (a pose
    estimator names the person's right arm right from either side); front and back swap."""
    out = np.array(rows, dtype=np.float32, copy=True)
    n = len(UPPER_BODY)
    out[:, 0: 2 * n: 2] *= -1.0
    front, back = 3 * n + VIEWS.index(View.FRONT), 3 * n + VIEWS.index(View.BACK)
    out[:, [front, back]] = out[:, [back, front]]
    return out
