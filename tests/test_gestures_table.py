"""Every gesture of the table on hand-built skeletons, and the table as a user-extendable file."""

import numpy as np
import pytest
from gesture_skeletons import side_skeleton, skeleton

from pose2drone.config import ConfigError, GestureConfig, ViewConfig, load_config
from pose2drone.gestures.arm_state import ArmState
from pose2drone.gestures.classifier import GestureClassifier
from pose2drone.gestures.table import FrontalGesture, GestureTable
from pose2drone.perception.view import ViewEstimator
from pose2drone.types import Joint, Skeleton, View

TABLE = GestureTable.load()
PROFILES = {"paper": GestureConfig().paper, "default": GestureConfig().default}
FRONTAL = {
    "Up": ("forearm_up", "forearm_up"), "Down": ("forearm_down", "forearm_down"), "Cheese": ("raised", "raised"),
    "Right": ("out", "forearm_up"), "Left": ("forearm_up", "out"), "Cw": ("forearm_up", "raised"),
    "Ccw": ("raised", "forearm_up"), "Forward": ("out", "forearm_down"), "Backward": ("forearm_up", "forearm_down"),
}
# Beyond the paper: video recording on and off.
OURS = {"Video": ("raised", "forearm_down")}


def classifier(profile="default", table=TABLE):
    return GestureClassifier(PROFILES[profile], table, 0.1)


def test_the_builtin_table_is_the_papers():
    assert {e.name: (e.right.value, e.left.value) for e in TABLE.entries if isinstance(e, FrontalGesture)} == FRONTAL | OURS
    assert set(TABLE.side.values()) == {"Side-Right", "Side-Left"}
    assert TABLE.action("Up") == "climb" and TABLE.action("Side-Left") == "circle"


@pytest.mark.parametrize("profile", list(PROFILES))
@pytest.mark.parametrize("name", list(FRONTAL))
def test_each_frontal_gesture(name, profile):
    right, left = FRONTAL[name]
    sk = skeleton(right=right, left=left)
    view = ViewEstimator(ViewConfig()).estimate(sk)
    assert view is View.FRONT
    assert classifier(profile).classify(sk, view) == name
    assert classifier(profile).classify(sk, View.AMBIGUOUS) == name  # e.g. seen from behind
    # A side view reads frontal gestures only by the default profile, and then only both arms
    # raised, the hands over the head.
    in_profile = name if (profile, name) == ("default", "Cheese") else None
    assert classifier(profile).classify(sk, View.SIDE) == in_profile


@pytest.mark.parametrize("profile", list(PROFILES))
@pytest.mark.parametrize("pointing, faces_right, name", [("right", True, "Side-Right"), ("left", False, "Side-Left")])
def test_each_side_gesture(pointing, faces_right, name, profile):
    sk = side_skeleton(pointing, faces_right)
    assert ViewEstimator(ViewConfig()).estimate(sk) is View.SIDE
    assert classifier(profile).classify(sk, View.SIDE) == name
    assert classifier(profile).classify(sk, View.FRONT) is None


def side_from_above(across: float) -> Skeleton:
    """Side-Right seen from above the shoulders: the far shoulder shows up the image, not beside."""
    sk = side_skeleton("right", True)
    xy = sk.xy.copy()
    xy[Joint.R_SHOULDER], xy[Joint.L_SHOULDER] = xy[Joint.NECK] + (across / 2, 25), xy[Joint.NECK] - (across / 2, 25)
    return Skeleton(xy=xy, confidence=sk.confidence)


def test_the_default_reads_a_side_gesture_seen_from_above():
    nose_to_neck, limit = float(np.hypot(30, 60)), PROFILES["default"].side_max_shoulder_dx
    close, apart = side_from_above((limit - 0.01) * nose_to_neck), side_from_above((limit + 0.01) * nose_to_neck)
    assert ViewEstimator(ViewConfig()).estimate(close) is View.AMBIGUOUS  # too far apart for Side, one ear
    assert classifier().classify(close, View.AMBIGUOUS) == "Side-Right"
    assert classifier().classify(apart, View.AMBIGUOUS) is None
    assert classifier().classify(close, View.FRONT) is None  # the view rule read the ears: no profile
    assert classifier("paper").classify(close, View.AMBIGUOUS) is None


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(torso_angle=20.0),  # the arm hangs forward, not perpendicular to the torso
        dict(alpha=100.0),  # the elbow is bent
    ],
)
def test_side_gesture_needs_a_straight_arm_square_to_the_torso(kwargs):
    assert classifier().classify(side_skeleton("right", True, **kwargs), View.SIDE) is None


