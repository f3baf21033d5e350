"""Head boxes from the head joints: from the back too, never from a single point."""

from __future__ import annotations

import numpy as np
import pytest

from pose2drone.perception.identity.head_box import head_box
from pose2drone.types import NUM_JOINTS, Joint, Skeleton


def skeleton_with(points: dict[Joint, tuple[float, float]]) -> Skeleton:
    xy = np.full((NUM_JOINTS, 2), np.nan)
    conf = np.zeros(NUM_JOINTS)
    for joint, p in points.items():
        xy[joint], conf[joint] = p, 0.9
    return Skeleton(xy, conf, 0)


def test_the_hull_widened_by_the_margin_of_its_longer_side():
    box = head_box(skeleton_with({Joint.NOSE: (100, 50), Joint.NECK: (105, 110), Joint.R_EAR: (80, 40),
                                  Joint.L_EAR: (130, 42), Joint.L_WRIST: (400, 400)}), 0.1)
    # hull x 80..130 (50), y 40..110 (70): 7 px on each side; the wrist is no head joint
    assert (box.x0, box.y0, box.x1, box.y1) == pytest.approx((73, 33, 137, 117))


def test_from_the_back_neck_and_ears_suffice():
    box = head_box(skeleton_with({Joint.NECK: (100, 100), Joint.R_EAR: (120, 60), Joint.L_EAR: (85, 62)}), 0.0)
    assert box is not None and box.width == pytest.approx(35) and box.height == pytest.approx(40)


@pytest.mark.parametrize("points", [{}, {Joint.NOSE: (10, 10)}, {Joint.NOSE: (10, 10), Joint.NECK: (10, 10)}])
def test_no_size_no_box(points):
    assert head_box(skeleton_with(points), 0.1) is None


def test_a_line_of_joints_still_gets_width_from_the_margin():
    box = head_box(skeleton_with({Joint.NOSE: (50, 10), Joint.NECK: (50, 60)}), 0.1)
    assert box.width == pytest.approx(10) and box.height == pytest.approx(60)
