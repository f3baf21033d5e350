"""Everyday poses that are no gesture, and a stream of them in motion for false-trigger tests.

Each pose is a sampler: draw(rng, body) returns an animation phase (0..1) -> Posture, so a pose can
move (walking, waving, push-ups) while its draw stays the same person doing the same thing.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator

import numpy as np

from pose2drone.geometry.body import BodyParams
from pose2drone.sim.gesture_poses import standing_legs
from pose2drone.sim.kinematics import arm_reaching
from pose2drone.sim.posture import ArmPose, LegPose, Posture, blend

Animation = Callable[[float], Posture]
PoseSampler = Callable[[np.random.Generator, BodyParams], Animation]


def uniform(rng: np.random.Generator, lo: float, hi: float) -> float:
    return float(rng.uniform(lo, hi))


def hanging_arm(rng: np.random.Generator) -> ArmPose:
    """An arm at rest by the side, a little forward or back, the elbow loose."""
    return ArmPose(uniform(rng, 0, 15), uniform(rng, -20, 30), uniform(rng, 0, 25), 0.0, 0.0, 1.0)


def _standing(rng: np.random.Generator, right: ArmPose, left: ArmPose) -> Posture:
    rl, ll = standing_legs(rng)
    return Posture(right_arm=right, left_arm=left, right_leg=rl, left_leg=ll, torso_pitch_deg=uniform(rng, -3, 8))


def _one_arm(rng: np.random.Generator, active: ArmPose) -> tuple[ArmPose, ArmPose]:
    """The active arm on a random side, the other hanging."""
    return (active, hanging_arm(rng)) if rng.random() < 0.5 else (hanging_arm(rng), active)


def _static(posture: Posture) -> Animation:
    return lambda phase: posture


def arms_hanging(rng: np.random.Generator, body: BodyParams) -> Animation:
    return _static(_standing(rng, hanging_arm(rng), hanging_arm(rng)))


def walking(rng: np.random.Generator, body: BodyParams) -> Animation:
    swing, stride, flex = uniform(rng, 10, 35), uniform(rng, 12, 25), uniform(rng, 5, 30)
    lean = uniform(rng, 0, 8)

    def at(phase: float) -> Posture:
        s = math.sin(2 * math.pi * phase)
        arm = lambda sign: ArmPose(abs(swing * s), 90.0 if sign * s > 0 else -90.0, flex, 0.0, 0.0, 1.0)
        leg = lambda sign: LegPose(-sign * stride * s, max(0.0, -sign * s) * 40.0)
        return Posture(right_arm=arm(1), left_arm=arm(-1), right_leg=leg(1), left_leg=leg(-1), torso_pitch_deg=lean)

    return at


def hands_on_hips(rng: np.random.Generator, body: BodyParams) -> Animation:
    """Wrists on the waist's sides, elbows out and a little back."""
    H = body.height_m
    inside = body.length_m("shoulder_width") / 2 - body.length_m("hip_width") / 2 - 0.03 * H
    def arm() -> ArmPose:
        waist = np.array([-inside + uniform(rng, -0.02, 0.02) * H, -uniform(rng, 0.21, 0.27) * H, uniform(rng, -0.04, 0.03) * H])
        return arm_reaching(waist, np.array([1.0, 0.0, uniform(rng, -0.6, 0.2)]), body)
    return _static(_standing(rng, arm(), arm()))


def arms_crossed(rng: np.random.Generator, body: BodyParams) -> Animation:
    arm = lambda: ArmPose(uniform(rng, 15, 40), uniform(rng, 100, 135), uniform(rng, 100, 135), -1.0, 0.4, uniform(rng, -0.2, 0.2))
    return _static(_standing(rng, arm(), arm()))


def one_arm_raised(rng: np.random.Generator, body: BodyParams) -> Animation:
    return _static(_standing(rng, *_one_arm(rng, ArmPose(uniform(rng, 130, 180), uniform(rng, -20, 40), uniform(rng, 0, 30), -1.0, 0.0, 0.0))))