def test_a_side_gestures_other_arm_rests_a_t_poses_is_held_out():
    # In profile a T-pose's near arm points ahead in the image too; its far arm, held out away
    # from a camera above, runs up the image from its shoulder instead of hanging along the torso.
    sk = side_skeleton("right", True)
    xy = sk.xy.copy()
    xy[Joint.L_ELBOW], xy[Joint.L_WRIST] = xy[Joint.L_SHOULDER] + (-10, -40), xy[Joint.L_SHOULDER] + (-20, -75)
    t_pose = Skeleton(xy=xy, confidence=sk.confidence)
    assert classifier().classify(t_pose, View.SIDE) is None
    assert classifier("paper").classify(t_pose, View.SIDE) == "Side-Right"  # the paper asks nothing of it
    hidden = Skeleton(xy=sk.xy, confidence=np.where(np.arange(len(xy)) == Joint.L_WRIST, 0.0, sk.confidence))
    assert classifier().classify(hidden, View.SIDE) == "Side-Right"  # behind the body, as in profile it mostly is


def test_side_gesture_points_where_the_face_points():
    # The right side faces the camera only while the person faces the image's right.
    assert classifier().classify(side_skeleton("right", False), View.SIDE) is None
    backwards = side_skeleton("right", True, torso_angle=-90.0)  # pointing behind the back
    assert classifier().classify(backwards, View.SIDE) is None


def test_side_boundaries_paper_and_default():
    inside = side_skeleton("right", True, torso_angle=60.5)
    outside = side_skeleton("right", True, torso_angle=59.5)
    assert classifier("paper").classify(inside, View.SIDE) == "Side-Right"
    assert classifier("paper").classify(outside, View.SIDE) is None
    assert classifier("default").classify(side_skeleton("right", True, torso_angle=50.5), View.SIDE) == "Side-Right"
    assert classifier("default").classify(side_skeleton("right", True, torso_angle=49.5), View.SIDE) is None


def with_torso(sk: Skeleton, shoulder_widths: float) -> Skeleton:
    """The hips this many shoulder widths below the neck: a torso foreshortened in the image."""
    xy = sk.xy.copy()
    width = xy[Joint.L_SHOULDER, 0] - xy[Joint.R_SHOULDER, 0]
    xy[[Joint.R_HIP, Joint.L_HIP], 1] = xy[Joint.NECK, 1] + shoulder_widths * width
    return Skeleton(xy=xy, confidence=sk.confidence)


def test_the_default_takes_a_torso_seen_from_above_but_not_one_end_on():
    cheese = skeleton(right="raised", left="raised")
    assert classifier().classify(with_torso(cheese, 0.85), View.FRONT) == "Cheese"  # from 40° above: ~1.0
    assert classifier().classify(with_torso(cheese, 0.75), View.FRONT) == "Cheese"  # the least seen: 0.77
    assert classifier().classify(with_torso(cheese, 0.65), View.FRONT) is None  # lying towards the camera


@pytest.mark.parametrize("profile", list(PROFILES))
def test_no_gesture_pairs_stay_silent(profile):
    for right, left in [("hanging", "hanging"), ("out", "out"), ("forearm_up", "hanging"), ("raised", "out")]:
        assert classifier(profile).classify(skeleton(right=right, left=left), View.FRONT) is None


@pytest.mark.parametrize("profile", list(PROFILES))
@pytest.mark.parametrize("joint", [Joint.NECK, Joint.L_ELBOW, Joint.R_WRIST, Joint.L_SHOULDER])
def test_missing_joint_gives_no_gesture(joint, profile):
    unseen = (joint,) if profile == "paper" or joint in (Joint.L_ELBOW, Joint.R_WRIST) else (joint, Joint.R_SHOULDER)
    sk = skeleton(right="forearm_up", left="forearm_up", unseen=unseen)  # the default puts back one of the shoulder line
    expected = "Up" if profile == "default" and joint == Joint.L_ELBOW else None  # the default reads the hand's place
    assert classifier(profile).classify(sk, ViewEstimator(ViewConfig()).estimate(sk)) == expected


