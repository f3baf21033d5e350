"""Frontal gestures where the view reads Side: both hands held up over the head still read, a
side gesture stays one, and a T-pose seen in profile (its arms end-on) reads none."""

from dataclasses import replace

import numpy as np
import pytest
from gesture_skeletons import side_skeleton

from pose2drone.config import GestureConfig, ViewConfig
from pose2drone.geometry.body import BodyParams
from pose2drone.gestures.classifier import GestureClassifier
from pose2drone.gestures.table import GestureTable
from pose2drone.perception.view import ViewEstimator
from pose2drone.sim.everyday import EVERYDAY_POSES
from pose2drone.sim.gesture_poses import Variation, gesture_posture
from pose2drone.sim.kinematics import pose_person
from pose2drone.sim.observe import ObservationNoise, observe
from pose2drone.sim.posture import Posture
from pose2drone.sim.scene import place_facing
from pose2drone.types import Joint, Skeleton, View

TABLE = GestureTable.load()
CONFIG = GestureConfig()
DEFAULT = GestureClassifier(CONFIG.default, TABLE, CONFIG.joint_min_confidence)
PAPER = GestureClassifier(CONFIG.paper, TABLE, CONFIG.joint_min_confidence)
EXACT = ObservationNoise(joint_noise=0.0, drop_probability=0.0, depth_noise=0.0, depth_scale=(1.0, 1.0))
VIEWS = ViewEstimator(ViewConfig())


def in_profile(posture: Posture, heading_offset_deg: float, seed: int = 0) -> Skeleton:
    rng = np.random.default_rng(seed)
    body = BodyParams()
    placement, camera = place_facing(body, heading_offset_deg, rng)
    return observe(pose_person(body, posture, placement), camera, EXACT, rng)


@pytest.mark.parametrize("heading", [80.0, -85.0])
def test_cheese_seen_in_profile_reads_cheese_by_the_default_only(heading):
    sk = in_profile(gesture_posture(TABLE.entry("Cheese"), np.random.default_rng(0), Variation(0.0, 0.0, 0.0)), heading)
    assert VIEWS.estimate(sk) is View.SIDE
    assert DEFAULT.classify(sk, View.SIDE) == "Cheese"
    assert PAPER.classify(sk, View.SIDE) is None  # the paper's rules: a side view has side gestures only
    off = GestureClassifier(replace(CONFIG.default, side_view_hands_over=None), TABLE, CONFIG.joint_min_confidence)
    assert off.classify(sk, View.SIDE) is None


@pytest.mark.parametrize("seed", range(5))
def test_a_t_pose_in_profile_is_no_frontal_gesture(seed):
    # Its arms point at and away from the camera: end-on, the shoulder line's noise reads them raised.
    rng = np.random.default_rng(seed)
    sk = in_profile(EVERYDAY_POSES["t_pose"](rng, BodyParams())(0.0), 90.0, seed)
    assert DEFAULT.classify(sk, VIEWS.estimate(sk)) is None


@pytest.mark.parametrize("pointing, faces_right, name", [("right", True, "Side-Right"), ("left", False, "Side-Left")])
def test_a_side_gesture_is_not_taken_over_by_a_frontal_one(pointing, faces_right, name):
    assert DEFAULT.classify(side_skeleton(pointing, faces_right), View.SIDE) == name


def hidden(sk: Skeleton, joint: Joint) -> Skeleton:
    confidence = sk.confidence.copy()
    confidence[joint] = 0.0
    return Skeleton(xy=sk.xy, confidence=confidence, depth=sk.depth)


@pytest.mark.parametrize("name, heading, joint", [("Side-Right", 90.0, Joint.R_ELBOW), ("Side-Left", -90.0, Joint.L_ELBOW),
                                                  ("Side-Right", 90.0, Joint.NOSE), ("Side-Left", -90.0, Joint.NOSE)])
def test_a_side_gesture_reads_with_its_elbow_or_the_nose_unseen(name, heading, joint):
    # The straight arm's reach stands in for the elbow, the eyes for the nose (the face's direction).
    posture = gesture_posture(TABLE.entry(name), np.random.default_rng(0), Variation(0.0, 0.0, 0.0))
    sk = hidden(in_profile(posture, heading), joint)
    assert DEFAULT.classify(sk, VIEWS.estimate(sk)) == name
    off = replace(CONFIG.default, side_unseen_elbow_reach=None, nose_from_eyes=False)
    assert GestureClassifier(off, TABLE, CONFIG.joint_min_confidence).classify(sk, VIEWS.estimate(sk)) is None


@pytest.mark.parametrize("pose", ["hands_on_hips", "arms_hanging", "phone_at_ear"])
@pytest.mark.parametrize("heading, joint", [(90.0, Joint.R_ELBOW), (-90.0, Joint.L_ELBOW)])
def test_an_everyday_arm_with_its_elbow_unseen_in_profile_is_no_side_gesture(pose, heading, joint):
    sk = hidden(in_profile(EVERYDAY_POSES[pose](np.random.default_rng(0), BodyParams())(0.0), heading), joint)
    assert DEFAULT.classify(sk, VIEWS.estimate(sk)) is None
