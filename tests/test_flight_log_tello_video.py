"""The Tello's own H.264 in the flight log, as received: a real drone's recorded port-11111
stream (../shared/data/tello/video_960x720.h264), datagram by datagram through the decoder and
through the Tello source on loopback, comes out of the log's /camera/video byte for byte, one
access unit a message, never decoded and encoded again."""

from __future__ import annotations

from pathlib import Path

import pytest
from mcap.reader import make_reader

from app_support import wait_until
from conftest import DATA
from h264_stream import ACCESS_UNIT_DELIMITER, LossySender, to_datagrams
from pose2drone.config import Config
from pose2drone.flightlog.protobuf_messages import decoder
from pose2drone.flightlog.wall_clock import WallAnchor
from pose2drone.flightlog.writer import FlightLog
from pose2drone.video.tello import TelloVideoSource
from pose2drone.video.tello_stream import TelloStreamDecoder

RECORDING = DATA / "tello" / "video_960x720.h264"
ANCHOR = WallAnchor(monotonic_ns=1_000 * 10**9, wall_ns=1_766_000_000 * 10**9)
# The recording (data README): three SPS/PPS/IDR groups and 88 P-slices.
PICTURES = 3 + 88


@pytest.fixture(scope="module")
def recording() -> bytes:
    return RECORDING.read_bytes()


def _video(path: Path) -> list[tuple[int, bytes, str]]:
    """(log time, data, format) of each /camera/video message, decoded with the schema in the file."""
    out = []
    with path.open("rb") as stream:
        for schema, channel, message in make_reader(stream).iter_messages(topics=["/camera/video"]):
            assert schema.name == "foxglove.CompressedVideo"
            video = decoder(schema.name, schema.data)(message.data)
            out.append((message.log_time, video.data, video.format))
    return out


def test_the_decoders_access_units_go_into_the_log_byte_for_byte(tmp_path: Path, recording: bytes) -> None:
    log = FlightLog(tmp_path / "flight.mcap", Config(), {"backend": "tello"}, anchor=ANCHOR)
    stream = TelloStreamDecoder()
    stream.keep_units = True
    times = []
    for i, datagram in enumerate(to_datagrams(recording)):
        t = 1_000.0 + i * 0.01
        stream.feed(datagram)
        for unit in stream.take_units():
            log.video(t, unit)
            times.append(ANCHOR.wall_ns_at(t))
    for unit in stream.flush_units():  # the stream's end: the last picture, held by the parser
        log.video(t, unit)
        times.append(ANCHOR.wall_ns_at(t))
    log.close()
    video = _video(log.path)
    assert b"".join(data for _, data, _ in video) == recording
    assert len(video) == PICTURES and {f for _, _, f in video} == {"h264"}
    assert [t for t, _, _ in video] == times
    # Each message one access unit: the keyframes' carry their parameter sets first.
    assert sum(data.startswith(b"\x00\x00\x00\x01\x67") for _, data, _ in video) == 3


def test_the_tello_source_passes_its_stream_to_the_log_as_received(tmp_path: Path, recording: bytes) -> None:
    log = FlightLog(tmp_path / "flight.mcap", Config(), {"backend": "tello"})
    with TelloVideoSource("127.0.0.1", 0) as source:
        assert source.pass_video(log.video)
        sender = LossySender(source.address)
        datagrams = [*to_datagrams(recording), ACCESS_UNIT_DELIMITER]  # the delimiter closes the last picture
        for i, datagram in enumerate(datagrams, start=1):
            sender.send(datagram)  # one at a time: loopback drops nothing it is not flooded with
            assert wait_until(lambda: source.stats().datagrams_received == i, 10.0)
        sender.close()
    log.close()
    video = _video(log.path)
    assert b"".join(data for _, data, _ in video) == recording
    assert len(video) == PICTURES
    assert [t for t, _, _ in video] == sorted(t for t, _, _ in video)
