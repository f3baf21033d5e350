"""Skeleton message and geometry helpers: NaN for what was not seen, never a guess."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pose2drone.perception.skeleton import angle_between, distance, head_points, joint_angle
from pose2drone.types import NUM_JOINTS, Joint, Skeleton


def make(points: dict[int, tuple[float, float]]) -> Skeleton:
    xy = np.full((NUM_JOINTS, 2), np.nan)
    conf = np.zeros(NUM_JOINTS)
    for joint, point in points.items():
        xy[joint], conf[joint] = point, 0.9
    return Skeleton(xy, conf)


def test_joint_without_confidence_or_with_nan_becomes_unseen():
    xy = np.zeros((NUM_JOINTS, 2))
    conf = np.ones(NUM_JOINTS)
    conf[Joint.NOSE] = 0.0
    xy[Joint.NECK] = (np.nan, 3.0)
    skeleton = Skeleton(xy, conf)
    assert np.isnan(skeleton.xy[Joint.NOSE]).all() and not skeleton.seen(Joint.NOSE)
    assert skeleton.confidence[Joint.NECK] == 0.0 and np.isnan(skeleton.xy[Joint.NECK]).all()
    assert skeleton.seen(Joint.R_EAR)


def test_skeleton_arrays_are_read_only():
    skeleton = make({Joint.NOSE: (1, 2)})
    with pytest.raises(ValueError):
        skeleton.xy[0, 0] = 5.0


def test_distance_and_angles():
    s = make({Joint.R_SHOULDER: (0, 0), Joint.R_ELBOW: (3, 4), Joint.R_WRIST: (3, 10)})
    assert distance(s, Joint.R_SHOULDER, Joint.R_ELBOW) == pytest.approx(5.0)
    # shoulder-elbow-wrist: rays (-3,-4) and (0,6)
    expected = math.degrees(math.acos((-4 * 6) / (5 * 6)))
    assert joint_angle(s, Joint.R_SHOULDER, Joint.R_ELBOW, Joint.R_WRIST) == pytest.approx(expected)
    assert angle_between(np.array([1.0, 0.0]), np.array([-1.0, 0.0])) == pytest.approx(180.0)


def test_geometry_of_unseen_joints_is_nan():
    s = make({Joint.R_SHOULDER: (0, 0)})
    assert math.isnan(distance(s, Joint.R_SHOULDER, Joint.R_ELBOW))
    assert math.isnan(joint_angle(s, Joint.R_SHOULDER, Joint.R_ELBOW, Joint.R_WRIST))
    assert math.isnan(angle_between(np.zeros(2), np.array([1.0, 0.0])))


def test_head_points_are_the_seen_head_joints():
    s = make({Joint.NOSE: (1, 1), Joint.R_EAR: (0, 1), Joint.L_WRIST: (9, 9)})
    assert sorted(map(tuple, head_points(s))) == [(0.0, 1.0), (1.0, 1.0)]
