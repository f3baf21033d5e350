"""Marshalling-style arm signals that are no gesture: waves overhead, sweeps through the
horizontal, beckoning forearms and goodbye waves, at 0.5-2 Hz with one arm or both. Each passes
through a gesture's arm states on its way, so a recognizer must not take a moving arm for a held
one. Samplers as in sim/everyday.py: draw(rng, body) -> phase (0..1) -> Posture."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator

import numpy as np

from pose2drone.geometry.body import BodyParams
from pose2drone.sim.everyday import Animation, PoseSampler, hanging_arm, pose_sequence, uniform
from pose2drone.sim.gesture_poses import standing_legs
from pose2drone.sim.posture import ArmPose, Posture

SIGNAL_HZ = (0.5, 2.0)
# A signal goes on for a few seconds before the next (marshallers repeat each one).
HOLD_S = (2.0, 6.0)


def _swing(phase: float) -> float:
    """-1..1 over one cycle."""
    return math.sin(2 * math.pi * phase)


def _signal(rng: np.random.Generator, arm_at: Callable[[float], ArmPose]) -> Animation:
    """One arm signalling (either side, the other at rest) or both, mirrored in step or alternating."""
    legs, lean = standing_legs(rng), uniform(rng, -3, 5)
    rest = hanging_arm(rng)
    both = rng.random() < 0.5
    right_side = rng.random() < 0.5
    lag = 0.5 if rng.random() < 0.5 else 0.0

    def at(phase: float) -> Posture:
        right = arm_at(phase) if both or right_side else rest
        left = arm_at((phase + lag) % 1.0) if both or not right_side else rest
        return Posture(right_arm=right, left_arm=left, right_leg=legs[0], left_leg=legs[1], torso_pitch_deg=lean)

    return at


def overhead_wave(rng: np.random.Generator, body: BodyParams) -> Animation:
    """The arm up, swaying from out to the side to across over the head (both: crossing overhead)."""
    outward, inward, flex = uniform(rng, 30, 60), uniform(rng, 10, 30), uniform(rng, 0, 30)

    def arm(phase: float) -> ArmPose:
        lean = (outward - inward) / 2 + (outward + inward) / 2 * _swing(phase)  # from vertical, + outward
        return ArmPose(180.0 - abs(lean), 0.0 if lean >= 0 else 180.0, flex, -1.0, 0.0, 0.0)

    return _signal(rng, arm)


def side_sweep(rng: np.random.Generator, body: BodyParams) -> Animation:
    """A straight arm flapping up and down through the horizontal, out to the side."""
    low, high, plane, flex = uniform(rng, 20, 50), uniform(rng, 130, 170), uniform(rng, -10, 30), uniform(rng, 0, 20)
    return _signal(rng, lambda p: ArmPose(low + (high - low) * (1 + _swing(p)) / 2, plane, flex, 0.0, 1.0, 0.0))


def level_sweep(rng: np.random.Generator, body: BodyParams) -> Animation:
    """An arm at shoulder height swinging from out to the side to straight ahead and back."""
    elevation, side, ahead, flex = uniform(rng, 75, 100), uniform(rng, -15, 10), uniform(rng, 80, 110), uniform(rng, 0, 20)
    return _signal(rng, lambda p: ArmPose(elevation, side + (ahead - side) * (1 + _swing(p)) / 2, flex, 0.0, 1.0, 0.0))


def beckoning(rng: np.random.Generator, body: BodyParams) -> Animation:
    """The upper arm low and forward, the forearm curling up towards the shoulder: come here."""
    elevation, plane = uniform(rng, 30, 80), uniform(rng, 40, 100)
    straight, curled = uniform(rng, 15, 45), uniform(rng, 100, 140)
    return _signal(rng, lambda p: ArmPose(elevation, plane, straight + (curled - straight) * (1 + _swing(p)) / 2,
                                          0.0, 1.0, 0.3))


def goodbye_wave(rng: np.random.Generator, body: BodyParams) -> Animation:
    """The upper arm out and up, the forearm up and swaying side to side."""
    elevation, plane, flex, sway = uniform(rng, 70, 120), uniform(rng, 0, 40), uniform(rng, 60, 100), uniform(rng, 20, 40)
    return _signal(rng, lambda p: ArmPose(elevation, plane, flex + sway * _swing(p), 0.8 * _swing(p), 1.0, 0.0))


SIGNALS: dict[str, PoseSampler] = {
    "overhead_wave": overhead_wave,
    "side_sweep": side_sweep,
    "level_sweep": level_sweep,
    "beckoning": beckoning,
    "goodbye_wave": goodbye_wave,
}


def signal_motion(rng: np.random.Generator, body: BodyParams, duration_s: float, fps: float) -> Iterator[tuple[str, Posture]]:
    """Signals one after another, each at its own rate in SIGNAL_HZ, held HOLD_S."""
    return pose_sequence(rng, body, duration_s, fps, SIGNALS, lambda name, r: uniform(r, *SIGNAL_HZ), HOLD_S)
