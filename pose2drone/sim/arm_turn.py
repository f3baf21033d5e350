"""Arms turned toward the camera: a person gesturing at a drone swings the whole arm about the
vertical through the shoulder (elbow and shoulder angles as held), which foreshortens it."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from pose2drone.sim.kinematics import LEFT, RIGHT
from pose2drone.sim.posture import ArmPose, Posture

# The swing planes a person reaches (ArmPose.plane_deg): an arm goes only so far behind the
# back (horizontal extension ~45°) or across the chest.
REACH_PLANE_DEG = (-45.0, 135.0)


def turned(arm: ArmPose, deg: float) -> ArmPose:
    """The arm rotated rigidly by `deg` about the vertical through the shoulder (from out towards
    forward): its swing plane and the forearm's bend direction turn together."""
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return replace(arm, plane_deg=arm.plane_deg + deg, bend_out=c * arm.bend_out - s * arm.bend_forward,
                   bend_forward=s * arm.bend_out + c * arm.bend_forward)


def camera_plane_deg(heading_offset_deg: float, side: float) -> float:
    """The swing plane that points one arm (side: kinematics.RIGHT or LEFT) at the camera, for a
    person turned `heading_offset_deg` from facing it (scene.place_facing's convention)."""
    bearing = math.radians(-heading_offset_deg)  # the camera, counter-clockwise from the person's front
    return math.degrees(math.atan2(math.cos(bearing), side * math.sin(bearing)))


def toward_camera(arm: ArmPose, camera_plane: float, turn_deg: float) -> ArmPose:
    """The arm turned by up to `turn_deg` toward the camera's plane, never past it, within reach."""
    gap = (camera_plane - arm.plane_deg + 180.0) % 360.0 - 180.0
    lo, hi = min(REACH_PLANE_DEG[0], arm.plane_deg), max(REACH_PLANE_DEG[1], arm.plane_deg)
    plane = float(np.clip(arm.plane_deg + np.clip(gap, -turn_deg, turn_deg), lo, hi))
    return turned(arm, plane - arm.plane_deg)


def arms_toward_camera(posture: Posture, heading_offset_deg: float, max_turn_deg: float,
                       rng: np.random.Generator) -> Posture:
    """Each arm turned toward the camera by its own amount, uniform up to `max_turn_deg`."""
    right, left = (toward_camera(arm, camera_plane_deg(heading_offset_deg, side), float(rng.uniform(0.0, max_turn_deg)))
                   for arm, side in ((posture.right_arm, RIGHT), (posture.left_arm, LEFT)))
    return replace(posture, right_arm=right, left_arm=left)
