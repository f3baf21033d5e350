"""The foreshortened views of the synthetic set: the camera up to 40° above and below the
shoulders and the arms turned toward it foreshorten every gesture of the table."""

import math
from dataclasses import replace

import numpy as np
import pytest

from pose2drone.eval.gestures.synthetic import SyntheticProtocol, foreshortened, gesture_samples
from pose2drone.geometry.body import BodyParams, sample_body
from pose2drone.gestures.table import FrontalGesture, GestureTable
from pose2drone.sim.arm_turn import REACH_PLANE_DEG, arms_toward_camera
from pose2drone.sim.gesture_poses import Variation, gesture_posture
from pose2drone.sim.kinematics import Placement, pose_person
from pose2drone.sim.observe import ObservationNoise
from pose2drone.sim.posture import Posture
from pose2drone.sim.scene import ElevatedViews, place_facing
from pose2drone.types import Joint

TABLE = GestureTable.load()
EXACT = SyntheticProtocol(noise=ObservationNoise(joint_noise=0.0, drop_probability=0.0))
SHOULDERS = [Joint.R_SHOULDER, Joint.L_SHOULDER]


def test_the_elevated_camera_spans_40_degrees_above_and_below_the_shoulders_and_looks_at_them():
    rng = np.random.default_rng(0)
    elevations = []
    for _ in range(300):
        body = sample_body(rng)
        placement, camera = place_facing(body, float(rng.uniform(-180, 180)), rng, ElevatedViews())
        person = pose_person(body, Posture(), placement)
        shoulders = person.joints[SHOULDERS].mean(axis=0)
        to_lens = camera.pose.position - shoulders
        elevations.append(math.degrees(math.atan2(to_lens[2], math.hypot(to_lens[0], to_lens[1]))))
        assert camera.pose.z >= ElevatedViews().min_lens_m - 1e-9 and 1.0 <= placement.x <= 3.0
        pixels, inside = camera.project(shoulders[None])
        assert inside[0] and abs(pixels[0, 1] - camera.intrinsics.height / 2) < 0.05 * camera.intrinsics.height
    assert min(elevations) < -35 and max(elevations) > 35 and max(map(abs, elevations)) < 42
    assert np.mean(np.abs(elevations) > 20) > 0.4  # steep views are common, not a tail


@pytest.mark.parametrize("offset", [0.0, 30.0, 90.0, -90.0, 180.0])
def test_an_arm_turned_toward_the_camera_keeps_its_angles_and_brings_the_wrist_closer(offset):
    rng = np.random.default_rng(1)
    body = BodyParams()
    # One arm out, one forearm down; the torso upright, so that its vertical is the world's.
    held = replace(gesture_posture(TABLE.entry("Forward"), rng, Variation(0.0, 0.0, 0.0)), torso_pitch_deg=0.0)
    turned = arms_toward_camera(held, offset, 60.0, rng)
    placement = Placement(2.0, 0.0, 180.0 + offset)  # the camera at the origin, the person facing it turned by offset
    lens = np.array([0.0, 0.0, 1.5])
    before, after = pose_person(body, held, placement).joints, pose_person(body, turned, placement).joints
    for shoulder, elbow, wrist in ((Joint.R_SHOULDER, Joint.R_ELBOW, Joint.R_WRIST), (Joint.L_SHOULDER, Joint.L_ELBOW, Joint.L_WRIST)):
        for joints in (before, after):
            assert joints[shoulder] == pytest.approx(before[shoulder])
        # The elbow's bend and the upper arm's rise stay as the person holds them.
        bend = lambda j: np.dot(j[elbow] - j[shoulder], j[wrist] - j[elbow])
        assert bend(after) == pytest.approx(bend(before), abs=1e-9)
        assert after[elbow, 2] == pytest.approx(before[elbow, 2]) and after[wrist, 2] == pytest.approx(before[wrist, 2])
        assert np.linalg.norm(after[wrist] - lens) <= np.linalg.norm(before[wrist] - lens) + 1e-9
    for arm_before, arm_after in ((held.right_arm, turned.right_arm), (held.left_arm, turned.left_arm)):
        assert abs(arm_after.plane_deg - arm_before.plane_deg) <= 60.0 + 1e-9
        assert REACH_PLANE_DEG[0] <= arm_after.plane_deg <= REACH_PLANE_DEG[1]


@pytest.mark.parametrize("offset, planes", [(0.0, (0.0, 60.0)), (180.0, (-45.0, 0.0)), (90.0, (0.0, 0.0))])
def test_the_arm_held_out_turns_up_to_60_degrees_toward_the_camera_within_reach(offset, planes):
    """Facing the camera it swings forward, seen from behind backward as far as a shoulder goes,
    and seen from its own side it points at the camera already."""
    rng = np.random.default_rng(3)
    out = gesture_posture(TABLE.entry("Forward"), rng, Variation(0.0, 0.0, 0.0))
    turns = [arms_toward_camera(out, offset, 60.0, rng).right_arm.plane_deg for _ in range(200)]
    assert min(turns) == pytest.approx(planes[0], abs=3.0) and max(turns) == pytest.approx(planes[1], abs=3.0)


def _upper_arm_over_shoulders(samples) -> list[float]:
    ratios = []
    for name, skeleton in samples:
        if isinstance(TABLE.entry(name), FrontalGesture):
            xy = skeleton.xy
            width = np.linalg.norm(xy[Joint.R_SHOULDER] - xy[Joint.L_SHOULDER])
            ratios += [np.linalg.norm(xy[e] - xy[s]) / width for s, e in ((Joint.R_SHOULDER, Joint.R_ELBOW),
                                                                            (Joint.L_SHOULDER, Joint.L_ELBOW))]
    return ratios


def test_the_foreshortened_set_holds_every_gesture_and_foreshortens_the_arms():
    standard = list(gesture_samples(TABLE, 30, np.random.default_rng(2), EXACT))
    fore = list(gesture_samples(TABLE, 30, np.random.default_rng(2), foreshortened(EXACT)))
    assert [name for name, _ in fore] == [name for name, _ in standard]
    assert {name: sum(n == name for n, _ in fore) for name in TABLE.names} == {name: 30 for name in TABLE.names}
    assert np.nanmean(_upper_arm_over_shoulders(fore)) < 0.97 * np.nanmean(_upper_arm_over_shoulders(standard))
