"""Every arm state, each interval boundary, missing joints and NaN, on hand-built skeletons."""

import dataclasses

import numpy as np
import pytest
from gesture_skeletons import ARM_SHAPES, NECK, skeleton

from pose2drone.config import GestureConfig, GestureProfile
from pose2drone.gestures.arm_state import ArmSide, ArmState, classify_arm, in_interval
from pose2drone.gestures.classifier import GestureClassifier
from pose2drone.gestures.geometry import trusted_points
from pose2drone.gestures.table import GestureTable
from pose2drone.types import Joint, Skeleton, View

PAPER = GestureConfig().paper
DEFAULT = GestureConfig().default
EPS = 0.05  # degrees either side of a boundary


def state(sk: Skeleton, side: ArmSide = ArmSide.RIGHT, profile: GestureProfile = PAPER) -> ArmState:
    return classify_arm(trusted_points(sk, 0.1), side, profile)


@pytest.mark.parametrize("profile", [PAPER, DEFAULT], ids=["paper", "default"])
@pytest.mark.parametrize("name", list(ARM_SHAPES))
def test_each_arm_state_on_both_arms(name, profile):
    sk = skeleton(right=name, left=name)
    assert state(sk, ArmSide.RIGHT, profile) is ArmState(name)
    assert state(sk, ArmSide.LEFT, profile) is ArmState(name)


def test_open_intervals_exclude_their_ends_and_read_reflex_angles():
    assert not in_interval(140.0, (140.0, 220.0)) and in_interval(140.01, (140.0, 220.0))
    assert in_interval(180.0, (140.0, 220.0))
    assert not in_interval(60.0, (60.0, 120.0)) and not in_interval(120.0, (60.0, 120.0))
    # A reflex reading of the same angle (360 - a) falls in too.
    assert in_interval(270.0, (60.0, 120.0)) and in_interval(299.0, (60.0, 120.0))
    assert not in_interval(300.0, (60.0, 120.0))


@pytest.mark.parametrize(
    "beta, expected",
    [
        (140.0 + EPS, ArmState.FOREARM_UP),  # just inside Straight
        (140.0 - EPS, ArmState.NONE),  # just outside: the paper's gap between the classes
        (120.0 + EPS, ArmState.NONE),
    ],
)
def test_upper_arm_straight_boundary_paper(beta, expected):
    sk = skeleton(right=dict(beta=beta, alpha=90.0, elbow_up=False, wrist_up=True))
    assert state(sk) is expected


@pytest.mark.parametrize(
    "beta, expected",
    [
        (60.0 + EPS, ArmState.RAISED),
        (60.0 - EPS, ArmState.NONE),
        (120.0 - EPS, ArmState.RAISED),
        (120.0 + EPS, ArmState.NONE),
        (90.0, ArmState.RAISED),
    ],
)
def test_upper_arm_perpendicular_boundaries_paper(beta, expected):
    # β measured from the neck line: 60 and 120 are both 30° off vertical, either side.
    sk = skeleton(right=dict(beta=beta, alpha=170.0, elbow_up=True, wrist_up=True))
    assert state(sk) is expected


@pytest.mark.parametrize(
    "alpha, expected",
    [
        (60.0 + EPS, ArmState.FOREARM_UP),
        (60.0 - EPS, ArmState.NONE),
        (120.0 - EPS, ArmState.FOREARM_UP),
        (120.0 + EPS, ArmState.NONE),
        (140.0 + EPS, ArmState.OUT),
        (140.0 - EPS, ArmState.NONE),
        (180.0, ArmState.OUT),
    ],
)
def test_elbow_boundaries_paper(alpha, expected):
    sk = skeleton(right=dict(beta=180.0, alpha=alpha, elbow_up=True, wrist_up=True))
    assert state(sk) is expected


