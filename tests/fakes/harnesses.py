"""One bridge wired to its fake, seen through the same questions, for the contract suite.

Each harness starts a fake endpoint on loopback, builds its bridge with short timeouts, and
answers in the bridge's own terms: which setpoints went on the wire (decoded back to forward,
right, up m/s and yaw deg/s), how the fake moved (north/forward, east/right, height, yaw
clockwise), and knobs to make the endpoint silent, refuse, or send garbage.
"""

from __future__ import annotations

import abc
import math
import struct
import time
from dataclasses import dataclass

from pymavlink.dialects.v20 import ardupilotmega as mav

from bridges.base import BackendBase
from bridges.mavlink import MavlinkBackend
from bridges.mavlink_protocol import Autopilot
from bridges.tello_udp import TelloBackend
from fakes.fake_tello import FakeTello, FullStickSpeeds, stick_velocity
from fakes.loopback import LOOPBACK, free_udp_port
from fakes.fake_vehicle import FORCE_MAGIC, FakeVehicle
from pose2drone.config import MavlinkConfig, TelloConfig
from pose2drone.types import Setpoint

# The Tello's own default. The contract suite runs on the real clock, and a bridge that hears no
# state for this long zeroes its stream until the next setpoint. At 0.3 s, one run beside a busy
# loop per core saw no motion reach the wire after a single send, as a pause of that length
# between two state datagrams would do. The tests of the bound itself step the bridge's clock.
LINK_TIMEOUT_S = 1.0
TAKEOFF_HEIGHT_M = 1.0


@dataclass(frozen=True)
class Pose:
    north_m: float
    east_m: float
    height_m: float
    yaw_deg: float


class Harness(abc.ABC):
    name: str
    vehicle: str
    rate_hz: float
    # Smallest step the wire can carry per axis (Tello rc is integer percent of full scale).
    resolution: Setpoint
    backend: BackendBase

    @abc.abstractmethod
    def __enter__(self) -> Harness: ...

    @abc.abstractmethod
    def __exit__(self, *exc: object) -> None: ...

    @abc.abstractmethod
    def wire_setpoints(self) -> list[tuple[float, Setpoint]]: ...

    @abc.abstractmethod
    def pose(self) -> Pose: ...

    @abc.abstractmethod
    def set_silent(self, silent: bool) -> None: ...

    @abc.abstractmethod
    def refuse_takeoff(self) -> None: ...

    @abc.abstractmethod
    def send_garbage(self) -> None: ...

    @abc.abstractmethod
    def emergency_times(self) -> list[float]: ...

    @abc.abstractmethod
    def motors_on(self) -> bool: ...

    @abc.abstractmethod
    def link_age_s(self) -> float:
        """On the bridge's clock, how long ago it last heard the vehicle (state / heartbeat)."""

    @abc.abstractmethod
    def link_bound_s(self) -> float:
        """How old link_age_s may grow before the bridge reports the link lost."""

    def wait_for(self, predicate, timeout_s: float = 2.0) -> bool:  # type: ignore[no-untyped-def]
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if predicate():
                return True
            time.sleep(0.01)
        return bool(predicate())


class TelloHarness(Harness):
    name = vehicle = "tello"
    rate_hz = 20.0
    scale = FullStickSpeeds(horizontal_mps=1.0, vertical_mps=0.8, yaw_dps=90.0)
    resolution = Setpoint(*stick_velocity(scale, (1, 1, 1, 1)))

    def __init__(self, drop_rate: float = 0.0, true_scale: FullStickSpeeds | None = None, clock=time.monotonic,  # type: ignore[no-untyped-def]
                 **config: object) -> None:  # fmt: skip
        """true_scale: the fake's full-stick speeds, if not the ones the bridge is configured with;
        clock: the bridge's and the fake's. Takeoff and land are instant here, as the contract
        suite runs on the real clock; the recorded seconds are flown on a fake clock elsewhere."""
        self.fake = FakeTello(state_port=0, scale=true_scale or self.scale, drop_rate=drop_rate, takeoff_s=0.0,
                              land_s=0.0, clock=clock)  # fmt: skip
        # Chosen once the fake holds its own port: a port probed before could be handed to the fake.
        self._state_port = self.fake.state_port = free_udp_port()
        self.config = TelloConfig(**{**self.test_config(self.fake.port, self._state_port), **config})  # type: ignore[arg-type]
        self.backend = TelloBackend(self.config, clock=clock)

    def test_config(self, port: int, state_port: int) -> dict[str, object]:
        return dict(
            host=LOOPBACK, command_port=port, local_host=LOOPBACK, state_port=state_port,
            command_timeout_s=0.15, connect_timeout_s=0.15, motion_timeout_s=0.3, link_timeout_s=LINK_TIMEOUT_S, rc_rate_hz=self.rate_hz,
            full_scale_horizontal_mps=self.scale.horizontal_mps, full_scale_vertical_mps=self.scale.vertical_mps,
            full_scale_yaw_dps=self.scale.yaw_dps, calibrated_on="fake",  # the fake flies the scale configured
            calibrated_serial=self.fake.serial,
        )  # fmt: skip

    def __enter__(self) -> TelloHarness:
        self.fake.__enter__()
        return self

    def __exit__(self, *exc: object) -> None:
        self.backend.close()
        self.fake.__exit__()

    def wire_setpoints(self) -> list[tuple[float, Setpoint]]:
        out = []
        with self.fake._lock:
            received = list(self.fake.received)
        for t, data in received:
            if data.startswith(b"rc "):
                a, b, c, d = (int(v) for v in data.split()[1:])
                out.append((t, Setpoint(*stick_velocity(self.scale, (a, b, c, d)))))
        return out

    def pose(self) -> Pose:
        p = self.fake.snapshot()
        return Pose(p.x_m, p.y_m, p.height_m, p.yaw_deg)

    def set_silent(self, silent: bool) -> None:
        self.fake.silent = silent

    def refuse_takeoff(self) -> None:
        self.fake.error_replies.add("takeoff")

    def send_garbage(self) -> None:
        for data in (b"\xff\xfe\x00binary", b"pitch:0;roll;;", b"bat:x;h:1;tof:2;", b"x" * 4000, "é;".encode()):
            self.fake.send_raw_state(data)
            self.fake.send_raw_reply(data)

    def emergency_times(self) -> list[float]:
        with self.fake._lock:
            return [t for t, data in self.fake.received if data == b"emergency"]

    def motors_on(self) -> bool:
        return self.fake.flying and not self.fake.motors_stopped

    def link_age_s(self) -> float:
        with self.backend._changed:
            return self.backend._clock() - self.backend._state_t

    def link_bound_s(self) -> float:
        return self.config.link_timeout_s