def test_nan_skeleton_gives_no_gesture_in_every_view():
    nan = Skeleton(xy=np.full((18, 2), np.nan), confidence=np.full(18, np.nan))
    for view in View:
        assert classifier().classify(nan, view) is None and classifier("paper").classify(nan, view) is None


def test_default_refuses_a_body_that_is_not_upright():
    sk = skeleton(right="forearm_up", left="forearm_up")
    xy = sk.xy.copy()
    xy[[Joint.R_HIP, Joint.L_HIP]] = xy[Joint.NECK] + np.array([[190.0, -40.0], [190.0, 40.0]])  # lying
    lying = Skeleton(xy=xy, confidence=sk.confidence)
    assert classifier("default").classify(lying, View.FRONT) is None
    assert classifier("paper").classify(lying, View.FRONT) == "Up"


def test_user_table_adds_a_gesture_and_names_it(tmp_path):
    extra = tmp_path / "mine.toml"
    extra.write_text('[[frontal]]\nname = "Stop"\nright = "out"\nleft = "out"\naction = "descend"\n')
    table = GestureTable.load((str(extra),))
    assert table.frontal[(ArmState.OUT, ArmState.OUT)] == "Stop" and table.action("Stop") == "descend"
    assert table.entry("Stop").source == str(extra) and table.entry("Up").source == "table.toml"
    assert classifier(table=table).classify(skeleton(right="out", left="out"), View.FRONT) == "Stop"
    assert len(table.names) == len(TABLE.names) + 1


def test_user_table_through_the_config_file(tmp_path):
    extra = tmp_path / "mine.toml"
    extra.write_text('[[frontal]]\nname = "Wave"\nright = "raised"\nleft = "out"\naction = "photo"\n')
    config = tmp_path / "p2d.toml"
    config.write_text(f'[gestures]\nextra_tables = ["{extra}"]\nprofile = "paper"\n')
    gestures = load_config(config).gestures
    assert gestures.active_profile == GestureConfig().paper
    assert GestureTable.load(gestures.extra_tables).frontal[(ArmState.RAISED, ArmState.OUT)] == "Wave"


@pytest.mark.parametrize(
    "text, complaint",
    [
        ('[[frontal]]\nname = "X"\nright = "up"\nleft = "out"\n', "not one of"),
        ('[[frontal]]\nname = "X"\nright = "forearm_up"\nleft = "forearm_up"\naction = "photo"\n', "same arms"),
        ('[[frontal]]\nname = "X"\nright = "out"\nleft = "out"\naction = "hover"\n', "'hover' is not one of"),
        ('[[side]]\nname = "X"\narm = "left"\n', "None is not one of"),
        ('[[frontal]]\nname = "none"\nright = "out"\nleft = "raised"\n', "other than 'none'"),
        ('[[sideways]]\nname = "X"\n', "unknown table sideways$"),
        ('[[sideways]]\nname = "X"\n[[upwards]]\nname = "Y"\n', "unknown tables sideways, upwards$"),
        ('[[frontal]]\nname = "X"\nright = "out"\nleft = "out"\ncolour = 1\n', "expected keys"),
        ("not = toml = at all", "not valid TOML"),
    ],
)
def test_bad_user_tables_are_refused_with_a_reason(tmp_path, text, complaint):
    extra = tmp_path / "bad.toml"
    extra.write_text(text)
    with pytest.raises(ConfigError, match=complaint):
        GestureTable.load((str(extra),))


def test_bad_profile_config_is_refused(tmp_path):
    config = tmp_path / "p2d.toml"
    config.write_text('[gestures.default]\nstraight_deg = [150]\n')
    with pytest.raises(ConfigError, match="straight_deg"):
        load_config(config)
    config.write_text('[gestures]\nprofile = "strict"\n')
    with pytest.raises(ConfigError, match="profile"):
        load_config(config)
