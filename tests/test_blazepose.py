"""The BlazePose pieces on their own: anchors, decoding, NMS, ROI geometry, graph pruning, joints."""

from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import DATA, read_image
from pose2drone.perception.blazepose.anchors import ssd_anchor_centers
from pose2drone.perception.blazepose.coco18 import to_skeleton
from pose2drone.perception.blazepose.detector import weighted_nms
from pose2drone.perception.blazepose.graph import prune_to_outputs
from pose2drone.perception.blazepose.landmarks import LANDMARK_OUTPUTS, Landmarks
from pose2drone.perception.blazepose.litert import TfliteModel
from pose2drone.perception.blazepose.regions import detection_tiles
from pose2drone.perception.blazepose.roi import Roi
from pose2drone.perception.models import POSE_LANDMARKS, load_model_bytes
from pose2drone.types import Frame, Joint


def test_anchor_grid_matches_the_detector_output():
    centers = ssd_anchor_centers()
    assert centers.shape == (2254, 2)
    # 28×28 cells of stride 8 first, two anchors each, starting at the first cell's centre.
    assert np.allclose(centers[0], [0.5 / 28, 0.5 / 28]) and np.allclose(centers[1], centers[0])
    assert np.allclose(centers[2], [1.5 / 28, 0.5 / 28])
    # The three stride-32 layers share one 7×7 grid, six anchors per cell, last cell last.
    assert np.allclose(centers[-6:], [6.5 / 7, 6.5 / 7])
    assert centers.min() > 0 and centers.max() < 1


def test_weighted_nms_merges_overlaps_by_score_and_keeps_separate_people():
    boxes = np.array([[0, 0, 10, 10], [1, 0, 11, 10], [50, 50, 60, 60]], dtype=float)
    keypoints = np.zeros((3, 4, 2))
    keypoints[:, 0, 0] = [0.0, 10.0, 100.0]
    scores = np.array([0.9, 0.3, 0.8])
    kept = weighted_nms(boxes, keypoints, scores, iou_threshold=0.3, max_count=5)
    assert len(kept) == 2
    box, kps, score = kept[0]
    assert score == pytest.approx(0.9)
    assert box[0] == pytest.approx(0.25) and kps[0, 0] == pytest.approx(2.5)  # 0.75·0 + 0.25·10
    assert kept[1][2] == pytest.approx(0.8)
    assert len(weighted_nms(boxes, keypoints, scores, 0.3, max_count=1)) == 1


def test_roi_of_an_upright_person_is_unrotated_and_scaled():
    roi = Roi.from_alignment(np.array([100.0, 200.0]), np.array([100.0, 100.0]), enlarge=1.25)
    assert roi.rotation == pytest.approx(0.0)
    assert roi.size == pytest.approx(250.0)
    to_image = roi.crop_to_image(256)
    assert to_image @ np.array([128, 128, 1]) == pytest.approx([100.0, 200.0])
    assert to_image @ np.array([0, 0, 1]) == pytest.approx([-25.0, 75.0])


def test_roi_turns_the_crop_so_the_body_points_up():
    # Lying with the head to the image's right: the crop's top must map to the right.
    roi = Roi.from_alignment(np.array([0.0, 0.0]), np.array([10.0, 0.0]), enlarge=1.0)
    assert roi.rotation == pytest.approx(math.pi / 2)
    top_middle = roi.crop_to_image(256) @ np.array([128, 0, 1])
    assert top_middle == pytest.approx([10.0, 0.0], abs=1e-9)


def test_degenerate_roi_is_not_usable():
    point = np.array([5.0, 5.0])
    assert not Roi.from_alignment(point, point, 1.25).usable
    assert not Roi.from_alignment(point, np.array([np.nan, 1.0]), 1.25).usable


def test_tiles_cover_the_frame_with_overlap():
    tiles = detection_tiles(960, 720, fraction=0.6, overlap=0.25)
    assert {t.x1 - t.x0 for t in tiles} == {432}
    assert min(t.x0 for t in tiles) == 0 and max(t.x1 for t in tiles) == 960
    assert min(t.y0 for t in tiles) == 0 and max(t.y1 for t in tiles) == 720
    assert detection_tiles(960, 720, fraction=1.0, overlap=0.25) == []


