"""Head box from the head joints, and the face square inside it that the face model reads."""

from __future__ import annotations

import numpy as np

from pose2drone.perception.skeleton import head_points
from pose2drone.types import Box, Joint, Skeleton

FACE_JOINTS = (Joint.NOSE, Joint.R_EYE, Joint.L_EYE, Joint.R_EAR, Joint.L_EAR)
# The face square against the face joints, matched by eye to dlib's own detector on the face photos:
# its side is 1.2x the wider of the ear span and 2.5 eye spans, its centre 70% of the way from
# the eyes down to the nose.
FACE_SIDE_PER_SPAN = 1.2
EYE_SPANS_PER_FACE = 2.5
CENTRE_TOWARDS_NOSE = 0.7
# A face square less than this much inside the image gives no embedding.
MIN_FACE_INSIDE = 0.6


def head_box(skeleton: Skeleton, margin: float) -> Box | None:
    """The bounding box of the head joints' hull, widened on each side by `margin` of its longer
    side; None when fewer than two distinct head joints are seen (no size to speak of)."""
    points = head_points(skeleton)
    if len(points) < 2:
        return None
    lo, hi = points.min(axis=0), points.max(axis=0)
    pad = margin * float(max(hi - lo))
    box = Box(float(lo[0]) - pad, float(lo[1]) - pad, float(hi[0]) + pad, float(hi[1]) + pad)
    return box if box.width > 0 and box.height > 0 else None


def face_box(skeleton: Skeleton, image_width: int, image_height: int, min_side_px: float) -> Box | None:
    """The square where the face is, when there is a face to see: nose and both eyes seen, big
    enough, and mostly inside the image. None from the back, from the side, or cut off."""
    if not all(skeleton.seen(j) for j in (Joint.NOSE, Joint.R_EYE, Joint.L_EYE)):
        return None
    xy = skeleton.xy
    face = np.array([xy[j] for j in FACE_JOINTS if skeleton.seen(j)])
    span = max(float(np.ptp(face[:, 0])), EYE_SPANS_PER_FACE * float(np.hypot(*(xy[Joint.R_EYE] - xy[Joint.L_EYE]))))
    side = FACE_SIDE_PER_SPAN * span
    if not side >= min_side_px:
        return None
    eyes = (xy[Joint.R_EYE] + xy[Joint.L_EYE]) / 2
    cx, cy = eyes + CENTRE_TOWARDS_NOSE * (xy[Joint.NOSE] - eyes)
    box = Box(cx - side / 2, cy - side / 2, cx + side / 2, cy + side / 2)
    inside = Box(max(box.x0, 0.0), max(box.y0, 0.0), min(box.x1, float(image_width)), min(box.y1, float(image_height)))
    if not (inside.width > 0 and inside.height > 0) or inside.area < MIN_FACE_INSIDE * box.area:
        return None
    return box
