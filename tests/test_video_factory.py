"""make_source: one command-line word to the right source, or a clear error."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from h264_stream import write_video
from pose2drone.config import Config
from pose2drone.video import (
    ImageSource,
    SourceError,
    TelloVideoSource,
    VideoFileSource,
    make_source,
)


def config_listening_on_loopback() -> Config:
    config = Config()
    video = dataclasses.replace(config.video, tello_video_host="127.0.0.1")
    return dataclasses.replace(config, video=video)


def test_paths_become_image_or_video_sources(tmp_path):
    image = np.zeros((8, 8, 3), dtype=np.uint8)
    video = write_video(tmp_path / "clip.mkv", [image] * 2)
    (tmp_path / "photos").mkdir()
    with make_source(str(tmp_path / "photos"), Config()) as source:
        assert isinstance(source, ImageSource)
    with make_source(str(video), Config()) as source:
        assert isinstance(source, VideoFileSource) and len(list(source)) == 2


def test_tello_with_a_port_listens_there():
    with make_source("tello:0", config_listening_on_loopback()) as source:
        assert isinstance(source, TelloVideoSource)
        assert source.address[0] == "127.0.0.1" and source.address[1] > 0


@pytest.mark.parametrize("spec", ["webcam:", "webcam:front", "tello:x", "no/such/path", ""])
def test_bad_specs_are_clear_errors(spec):
    with pytest.raises(SourceError):
        make_source(spec, Config())
