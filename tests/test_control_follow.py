"""Face following: the signs of each axis, the dead band, the search for an unseen user."""

from __future__ import annotations

import math

import pytest

from pose2drone.config import FollowConfig
from pose2drone.control.follow import FaceFollower
from pose2drone.control.smoother import FollowEstimate

DT = 1 / 30


def one_step(estimate: FollowEstimate | None) -> tuple[float, float, float, float]:
    sp = FaceFollower(FollowConfig()).step(estimate, 1.0, DT)
    return sp.forward, sp.right, sp.up, sp.yaw_rate_dps


def test_head_right_of_centre_turns_clockwise_and_left_counter_clockwise() -> None:
    assert one_step(FollowEstimate(0.2, 0.0, 200.0))[3] > 0
    assert one_step(FollowEstimate(-0.2, 0.0, 200.0))[3] < 0


def test_head_above_centre_climbs_and_below_descends() -> None:
    assert one_step(FollowEstimate(0.0, -0.2, 200.0))[2] > 0  # image y grows downwards
    assert one_step(FollowEstimate(0.0, 0.2, 200.0))[2] < 0


def test_too_far_moves_forward_too_close_backs_off() -> None:
    assert one_step(FollowEstimate(0.0, 0.0, 300.0))[0] > 0
    assert one_step(FollowEstimate(0.0, 0.0, 120.0))[0] < 0


def test_following_never_slides_sideways() -> None:
    assert one_step(FollowEstimate(0.3, 0.3, 300.0))[1] == 0.0


def test_inside_the_dead_band_nothing_moves() -> None:
    c = FollowConfig()
    inside = FollowEstimate(0.5 * c.dead_band, -0.5 * c.dead_band, c.target_distance_cm + 0.5 * c.distance_dead_band_cm)
    assert one_step(inside) == (0.0, 0.0, 0.0, 0.0)


def test_unknown_distance_holds_the_range_and_still_centres() -> None:
    forward, _, _, yaw = one_step(FollowEstimate(0.2, 0.0, math.nan))
    assert forward == 0.0 and yaw > 0


def test_outputs_stay_within_their_clamps() -> None:
    c = FollowConfig()
    forward, _, up, yaw = one_step(FollowEstimate(0.5, -0.5, 2000.0))
    assert abs(forward) <= c.forward.output_limit and abs(up) <= c.vertical.output_limit
    assert abs(yaw) <= c.yaw.output_limit


def test_a_never_seen_user_gives_hover() -> None:
    assert one_step(None) == (0.0, 0.0, 0.0, 0.0)


@pytest.mark.parametrize("own_yaw_dps, expected_sign", [(60.0, -1.0), (-60.0, 1.0)])
def test_an_unseen_user_is_searched_where_our_own_turn_left_them(own_yaw_dps: float, expected_sign: float) -> None:
    c = FollowConfig()
    follower = FaceFollower(c)
    follower.step(FollowEstimate(0.0, 0.0, 200.0), 0.0, DT)  # seen straight ahead
    for _ in range(45):  # we turned 90° (a Cw or Ccw maneuver): the user is now 90° the other way
        follower.note_own_yaw(own_yaw_dps, DT)
    sp = follower.step(None, 1.5, DT)
    assert sp.yaw_rate_dps == pytest.approx(expected_sign * c.search_rate_dps)
    assert follower.bearing_deg == pytest.approx(-math.copysign(90.0, own_yaw_dps), abs=0.5)


def test_the_search_gives_up_after_search_s() -> None:
    c = FollowConfig(search_s=1.0)
    follower = FaceFollower(c)
    follower.step(FollowEstimate(-0.45, 0.0, 200.0), 0.0, DT)  # last seen far left
    follower.note_own_yaw(30.0, 1.0)  # and we turned right since
    turning = [follower.step(None, k * DT, DT).yaw_rate_dps for k in range(60)]
    assert turning[0] < 0 and turning[-1] == 0.0
