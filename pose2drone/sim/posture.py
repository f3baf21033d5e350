"""Joint angles of a whole body, in degrees, that blend linearly for smooth motion."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import TypeVar

T = TypeVar("T")


@dataclass(frozen=True)
class ArmPose:
    """One arm in its own mirrored torso frame (outward, up, forward), so left and right read alike.

    elevation: the upper arm from hanging (0) through level (90) to straight up (180);
    plane: the upper arm's swing plane, 0 = out to the side, 90 = forward, 180 = across the chest,
    negative = behind; flexion: the elbow's bend, 0 = straight; bend_*: the direction the
    forearm bends towards, in the same (outward, up, forward) frame.
    """

    elevation_deg: float = 5.0
    plane_deg: float = 0.0
    flexion_deg: float = 10.0
    bend_out: float = 0.0
    bend_up: float = 0.0
    bend_forward: float = 1.0


@dataclass(frozen=True)
class LegPose:
    hip_flexion_deg: float = 0.0  # thigh forward from hanging
    knee_flexion_deg: float = 0.0  # shin back from the thigh's line


@dataclass(frozen=True)
class Posture:
    """torso_pitch bends the torso forward at the hips; body_pitch tilts the whole body forward
    about the hips (90: face down, as for push-ups; -90: lying on the back)."""

    right_arm: ArmPose = field(default_factory=ArmPose)
    left_arm: ArmPose = field(default_factory=ArmPose)
    right_leg: LegPose = field(default_factory=LegPose)
    left_leg: LegPose = field(default_factory=LegPose)
    torso_pitch_deg: float = 0.0
    body_pitch_deg: float = 0.0


def blend(a: T, b: T, w: float) -> T:
    """(1 - w) a + w b, field by field, through nested dataclasses."""
    values = {}
    for f in dataclasses.fields(a):  # type: ignore[arg-type]
        x, y = getattr(a, f.name), getattr(b, f.name)
        values[f.name] = blend(x, y, w) if dataclasses.is_dataclass(x) else (1.0 - w) * x + w * y
    return dataclasses.replace(a, **values)  # type: ignore[type-var]
