"""Our bridges against the reference clients, each pointed at the same kind of fake.

djitellopy (the most used Tello client) and TelloBackend must put byte-identical datagrams on the
wire for the same commands and rc values. MAVSDK (native binding, v4 API) must discover the fake
PX4 as an autopilot, and its offboard set_velocity_body must produce the same
SET_POSITION_TARGET_LOCAL_NED (frame, type mask, velocities, yaw rate) as MavlinkBackend. For
ArduPilot, pymavlink encoding the message as ArduPilot's Guided-mode page describes it must give
the very bytes our bridge sent.
"""

from __future__ import annotations

import itertools
import math
import socket
import time
import types

import djitellopy.tello as djitellopy
import pytest
from fakes.fake_tello import FakeTello
from fakes.loopback import LOOPBACK, free_udp_port, free_udp_ports
from fakes.fake_vehicle import FakeVehicle
from fakes.harnesses import MavlinkHarness, TelloHarness
from mavsdk import ComponentType, Configuration, Mavsdk
from mavsdk.plugins.offboard import Offboard, VelocityBodyYawspeed
from pymavlink.dialects.v20 import ardupilotmega as mav

from bridges.mavlink_protocol import Autopilot
from pose2drone.types import Setpoint

RC_CASES = [(0, 50, 0, 0), (-25, 0, 40, -100), (10, -10, -60, 30), (100, 100, -100, 1)]


class LoopbackSocket(socket.socket):
    """djitellopy binds to every interface; in the tests it may bind loopback only."""

    def bind(self, address: tuple[str, int]) -> None:  # type: ignore[override]
        super().bind((address[0] or LOOPBACK, address[1]))


def distinct_in_order(datagrams: list[bytes]) -> list[bytes]:
    return [key for key, _ in itertools.groupby(datagrams)]


def split(datagrams: list[bytes]) -> tuple[list[bytes], list[bytes]]:
    commands = [d for d in datagrams if not d.startswith(b"rc ")]
    sticks = [d for d in datagrams if d.startswith(b"rc ") and d != b"rc 0 0 0 0"]
    return distinct_in_order(commands), distinct_in_order(sticks)


def fly_djitellopy(monkeypatch: pytest.MonkeyPatch) -> list[bytes]:
    monkeypatch.setattr(djitellopy, "socket", types.SimpleNamespace(
        socket=LoopbackSocket, AF_INET=socket.AF_INET, SOCK_DGRAM=socket.SOCK_DGRAM))  # fmt: skip
    monkeypatch.setattr(djitellopy, "threads_initialized", False)
    monkeypatch.setattr(djitellopy.Tello, "RESPONSE_TIMEOUT", 1)
    with FakeTello(state_port=0, scale=TelloHarness.scale, takeoff_s=0.0, land_s=0.0) as fake:
        control_port, fake.state_port = free_udp_ports(2)
        monkeypatch.setattr(djitellopy.Tello, "CONTROL_UDP_PORT", control_port)
        monkeypatch.setattr(djitellopy.Tello, "STATE_UDP_PORT", fake.state_port)
        tello = djitellopy.Tello(host=LOOPBACK)
        tello.address = (LOOPBACK, fake.port)  # its own port is the default; the fake's is not
        tello.connect()
        tello.streamon()
        tello.query_serial_number()  # as our bridge does, to know its calibration is this drone's
        tello.takeoff()
        for values in RC_CASES:
            tello.send_rc_control(*values)
            time.sleep(0.05)
        tello.land()
        tello.emergency()
        time.sleep(0.1)
        tello.stream_on = tello.is_flying = False  # its __del__ would otherwise talk to a closed fake
        return fake.commands()


def fly_our_bridge() -> list[bytes]:
    scale = TelloHarness.scale
    with TelloHarness() as rig:
        rig.backend.connect()
        rig.backend.takeoff()
        for a, b, c, d in RC_CASES:
            rig.backend.send(Setpoint(forward=b / 100 * scale.horizontal_mps, right=a / 100 * scale.horizontal_mps,
                                      up=c / 100 * scale.vertical_mps, yaw_rate_dps=d / 100 * scale.yaw_dps))  # fmt: skip
            time.sleep(0.08)
        rig.backend.land()
        rig.backend.emergency()
        time.sleep(0.1)
        return rig.fake.commands()


def test_djitellopy_and_our_tello_bridge_send_identical_datagrams(monkeypatch: pytest.MonkeyPatch) -> None:
    reference_commands, reference_sticks = split(fly_djitellopy(monkeypatch))
    our_commands, our_sticks = split(fly_our_bridge())
    assert reference_commands == [b"command", b"streamon", b"sn?", b"takeoff", b"land", b"emergency"]
    assert our_commands == reference_commands
    assert our_sticks == reference_sticks == [b"rc %d %d %d %d" % v for v in RC_CASES]


