"""Fuzz: any datagrams into the Tello H.264 reassembly give pictures or counted drops, and the
bytes held without a picture stay under the configured cap."""

from __future__ import annotations

from functools import cache

from h264_stream import encode_h264, load_photos
from hypothesis import given, settings
from hypothesis import strategies as st

from pose2drone.video.tello_stream import TelloStreamDecoder

DATAGRAM_BYTES = 256
MAX_PENDING_BYTES = 2048
FUZZ = settings(derandomize=True, max_examples=60, deadline=None)


@cache
def real_stream() -> bytes:
    return b"".join(encode_h264(load_photos(2, (160, 120)), keyframe_interval=1))


def feed_all(datagrams: list[bytes]) -> TelloStreamDecoder:
    decoder = TelloStreamDecoder(DATAGRAM_BYTES, MAX_PENDING_BYTES)
    for datagram in datagrams:
        for image in decoder.feed(datagram):
            assert image.ndim == 3 and image.shape[2] == 3
        assert decoder._pending_bytes <= MAX_PENDING_BYTES
    assert decoder.datagrams_received == len(datagrams)
    return decoder


@FUZZ
@given(st.lists(st.binary(max_size=DATAGRAM_BYTES + 8), max_size=40))
def test_random_datagrams_are_dropped_or_decoded_within_the_cap(datagrams: list[bytes]) -> None:
    decoder = feed_all(datagrams)
    assert decoder.datagrams_oversized == sum(len(d) > DATAGRAM_BYTES for d in datagrams)


@FUZZ
@given(st.lists(st.tuples(st.integers(0, 10_000), st.integers(1, 255)), max_size=30), st.integers(1, DATAGRAM_BYTES))
def test_damaged_real_stream_never_raises(flips: list[tuple[int, int]], size: int) -> None:
    stream = bytearray(real_stream())
    for index, mask in flips:
        stream[index % len(stream)] ^= mask
    feed_all([bytes(stream[i:i + size]) for i in range(0, len(stream), size)])


def test_a_noise_flood_resets_the_decoder_instead_of_growing() -> None:
    # After the stream's first SPS: before it, nothing reaches the parser to grow.
    decoder = feed_all([real_stream()[:DATAGRAM_BYTES]] + [bytes([0x5A]) * DATAGRAM_BYTES] * 40)
    assert decoder.decoder_resets >= 1