@pytest.mark.parametrize(
    "beta, alpha, expected",
    [
        (130.0 + EPS, 90.0, ArmState.FOREARM_UP),  # an upper arm 50° low still counts as level
        (130.0 - EPS, 170.0, ArmState.HANGING),  # ...and just below, Perpendicular takes over
        (175.0, 45.0 + EPS, ArmState.FOREARM_UP),  # an elbow folded to 46°
        (175.0, 45.0 - EPS, ArmState.NONE),
        (175.0, 130.0 - EPS, ArmState.FOREARM_UP),
        (175.0, 130.0 + EPS, ArmState.OUT),
    ],
)
def test_default_profile_boundaries(beta, alpha, expected):
    sk = skeleton(right=dict(beta=beta, alpha=alpha, elbow_up=False, wrist_up=True))
    # The intervals alone: a forearm folded to 45° also brings the hand back over the shoulder.
    assert state(sk, profile=dataclasses.replace(DEFAULT, min_hand_out=None)) is expected


def test_loose_real_poses_pass_the_default_but_not_the_paper():
    # An upper arm 40° below level, the elbow folded to 55°: how people hold "forearm up".
    sk = skeleton(right=dict(beta=140.0 - 2.0, alpha=55.0, elbow_up=False, wrist_up=True))
    assert state(sk, profile=PAPER) is ArmState.NONE
    assert state(sk, profile=DEFAULT) is ArmState.FOREARM_UP


def test_default_needs_the_hand_outside_the_shoulder():
    # Hands on hips: upper arm 50° low, forearm slanting back in to the waist.
    sk = skeleton(right=dict(beta=140.0, alpha=80.0, elbow_up=False, wrist_up=False))
    assert state(sk, profile=PAPER) is ArmState.FOREARM_DOWN  # the paper's rules take it for Down
    assert state(sk, profile=DEFAULT) is ArmState.NONE


def test_default_ignores_an_upper_arm_seen_end_on():
    sk = skeleton(right="forearm_up")
    xy = sk.xy.copy()
    xy[Joint.R_ELBOW] = xy[Joint.R_SHOULDER] + (-8.0, -1.0)  # pointing at the camera: 8 px long
    xy[Joint.R_WRIST] = xy[Joint.R_ELBOW] + (0.0, -60.0)
    short = Skeleton(xy=xy, confidence=sk.confidence)
    assert state(short, profile=DEFAULT) is ArmState.NONE


def right_arm(upper_px: float, below_level_deg: float, forearm_px: float, tilt_in_deg: float) -> Skeleton:
    """A frontal skeleton whose right upper arm runs `below_level_deg` under the outward level
    (negative: above) and whose forearm leans `tilt_in_deg` from straight up toward the body."""
    sk = skeleton()
    xy = sk.xy.copy()
    low, tilt = np.radians(below_level_deg), np.radians(tilt_in_deg)
    xy[Joint.R_ELBOW] = xy[Joint.R_SHOULDER] + upper_px * np.array([-np.cos(low), np.sin(low)])  # outward: image left
    xy[Joint.R_WRIST] = xy[Joint.R_ELBOW] + forearm_px * np.array([np.sin(tilt), -np.cos(tilt)])
    return Skeleton(xy=xy, confidence=sk.confidence)


SHOULDER_WIDTH_PX = 120.0  # gesture_skeletons: shoulders 60 px either side of the neck


def test_default_reads_up_from_a_long_upright_forearm_on_an_upper_arm_seen_end_on():
    # Up held toward the camera: the upper arm a third of the shoulder width, the elbow at ~105°,
    # the forearm long and upright.
    up = right_arm(SHOULDER_WIDTH_PX / 3, -15.0, 0.83 * SHOULDER_WIDTH_PX, 0.0)
    assert state(up, profile=DEFAULT) is ArmState.FOREARM_UP
    assert state(up, profile=dataclasses.replace(DEFAULT, end_on_min_forearm=None)) is ArmState.NONE
    # Truly pointing at the camera: the upper arm and the forearm both short.
    at_camera = right_arm(8.0, -15.0, 0.3 * SHOULDER_WIDTH_PX, 0.0)
    assert state(at_camera, profile=DEFAULT) is ArmState.NONE


