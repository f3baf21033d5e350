"""Skeletons drawn on a frame, for `perceive --annotate` and the HUD."""

from __future__ import annotations

import cv2
import numpy as np

from pose2drone.types import Joint, Skeleton, View

# OpenPose's COCO-18 limbs.
LIMBS = (
    (Joint.NECK, Joint.R_SHOULDER), (Joint.R_SHOULDER, Joint.R_ELBOW), (Joint.R_ELBOW, Joint.R_WRIST),
    (Joint.NECK, Joint.L_SHOULDER), (Joint.L_SHOULDER, Joint.L_ELBOW), (Joint.L_ELBOW, Joint.L_WRIST),
    (Joint.NECK, Joint.R_HIP), (Joint.R_HIP, Joint.R_KNEE), (Joint.R_KNEE, Joint.R_ANKLE),
    (Joint.NECK, Joint.L_HIP), (Joint.L_HIP, Joint.L_KNEE), (Joint.L_KNEE, Joint.L_ANKLE),
    (Joint.NECK, Joint.NOSE), (Joint.NOSE, Joint.R_EYE), (Joint.R_EYE, Joint.R_EAR),
    (Joint.NOSE, Joint.L_EYE), (Joint.L_EYE, Joint.L_EAR),
)
RIGHT_SIDE = (0, 0, 255)  # BGR red: the person's right
LEFT_SIDE = (255, 128, 0)  # blue: the person's left
CENTRE = (0, 220, 0)


def _limb_colour(a: Joint, b: Joint) -> tuple[int, int, int]:
    names = a.name + b.name
    if "R_" in names:
        return RIGHT_SIDE
    if "L_" in names:
        return LEFT_SIDE
    return CENTRE


def draw_skeleton(image: np.ndarray, skeleton: Skeleton, label: str = "") -> None:
    """Draws in place: limbs between seen joints, joints as dots, the label above the head."""
    scale = max(1, round(max(image.shape[:2]) / 640))
    for a, b in LIMBS:
        if skeleton.seen(a) and skeleton.seen(b):
            p, q = skeleton.xy[a].round().astype(int), skeleton.xy[b].round().astype(int)
            cv2.line(image, tuple(p), tuple(q), _limb_colour(a, b), 2 * scale, cv2.LINE_AA)
    seen = skeleton.confidence > 0
    for point in skeleton.xy[seen].round().astype(int):
        cv2.circle(image, tuple(point), 3 * scale, (255, 255, 255), -1, cv2.LINE_AA)
    if label and seen.any():
        top = skeleton.xy[seen]
        anchor = (int(top[:, 0].min()), max(12 * scale, int(top[:, 1].min()) - 8 * scale))
        cv2.putText(image, label, anchor, cv2.FONT_HERSHEY_SIMPLEX, 0.5 * scale, (255, 255, 255),
                    scale, cv2.LINE_AA)


def person_label(skeleton: Skeleton, view: View) -> str:
    return f"#{skeleton.track_id} {view.value}"
