"""The Tello source on loopback: real photos as H.264 datagrams, lossless, lossy and hostile."""

from __future__ import annotations

import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from h264_stream import (
    ACCESS_UNIT_DELIMITER,
    LossySender,
    encode_h264,
    load_photos,
    psnr_db,
    stream_through,
    to_datagrams,
)
from pose2drone.video import SourceError, TelloVideoSource
from pose2drone.video.tello_stream import TelloStreamDecoder

MIN_PSNR_DB = 30.0


@pytest.fixture(scope="module")
def photos() -> list[np.ndarray]:
    return load_photos(10)


@pytest.fixture(scope="module")
def units(photos: list[np.ndarray]) -> list[bytes]:
    return encode_h264(photos, keyframe_interval=5)


@pytest.fixture()
def source():
    with TelloVideoSource("127.0.0.1", 0, stall_timeout_s=0.3) as src:
        yield src


def wait_for(condition, timeout_s: float = 3.0) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.01)
    return False


def test_stream_decodes_to_the_photos(source, photos, units):
    frames = stream_through(source, units)
    for i, frame in enumerate(frames):
        assert frame.image.shape == (720, 960, 3) and frame.image.dtype == np.uint8
        own = psnr_db(frame.image, photos[i])
        best_other = max(psnr_db(frame.image, p) for j, p in enumerate(photos) if j != i)
        assert own > MIN_PSNR_DB, f"frame {i}: {own:.1f} dB"
        assert own > best_other + 5.0, f"frame {i} looks like another photo"
    assert [f.t for f in frames] == sorted(f.t for f in frames)
    stats = source.stats()
    assert stats.frames_decoded == stats.frames_delivered == len(units)
    assert stats.frames_dropped_stale == stats.frames_corrupt == stats.decode_errors == 0
    assert stats.datagrams_bad == stats.datagrams_oversized == 0
    assert stats.datagrams_received == sum(len(to_datagrams(u)) for u in units) + 1


def test_ten_percent_loss_keeps_frames_coming_and_recovers(source, photos, units):
    sender = LossySender(source.address, drop_fraction=0.1, seed=7)
    yielded = 0
    longest_read_s = 0.0
    timeout_s = 0.05
    for unit in units * 6:
        sender.send_unit(unit)
        start = time.monotonic()
        yielded += source.read(timeout_s) is not None
        longest_read_s = max(longest_read_s, time.monotonic() - start)
    sender.send(ACCESS_UNIT_DELIMITER)  # closes the last damaged picture
    sender.close()
    lossy = source.stats()
    assert longest_read_s < timeout_s + 0.2  # margin for a loaded machine, not for waiting
    assert yielded >= len(units * 6) // 3, f"only {yielded} of {len(units * 6)} frames: {lossy}"
    assert lossy.failure == "" and not lossy.ended

    # A clean stream after the damage: decoding is back with its first keyframe.
    while source.read(0.2) is not None:
        pass
    for i, frame in enumerate(stream_through(source, units)):
        assert psnr_db(frame.image, photos[i]) > MIN_PSNR_DB


def test_slow_consumer_gets_the_newest_frame(source, photos, units):
    sender = LossySender(source.address)
    for unit in units:
        sender.send_unit(unit)
    sender.send(ACCESS_UNIT_DELIMITER)
    sender.close()
    assert wait_for(lambda: source.stats().frames_decoded == len(units))
    frame = source.read(1.0)
    assert frame is not None and frame.index == len(units) - 1
    assert psnr_db(frame.image, photos[-1]) > MIN_PSNR_DB
    start = time.monotonic()
    assert source.read(0.1) is None, "a frame must be delivered once, never again"
    assert time.monotonic() - start < 0.3
    stats = source.stats()
    assert stats.frames_dropped_stale == len(units) - 1
    assert stats.frames_delivered == 1


