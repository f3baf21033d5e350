"""The OpenCV camera source: its reader thread and the newest-frame policy, shown with a video
file played through OpenCV (no camera on a test machine)."""

from __future__ import annotations

import time

import pytest

from h264_stream import load_photos, psnr_db, write_video
from pose2drone.video import CameraSource, SourceError


def test_a_missing_camera_is_a_clear_error():
    with pytest.raises(SourceError, match="cannot open camera 97"):
        CameraSource(97)


def test_a_slow_consumer_gets_the_newest_frame_and_the_stale_are_counted(tmp_path):
    photos = load_photos(20, (320, 240))
    path = write_video(tmp_path / "clip.mkv", photos)
    with CameraSource(str(path)) as source:
        assert source.live
        deadline = time.monotonic() + 5.0
        while source.stats().frames_decoded < len(photos) and time.monotonic() < deadline:
            time.sleep(0.01)
        frame = source.read(1.0)
        assert frame is not None and frame.index == len(photos) - 1
        assert psnr_db(frame.image, photos[-1]) > 30.0
        assert source.read(0.5) is None and source.ended  # the clip is over: the camera is gone
        stats = source.stats()
    assert stats.frames_dropped_stale == len(photos) - 1 and stats.frames_delivered == 1
    assert stats.failure == ""
