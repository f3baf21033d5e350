"""BlazePose on real pixels: who is found, which joints are seen, and how tracks persist."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import read_image
from pose2drone.perception.skeleton import joint_angle
from pose2drone.types import Frame, Joint

ARM_JOINTS = (Joint.R_SHOULDER, Joint.R_ELBOW, Joint.R_WRIST, Joint.L_SHOULDER, Joint.L_ELBOW, Joint.L_WRIST)


@pytest.fixture(scope="module")
def estimator(pose_estimator_factory):
    return pose_estimator_factory()


def people_in(estimator, image: np.ndarray):
    estimator.reset()
    return estimator.estimate(Frame(image, 0.0, 0))


def test_every_whole_person_photo_gives_one_person_with_arms_seen(estimator, gesture_labels):
    failures = []
    for item in gesture_labels:
        if item["partial"]:
            continue
        people = people_in(estimator, read_image(f"gestures/{item['image']}"))
        if len(people) != 1 or not all(people[0].seen(j) for j in ARM_JOINTS):
            failures.append((item["image"], len(people)))
    assert failures == []


def test_straight_arms_have_open_elbows(estimator, gesture_labels):
    angles = []
    for item in gesture_labels:
        for side, (s, e, w) in (("right_arm", (2, 3, 4)), ("left_arm", (5, 6, 7))):
            if item[side] == "out":
                (person,) = people_in(estimator, read_image(f"gestures/{item['image']}"))
                angles.append(joint_angle(person, s, e, w))
    assert len(angles) >= 6
    assert min(angles) > 150.0


def test_two_people_photo_gives_exactly_two(estimator):
    people = people_in(estimator, read_image("faces/two_people.jpg"))
    assert len(people) == 2
    assert people[0].track_id != people[1].track_id


def test_both_men_found_side_by_side(estimator):
    image = read_image("faces/obama_and_biden.jpg")
    people = people_in(estimator, image)
    assert len(people) >= 2
    assert len({p.track_id for p in people}) == len(people)
    noses = sorted(p.xy[Joint.NOSE, 0] for p in people if p.seen(Joint.NOSE))
    # Biden stands left of centre, Obama right of it.
    assert noses[0] < 0.5 * image.shape[1] < noses[-1]


@pytest.mark.parametrize("image", [
    np.zeros((480, 640, 3), np.uint8),
    np.full((720, 960, 3), 255, np.uint8),
    np.zeros((8, 8, 3), np.uint8),
    np.zeros((480, 640), np.uint8),
    np.zeros((480, 640, 3), np.float32),
], ids=["black", "white", "tiny", "grey-2d", "float"])
def test_nobody_in_blank_or_unusable_frames(estimator, image):
    assert people_in(estimator, image) == []


def test_unusable_frames_are_counted(pose_estimator_factory):
    estimator = pose_estimator_factory()
    estimator.estimate(Frame(np.zeros((4, 4, 3), np.uint8), 0.0, 0))
    assert estimator.stats.frames_rejected == 1


def test_a_still_fed_as_video_keeps_one_track_and_rarely_detects(pose_estimator_factory, gesture_labels):
    estimator = pose_estimator_factory()
    image = read_image(f"gestures/{gesture_labels[0]['image']}")
    ids = set()
    for index in range(30):
        for person in estimator.estimate(Frame(image, index / 30.0, index)):
            ids.add(person.track_id)
    assert len(ids) == 1
    assert estimator.stats.detector_runs < 10


def test_two_people_keep_their_tracks_over_a_video(pose_estimator_factory):
    estimator = pose_estimator_factory()
    image = read_image("faces/obama_and_biden.jpg")
    seen = [{p.track_id for p in estimator.estimate(Frame(image, i / 30.0, i))} for i in range(15)]
    # Both men from the first frame on, in every frame; the tile sweep may add the girl at the edge.
    assert len(seen[0]) >= 2
    assert all(seen[0] <= ids for ids in seen)


def test_max_people_bounds_the_count(pose_estimator_factory):
    estimator = pose_estimator_factory(max_people=1)
    assert len(estimator.estimate(Frame(read_image("faces/two_people.jpg"), 0.0, 0))) == 1


def test_unseen_joints_are_nan_with_zero_confidence(estimator):
    # The lower half of a person cut off by the frame: ankles cannot be seen.
    image = read_image("faces/obama.jpg")
    (person,) = people_in(estimator, image)
    for joint in (Joint.R_ANKLE, Joint.L_ANKLE):
        assert person.confidence[joint] == 0.0 and np.isnan(person.xy[joint]).all()
    assert person.seen(Joint.NOSE)
