"""Recorded video files: every frame in order on the stream's clock; damage ends or skips."""

from __future__ import annotations

import numpy as np
import pytest

from h264_stream import load_photos, psnr_db, write_video
from pose2drone.video import SourceError, VideoFileSource

SIZE = (320, 240)


@pytest.fixture(scope="module")
def photos() -> list[np.ndarray]:
    return load_photos(12, SIZE)


def test_every_frame_in_order_on_the_streams_clock(tmp_path, photos):
    path = write_video(tmp_path / "clip.mp4", photos, fps=30)
    with VideoFileSource(path) as source:
        assert not source.live and not source.independent_frames
        frames = list(source)
        stats = source.stats()
    assert [f.index for f in frames] == list(range(len(photos)))
    assert all(psnr_db(f.image, p) > 30.0 for f, p in zip(frames, photos))
    assert np.allclose(np.diff([f.t for f in frames]), 1 / 30, atol=1e-3)
    assert stats.frames_delivered == len(photos) and stats.decode_errors == 0 and stats.ended


def test_truncated_stream_container_yields_its_first_frames(tmp_path, photos):
    whole = write_video(tmp_path / "clip.mkv", photos).read_bytes()
    cut = tmp_path / "cut.mkv"
    cut.write_bytes(whole[: len(whole) // 2])
    with VideoFileSource(cut) as source:
        frames = list(source)
        assert source.ended and source.read() is None
    assert 0 < len(frames) < len(photos)
    assert all(psnr_db(f.image, p) > 30.0 for f, p in zip(frames, photos))


def test_truncated_mp4_without_its_index_is_a_clear_error(tmp_path, photos):
    whole = write_video(tmp_path / "clip.mp4", photos).read_bytes()
    cut = tmp_path / "cut.mp4"
    cut.write_bytes(whole[: len(whole) // 2])  # mp4 keeps its index (moov) at the end
    with pytest.raises(SourceError, match="cannot open video"):
        VideoFileSource(cut)


def test_garbled_middle_skips_damage_without_raising(tmp_path, photos):
    data = bytearray(write_video(tmp_path / "clip.ts", photos).read_bytes())
    middle = len(data) // 2
    data[middle : middle + 4000] = np.random.default_rng(1).bytes(4000)
    damaged = tmp_path / "damaged.ts"
    damaged.write_bytes(bytes(data))
    with VideoFileSource(damaged) as source:
        frames = list(source)
        stats = source.stats()
    assert 0 < len(frames) <= len(photos) and stats.ended
    assert psnr_db(frames[0].image, photos[0]) > 30.0


def test_not_a_video_is_a_clear_error(tmp_path):
    text = tmp_path / "notes.mp4"
    text.write_text("not a video at all")
    with pytest.raises(SourceError, match="cannot open video"):
        VideoFileSource(text)
    with pytest.raises(SourceError):
        VideoFileSource(tmp_path / "missing.mp4")
