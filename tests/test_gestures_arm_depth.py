"""Arm states read with BlazePose's per-joint depth: an arm turned toward a camera above or below
reads as held, where its 2D angles alone do not; the paper's rules never read depth."""

import math
from dataclasses import replace

import numpy as np
import pytest
from gesture_skeletons import skeleton as gesture_skeleton

from pose2drone.config import GestureConfig
from pose2drone.gestures.arm_depth import classify_arm_3d, fused_limb, held_ahead_3d
from pose2drone.gestures.arm_state import ArmSide, ArmState
from pose2drone.gestures.classifier import FORESHORTENED_READINGS, GestureClassifier
from pose2drone.gestures.table import GestureTable
from pose2drone.geometry.body import BodyParams
from pose2drone.sim.arm_turn import turned
from pose2drone.sim.gesture_poses import Variation, gesture_posture, side_heading_offset_deg
from pose2drone.sim.kinematics import pose_person
from pose2drone.sim.observe import ObservationNoise, observe
from pose2drone.sim.scene import ElevatedViews, place_facing
from pose2drone.types import Joint, Skeleton, View


TABLE = GestureTable.load()
CONFIG = GestureConfig()
DEFAULT = GestureClassifier(CONFIG.default, TABLE, CONFIG.joint_min_confidence)
PAPER = GestureClassifier(CONFIG.paper, TABLE, CONFIG.joint_min_confidence)
EXACT = ObservationNoise(joint_noise=0.0, drop_probability=0.0, depth_noise=0.0, depth_scale=(1.0, 1.0))


def seen_from(elevation_deg: float, gesture: str, turn_deg: float, noise: ObservationNoise, seed: int = 0,
              variation: Variation = Variation(0.0, 0.0, 0.0)) -> Skeleton:
    """The gesture (held exactly unless varied), facing the camera, both arms swung `turn_deg`
    toward it, the camera 2 m away and `elevation_deg` above (below) the shoulders."""
    rng = np.random.default_rng(seed)
    body = BodyParams()
    posture = gesture_posture(TABLE.entry(gesture), rng, variation)
    posture = replace(posture, torso_pitch_deg=0.0, right_arm=turned(posture.right_arm, turn_deg),
                      left_arm=turned(posture.left_arm, turn_deg))
    views = ElevatedViews(distance_m=(2.0, 2.0), elevation_deg=(elevation_deg, elevation_deg), off_axis=0.0)
    placement, camera = place_facing(body, 0.0, rng, views)
    return observe(pose_person(body, posture, placement), camera, noise, rng)


def without_depth(skeleton: Skeleton) -> Skeleton:
    return Skeleton(skeleton.xy, skeleton.confidence, skeleton.track_id)


def test_up_with_both_arms_turned_50_degrees_toward_a_camera_above_reads_up_with_depth_only():
    skeleton = seen_from(40.0, "Up", 50.0, EXACT, seed=2, variation=Variation())
    flat = DEFAULT.read(without_depth(skeleton), View.FRONT)
    # The right upper arm, a little low and turned toward the camera above, runs down the image
    # with its forearm leaning: the 2D rules read it hanging.
    assert flat.gesture is None and flat.arms == (ArmState.HANGING, ArmState.FOREARM_UP)
    assert flat.arms[0] in FORESHORTENED_READINGS
    deep = DEFAULT.read(skeleton, View.FRONT)
    assert deep.gesture == "Up" and deep.arms == (ArmState.FOREARM_UP, ArmState.FOREARM_UP)


def test_with_blazepose_like_depth_noise_depth_recovers_most_foreshortened_downs():
    noise = ObservationNoise()  # the synthetic set's: depth error ~7 cm a joint, stretched 1-3 times
    flat = deep = 0
    for seed in range(60):
        skeleton = seen_from(40.0, "Down", 50.0, noise, seed, Variation())
        flat += DEFAULT.read(without_depth(skeleton), View.FRONT).gesture == "Down"
        deep += DEFAULT.read(skeleton, View.FRONT).gesture == "Down"
    assert deep >= 0.8 * 60 and deep >= flat + 0.3 * 60


@pytest.mark.parametrize("gesture", ["Up", "Down", "Right", "Forward", "Cheese"])
@pytest.mark.parametrize("elevation", [-40.0, 0.0, 40.0])
def test_depth_never_costs_a_gesture_held_exactly(gesture, elevation):
    skeleton = seen_from(elevation, gesture, 30.0, EXACT)
    assert DEFAULT.read(skeleton, View.FRONT).gesture == gesture


