"""A vehicle no one here wrote: MAVSDK 4's own server plugins (action_server, telemetry_server,
param_server) on an AUTOPILOT component, on loopback, flown through MavlinkBackend.

What the plugins are, found here: action_server acks arm, takeoff, force-disarm and PX4's mode
changes (custom main/sub modes) and shows the mode in its heartbeat; param_server answers
PARAM_REQUEST_READ as PX4 does (integers bytewise); telemetry_server sends what it is handed.
Its HEARTBEAT names MAV_AUTOPILOT_GENERIC (0), not PX4 (12): with `autopilot = "auto"` the
bridge refuses it at connect, with one line saying what to set; with `autopilot = "px4"` it flies
it. The plugins keep no physics, so the test is the airframe: it climbs when the takeoff is
accepted, descends in LAND, disarms on the ground (set_armed_state, as PX4 does), and reports
position and landed state through telemetry_server. MAVSDK calls the arm_disarm subscriber for
its own set_armed_state(False) too, with force set, so the emergency is judged by the disarms
that come after it.
"""

from __future__ import annotations

import threading
from collections.abc import Iterator

import pytest
from app_support import wait_until
from fakes.loopback import LOOPBACK, free_udp_port
from mavsdk import ComponentType, Configuration, Mavsdk
from mavsdk.plugins.action_server import ActionServer, AllowableFlightModes, FlightMode
from mavsdk.plugins.param_server import ParamServer
from mavsdk.plugins.telemetry_server import (
    Heading,
    LandedState,
    Position,
    PositionNed,
    PositionVelocityNed,
    TelemetryServer,
    VelocityNed,
    VtolState,
)

from bridges.base import ConnectFailed
from bridges.mavlink import MavlinkBackend
from bridges.mavlink_protocol import Autopilot
from pose2drone.config import MavlinkConfig

PARAMS = {"COM_OF_LOSS_T": 1.5, "COM_OBL_RC_ACT": 4, "COM_RC_IN_MODE": 3}
TAKEOFF_ALT_M = 2.5  # PX4's MIS_TAKEOFF_ALT default: action_server passes no altitude on
CLIMB_MPS = DESCENT_MPS = 5.0
HOME_AMSL_M = 488.0
HANG_GUARD_S = 10.0  # no timing rule rests on it


class MavsdkVehicle:
    """An AUTOPILOT component of MAVSDK with its action, telemetry and param servers, sending to one
    UDP port on loopback, and a 20 Hz airframe loop of the test's own."""

    def __init__(self, port: int) -> None:
        self.mavsdk = Mavsdk(Configuration.create_with_component_type(ComponentType.AUTOPILOT))
        self.mavsdk.add_any_connection(f"udpout://{LOOPBACK}:{port}")
        component = self.mavsdk.server_component()
        self.action, self.telemetry, self.params = ActionServer(component), TelemetryServer(component), ParamServer(component)
        self.action.set_armable(True, True)
        self.action.set_disarmable(True, True)
        self.action.set_allow_takeoff(True)
        self.action.set_allowable_flight_modes(AllowableFlightModes(*[True] * 7))
        self.params.provide_param_float("COM_OF_LOSS_T", PARAMS["COM_OF_LOSS_T"])
        for name in ("COM_OBL_RC_ACT", "COM_RC_IN_MODE"):
            self.params.provide_param_int(name, PARAMS[name])
        self.lock = threading.Lock()
        self.armed = self.climbing = self.landing = False
        self.height_m = 0.0
        # The force flag of each disarm. MAVSDK calls this callback for its own set_armed_state(False)
        # too (with force set), so the auto-disarm after touchdown shows here as well.
        self.disarms: list[bool] = []
        self.action.subscribe_arm_disarm(self._on_arm)
        self.action.subscribe_takeoff(self._on_takeoff)
        self.action.subscribe_flight_mode_change(self._on_mode)
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._fly, daemon=True)
        self.thread.start()

    def _on_arm(self, _result, arm_disarm, _user_data=None) -> None:  # type: ignore[no-untyped-def]
        with self.lock:
            self.armed = bool(arm_disarm.arm)
            if not self.armed:
                self.disarms.append(bool(arm_disarm.force))
                self.height_m, self.climbing, self.landing = 0.0, False, False  # motors off: it falls

    def _on_takeoff(self, _result, takeoff, _user_data=None) -> None:  # type: ignore[no-untyped-def]
        with self.lock:
            self.climbing = bool(takeoff) and self.armed

    def _on_mode(self, _result, mode, _user_data=None) -> None:  # type: ignore[no-untyped-def]
        with self.lock:
            self.landing = mode == FlightMode.LAND

    def _fly(self) -> None:
        dt = 0.05
        while not self.stop.wait(dt):
            with self.lock:
                if self.climbing:
                    self.height_m = min(TAKEOFF_ALT_M, self.height_m + CLIMB_MPS * dt)
                    self.climbing = self.height_m < TAKEOFF_ALT_M
                elif self.landing and self.armed:
                    self.height_m = max(0.0, self.height_m - DESCENT_MPS * dt)
                touched_down = self.landing and self.armed and self.height_m == 0.0
                if touched_down:
                    self.armed = False  # auto-disarm after touchdown, as PX4 does
                height, climbing, landing = self.height_m, self.climbing, self.landing
            if touched_down:
                self.action.set_armed_state(False)
            if climbing:
                landed = LandedState.TAKING_OFF
            elif height > 0.05:
                landed = LandedState.LANDING if landing else LandedState.IN_AIR
            else:
                landed = LandedState.ON_GROUND
            self.telemetry.publish_extended_sys_state(VtolState.MC, landed)
            self.telemetry.publish_position_velocity_ned(PositionVelocityNed(PositionNed(0.0, 0.0, -height),
                                                                             VelocityNed(0.0, 0.0, 0.0)))  # fmt: skip
            self.telemetry.publish_position(Position(47.39, 8.54, HOME_AMSL_M + height, height),
                                            VelocityNed(0.0, 0.0, 0.0), Heading(0.0))  # fmt: skip

    def close(self) -> None:
        self.stop.set()
        self.thread.join(timeout=1.0)
        for plugin in (self.action, self.telemetry, self.params, self.mavsdk):
            plugin.destroy()