class MavlinkHarness(Harness):
    rate_hz = 20.0
    resolution = Setpoint(1e-6, 1e-6, 1e-6, 1e-4)

    def __init__(self, autopilot: Autopilot, clock=time.monotonic, heartbeat_hz: float = 1.0,  # type: ignore[no-untyped-def]
                 **config: object) -> None:  # fmt: skip
        """clock: the bridge's; heartbeat_hz: the fake's (PX4's and ArduPilot's real 1 Hz unless a test
        needs a faster one)."""
        self.name = self.vehicle = autopilot.value
        self.fake = FakeVehicle(autopilot.value, heartbeat_hz=heartbeat_hz)
        self.config = MavlinkConfig(**{**self.test_config(self.fake.port), **config})  # type: ignore[arg-type]
        self.backend = MavlinkBackend(self.config, clock=clock)

    def test_config(self, port: int) -> dict[str, object]:
        # We call the vehicle (udpout): its 1 Hz heartbeat starts at our first word, no wait for a beat.
        return dict(
            connect=f"udpout:{LOOPBACK}:{port}", connect_timeout_s=0.5, ack_timeout_s=0.2, retries=2,
            link_timeout_s=LINK_TIMEOUT_S, setpoint_rate_hz=self.rate_hz, takeoff_height_m=TAKEOFF_HEIGHT_M,
            takeoff_timeout_s=2.0, land_timeout_s=2.0, offboard_prime_s=1.1,
        )  # fmt: skip

    def __enter__(self) -> MavlinkHarness:
        self.fake.__enter__()
        return self

    def __exit__(self, *exc: object) -> None:
        self.backend.close()
        self.fake.__exit__()

    def wire_setpoints(self) -> list[tuple[float, Setpoint]]:
        out = []
        for r in self.fake.messages("SET_POSITION_TARGET_LOCAL_NED"):
            m = r.msg
            out.append((r.t, Setpoint(m.vx, m.vy, -m.vz, math.degrees(m.yaw_rate))))  # type: ignore[attr-defined]
        return out

    def pose(self) -> Pose:
        return Pose(*self.fake.position())

    def set_silent(self, silent: bool) -> None:
        self.fake.silent = silent

    def refuse_takeoff(self) -> None:
        self.fake.deny[mav.MAV_CMD_NAV_TAKEOFF] = mav.MAV_RESULT_DENIED

    def send_garbage(self) -> None:
        good = mav.MAVLink_heartbeat_message(mav.MAV_TYPE_QUADROTOR, self.fake.mav_autopilot, 0, 0, 3, 3)
        with self.fake._lock:
            packet = bytearray(good.pack(self.fake._mav))
        bad_crc = bytes(packet[:-2]) + bytes([packet[-2] ^ 0xFF, packet[-1]])
        # A well-framed MAVLink 2 packet with a message id nobody defines (0xABCDEF).
        unknown = bytes([0xFD, 4, 0, 0, 7, 1, 1]) + (0xABCDEF).to_bytes(3, "little") + b"\x01\x02\x03\x04\x00\x00"
        for data in (bad_crc, unknown, b"\x00\xff" * 300, struct.pack("<d", math.nan)):
            self.fake.send_raw(data)

    def emergency_times(self) -> list[float]:
        return [
            r.t for r in self.fake.messages("COMMAND_LONG")
            if r.msg.command == mav.MAV_CMD_COMPONENT_ARM_DISARM and r.msg.param1 == 0  # type: ignore[attr-defined]
            and r.msg.param2 == FORCE_MAGIC  # type: ignore[attr-defined]  (common.xml's value, not the bridge's)
        ]  # fmt: skip

    def motors_on(self) -> bool:
        return self.fake.armed

    def link_age_s(self) -> float:
        status = self.backend._link.status() if self.backend._link is not None else None
        return status.heartbeat_age_s if status is not None else float("inf")

    def link_bound_s(self) -> float:
        """Several missed heartbeats at the fake's measured rate, never under the floor."""
        return self.backend.telemetry().extra["link_bound_s"]


HARNESS_NAMES = ("tello", "px4", "ardupilot")


def make_harness(name: str, **config: object) -> Harness:
    if name == "tello":
        return TelloHarness(**config)
    return MavlinkHarness(Autopilot(name), **config)