def waving(rng: np.random.Generator, body: BodyParams) -> Animation:
    elevation, plane, flex = uniform(rng, 60, 110), uniform(rng, 0, 40), uniform(rng, 60, 100)
    amplitude = uniform(rng, 15, 30)
    rest = hanging_arm(rng)
    right_side = rng.random() < 0.5
    legs = standing_legs(rng)

    def at(phase: float) -> Posture:
        s = math.sin(2 * math.pi * phase)
        wave = ArmPose(elevation, plane, flex + amplitude * s, 0.6 * s, 1.0, 0.0)
        right, left = (wave, rest) if right_side else (rest, wave)
        return Posture(right_arm=right, left_arm=left, right_leg=legs[0], left_leg=legs[1])

    return at


def phone_at_ear(rng: np.random.Generator, body: BodyParams) -> Animation:
    """The hand at the ear, the elbow down and forward or out."""
    H = body.height_m
    ear = np.array([body.head_width / 2 * H - body.length_m("shoulder_width") / 2, (body.nose_rise + 0.013) * H, 0.01 * H])
    phone = arm_reaching(ear, np.array([uniform(rng, 0.0, 1.0), -1.0, uniform(rng, 0.2, 1.0)]), body)
    return _static(_standing(rng, *_one_arm(rng, phone)))


def t_pose(rng: np.random.Generator, body: BodyParams) -> Animation:
    arm = lambda: ArmPose(uniform(rng, 78, 100), uniform(rng, -10, 15), uniform(rng, 0, 15), 0.0, 1.0, 0.0)
    return _static(_standing(rng, arm(), arm()))


def reaching(rng: np.random.Generator, body: BodyParams) -> Animation:
    """Both hands down to a table top at hip height (the arm ~30° ahead of vertical), or one up to
    a shelf (a straight arm level ahead is the side gesture itself, and both arms up Cheese)."""
    down = lambda: ArmPose(uniform(rng, 15, 45), uniform(rng, 50, 100), uniform(rng, 0, 30), 0.0, 1.0, 0.0)
    if rng.random() < 0.5:
        return _static(_standing(rng, down(), down()))
    up = ArmPose(uniform(rng, 135, 165), uniform(rng, 50, 100), uniform(rng, 0, 30), 0.0, 1.0, 0.0)
    return _static(_standing(rng, *_one_arm(rng, up)))


def sitting(rng: np.random.Generator, body: BodyParams) -> Animation:
    lap = lambda: ArmPose(uniform(rng, 15, 40), uniform(rng, 70, 100), uniform(rng, 30, 70), 0.0, -0.3, 1.0)
    leg = lambda: LegPose(uniform(rng, 80, 100), uniform(rng, 80, 100))
    return _static(Posture(right_arm=lap(), left_arm=lap(), right_leg=leg(), left_leg=leg(), torso_pitch_deg=uniform(rng, -10, 15)))


def squatting(rng: np.random.Generator, body: BodyParams) -> Animation:
    forward = lambda: ArmPose(uniform(rng, 40, 90), uniform(rng, 70, 100), uniform(rng, 0, 40), 0.0, 1.0, 0.0)
    leg = lambda: LegPose(uniform(rng, 100, 130), uniform(rng, 110, 140))
    return _static(Posture(right_arm=forward(), left_arm=forward(), right_leg=leg(), left_leg=leg(), torso_pitch_deg=uniform(rng, 20, 45)))


def bending(rng: np.random.Generator, body: BodyParams) -> Animation:
    pitch = uniform(rng, 45, 100)
    down = lambda: ArmPose(pitch + uniform(rng, -15, 15), uniform(rng, 80, 100), uniform(rng, 0, 25), 0.0, 0.0, 1.0)
    legs = standing_legs(rng)
    return _static(Posture(right_arm=down(), left_arm=down(), right_leg=legs[0], left_leg=legs[1], torso_pitch_deg=pitch))


