"""What the simulated pose estimator reports: visibility by heading, noise scaled to size, drops."""

from dataclasses import replace

import numpy as np
import pytest

from pose2drone.config import ViewConfig
from pose2drone.geometry.body import BodyParams
from pose2drone.geometry.camera import CameraPose, PinholeCamera
from pose2drone.perception.view import ViewEstimator
from pose2drone.sim.kinematics import Placement, pose_person
from pose2drone.sim.observe import ObservationNoise, observe
from pose2drone.sim.posture import ArmPose, Posture
from pose2drone.types import Joint, View

BODY = BodyParams(height_m=1.75)
CAMERA = PinholeCamera(pose=CameraPose(z=1.0))
EXACT = ObservationNoise(joint_noise=0.0, drop_probability=0.0)


def seen_from(heading_offset_deg: float, posture: Posture = Posture(), distance: float = 3.0, noise=EXACT, seed=0):
    # The camera looks along +x from the origin; heading 180 faces it.
    person = pose_person(BODY, posture, Placement(distance, 0.0, 180.0 + heading_offset_deg))
    return observe(person, CAMERA, noise, np.random.default_rng(seed))


def test_front_view_sees_everything_with_right_on_the_image_left():
    sk = seen_from(0.0)
    assert sk.confidence.all()
    assert sk.xy[Joint.R_SHOULDER, 0] < sk.xy[Joint.L_SHOULDER, 0]
    assert ViewEstimator(ViewConfig()).estimate(sk) is View.FRONT


def test_back_view_hides_the_face_and_mirrors_the_sides():
    sk = seen_from(180.0)
    assert not sk.seen(Joint.NOSE) and not sk.seen(Joint.R_EYE) and sk.seen(Joint.R_EAR) and sk.seen(Joint.L_EAR)
    assert sk.xy[Joint.R_SHOULDER, 0] > sk.xy[Joint.L_SHOULDER, 0]


def test_side_view_hides_the_far_ear_and_the_arm_behind_the_torso():
    sk = seen_from(90.0)  # the right side faces the camera
    assert sk.seen(Joint.R_EAR) and not sk.seen(Joint.L_EAR)
    assert not sk.seen(Joint.L_ELBOW) and sk.seen(Joint.R_ELBOW)
    assert ViewEstimator(ViewConfig()).estimate(sk) is View.SIDE
    assert sk.xy[Joint.NOSE, 0] > sk.xy[Joint.NECK, 0]  # faces the image's right


def test_close_up_cuts_off_what_leaves_the_frame():
    arms_out = Posture(right_arm=ArmPose(90, 0, 0), left_arm=ArmPose(90, 0, 0))
    sk = seen_from(0.0, arms_out, distance=1.0)
    assert not sk.seen(Joint.R_WRIST) and not sk.seen(Joint.R_ANKLE) and sk.seen(Joint.NECK)


def test_noise_scales_with_the_persons_size_in_pixels():
    exact_near, exact_far = seen_from(0.0, distance=1.5), seen_from(0.0, distance=3.0)
    noise = ObservationNoise(joint_noise=0.01, drop_probability=0.0)
    spread = {}
    for d, exact in ((1.5, exact_near), (3.0, exact_far)):
        errors = [seen_from(0.0, distance=d, noise=noise, seed=s).xy - exact.xy for s in range(40)]
        spread[d] = np.nanstd(np.array(errors))
    height_px = CAMERA.intrinsics.focal_px * 1.75 / 3.0
    assert spread[3.0] == pytest.approx(0.01 * height_px, rel=0.2)
    assert spread[1.5] / spread[3.0] == pytest.approx(2.0, rel=0.2)


def test_joints_drop_at_the_given_rate():
    noise = ObservationNoise(joint_noise=0.0, drop_probability=0.1)
    lost = np.mean([(~seen_from(0.0, noise=noise, seed=s).confidence.astype(bool)).mean() for s in range(200)])
    assert lost == pytest.approx(0.1, abs=0.02)


def test_depth_is_blazepose_like_relative_to_the_hips_and_smaller_nearer():
    reaching = Posture(right_arm=ArmPose(90.0, 90.0, 0.0, 0.0, 1.0, 0.0))  # the right arm straight ahead
    exact = ObservationNoise(joint_noise=0.0, drop_probability=0.0, depth_noise=0.0, depth_scale=(1.0, 1.0))
    sk = seen_from(0.0, reaching, noise=exact)
    hips = (sk.depth[Joint.R_HIP] + sk.depth[Joint.L_HIP]) / 2
    assert hips == pytest.approx(0.0, abs=1e-9)
    assert sk.depth[Joint.NECK] == pytest.approx((sk.depth[Joint.R_SHOULDER] + sk.depth[Joint.L_SHOULDER]) / 2)
    # The wrist, an arm's length nearer the camera, on x's pixel scale at the hips' distance.
    reach_px = sk.depth[Joint.R_SHOULDER] - sk.depth[Joint.R_WRIST]
    arm_m = BODY.length_m("upper_arm") + BODY.length_m("forearm")
    assert reach_px == pytest.approx(CAMERA.intrinsics.focal_px * arm_m / 3.0, rel=0.1)
    assert abs(sk.depth[Joint.L_WRIST] - sk.depth[Joint.L_SHOULDER]) < 0.2 * reach_px


def test_depth_noise_leaves_the_2d_draws_as_they_were_and_none_means_no_depth():
    noisy = ObservationNoise()
    flat = replace(noisy, depth_noise=None)
    a, b = seen_from(20.0, noise=noisy, seed=3), seen_from(20.0, noise=flat, seed=3)
    assert b.depth is None and a.depth is not None
    assert np.array_equal(a.xy, b.xy, equal_nan=True) and np.array_equal(a.confidence, b.confidence)
    assert np.isnan(a.depth[a.confidence == 0]).all() and np.isfinite(a.depth[a.confidence > 0]).all()