@pytest.mark.parametrize("tilt_in_deg, expected", [(25.0, ArmState.FOREARM_UP), (35.0, ArmState.NONE)])
def test_default_reads_an_upright_forearm_where_the_elbow_angle_falls_in_no_class(tilt_in_deg, expected):
    # The upper arm 48° below level (seen from above, turned toward the camera), the forearm
    # upright: the elbow angle, 42° and less, is in neither class.
    sk = right_arm(90.0, 48.0, 75.0, tilt_in_deg)
    assert state(sk, profile=DEFAULT) is expected
    assert state(sk, profile=dataclasses.replace(DEFAULT, upright_forearm_deg=None)) is ArmState.NONE
    assert state(sk, profile=PAPER) is ArmState.NONE


def test_default_reads_a_forearm_hanging_upright_below_a_slanting_upper_arm_as_down():
    # The upper arm 45° below level (seen from below, turned toward the camera), the forearm
    # straight down: the elbow angle, 135°, reads Straight, but the arm is no straight arm.
    down = right_arm(90.0, 45.0, 75.0, 180.0)
    assert state(down, profile=DEFAULT) is ArmState.FOREARM_DOWN
    assert state(down, profile=dataclasses.replace(DEFAULT, upright_forearm_deg=None)) is ArmState.OUT
    assert state(down, profile=PAPER) is ArmState.NONE
    # A straight arm sagging 40°: out.
    assert state(right_arm(90.0, 40.0, 75.0, 230.0), profile=DEFAULT) is ArmState.OUT


def test_default_reads_an_upright_forearm_above_an_upper_arm_read_hanging_as_up():
    # Up seen from above, the upper arm turned toward the camera: it runs 55° below level in the
    # image and reads hanging, but the forearm rises straight up from the elbow.
    up = right_arm(90.0, 55.0, 75.0, 0.0)
    assert state(up, profile=DEFAULT) is ArmState.FOREARM_UP
    assert state(up, profile=dataclasses.replace(DEFAULT, upright_forearm_deg=None)) is ArmState.HANGING
    assert state(up, profile=PAPER) is ArmState.NONE
    assert state(right_arm(90.0, 55.0, 75.0, 180.0), profile=DEFAULT) is ArmState.HANGING  # the forearm down


def test_default_reads_a_plumb_forearm_down_on_an_elbow_held_out_short_as_down():
    # Down with the upper arm turned toward the camera: the elbow only half a shoulder width out,
    # the forearm hanging 15° off plumb, the wrist 0.32 shoulder widths out (under min_hand_out).
    down = right_arm(0.5 * SHOULDER_WIDTH_PX, 0.0, 0.7 * SHOULDER_WIDTH_PX, 165.0)
    assert state(down, profile=DEFAULT) is ArmState.FOREARM_DOWN
    assert state(down, profile=dataclasses.replace(DEFAULT, plumb_forearm_deg=None)) is ArmState.NONE
    # A hand on the hip: the forearm slants 40° in to the waist.
    assert state(right_arm(0.5 * SHOULDER_WIDTH_PX, 0.0, 0.7 * SHOULDER_WIDTH_PX, 140.0), profile=DEFAULT) is ArmState.NONE


def test_default_reads_a_plumb_forearm_up_on_a_short_rising_upper_arm_as_up():
    # Up seen from below, the upper arm turned toward the camera: short, it rises 45° in the
    # image, and the elbow angle (145°) reads Straight, but the forearm stands 10° off plumb.
    up = right_arm(0.6 * SHOULDER_WIDTH_PX, -45.0, 0.6 * SHOULDER_WIDTH_PX, -10.0)
    assert state(up, profile=DEFAULT) is ArmState.FOREARM_UP
    assert state(up, profile=dataclasses.replace(DEFAULT, turned_max_upper_arm=None)) is ArmState.OUT
    # The whole upper arm in view: an arm held out and up, straight.
    assert state(right_arm(SHOULDER_WIDTH_PX, -45.0, 0.6 * SHOULDER_WIDTH_PX, -10.0), profile=DEFAULT) is ArmState.OUT