def test_a_forearm_down_read_raised_from_a_camera_below_is_read_again_in_3d():
    # Forward from 40° below, the arms turned 60° toward the camera: the left upper arm, level,
    # rises in the image out of Straight (β over 110°) and reads raised; depth finds it level.
    skeleton = seen_from(-40.0, "Forward", 60.0, EXACT, 0, Variation())
    flat = DEFAULT.read(without_depth(skeleton), View.FRONT)
    assert flat.arms == (ArmState.OUT, ArmState.RAISED) and flat.gesture is None
    deep = DEFAULT.read(skeleton, View.FRONT)
    assert deep.arms == (ArmState.OUT, ArmState.FOREARM_DOWN) and deep.gesture == "Forward"
    unread = GestureClassifier(replace(CONFIG.default, depth_raised_min_beta_deg=None), TABLE, CONFIG.joint_min_confidence)
    assert unread.read(skeleton, View.FRONT).arms == flat.arms


def test_a_side_arm_turned_toward_the_camera_counts_shortened_where_depth_holds_it_ahead():
    # Side-Right in profile, the arm swung 65° from ahead toward the camera: 1.7 nose-to-neck
    # lengths in the image, under min_side_arm_ratio, but ahead of the shoulder line in 3D.
    rng = np.random.default_rng(6)
    body = BodyParams()
    posture = gesture_posture(TABLE.entry("Side-Right"), rng, Variation(0.0, 0.0, 0.0))
    posture = replace(posture, right_arm=turned(posture.right_arm, -65.0))
    placement, camera = place_facing(body, side_heading_offset_deg(TABLE.entry("Side-Right")), rng)
    skeleton = observe(pose_person(body, posture, placement), camera, EXACT, rng)
    assert DEFAULT.classify(skeleton, View.SIDE) == "Side-Right"
    assert DEFAULT.classify(without_depth(skeleton), View.SIDE) is None
    whole = replace(CONFIG.default, depth_min_side_arm_ratio=CONFIG.default.min_side_arm_ratio)
    assert GestureClassifier(whole, TABLE, CONFIG.joint_min_confidence).classify(skeleton, View.SIDE) is None


def side_from(elevation_deg: float, arm_elevation_deg: float, depth_stretch: float) -> Skeleton:
    """Side-Right, the arm at `arm_elevation_deg` from hanging (90 level) swung 60° toward a camera
    2 m away and `elevation_deg` above the shoulders, the depth exact but stretched."""
    rng = np.random.default_rng(0)
    body = BodyParams()
    posture = gesture_posture(TABLE.entry("Side-Right"), rng, Variation(0.0, 0.0, 0.0))
    arm = replace(posture.right_arm, elevation_deg=arm_elevation_deg)
    posture = replace(posture, torso_pitch_deg=0.0, right_arm=turned(arm, -60.0))
    views = ElevatedViews(distance_m=(2.0, 2.0), elevation_deg=(elevation_deg, elevation_deg), off_axis=0.0)
    placement, camera = place_facing(body, side_heading_offset_deg(TABLE.entry("Side-Right")), rng, views)
    noise = replace(EXACT, depth_scale=(depth_stretch, depth_stretch))
    return observe(pose_person(body, posture, placement), camera, noise, rng)


def test_a_side_arm_turned_toward_a_camera_above_counts_sagging_or_read_raised_by_stretched_depth():
    # It runs down the image; a depth stretched 3 times tilts the body's up toward the camera and
    # reads the level arm raised, past 30° off level; a sagging one reads past 30° low.
    narrow = replace(CONFIG.default, depth_side_torso_deg=(60.0, 120.0), depth_side_turned_deg=None)
    old = GestureClassifier(narrow, TABLE, CONFIG.joint_min_confidence)
    for skeleton in (side_from(40.0, 90.0, 3.0), side_from(40.0, 70.0, 1.0)):
        assert DEFAULT.classify(skeleton, View.SIDE) == "Side-Right"
        assert old.classify(skeleton, View.SIDE) is None
    # An arm raised 60° ahead rises in the image: the window widens only on the side it denies.
    assert DEFAULT.classify(side_from(40.0, 150.0, 3.0), View.SIDE) is None


def _arm(shoulder, elbow, wrist, side=ArmSide.RIGHT) -> list:
    """3D points (x right, y down, depth: smaller nearer), a shoulder width of 100."""
    points = [(math.nan,) * 3] * 18
    points[Joint.NECK] = (0.0, 0.0, 0.0)
    points[Joint.R_SHOULDER], points[Joint.L_SHOULDER] = (-50.0, 0.0, 0.0), (50.0, 0.0, 0.0)
    points[Joint.R_HIP], points[Joint.L_HIP] = (-35.0, 150.0, 0.0), (35.0, 150.0, 0.0)
    s, e, w = side.joints
    points[e], points[w] = elbow, wrist
    return points


