"""Hand-built 2D skeletons for the gesture tests: arms posed by their (β, α) angles."""

from __future__ import annotations

import math

import numpy as np

from pose2drone.types import NUM_JOINTS, Joint, Skeleton

NECK = (480.0, 300.0)
HALF_SHOULDERS = 60.0
UPPER_ARM, FOREARM = 90.0, 75.0


def arm_points(outward: float, beta: float, alpha: float, elbow_up: bool, wrist_up: bool):
    """Shoulder, elbow, wrist with β at the shoulder and α at the elbow (front view).

    outward: -1 for the person's right arm (the image's left when facing the camera), +1 left.
    """
    shoulder = np.array([NECK[0] + outward * HALF_SHOULDERS, NECK[1]])
    phi_upper = (180.0 - beta) * (1 if elbow_up else -1)  # from the outward horizontal, + up

    def step(origin, phi, length):
        r = math.radians(phi)
        return origin + length * np.array([outward * math.cos(r), -math.sin(r)])

    elbow = step(shoulder, phi_upper, UPPER_ARM)
    # The elbow angle turns either way from the shoulder's ray: take the wrist above or below.
    wrists = sorted((step(elbow, phi_upper + 180.0 + turn * alpha, FOREARM) for turn in (1, -1)), key=lambda w: w[1])
    return shoulder, elbow, wrists[0] if wrist_up else wrists[1]


ARM_SHAPES = {
    "out": dict(beta=175.0, alpha=175.0, elbow_up=True, wrist_up=True),
    "forearm_up": dict(beta=175.0, alpha=90.0, elbow_up=True, wrist_up=True),
    "forearm_down": dict(beta=175.0, alpha=90.0, elbow_up=True, wrist_up=False),
    "raised": dict(beta=90.0, alpha=170.0, elbow_up=True, wrist_up=True),
    "hanging": dict(beta=95.0, alpha=170.0, elbow_up=False, wrist_up=False),
}


def skeleton(right: dict | str = "hanging", left: dict | str = "hanging", *, confidence: float = 0.9,
             unseen: tuple[int, ...] = ()) -> Skeleton:
    """A frontal, upright person (head, both ears, hips); arms by name or by arm_points kwargs."""
    xy = np.full((NUM_JOINTS, 2), np.nan)
    xy[Joint.NECK] = NECK
    xy[Joint.NOSE] = (NECK[0], NECK[1] - 55)
    xy[Joint.R_EYE], xy[Joint.L_EYE] = (NECK[0] - 10, NECK[1] - 65), (NECK[0] + 10, NECK[1] - 65)
    xy[Joint.R_EAR], xy[Joint.L_EAR] = (NECK[0] - 25, NECK[1] - 60), (NECK[0] + 25, NECK[1] - 60)
    xy[Joint.R_HIP], xy[Joint.L_HIP] = (NECK[0] - 40, NECK[1] + 190), (NECK[0] + 40, NECK[1] + 190)
    xy[Joint.R_KNEE], xy[Joint.L_KNEE] = (NECK[0] - 40, NECK[1] + 300), (NECK[0] + 40, NECK[1] + 300)
    xy[Joint.R_ANKLE], xy[Joint.L_ANKLE] = (NECK[0] - 40, NECK[1] + 400), (NECK[0] + 40, NECK[1] + 400)
    for outward, shape, joints in ((-1.0, right, (2, 3, 4)), (1.0, left, (5, 6, 7))):
        kwargs = ARM_SHAPES[shape] if isinstance(shape, str) else shape
        for j, p in zip(joints, arm_points(outward, **kwargs)):
            xy[j] = p
    conf = np.where(np.isfinite(xy).all(axis=1), confidence, 0.0)
    conf[list(unseen)] = 0.0
    return Skeleton(xy=xy, confidence=conf)


def side_skeleton(pointing: str, faces_right: bool, *, torso_angle: float = 90.0, alpha: float = 178.0) -> Skeleton:
    """A person in profile, facing the image's right or left, `pointing` arm ("right"/"left")
    straight ahead at `torso_angle` from the neck-to-hip direction, the other arm hanging."""
    sign = 1.0 if faces_right else -1.0
    xy = np.full((NUM_JOINTS, 2), np.nan)
    neck = np.array(NECK)
    xy[Joint.NECK] = neck
    xy[Joint.NOSE] = neck + (sign * 30, -60)
    ear = Joint.R_EAR if faces_right else Joint.L_EAR  # the near ear
    xy[ear] = neck + (-sign * 5, -65)
    xy[Joint.R_SHOULDER] = neck + (1, 0)
    xy[Joint.L_SHOULDER] = neck + (-1, 0)
    xy[Joint.R_HIP], xy[Joint.L_HIP] = neck + (1, 190), neck + (-1, 190)
    near, far = ((2, 3, 4), (5, 6, 7)) if pointing == "right" else ((5, 6, 7), (2, 3, 4))
    r = math.radians(torso_angle)
    ahead = np.array([sign * math.sin(r), math.cos(r)])  # from straight down towards the face
    s = xy[near[0]]
    xy[near[1]] = s + UPPER_ARM * ahead
    bend = math.radians(180.0 - alpha)
    rot = np.array([[math.cos(bend), -math.sin(bend)], [math.sin(bend), math.cos(bend)]])
    xy[near[2]] = xy[near[1]] + FOREARM * (rot @ ahead)
    xy[far[1]] = xy[far[0]] + (0, UPPER_ARM)
    xy[far[2]] = xy[far[1]] + (0, FOREARM)
    return Skeleton(xy=xy, confidence=np.where(np.isfinite(xy).all(axis=1), 0.9, 0.0))