@pytest.fixture
def vehicle_port() -> Iterator[tuple[MavsdkVehicle, int]]:
    port = free_udp_port()
    vehicle = MavsdkVehicle(port)
    yield vehicle, port
    vehicle.close()


def config(port: int, autopilot: str) -> MavlinkConfig:
    return MavlinkConfig(connect=f"udpin:{LOOPBACK}:{port}", autopilot=autopilot, connect_timeout_s=3.0,
                         ack_timeout_s=0.5, retries=2, takeoff_height_m=1.0, takeoff_timeout_s=10.0,
                         land_timeout_s=10.0, offboard_prime_s=1.1)  # fmt: skip


def test_as_is_the_bridge_refuses_it_saying_what_to_set(vehicle_port) -> None:  # type: ignore[no-untyped-def]
    _, port = vehicle_port
    with pytest.raises(ConnectFailed, match='MAV_AUTOPILOT_GENERIC one came: set \\[mavlink\\] autopilot'):
        MavlinkBackend(config(port, "auto")).connect()


def test_the_key_names_whose_modes_and_parameters_it_speaks(vehicle_port) -> None:  # type: ignore[no-untyped-def]
    _, port = vehicle_port
    with MavlinkBackend(config(port, "ardupilot")) as backend:
        assert backend.autopilot is Autopilot.ARDUPILOT
        # It holds PX4's parameters only: ArduPilot's are asked for, unanswered, and said so.
        assert set(backend.failsafe.values) == {"GUID_TIMEOUT", "FS_GCS_ENABLE"}
        assert all("unknown" in text for text in backend.failsafe.warnings) and len(backend.failsafe.warnings) == 2


def test_the_bridge_flies_it_connect_params_takeoff_land_and_emergency(vehicle_port) -> None:  # type: ignore[no-untyped-def]
    vehicle, port = vehicle_port
    with MavlinkBackend(config(port, "px4")) as backend:
        assert dict(backend.failsafe.values) == {name: float(v) for name, v in PARAMS.items()}
        assert backend.failsafe.warnings == ()

        backend.takeoff()
        telemetry = backend.telemetry()
        assert telemetry.in_air and telemetry.armed and telemetry.height_m == pytest.approx(TAKEOFF_ALT_M)
        # Its heartbeat (1 Hz) shows OFFBOARD from the next one on, and that is ours: no take over.
        assert wait_until(lambda: backend.telemetry().extra["mode"] == "OFFBOARD", HANG_GUARD_S)
        assert backend.telemetry().taken_over is None

        backend.land()  # returns on its ON_GROUND; the disarm shows in its next heartbeat
        assert vehicle.height_m == 0.0 and not backend.telemetry().in_air
        assert wait_until(lambda: not backend.telemetry().armed, HANG_GUARD_S)

        backend.takeoff()
        assert backend.telemetry().in_air and vehicle.height_m > 0.0
        before = len(vehicle.disarms)
        backend.emergency()  # returns once the disarm is written; the vehicle's callback follows
        assert wait_until(lambda: len(vehicle.disarms) > before, HANG_GUARD_S)
        # Every disarm it got from here on is the forced one (written, then resent with its ack awaited).
        assert all(vehicle.disarms[before:]) and vehicle.height_m == 0.0 and not vehicle.armed