def test_a_straight_arm_pointing_at_the_camera_is_no_state_one_turned_60_degrees_is_out_a_bent_one_holds():
    at_camera = _arm(None, (-50.0, 0.0, -90.0), (-50.0, 0.0, -160.0))
    assert classify_arm_3d(at_camera, ArmSide.RIGHT, CONFIG.default) is ArmState.NONE
    c, s = math.cos(math.radians(60)), math.sin(math.radians(60))
    turned_out = _arm(None, (-50.0 - 90 * c, 0.0, -90 * s), (-50.0 - 160 * c, 0.0, -160 * s))
    assert classify_arm_3d(turned_out, ArmSide.RIGHT, CONFIG.default) is ArmState.OUT
    # Bent, its forearm hanging: the forearm shows the state wherever the upper arm points.
    bent_at_camera = _arm(None, (-55.0, 0.0, -90.0), (-55.0, 75.0, -90.0))
    assert classify_arm_3d(bent_at_camera, ArmSide.RIGHT, CONFIG.default) is ArmState.FOREARM_DOWN


def test_a_hand_on_the_hip_is_no_forearm_down_however_the_elbow_turns():
    # The elbow out and back, the wrist at the hip: inside the shoulder along the arm's bearing.
    on_hip = _arm(None, (-85.0, 60.0, 30.0), (-40.0, 120.0, 0.0))
    assert classify_arm_3d(on_hip, ArmSide.RIGHT, CONFIG.default) in (ArmState.NONE, ArmState.HANGING)


def test_without_depth_or_hips_the_3d_reading_defers_to_the_2d_rules():
    points = _arm(None, (-140.0, 0.0, 0.0), (-210.0, 0.0, math.nan))
    assert classify_arm_3d(points, ArmSide.RIGHT, CONFIG.default) is None
    points = _arm(None, (-140.0, 0.0, 0.0), (-210.0, 0.0, 0.0))
    points[Joint.R_HIP] = points[Joint.L_HIP] = (math.nan,) * 3
    assert classify_arm_3d(points, ArmSide.RIGHT, CONFIG.default) is None


def test_a_side_gestures_arm_in_3d_points_ahead_not_out_to_the_side_nor_down():
    ahead = _arm(None, (-50.0, 0.0, -90.0), (-50.0, 0.0, -160.0))
    assert held_ahead_3d(ahead, ArmSide.RIGHT, CONFIG.default)
    # Square to the torso as well, its limbs as long as the torso makes them (shorter, they would
    # reach ~14° into depth: the side rules then ask the other arm to rest).
    t_pose = _arm(None, (-147.5, 0.0, 0.0), (-224.0, 0.0, 0.0))
    hanging = _arm(None, (-50.0, 90.0, 0.0), (-50.0, 160.0, 0.0))
    bent = _arm(None, (-50.0, 0.0, -90.0), (-50.0, -70.0, -90.0))  # the forearm up
    assert not any(held_ahead_3d(p, ArmSide.RIGHT, CONFIG.default) for p in (t_pose, hanging, bent))


def test_an_end_on_limb_reaches_its_length_in_depth_the_way_the_estimate_says():
    start = np.array([0.0, 0.0, 0.0])
    # 10 px long in the image, 65 long, the estimate says 30 nearer: about 64 nearer.
    v = fused_limb(start, np.array([10.0, 0.0, -30.0]), 65.0, depth_sigma=30.0)
    assert v[0] == 10.0 and -66.0 < v[2] < -55.0
    # A limb as long in the image as it is: the estimate's noisy depth counts for less.
    v = fused_limb(start, np.array([65.0, 0.0, 30.0]), 65.0, depth_sigma=30.0)
    assert 0.0 < v[2] < 30.0


def test_the_paper_profile_reads_the_same_with_and_without_depth():
    for seed in range(20):
        skeleton = seen_from(40.0, "Up", 50.0, ObservationNoise(), seed)
        assert PAPER.read(skeleton, View.FRONT) == PAPER.read(without_depth(skeleton), View.FRONT)


def test_a_skeleton_without_depth_keeps_none_and_unseen_joints_lose_theirs():
    xy, conf = np.zeros((18, 2)), np.ones(18)
    assert Skeleton(xy, conf).depth is None
    conf[Joint.R_WRIST] = 0.0
    depth = Skeleton(xy, conf, depth=np.arange(18.0)).depth
    assert math.isnan(depth[Joint.R_WRIST]) and depth[Joint.L_WRIST] == Joint.L_WRIST and not depth.flags.writeable


def test_a_forearm_bent_down_toward_a_camera_above_that_reads_out_is_read_again_in_3d():
    # Backward from 40° above, the arms turned 40° toward the camera: the left forearm, bent down
    # toward the camera, lines up with its upper arm in the image and reads out (Left).
    skeleton = seen_from(40.0, "Backward", 40.0, EXACT, 0, Variation())
    assert DEFAULT.read(without_depth(skeleton), View.FRONT).gesture == "Left"
    assert DEFAULT.read(skeleton, View.FRONT).gesture == "Backward"
    unread = replace(CONFIG.default, depth_out_upright_deg=None, depth_straight_elbow_deg=None)
    assert GestureClassifier(unread, TABLE, CONFIG.joint_min_confidence).classify(skeleton, View.FRONT) == "Left"