def test_pruned_landmark_graph_gives_identical_outputs():
    full_bytes = load_model_bytes(POSE_LANDMARKS)
    full = TfliteModel(full_bytes, num_threads=1)
    pruned = TfliteModel(prune_to_outputs(full_bytes, LANDMARK_OUTPUTS), num_threads=1)
    crop = read_image("faces/obama.jpg")[200:712, 200:712:2][::2, :256]
    tensor = crop[:256, :256, ::-1].astype(np.float32) / 255.0
    full_out, pruned_out = full.run(tensor), pruned.run(tensor)
    assert len(full_out) == 5 and len(pruned_out) == 2
    assert np.allclose(full_out[0], pruned_out[0]) and np.allclose(full_out[1], pruned_out[1])


def _landmarks(visibility: float = 0.99) -> Landmarks:
    xy = np.stack([np.linspace(10, 50, 39), np.linspace(20, 60, 39)], axis=1)
    return Landmarks(xy=xy, depth=np.linspace(-30, 30, 39), visibility=np.full(39, visibility), presence=np.full(39, 0.99), pose_score=1.0)


def test_coco18_mapping_takes_sides_and_neck_right():
    landmarks = _landmarks()
    skeleton = to_skeleton(landmarks, (100, 100, 3), min_visibility=0.3, track_id=7)
    assert skeleton.track_id == 7
    assert skeleton.xy[Joint.R_SHOULDER] == pytest.approx(landmarks.xy[12])
    assert skeleton.xy[Joint.L_WRIST] == pytest.approx(landmarks.xy[15])
    assert skeleton.xy[Joint.R_EAR] == pytest.approx(landmarks.xy[8])
    assert skeleton.xy[Joint.NECK] == pytest.approx((landmarks.xy[11] + landmarks.xy[12]) / 2)


def test_low_visibility_and_off_frame_points_are_unseen():
    skeleton = to_skeleton(_landmarks(visibility=0.1), (100, 100, 3), min_visibility=0.3, track_id=0)
    assert not skeleton.confidence.any() and np.isnan(skeleton.xy).all()
    small_frame = to_skeleton(_landmarks(), (30, 30, 3), min_visibility=0.3, track_id=0)
    assert not small_frame.seen(Joint.L_ANKLE)  # lies at (~47, ~57), outside a 30×30 frame
    assert small_frame.seen(Joint.NOSE)


def test_coco18_carries_each_joints_depth_and_the_neck_is_the_shoulders_midpoint():
    landmarks = _landmarks()
    skeleton = to_skeleton(landmarks, (100, 100, 3), min_visibility=0.3, track_id=0)
    assert skeleton.depth[Joint.R_WRIST] == pytest.approx(landmarks.depth[16])
    assert skeleton.depth[Joint.L_HIP] == pytest.approx(landmarks.depth[23])
    assert skeleton.depth[Joint.NECK] == pytest.approx((landmarks.depth[11] + landmarks.depth[12]) / 2)
    unseen = to_skeleton(_landmarks(visibility=0.1), (100, 100, 3), min_visibility=0.3, track_id=0)
    assert np.isnan(unseen.depth).all()


@pytest.mark.parametrize("photo", sorted((DATA / "gestures" / "further").glob("*.jpg")), ids=lambda p: p.name[:8])
def test_an_arm_reaching_toward_the_camera_is_nearer_in_blazeposes_depth(photo, pose_estimator_factory):
    # "further": the person's right arm stretched toward the camera, the left hanging.
    skeleton = max(pose_estimator_factory().estimate(Frame(read_image(str(photo.relative_to(DATA))), 0.0, 0)),
                   key=lambda s: s.confidence.sum())
    width = np.linalg.norm(skeleton.xy[Joint.R_SHOULDER] - skeleton.xy[Joint.L_SHOULDER])
    nearer = (skeleton.depth[[Joint.R_SHOULDER, Joint.L_SHOULDER]] - skeleton.depth[[Joint.R_WRIST, Joint.L_WRIST]]) / width
    assert nearer[0] > 2.0 and abs(nearer[1]) < 0.5