def lying_down(rng: np.random.Generator, body: BodyParams) -> Animation:
    along = lambda: ArmPose(uniform(rng, 0, 30), uniform(rng, -20, 20), uniform(rng, 0, 40), 0.0, 0.0, 1.0)
    overhead = lambda: ArmPose(uniform(rng, 140, 180), uniform(rng, -20, 20), uniform(rng, 0, 40), -1.0, 0.0, 0.0)
    arm = along if rng.random() < 0.7 else overhead
    leg = lambda: LegPose(uniform(rng, 0, 30), uniform(rng, 0, 40))
    return _static(Posture(right_arm=arm(), left_arm=arm(), right_leg=leg(), left_leg=leg(),
                           body_pitch_deg=uniform(rng, -95, -80)))


def push_up(rng: np.random.Generator, body: BodyParams) -> Animation:
    tilt, plane = uniform(rng, 70, 90), uniform(rng, 80, 100)

    def at(phase: float) -> Posture:
        flex = 45.0 * (1 - math.cos(2 * math.pi * phase))
        arm = ArmPose(90.0 - flex / 2, plane, flex, 0.0, 1.0, 0.0)
        return Posture(right_arm=arm, left_arm=arm, body_pitch_deg=tilt + flex / 6)

    return at


def plank(rng: np.random.Generator, body: BodyParams) -> Animation:
    arm = lambda: ArmPose(uniform(rng, 80, 100), uniform(rng, 80, 100), uniform(rng, 80, 100), 0.0, 1.0, 0.0)
    return _static(Posture(right_arm=arm(), left_arm=arm(), body_pitch_deg=uniform(rng, 75, 90)))


EVERYDAY_POSES: dict[str, PoseSampler] = {
    "arms_hanging": arms_hanging,
    "walking": walking,
    "hands_on_hips": hands_on_hips,
    "arms_crossed": arms_crossed,
    "one_arm_raised": one_arm_raised,
    "waving": waving,
    "phone_at_ear": phone_at_ear,
    "t_pose": t_pose,
    "reaching": reaching,
    "sitting": sitting,
    "squatting": squatting,
    "bending": bending,
    "lying_down": lying_down,
    "push_up": push_up,
    "plank": plank,
}
# Cycles per second of the animated poses (a stride, a wave, a push-up).
PHASE_RATE_HZ = {"walking": 0.9, "waving": 2.0, "push_up": 0.5}


# rate(name, rng): the cycles per second of one take of the named pose.
Rate = Callable[[str, np.random.Generator], float]
# motion(rng, body, duration_s, fps): one (pose name, posture) per frame.
Motion = Callable[[np.random.Generator, BodyParams, float, float], Iterator[tuple[str, Posture]]]


def pose_sequence(rng: np.random.Generator, body: BodyParams, duration_s: float, fps: float,
                  poses: dict[str, PoseSampler], rate: Rate, hold_s: tuple[float, float]) -> Iterator[tuple[str, Posture]]:
    """One posture per frame: random poses held `hold_s` each, blended into one another over 0.5-1.5 s."""
    frames = int(round(duration_s * fps))
    previous: Posture | None = None
    frame = 0
    while frame < frames:
        name = list(poses)[rng.integers(len(poses))]
        animation = poses[name](rng, body)
        hz, phase0 = rate(name, rng), float(rng.random())
        blend_frames = int(uniform(rng, 0.5, 1.5) * fps) if previous is not None else 0
        hold_frames = int(uniform(rng, *hold_s) * fps)
        for k in range(min(blend_frames + hold_frames, frames - frame)):
            posture = animation((phase0 + hz * k / fps) % 1.0)
            if k < blend_frames and previous is not None:
                posture = blend(previous, posture, (k + 1) / (blend_frames + 1))
            yield name, posture
        previous = posture
        frame += blend_frames + hold_frames


def everyday_motion(rng: np.random.Generator, body: BodyParams, duration_s: float, fps: float) -> Iterator[tuple[str, Posture]]:
    """Everyday poses held 1-4 s each."""
    return pose_sequence(rng, body, duration_s, fps, EVERYDAY_POSES, lambda name, _: PHASE_RATE_HZ.get(name, 0.0), (1.0, 4.0))
