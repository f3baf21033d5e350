"""Photos through the drone's video path (H.264, 1460-byte datagrams on loopback) keep their skeletons."""

from __future__ import annotations

import numpy as np
import pytest

from h264_stream import encode_h264, load_photos, stream_through
from pose2drone.types import Frame
from pose2drone.video import TelloVideoSource

PHOTOS = 8


@pytest.fixture(scope="module")
def estimator(pose_estimator_factory):
    return pose_estimator_factory()


def skeletons_of(estimator, image: np.ndarray):
    estimator.reset()
    return estimator.estimate(Frame(image, 0.0, 0))


def test_streamed_frames_give_the_photos_skeletons(estimator):
    photos = load_photos(PHOTOS)
    with TelloVideoSource("127.0.0.1", 0) as source:
        frames = stream_through(source, encode_h264(photos))
    width = photos[0].shape[1]
    worst = 0.0
    for photo, frame in zip(photos, frames):
        original, streamed = skeletons_of(estimator, photo), skeletons_of(estimator, frame.image)
        assert len(original) == len(streamed) == 1
        both = (original[0].confidence > 0) & (streamed[0].confidence > 0)
        assert both.sum() >= 14
        error = np.hypot(*(original[0].xy[both] - streamed[0].xy[both]).T)
        worst = max(worst, float(error.max()))
    assert worst <= 0.01 * width, f"a joint moved {worst:.1f} px"
