"""Arm angles that perform each arm state and gesture, with natural variation."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from pose2drone.gestures.arm_state import ArmSide, ArmState
from pose2drone.gestures.table import FrontalGesture, SideGesture
from pose2drone.sim.posture import ArmPose, LegPose, Posture

# The ideal arm for each state (elevation, plane, flexion, bend towards).
IDEAL_ARMS: dict[ArmState, ArmPose] = {
    ArmState.OUT: ArmPose(90.0, 0.0, 0.0, 0.0, 1.0, 0.0),
    ArmState.FOREARM_UP: ArmPose(90.0, 0.0, 90.0, 0.0, 1.0, 0.0),
    ArmState.FOREARM_DOWN: ArmPose(90.0, 0.0, 90.0, 0.0, -1.0, 0.0),
    ArmState.RAISED: ArmPose(180.0, 0.0, 10.0, -1.0, 0.0, 0.0),
    ArmState.HANGING: ArmPose(5.0, 0.0, 10.0, 0.0, 0.0, 1.0),
}
# A side gesture: the arm straight out in front, level.
POINTING_AHEAD = ArmPose(90.0, 90.0, 0.0, 0.0, 1.0, 0.0)
LEVEL_STATES = (ArmState.OUT, ArmState.FOREARM_UP, ArmState.FOREARM_DOWN)


@dataclass(frozen=True)
class Variation:
    """joint_deg: each arm angle off by up to this (uniform), as the paper's test subjects were;
    sag_deg: imperfect execution, an upper arm meant level held up to this much low;
    bend_jitter: the forearm's bend direction off by up to this (per unit component)."""

    joint_deg: float = 15.0
    sag_deg: float = 20.0
    bend_jitter: float = 0.25


def vary_arm(ideal: ArmPose, rng: np.random.Generator, variation: Variation, level: bool, forearm_aim: float = 0.0) -> ArmPose:
    """forearm_aim: +1 (-1) for a forearm aimed up (down), which stays aimed as the upper arm sags."""
    d = variation.joint_deg
    sag = rng.uniform(0.0, variation.sag_deg) if level else 0.0
    j = variation.bend_jitter
    return replace(
        ideal,
        elevation_deg=ideal.elevation_deg + rng.uniform(-d, d) - sag,
        plane_deg=ideal.plane_deg + rng.uniform(-d, d),
        flexion_deg=max(0.0, ideal.flexion_deg + forearm_aim * sag + rng.uniform(-d, d)),
        bend_out=ideal.bend_out + rng.uniform(-j, j),
        bend_up=ideal.bend_up + rng.uniform(-j, j),
        bend_forward=ideal.bend_forward + rng.uniform(-j, j),
    )


def arm_for_state(state: ArmState, rng: np.random.Generator, variation: Variation = Variation()) -> ArmPose:
    aim = {ArmState.FOREARM_UP: 1.0, ArmState.FOREARM_DOWN: -1.0}.get(state, 0.0)
    return vary_arm(IDEAL_ARMS[state], rng, variation, level=state in LEVEL_STATES, forearm_aim=aim)


def standing_legs(rng: np.random.Generator) -> tuple[LegPose, LegPose]:
    return tuple(LegPose(rng.uniform(-5.0, 8.0), rng.uniform(0.0, 8.0)) for _ in range(2))  # type: ignore[return-value]


def gesture_posture(gesture: FrontalGesture | SideGesture, rng: np.random.Generator, variation: Variation = Variation()) -> Posture:
    """A standing person performing the gesture."""
    if isinstance(gesture, FrontalGesture):
        right, left = arm_for_state(gesture.right, rng, variation), arm_for_state(gesture.left, rng, variation)
    else:
        pointing = vary_arm(POINTING_AHEAD, rng, variation, level=True)
        other = arm_for_state(ArmState.HANGING, rng, variation)
        right, left = (pointing, other) if gesture.arm is ArmSide.RIGHT else (other, pointing)
    right_leg, left_leg = standing_legs(rng)
    return Posture(right_arm=right, left_arm=left, right_leg=right_leg, left_leg=left_leg,
                   torso_pitch_deg=rng.uniform(-3.0, 5.0))


def side_heading_offset_deg(gesture: SideGesture) -> float:
    """The person's heading against the bearing to the camera: the gesturing side faces it."""
    return 90.0 if gesture.arm is ArmSide.RIGHT else -90.0
