"""BlazePose's 33 points to the 18 OpenPose/COCO joints of the paper."""

from __future__ import annotations

import numpy as np

from pose2drone.perception.blazepose.landmarks import Landmarks
from pose2drone.types import NUM_JOINTS, Joint, Skeleton

# COCO-18 joint -> BlazePose index (the neck has none: it is the shoulders' midpoint).
BLAZEPOSE_INDEX = {
    Joint.NOSE: 0,
    Joint.R_SHOULDER: 12, Joint.R_ELBOW: 14, Joint.R_WRIST: 16,
    Joint.L_SHOULDER: 11, Joint.L_ELBOW: 13, Joint.L_WRIST: 15,
    Joint.R_HIP: 24, Joint.R_KNEE: 26, Joint.R_ANKLE: 28,
    Joint.L_HIP: 23, Joint.L_KNEE: 25, Joint.L_ANKLE: 27,
    Joint.R_EYE: 5, Joint.L_EYE: 2, Joint.R_EAR: 8, Joint.L_EAR: 7,
}
_COCO = np.array(list(BLAZEPOSE_INDEX.keys()), dtype=int)
_BLAZE = np.array(list(BLAZEPOSE_INDEX.values()), dtype=int)


def to_skeleton(landmarks: Landmarks, image_shape: tuple[int, ...], min_visibility: float,
                track_id: int) -> Skeleton:
    """A joint is kept when the model calls it visible and it lies inside the image; else unseen."""
    height, width = image_shape[:2]
    xy = np.full((NUM_JOINTS, 2), np.nan)
    confidence = np.zeros(NUM_JOINTS)
    depth = np.full(NUM_JOINTS, np.nan)
    xy[_COCO] = landmarks.xy[_BLAZE]
    depth[_COCO] = landmarks.depth[_BLAZE]
    confidence[_COCO] = np.minimum(landmarks.visibility[_BLAZE], landmarks.presence[_BLAZE])
    xy[Joint.NECK] = (landmarks.xy[11] + landmarks.xy[12]) / 2.0
    depth[Joint.NECK] = (landmarks.depth[11] + landmarks.depth[12]) / 2.0
    confidence[Joint.NECK] = min(confidence[Joint.R_SHOULDER], confidence[Joint.L_SHOULDER])
    inside = (xy[:, 0] >= 0) & (xy[:, 0] < width) & (xy[:, 1] >= 0) & (xy[:, 1] < height)
    confidence[~inside | (confidence < min_visibility)] = 0.0
    return Skeleton(xy=xy, confidence=confidence, track_id=track_id, depth=depth)
