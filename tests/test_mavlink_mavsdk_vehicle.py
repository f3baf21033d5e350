"""A vehicle no one here wrote: MAVSDK 4's own server plugins (action_server, telemetry_server,
param_server) on an AUTOPILOT component, on loopback.

What it is, found by these tests: it answers PARAM_REQUEST_READ as PX4 does (integers bytewise)
and acks arm, takeoff and OFFBOARD, but its HEARTBEAT names MAV_AUTOPILOT_GENERIC (0), not PX4
(12) or ArduPilot (3). The bridge only flies an autopilot whose mode numbers it knows, so it
refuses this one at connect, with one line; it cannot take off, land or be stopped through the
bridge. What can be checked against it is checked: that refusal, and our reading of its
parameters.
"""

from __future__ import annotations

import socket
import time
from collections.abc import Iterator

import pytest
from fakes.loopback import LOOPBACK, free_udp_port
from mavsdk import ComponentType, Configuration, Mavsdk
from mavsdk.plugins.action_server import ActionServer
from mavsdk.plugins.param_server import ParamServer
from mavsdk.plugins.telemetry_server import TelemetryServer
from pymavlink.dialects.v20 import ardupilotmega as mav

from bridges.base import ConnectFailed
from bridges.mavlink_link import MavlinkLink
from bridges.mavlink_protocol import Autopilot, decode_param

HANG_GUARD_S = 10.0
PARAMS = {"COM_OF_LOSS_T": 1.5, "COM_OBL_RC_ACT": 4, "COM_RC_IN_MODE": 3}


class MavsdkVehicle:
    """An AUTOPILOT component of MAVSDK with its action, telemetry and param servers, talking to
    one UDP port on loopback."""

    def __init__(self, port: int) -> None:
        self.mavsdk = Mavsdk(Configuration.create_with_component_type(ComponentType.AUTOPILOT))
        self.mavsdk.add_any_connection(f"udpout://{LOOPBACK}:{port}")
        component = self.mavsdk.server_component()
        self.action, self.telemetry, self.params = ActionServer(component), TelemetryServer(component), ParamServer(component)
        self.action.set_armable(True, True)
        self.action.set_disarmable(True, True)
        self.action.set_allow_takeoff(True)
        self.params.provide_param_float("COM_OF_LOSS_T", PARAMS["COM_OF_LOSS_T"])
        for name in ("COM_OBL_RC_ACT", "COM_RC_IN_MODE"):
            self.params.provide_param_int(name, PARAMS[name])

    def close(self) -> None:
        for plugin in (self.action, self.telemetry, self.params, self.mavsdk):
            plugin.destroy()


@pytest.fixture
def listener() -> Iterator[socket.socket]:
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind((LOOPBACK, 0))
    sock.settimeout(0.05)
    yield sock
    sock.close()


def receive(sock: socket.socket, parser: mav.MAVLink, kind: str) -> tuple[object, tuple[str, int]]:
    deadline = time.monotonic() + HANG_GUARD_S
    while time.monotonic() < deadline:
        try:
            data, source = sock.recvfrom(65535)
        except TimeoutError:
            continue
        for msg in parser.parse_buffer(data) or []:
            if msg.get_type() == kind:
                return msg, source
    raise AssertionError(f"no {kind} from the MAVSDK vehicle")


def test_the_bridge_refuses_it_at_connect_for_its_generic_autopilot_heartbeat() -> None:
    port = free_udp_port()
    link = MavlinkLink(f"udpin:{LOOPBACK}:{port}", 245, 191)
    vehicle = MavsdkVehicle(port)
    try:
        link.start(1.0)
        with pytest.raises(ConnectFailed, match="no PX4 or ArduPilot heartbeat"):
            link.wait_vehicle(2.5)  # over two of its 1 Hz heartbeats
        assert link.drops().get("foreign", 0) >= 1  # heard, and not taken for a vehicle
    finally:
        link.close()
        vehicle.close()


def test_it_answers_parameters_as_px4_does_and_we_read_them(listener: socket.socket) -> None:
    vehicle = MavsdkVehicle(listener.getsockname()[1])
    try:
        parser = mav.MAVLink(None, srcSystem=245, srcComponent=191)
        parser.robust_parsing = True
        heartbeat, address = receive(listener, parser, "HEARTBEAT")
        assert heartbeat.autopilot == mav.MAV_AUTOPILOT_GENERIC  # type: ignore[attr-defined]
        assert Autopilot.from_heartbeat(heartbeat.autopilot) is None  # type: ignore[attr-defined]
        read = {}
        for name in PARAMS:
            request = mav.MAVLink_param_request_read_message(1, 1, name.encode(), -1)
            listener.sendto(bytes(request.pack(parser)), address)
            value, _ = receive(listener, parser, "PARAM_VALUE")
            read[value.param_id] = decode_param(Autopilot.PX4, value.param_value, value.param_type)  # type: ignore[attr-defined]
        assert read == {name: float(v) for name, v in PARAMS.items()}
    finally:
        vehicle.close()