def test_an_arm_held_out_across_the_image_stays_out_whatever_its_depth_says():
    # BlazePose's z on the development photos reads straight arms held out as bent or hanging: a
    # misread depth of the hips tilts the body's up, and the right arm reads hanging in 3D.
    flat = gesture_skeleton("out", "forearm_up")
    depth = np.zeros(18)
    depth[Joint.R_ELBOW], depth[Joint.R_WRIST] = 40.0, 80.0
    depth[Joint.R_HIP] = depth[Joint.L_HIP] = 300.0
    skeleton = Skeleton(flat.xy, flat.confidence, depth=depth)
    assert classify_arm_3d(DEFAULT._points_3d(skeleton), ArmSide.RIGHT, CONFIG.default) is ArmState.HANGING
    assert DEFAULT.read(skeleton, View.FRONT).gesture == "Right"


def test_an_upper_arm_just_past_hanging_with_its_forearm_up_is_level_one_hanging_further_is_not():
    # Depth stretched along the camera's axis tilts the body's up: an upper arm held level with
    # its forearm up reads 45-65° below level (Up from 40° below, the arms turned 60°).
    skeleton = seen_from(-40.0, "Up", 60.0, ObservationNoise(), 0, Variation())
    assert DEFAULT.read(skeleton, View.FRONT).gesture == "Up"
    untilted = replace(CONFIG.default, depth_up_tilt_deg=None)
    assert GestureClassifier(untilted, TABLE, CONFIG.joint_min_confidence).classify(skeleton, View.FRONT) is None
    # 143° from the body's up, the forearm up: level. 163° (a push-up's arm, its forearm folded
    # back up by a misread depth): hanging.
    tilted = _arm(None, (-80.0, 75.0, -30.0), (-80.0, 5.0, -50.0))
    assert classify_arm_3d(tilted, ArmSide.RIGHT, CONFIG.default) is ArmState.FOREARM_UP
    folded = _arm(None, (-60.0, 90.0, -10.0), (-60.0, 30.0, -50.0))
    assert classify_arm_3d(folded, ArmSide.RIGHT, CONFIG.default) is ArmState.HANGING


def test_a_straight_arm_rising_toward_a_camera_below_that_reads_forearm_up_is_read_again_in_3d():
    # Forward from below, the right arm held out and turned toward the camera (a synthetic
    # foreshortened sample, rounded): it rises straight up the image from a short upper arm, which
    # the 2D rules read forearm up (Backward); its depth holds it level and straight.
    nan = math.nan
    xy = [[430, 277], [399, 368], [322, 346], [293, 282], [262, 166], [472, 378], [594, 422], [596, 525],
          [328, 588], [nan, nan], [nan, nan], [464, 578], [nan, nan], [nan, nan], [406, 252], [433, 271],
          [363, 281], [nan, nan]]
    depth = [119, 161, 93, -217, -392, 229, 222, 117, -80, nan, nan, 29, nan, nan, 120, 131, 172, nan]
    confidence = np.where(np.isnan(np.array(xy)[:, 0]), 0.0, 0.8)
    skeleton = Skeleton(np.array(xy, float), confidence, depth=np.array(depth, float))
    assert DEFAULT.read(without_depth(skeleton), View.AMBIGUOUS).gesture == "Backward"
    assert DEFAULT.read(skeleton, View.AMBIGUOUS).gesture == "Forward"
    unread = replace(CONFIG.default, depth_straight_elbow_deg=None)
    assert GestureClassifier(unread, TABLE, CONFIG.joint_min_confidence).classify(skeleton, View.AMBIGUOUS) == "Backward"


def test_a_straight_arm_the_image_shows_long_holds_out_where_stretched_depth_turns_it_past_the_camera():
    # A person turned from the camera, their depth stretched: the shoulder line swings toward the
    # camera's axis and the arm held out reads turned 94° from it, yet runs 60 of a shoulder width
    # of 100 across the image: not end-on, so not pointing at the camera (end-on it stays none).
    seen_long = _arm(None, (-110.0, 0.0, -31.0), (-155.0, 0.0, -88.0))
    seen_long[Joint.R_SHOULDER], seen_long[Joint.L_SHOULDER] = (-50.0, 0.0, 45.0), (50.0, 0.0, -45.0)
    assert classify_arm_3d(seen_long, ArmSide.RIGHT, CONFIG.default) is ArmState.OUT
    straight_limit = replace(CONFIG.default, depth_bent_max_turn_deg=None)
    assert classify_arm_3d(seen_long, ArmSide.RIGHT, straight_limit) is ArmState.NONE
