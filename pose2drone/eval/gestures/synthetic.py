"""Labelled synthetic skeletons for the evaluation: the gestures under the paper's rotating
protocol (or foreshortened), everyday poses that are no gesture, and minutes of everyday motion
or of arm signals that are no gesture."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field, replace

import numpy as np

from pose2drone.geometry.body import BodyParams, sample_body
from pose2drone.geometry.camera import PinholeCamera
from pose2drone.gestures.table import NO_GESTURE, FrontalGesture, GestureTable, SideGesture
from pose2drone.sim.arm_turn import arms_toward_camera
from pose2drone.sim.everyday import EVERYDAY_POSES, Motion, everyday_motion
from pose2drone.sim.gesture_poses import Variation, gesture_posture, side_heading_offset_deg
from pose2drone.sim.kinematics import Placement, pose_person
from pose2drone.sim.observe import ObservationNoise, observe
from pose2drone.sim.posture import Posture
from pose2drone.sim.scene import ElevatedViews, ViewSampling, place_facing
from pose2drone.sim.signals import signal_motion
from pose2drone.types import Joint, Skeleton

# A test photo of a gesture shows the arms: placements that crop them are drawn again.
GESTURE_JOINTS = [Joint.NECK, Joint.R_SHOULDER, Joint.R_ELBOW, Joint.R_WRIST, Joint.L_SHOULDER, Joint.L_ELBOW, Joint.L_WRIST]
FRAMING_TRIES = 50
# Everyday motion: a new person and shot this often; heading rates wander (about ±30°/s).
SHOT_S = 60.0
TURN_MEMORY, TURN_KICK_DPS = 0.98, 6.0


@dataclass(frozen=True)
class SyntheticProtocol:
    """The rotating protocol: frontal gestures turned up to ±front_turn_deg from the front and the
    back, side gestures within ±side_turn_deg of a clean side view (the view rule, shoulders
    within γ = 0.5 nose-to-neck lengths, holds only near a true profile); no-gesture poses at any
    heading. arm_turn_deg: each arm of a gesture turned toward the camera by up to this."""

    noise: ObservationNoise = field(default_factory=ObservationNoise)
    variation: Variation = field(default_factory=Variation)
    views: ViewSampling | ElevatedViews = field(default_factory=ViewSampling)
    front_turn_deg: float = 35.0
    side_turn_deg: float = 5.0
    arm_turn_deg: float = 0.0


# The foreshortened views: the camera up to 40° above or below the shoulders, the arms turned
# toward it by up to 60°.
FORESHORTENED_VIEWS = ElevatedViews()
FORESHORTENED_ARM_TURN_DEG = 60.0


def foreshortened(protocol: SyntheticProtocol = SyntheticProtocol()) -> SyntheticProtocol:
    """The protocol seen from up to 40° above and below the shoulders, the arms turned toward the
    camera: how a drone sees a person gesturing at it from wherever it hovers."""
    return replace(protocol, views=FORESHORTENED_VIEWS, arm_turn_deg=FORESHORTENED_ARM_TURN_DEG)


def heading_offset(gesture: FrontalGesture | SideGesture, rng: np.random.Generator, protocol: SyntheticProtocol) -> float:
    if isinstance(gesture, SideGesture):
        return side_heading_offset_deg(gesture) + rng.uniform(-protocol.side_turn_deg, protocol.side_turn_deg)
    back = 180.0 if rng.random() < 0.5 else 0.0
    return back + rng.uniform(-protocol.front_turn_deg, protocol.front_turn_deg)


def framed(body: BodyParams, posture: Posture, offset_deg: float, rng: np.random.Generator,
           protocol: SyntheticProtocol) -> tuple[Placement, PinholeCamera]:
    """A placement whose image holds the arms: at 1 m the Tello's 960 px cannot hold an
    outstretched adult arm (that needs ~1.3 m), so such draws are redrawn, up to FRAMING_TRIES."""
    for _ in range(FRAMING_TRIES):
        placement, camera = place_facing(body, offset_deg, rng, protocol.views)
        _, inside = camera.project(pose_person(body, posture, placement).joints[GESTURE_JOINTS])
        if inside.all():
            break
    return placement, camera


def gesture_samples(table: GestureTable, per_gesture: int, rng: np.random.Generator,
                    protocol: SyntheticProtocol = SyntheticProtocol()) -> Iterator[tuple[str, Skeleton]]:
    for gesture in table.entries:
        for _ in range(per_gesture):
            body = sample_body(rng)
            posture = gesture_posture(gesture, rng, protocol.variation)
            offset = heading_offset(gesture, rng, protocol)
            if protocol.arm_turn_deg:
                posture = arms_toward_camera(posture, offset, protocol.arm_turn_deg, rng)
            placement, camera = framed(body, posture, offset, rng, protocol)
            yield gesture.name, observe(pose_person(body, posture, placement), camera, protocol.noise, rng)


def everyday_samples(per_pose: int, rng: np.random.Generator,
                     protocol: SyntheticProtocol = SyntheticProtocol()) -> Iterator[tuple[str, Skeleton]]:
    """Every everyday pose at a random heading and animation phase, labelled no gesture."""
    for draw in EVERYDAY_POSES.values():
        for _ in range(per_pose):
            body = sample_body(rng)
            posture = draw(rng, body)(float(rng.random()))
            placement, camera = place_facing(body, float(rng.uniform(-180.0, 180.0)), rng, protocol.views)
            yield NO_GESTURE, observe(pose_person(body, posture, placement), camera, protocol.noise, rng)


def everyday_stream(duration_s: float, fps: float, rng: np.random.Generator,
                    protocol: SyntheticProtocol = SyntheticProtocol()) -> Iterator[tuple[float, Skeleton]]:
    """Everyday motion (sim/everyday.py): no gesture."""
    return motion_stream(everyday_motion, duration_s, fps, rng, protocol)


def signal_stream(duration_s: float, fps: float, rng: np.random.Generator,
                  protocol: SyntheticProtocol = SyntheticProtocol()) -> Iterator[tuple[float, Skeleton]]:
    """Waving, beckoning and sweeping arms (sim/signals.py): motion that must complete no gesture."""
    return motion_stream(signal_motion, duration_s, fps, rng, protocol)


def motion_stream(motion: Motion, duration_s: float, fps: float, rng: np.random.Generator,
                  protocol: SyntheticProtocol) -> Iterator[tuple[float, Skeleton]]:
    """The motion in front of a hovering camera, turning as people do; a new person and shot
    every minute."""
    k = 0
    for start in np.arange(0.0, duration_s, SHOT_S):
        body = sample_body(rng)
        placement, camera = place_facing(body, 0.0, rng, protocol.views)
        turn_rate_dps = 0.0
        for _, posture in motion(rng, body, min(SHOT_S, duration_s - start), fps):
            # A smooth random walk of the heading: people turn, and stop turning.
            turn_rate_dps = TURN_MEMORY * turn_rate_dps + rng.normal(0.0, TURN_KICK_DPS)
            placement = Placement(placement.x, placement.y, placement.heading_deg + turn_rate_dps / fps)
            yield k / fps, observe(pose_person(body, posture, placement), camera, protocol.noise, rng)
            k += 1