def test_garbage_oversized_and_empty_datagrams_are_counted(source, photos, units):
    rng = np.random.default_rng(3)
    garbage = [rng.bytes(int(n)) for n in rng.integers(1, 1461, 40)]
    oversized = [b"\x00\x00\x00\x01" + bytes(3000), bytes(60000)]
    empty = [b"", b""]
    sender = LossySender(source.address)
    for datagram in garbage + oversized + empty:
        sender.send(datagram)
    sender.close()
    sent = len(garbage) + len(oversized) + len(empty)
    assert wait_for(lambda: source.stats().datagrams_received == sent)
    stats = source.stats()
    assert stats.datagrams_oversized == len(oversized)
    assert stats.datagrams_bad >= len(empty) + 1  # garbage that starts a run without a start code
    assert stats.failure == ""
    # The stream that follows decodes as if nothing had happened.
    for i, frame in enumerate(stream_through(source, units)):
        assert psnr_db(frame.image, photos[i]) > MIN_PSNR_DB


def test_stall_is_reported_until_frames_come(source, units):
    assert wait_for(lambda: source.stats().stalled, timeout_s=1.0)
    stream_through(source, units[:2])
    assert not source.stats().stalled


def test_close_stops_the_reader_and_frees_the_port():
    src = TelloVideoSource("127.0.0.1", 0)
    host, port = src.address
    start = time.monotonic()
    src.close()
    assert time.monotonic() - start < 1.0
    assert src.ended and src.read(5.0) is None
    with TelloVideoSource(host, port) as again:
        assert again.address == (host, port)


def test_port_in_use_is_a_clear_error():
    with TelloVideoSource("127.0.0.1", 0) as first:
        with pytest.raises(SourceError, match="cannot listen"):
            TelloVideoSource(*first.address)


def test_decoder_waits_for_the_first_keyframe(units):
    decoder = TelloStreamDecoder()
    # Joined mid-stream: units 2..4 are P-frames whose references never came.
    images = [img for unit in units[2:] for d in to_datagrams(unit) for img in decoder.feed(d)]
    images += decoder.feed(ACCESS_UNIT_DELIMITER)
    assert len(images) == len(units) - 5  # from the keyframe at unit 5 on
    assert decoder.frames_corrupt + decoder.decode_errors <= 3


def test_decoder_survives_a_noise_flood(photos, units):
    decoder = TelloStreamDecoder(max_pending_bytes=100_000)
    decoder.feed(to_datagrams(units[0])[0])  # mid-stream: before its first SPS nothing is parsed
    for _ in range(200):
        assert decoder.feed(b"\xff" * 1460) == []
    assert decoder.decoder_resets >= 1
    images = [img for unit in units for d in to_datagrams(unit) for img in decoder.feed(d)]
    images += decoder.feed(ACCESS_UNIT_DELIMITER)
    # Noise still pending may push the first keyframe over the limit: one group of pictures
    # (5 here) may go, the rest must decode.
    assert len(images) >= len(units) - 5
    assert psnr_db(images[-1], photos[-1]) > MIN_PSNR_DB


def test_other_datagram_sizes_still_decode_and_are_counted(photos, units):
    # A sender chunking into 500-byte datagrams: each looks like the end of a run, so the next
    # one lacks the start code a run begins with; the parser does not rely on that.
    decoder = TelloStreamDecoder()
    images = []
    for unit in units:
        for start in range(0, len(unit), 500):
            images += decoder.feed(unit[start : start + 500])
    images += decoder.feed(ACCESS_UNIT_DELIMITER)
    assert len(images) == len(units)
    assert all(psnr_db(img, p) > MIN_PSNR_DB for img, p in zip(images, photos))
    assert decoder.datagrams_bad > len(units)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.binary(max_size=2000), max_size=40), st.binary(max_size=3000))
def test_any_bytes_at_all_are_counted_never_raised(datagrams, prefix):
    decoder = TelloStreamDecoder(max_pending_bytes=20_000)
    # Random bytes, the last behind a start code so the parser and decoder get to chew on it.
    stream = datagrams + [b"\x00\x00\x00\x01" + prefix]
    for datagram in stream:
        for image in decoder.feed(datagram):
            assert image.ndim == 3 and image.dtype == np.uint8
    assert decoder.datagrams_received == len(stream)
    assert decoder.datagrams_oversized == sum(len(d) > 1460 for d in stream)
    assert decoder.datagrams_bad >= sum(len(d) == 0 for d in datagrams)
