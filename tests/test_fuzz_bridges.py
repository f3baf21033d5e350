"""Fuzz: garbage on the Tello and MAVLink links is dropped and counted, and moves nothing.

The properties live in fakes/garbage.py, shared with the atheris harnesses under fuzz/.
"""

from __future__ import annotations

import logging
from collections.abc import Iterator

import pytest
from fakes.garbage import MavlinkGarbageRig, TelloGarbageRig, mavlink_frame
from hypothesis import given, settings
from hypothesis import strategies as st
from pymavlink.dialects.v20 import ardupilotmega as mav

from bridges.tello_protocol import MAX_DATAGRAM, parse_state

FUZZ = settings(derandomize=True, max_examples=300, deadline=None)

# Text close to a state string, so the parser's field rules are reached, not only its decoding.
state_like = st.lists(
    st.tuples(st.sampled_from(["bat", "h", "tof", "yaw", "mpry", "", "é", "1x"]),
              st.sampled_from([":", "", "::"]),
              st.one_of(st.integers(-10**30, 10**30).map(str), st.floats().map(str),
                        st.text("0123456789.-e,nainf", max_size=8))),
    max_size=8,
).map(lambda fields: ";".join(k + s + v for k, s, v in fields).encode())  # fmt: skip
datagrams = st.one_of(st.binary(max_size=2 * MAX_DATAGRAM), state_like, st.text(max_size=40).map(str.encode))

MESSAGE_IDS = sorted(mav.mavlink_map)
sources = st.sampled_from([MavlinkGarbageRig.VEHICLE, (1, 2), (2, 1), (255, 190), (0, 0)])
framed = st.builds(mavlink_frame, st.sampled_from(MESSAGE_IDS), st.binary(max_size=255), sources,
                   st.integers(0, 255))  # fmt: skip


@st.composite
def corrupted(draw: st.DrawFn) -> bytes:
    """A valid vehicle packet with some of its bytes changed: the CRC must catch it."""
    packet = bytearray(draw(framed.filter(lambda p: len(p) > 12)))
    for index in draw(st.lists(st.integers(0, len(packet) - 1), min_size=1, max_size=4)):
        packet[index] ^= draw(st.integers(1, 255))
    return bytes(packet)


@pytest.fixture(autouse=True)
def quiet_drops(caplog: pytest.LogCaptureFixture) -> None:
    caplog.set_level(logging.ERROR)  # each dropped datagram warns once per kind


@pytest.fixture(scope="module")
def tello_rig() -> TelloGarbageRig:
    return TelloGarbageRig()


@pytest.fixture(scope="module")
def mavlink_rig() -> Iterator[MavlinkGarbageRig]:
    rig = MavlinkGarbageRig()
    yield rig
    rig.close()


@FUZZ
@given(datagrams)
def test_tello_garbage_changes_no_state_and_is_counted(tello_rig: TelloGarbageRig, data: bytes) -> None:
    tello_rig.feed(data)


@FUZZ
@given(state_like)
def test_tello_state_parses_to_numbers_or_is_rejected_whole(data: bytes) -> None:
    state = parse_state(data)
    if state is not None:
        assert all(isinstance(state[k], (int, float)) for k in ("bat", "h", "tof"))


@FUZZ
@given(st.one_of(st.binary(max_size=600), corrupted()))
def test_mavlink_garbage_changes_no_state_and_is_counted(mavlink_rig: MavlinkGarbageRig, data: bytes) -> None:
    mavlink_rig.feed(data)


@FUZZ
@given(st.lists(framed, min_size=1, max_size=3).map(b"".join))
def test_mavlink_any_framed_payload_is_read_without_error(mavlink_rig: MavlinkGarbageRig, data: bytes) -> None:
    """Well-formed packets with any field values: only the vehicle's may change the state."""
    mavlink_rig.feed(data)
    assert mavlink_rig.link.status() is not None


def test_corrupted_vehicle_heartbeat_is_counted_as_bad_data() -> None:
    rig = MavlinkGarbageRig()
    try:
        disarm = mavlink_frame(0, bytes(9), MavlinkGarbageRig.VEHICLE)
        rig.feed(disarm[:-1] + bytes([disarm[-1] ^ 0x01]))
        assert rig.link.drops()["bad_data"] == 1
        assert rig.link.status().armed
        rig.feed(disarm)  # the same packet intact does disarm: the rig can tell
        assert not rig.link.status().armed
    finally:
        rig.close()
