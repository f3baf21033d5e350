"""A real Tello's video (../shared/data/tello/video_960x720.h264: its port-11111 payloads, 91
pictures in three SPS/PPS/IDR groups) through the Tello source over loopback UDP, sent as the
drone sends it, and through the file source: every picture decodes, at 960x720, to the same
pixels both ways; and a stream joined midway starts at the first keyframe, silently."""

from __future__ import annotations

import logging

import numpy as np
import pytest
from h264_stream import ACCESS_UNIT_DELIMITER, TELLO_SIZE, stream_through, to_datagrams

from conftest import DATA
from pose2drone.video import TelloVideoSource
from pose2drone.video.file import VideoFileSource
from pose2drone.video.tello_stream import TelloStreamDecoder

CAPTURE = DATA / "tello" / "video_960x720.h264"
START_CODE = b"\x00\x00\x01"
SPS, PPS, IDR, NON_IDR = 7, 8, 5, 1  # nal_unit_type, H.264 (ITU-T H.264 table 7-1)
PICTURES = 91  # the README: three IDR pictures and 88 P-slices, one slice a picture


def nal_units(stream: bytes) -> list[bytes]:
    """Annex-B NAL units, each with its start code (3 or 4 bytes: the zero before 00 00 01)."""
    starts = []
    at = stream.find(START_CODE)
    while at >= 0:
        starts.append(at - 1 if at > 0 and stream[at - 1] == 0 else at)
        at = stream.find(START_CODE, at + len(START_CODE))
    return [stream[a:b] for a, b in zip(starts, starts[1:] + [len(stream)])]


def nal_type(unit: bytes) -> int:
    return unit[unit.index(START_CODE) + len(START_CODE)] & 0x1F


def access_units(units: list[bytes]) -> list[bytes]:
    """Pictures with the parameter sets before them: one per IDR or P slice."""
    pictures, pending = [], b""
    for unit in units:
        pending += unit
        if nal_type(unit) in (IDR, NON_IDR):
            pictures.append(pending)
            pending = b""
    return pictures


def as_the_tello_sends(picture: bytes) -> list[bytes]:
    """Each NAL unit its own run of 1460-byte datagrams, the shorter rest ending it."""
    return [datagram for unit in nal_units(picture) for datagram in to_datagrams(unit)]


@pytest.fixture(scope="module")
def capture() -> list[bytes]:
    units = nal_units(CAPTURE.read_bytes())
    assert [nal_type(u) for u in units].count(IDR) == 3 and len(access_units(units)) == PICTURES
    return units


@pytest.fixture(scope="module")
def from_the_file() -> list[np.ndarray]:
    with VideoFileSource(CAPTURE) as source:
        images = [frame.image for frame in iter(source.read, None)]
        assert source.stats().decode_errors == 0 and source.stats().frames_corrupt == 0
    return images


def test_the_file_source_decodes_every_picture_at_960x720(from_the_file: list[np.ndarray]) -> None:
    assert len(from_the_file) == PICTURES
    assert {image.shape for image in from_the_file} == {(TELLO_SIZE[1], TELLO_SIZE[0], 3)}


def test_over_udp_as_the_tello_sends_it_every_picture_decodes_as_from_the_file(
    capture: list[bytes], from_the_file: list[np.ndarray]
) -> None:
    pictures = access_units(capture)
    assert max(len(d) for p in pictures for d in as_the_tello_sends(p)) == 1460
    with TelloVideoSource("127.0.0.1", 0) as source:
        frames = stream_through(source, pictures, split=as_the_tello_sends)
        stats = source.stats()
    assert len(frames) == PICTURES
    assert all(np.array_equal(f.image, image) for f, image in zip(frames, from_the_file))
    assert stats.datagrams_bad == stats.decode_errors == stats.frames_corrupt == 0


def test_joined_midway_the_first_picture_is_the_first_keyframe_and_nothing_is_printed(
    capture: list[bytes], from_the_file: list[np.ndarray], capfd: pytest.CaptureFixture[str],
    caplog: pytest.LogCaptureFixture,
) -> None:  # fmt: skip
    types = [nal_type(u) for u in capture]
    joined = types.index(NON_IDR) + 2  # P-slices of the first group, no SPS/PPS seen yet
    keyframe = types.index(IDR, joined)
    # The picture index of that keyframe in the whole stream, as the file decodes it.
    first = len(access_units(capture[:keyframe + 1])) - 1  # fmt: skip
    decoder = TelloStreamDecoder()
    capfd.readouterr()
    with caplog.at_level(logging.DEBUG):
        images = [image for unit in capture[joined:] for d in to_datagrams(unit) for image in decoder.feed(d)]
        images += decoder.feed(ACCESS_UNIT_DELIMITER)
    printed = capfd.readouterr()
    assert first > 0 and len(images) == PICTURES - first
    assert np.array_equal(images[0], from_the_file[first])
    assert all(np.array_equal(a, b) for a, b in zip(images, from_the_file[first:]))
    assert printed.err == "" and printed.out == ""
    assert [r for r in caplog.records if r.levelno >= logging.WARNING] == []
    assert decoder.decode_errors == decoder.frames_corrupt == 0