VELOCITY_CASES = [(1.0, -0.5, -0.3, 45.0), (-0.25, 0.75, 0.5, -120.0), (0.0, 0.0, 0.0, 0.0)]


def settled_setpoint(fake: FakeVehicle, t0: float, forward: float, right: float, down: float) -> object:
    """The first setpoint since t0 that carries these velocities (both clients stream, so the
    first to arrive may still be the previous one); waits for it, however loaded the machine."""
    def carrying() -> list[object]:
        return [r.msg for r in fake.messages("SET_POSITION_TARGET_LOCAL_NED") if r.t >= t0
                and (r.msg.vx, r.msg.vy, r.msg.vz) == pytest.approx((forward, right, down), abs=1e-6)]  # type: ignore[attr-defined]

    deadline = time.monotonic() + 5.0
    while not carrying() and time.monotonic() < deadline:
        time.sleep(0.01)
    assert carrying(), f"no setpoint ({forward}, {right}, {down}) reached the fake"
    return carrying()[0]


def mavsdk_setpoints(fake: FakeVehicle, port: int) -> tuple[bool, list[object]]:
    system = offboard = None
    mavsdk = Mavsdk(Configuration.create_with_component_type(ComponentType.COMPANION_COMPUTER))
    try:
        mavsdk.add_any_connection(f"udpin://{LOOPBACK}:{port}")
        system = mavsdk.first_autopilot(3.0)
        assert system is not None, "MAVSDK did not discover the fake PX4"
        is_autopilot = system.has_autopilot()
        offboard = Offboard(system)
        found = []
        for forward, right, down, yaw_dps in VELOCITY_CASES:
            t0 = time.monotonic()
            offboard.set_velocity_body(VelocityBodyYawspeed(forward, right, down, yaw_dps))
            found.append(settled_setpoint(fake, t0, forward, right, down))
        return is_autopilot, found
    finally:
        for handle in (offboard, system, mavsdk):
            if handle is not None:
                handle.destroy()


def bridge_setpoints(autopilot: Autopilot = Autopilot.PX4) -> list[object]:
    with MavlinkHarness(autopilot) as rig:
        rig.backend.connect()
        rig.backend.takeoff()
        found = []
        for forward, right, down, yaw_dps in VELOCITY_CASES:
            t0 = time.monotonic()
            rig.backend.send(Setpoint(forward=forward, right=right, up=-down, yaw_rate_dps=yaw_dps))
            found.append(settled_setpoint(rig.fake, t0, forward, right, down))
        return found


FIELDS = ("coordinate_frame", "type_mask", "vx", "vy", "vz", "yaw_rate", "target_system", "target_component")


def test_mavsdk_discovers_the_fake_px4_and_sends_the_same_body_velocity_as_our_bridge() -> None:
    with FakeVehicle(Autopilot.PX4.value) as fake:
        port = free_udp_port()
        fake.add_peer((LOOPBACK, port))
        is_autopilot, reference = mavsdk_setpoints(fake, port)
    ours = bridge_setpoints()
    assert is_autopilot
    for theirs, mine in zip(reference, ours, strict=True):
        assert {f: getattr(mine, f) for f in FIELDS} == {f: getattr(theirs, f) for f in FIELDS}


# ArduPilot, "Copter Commands in Guided Mode" (ardupilot.org/dev/docs/copter-commands-in-guided-mode.html):
# "Use Velocity: 0b110111000111", "Use Yaw Rate: 0b010111111111"; both at once clears bits 3-5 and 11.
# Velocities relative to the heading: MAV_FRAME_BODY_OFFSET_NED, 9, one of the frames the page lists.
ARDUPILOT_VELOCITY_YAW_RATE_MASK = 0b010111000111
ARDUPILOT_BODY_FRAME = 9


def test_our_ardupilot_setpoint_is_byte_for_byte_what_its_docs_describe() -> None:
    """pymavlink encodes SET_POSITION_TARGET_LOCAL_NED with the docs' frame and type mask, from
    our system and component, at the time stamp and sequence number ours carried."""
    for (forward, right, down, yaw_dps), ours in zip(VELOCITY_CASES, bridge_setpoints(Autopilot.ARDUPILOT), strict=True):
        encoder = mav.MAVLink(None, srcSystem=245, srcComponent=191)
        encoder.seq = ours.get_seq()  # type: ignore[attr-defined]
        reference = mav.MAVLink_set_position_target_local_ned_message(
            ours.time_boot_ms, 1, 1, ARDUPILOT_BODY_FRAME, ARDUPILOT_VELOCITY_YAW_RATE_MASK,  # type: ignore[attr-defined]
            0, 0, 0, forward, right, down, 0, 0, 0, 0, math.radians(yaw_dps),
        )  # fmt: skip
        assert bytes(reference.pack(encoder)) == bytes(ours.get_msgbuf())  # type: ignore[attr-defined]