@pytest.mark.parametrize("joint", [Joint.NECK, Joint.R_SHOULDER, Joint.R_ELBOW, Joint.R_WRIST])
def test_a_missing_joint_gives_none(joint):
    assert state(skeleton(right="forearm_up", unseen=(joint,))) is ArmState.NONE


@pytest.mark.parametrize("name", ["out", "forearm_up", "forearm_down", "raised"])
def test_default_reads_an_arm_with_its_elbow_unseen_from_the_hands_place(name):
    """The elbow hidden behind the torso: where the hand lies from the shoulder still tells the
    state; the paper's rules, which need the elbow's angle, read none."""
    sk = skeleton(right=name, unseen=(Joint.R_ELBOW,))
    assert state(sk, profile=DEFAULT) is ArmState(name) and state(sk) is ArmState.NONE


def test_default_reads_no_state_for_an_unseen_elbow_where_the_hand_tells_none():
    hanging = skeleton(right="hanging", unseen=(Joint.R_ELBOW,))
    assert state(hanging, profile=DEFAULT) is ArmState.NONE
    # A hand on the hip: down, but inside the shoulder.
    on_hip = dict(beta=135.0, alpha=100.0, elbow_up=False, wrist_up=False)
    assert state(skeleton(right=on_hip, unseen=(Joint.R_ELBOW,)), profile=DEFAULT) is ArmState.NONE
    # A forearm up's hand seen from the side: the shoulders closed to a fifth of their width.
    sk = skeleton(right="forearm_up", unseen=(Joint.R_ELBOW,))
    xy = sk.xy.copy()
    xy[:, 0] = NECK[0] + (xy[:, 0] - NECK[0]) * 0.2
    assert state(Skeleton(xy=xy, confidence=sk.confidence), profile=DEFAULT) is ArmState.NONE


def test_raised_and_hanging_need_no_wrist():
    assert state(skeleton(right="raised", unseen=(Joint.R_WRIST,))) is ArmState.RAISED


def test_low_confidence_counts_as_unseen():
    assert state(skeleton(right="out", left="out", confidence=0.05)) is ArmState.NONE


def test_nan_and_empty_input_give_none():
    nan = Skeleton(xy=np.full((18, 2), np.nan), confidence=np.ones(18))
    zeros = Skeleton(xy=np.zeros((18, 2)), confidence=np.ones(18))  # every joint on one pixel
    for sk in (nan, zeros):
        assert state(sk) is ArmState.NONE and state(sk, profile=DEFAULT) is ArmState.NONE


@pytest.mark.parametrize("dropped", [Joint.NECK, Joint.R_SHOULDER, Joint.L_SHOULDER])
def test_the_default_puts_back_one_dropped_point_of_the_shoulder_line(dropped):
    """The neck is the shoulders' midpoint: one of the three dropped follows from the other two
    (the default reads Up on; the paper's rules, which lack that, lose the gesture)."""
    up = skeleton(right="forearm_up", left="forearm_up")
    confidence = up.confidence.copy()
    confidence[dropped] = 0.0
    one_dropped = Skeleton(xy=up.xy, confidence=confidence)
    confidence = confidence.copy()
    confidence[Joint.NECK if dropped != Joint.NECK else Joint.R_SHOULDER] = 0.0
    two_dropped = Skeleton(xy=up.xy, confidence=confidence)
    table = GestureTable.load()
    default, paper = GestureClassifier(DEFAULT, table, 0.1), GestureClassifier(PAPER, table, 0.1)
    assert default.classify(up, View.FRONT) == paper.classify(up, View.FRONT) == "Up"
    assert default.classify(one_dropped, View.FRONT) == "Up"
    assert paper.classify(one_dropped, View.FRONT) is None
    assert default.classify(two_dropped, View.FRONT) is None  # nothing to take it from
