"""Bridges fed garbage, for the fuzz tests and the atheris harnesses (fuzz/) alike.

Each rig holds a bridge that has seen a flying vehicle; feed() delivers one input the way the
bridge receives it and asserts what garbage must never do: raise, move the vehicle, change the
link's state, or go uncounted.
"""

from __future__ import annotations

import dataclasses
import socket
import struct
from collections import Counter

from pymavlink.dialects.v20 import ardupilotmega as mav
from pymavlink.generator.mavcrc import x25crc

from bridges.mavlink_link import MavlinkLink
from bridges.mavlink_protocol import PX4_MAIN_OFFBOARD, px4_custom_mode
from bridges.tello_protocol import decode_reply, parse_state
from bridges.tello_udp import TelloBackend
from fakes.loopback import LOOPBACK, free_udp_port
from pose2drone.config import TelloConfig

# The most a MAVLink parser may hold back between datagrams: one unfinished packet (v2, signed).
MAVLINK_MAX_PACKET = 280
MAX_UDP_PAYLOAD = 65507


class TelloGarbageRig:
    """A Tello bridge that last heard a flying drone; feed() hands data to both receive handlers."""

    FLYING = b"pitch:0;roll:0;yaw:10;h:120;bat:80;tof:130;baro:1.5;mpry:0,0,0;"

    def __init__(self) -> None:
        config = TelloConfig(host=LOOPBACK)
        self.drone = (config.host, config.command_port)
        self.backend = TelloBackend(config)  # never connected: no socket, handlers called directly

    def feed(self, data: bytes) -> None:
        self.backend._on_state(self.FLYING, self.drone)
        before, drops = self.backend.telemetry(), Counter(self.backend.drops())
        self.backend._on_state(data, self.drone)
        self.backend._on_reply(data, self.drone)
        after, grown = self.backend.telemetry(), Counter(self.backend.drops()) - drops
        if parse_state(data) is None:
            assert (after.armed, after.in_air, after.height_m, after.battery_pct) == (
                before.armed, before.in_air, before.height_m, before.battery_pct)
            assert grown["malformed_state"] == 1
        queued = self._take_replies()
        assert queued == ([] if decode_reply(data) is None else [decode_reply(data)])
        assert grown["garbage_reply"] == (not queued)
        assert not self.backend._stream.enabled and self.backend._stream._latest.is_zero

    def _take_replies(self) -> list[str]:
        replies = []
        while not self.backend._replies.empty():
            replies.append(self.backend._replies.get_nowait())
        return replies


def mavlink_frame(msgid: int, payload: bytes, source: tuple[int, int], seq: int = 0) -> bytes:
    """A well-formed MAVLink 2 packet (right CRC) around any payload: garbage that gets parsed."""
    header = struct.pack("<BBBBBBBHB", 0xFD, len(payload), 0, 0, seq, *source, msgid & 0xFFFF, msgid >> 16)
    crc = x25crc(header[1:] + payload)
    crc.accumulate([mav.mavlink_map[msgid].crc_extra] if msgid in mav.mavlink_map else [])
    return header + payload + struct.pack("<H", crc.crc)


class MavlinkGarbageRig:
    """A MAVLink link that has seen a flying PX4 at system 1, component 1; feed() sends data to it
    over loopback and reads it as the read thread does."""

    VEHICLE = (1, 1)

    def __init__(self) -> None:
        port = free_udp_port()
        self.link = MavlinkLink(f"udpin:{LOOPBACK}:{port}", 245, 191)
        self.sent: list[object] = []
        self.link._send = self.sent.append  # type: ignore[method-assign]  # whatever arrives, nothing goes out
        self._target = (LOOPBACK, port)
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        # Parses the same stream in lockstep with the link, to tell what the link should have seen.
        self._reference = mav.MAVLink(None)
        self._reference.robust_parsing = True
        self._vehicle = mav.MAVLink(None, srcSystem=self.VEHICLE[0], srcComponent=self.VEHICLE[1])
        armed_offboard = mav.MAVLink_heartbeat_message(
            mav.MAV_TYPE_QUADROTOR, mav.MAV_AUTOPILOT_PX4, mav.MAV_MODE_FLAG_SAFETY_ARMED | 1,
            px4_custom_mode(PX4_MAIN_OFFBOARD), mav.MAV_STATE_ACTIVE, 3)  # fmt: skip
        for msg in (
            armed_offboard,
            mav.MAVLink_extended_sys_state_message(0, mav.MAV_LANDED_STATE_IN_AIR),
            mav.MAVLink_local_position_ned_message(0, 1.0, 2.0, -1.5, 0.0, 0.0, 0.0),
            mav.MAVLink_global_position_int_message(0, 0, 0, 101_500, 1_500, 0, 0, 0, 9_000),
            mav.MAVLink_sys_status_message(0, 0, 0, 0, 12_000, 0, 70, 0, 0, 0, 0, 0, 0),
        ):
            self.feed(bytes(msg.pack(self._vehicle)))
        assert self.state() is not None and "OFFBOARD" in self.state()

    def state(self) -> str | None:
        """Everything the link reports but the heartbeat's age, comparable across feeds."""
        status = self.link.status()
        return None if status is None else repr(dataclasses.replace(status, heartbeat_age_s=0.0))

    def feed(self, data: bytes) -> None:
        data = data[:MAX_UDP_PAYLOAD]
        before, drops = self.state(), Counter(self.link.drops())
        expected = self._reference.parse_buffer(data) or []
        self._sock.sendto(data, self._target)
        while (msg := self.link._conn.recv_match(blocking=False)) is not None:
            self.link._on_message(msg)
        grown = Counter(self.link.drops()) - drops
        vehicle = [m for m in expected if m.get_type() != "BAD_DATA"
                   and (m.get_srcSystem(), m.get_srcComponent()) == self.VEHICLE]  # fmt: skip
        if not vehicle:
            assert self.state() == before
        bad = sum(m.get_type() == "BAD_DATA" for m in expected)
        assert grown["bad_data"] == bad
        assert grown["foreign"] == len(expected) - bad - len(vehicle)
        assert not self.sent
        parser = self.link._conn.mav
        assert len(parser.buf) - parser.buf_index <= MAVLINK_MAX_PACKET

    def close(self) -> None:
        self._sock.close()
        self.link.close()
