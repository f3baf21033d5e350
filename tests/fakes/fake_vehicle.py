"""A MAVLink 2 copter on loopback that speaks as PX4 or as ArduPilot Copter, each written from
its autopilot's documentation, not from the bridge: every mode number, flag and parameter below is
this file's own, with its source.

PX4, from "Offboard Mode" (https://docs.px4.io/main/en/flight_modes/offboard.html; v1.13-v1.16
say the same): the vehicle must be armed and already receiving a setpoint stream before the
mode can be engaged, and PX4 "enables offboard control only after receiving the signal for
more than a second" at > 2 Hz: OFFBOARD is refused unless setpoints have come for over
`offboard_prime_s` with no gap longer than 1 / `offboard_min_rate_hz`. Without setpoints for
COM_OF_LOSS_T (`offboard_loss_s`) it leaves OFFBOARD for its failsafe (here Hold, AUTO_LOITER).
SET_POSITION_TARGET_LOCAL_NED in MAV_FRAME_LOCAL_NED (velocity north-east-down) or
MAV_FRAME_BODY_NED (velocity along the current heading, so rotated by it); other frames ignored.
ArduPilot Copter, from "Copter Commands in Guided Mode"
(https://ardupilot.org/dev/docs/copter-commands-in-guided-mode.html): velocity targets are
obeyed in GUIDED once airborne, in the frames the page lists, MAV_FRAME_LOCAL_NED (1) and
MAV_FRAME_LOCAL_OFFSET_NED (7) as north-east-down, MAV_FRAME_BODY_NED (8) and
MAV_FRAME_BODY_OFFSET_NED (9) relative to the current heading; a setpoint in any other frame is
ignored (counted), so the vehicle keeps its last target until "the vehicle will stop after 3
seconds if no command is received" (`guided_timeout_s`, GUID_TIMEOUT), and stays in GUIDED.
Both: arming, MAV_CMD_NAV_TAKEOFF (ArduPilot only in GUIDED), LAND modes, auto-disarm after
touchdown, a plain disarm refused in flight, force-disarm (21196) obeyed.
Rates as the real ones send: HEARTBEAT at 1 Hz (MAVLink's "Heartbeat" microservice; a real
ArduPilot log in ../shared/data shows a 1.00 s median interval, 1.03 s at most), the rest at
`telemetry_hz`. The 1 Hz train starts when it first hears a new peer (the vehicle "boots" when a
test talks to it), so a connect costs no wait for the next beat.
Parameters (PARAM_REQUEST_READ by name -> PARAM_VALUE), as each autopilot encodes them: PX4
puts an integer's bytes into the float field (MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_BYTEWISE),
ArduPilot casts it to a float (PARAM_ENCODE_C_CAST); an unknown name gets no answer, as from both.
RC_CHANNELS carries the pilot's sticks (1500 us centred, `move_sticks` to deflect them).
It binds 127.0.0.1 only and sends to the peers it is given and to whoever writes to it (as
PX4 SITL sends to 14540). `failsafe_t` is when a lost stream last made it stop.
Knobs: `deny` (command id -> MAV_RESULT), `deny_modes`, `unanswered` (command ids never
acked), `ignore_first` (command id -> how many tries to leave unanswered), `ack_as` (command id
-> the command id its ack wrongly names), `in_progress` (command ids answered
MAV_RESULT_IN_PROGRESS at every try, never finished), `params`, `silent` (sends nothing).
Everything received is recorded for the tests with its arrival time (the kernel's, on the monotonic
clock), and when each heartbeat went out (`heartbeats_sent`).
"""

from __future__ import annotations

import math
import struct
import threading
import time
from dataclasses import dataclass
from types import MappingProxyType

from pymavlink.dialects.v20 import ardupilotmega as mav

from fakes.loopback import LoopbackEndpoint

PX4 = "px4"
ARDUPILOT = "ardupilot"
# common.xml MAV_AUTOPILOT: 3 ARDUPILOTMEGA, 12 PX4.
MAV_AUTOPILOT = MappingProxyType({PX4: 12, ARDUPILOT: 3})
# common.xml MAV_CMD_COMPONENT_ARM_DISARM, param2: "21196: force arming/disarming (e.g. allow
# arming to override preflight checks and disarming in flight)".
FORCE_MAGIC = 21196
# PX4 src/modules/commander/px4_custom_mode.h: custom_mode = main mode << 16 | sub mode << 24.
PX4_MODES = MappingProxyType({
    "MANUAL": (1, 0), "ALTCTL": (2, 0), "POSCTL": (3, 0), "AUTO_READY": (4, 1), "AUTO_TAKEOFF": (4, 2),
    "AUTO_LOITER": (4, 3), "AUTO_MISSION": (4, 4), "AUTO_RTL": (4, 5), "AUTO_LAND": (4, 6), "ACRO": (5, 0),
    "OFFBOARD": (6, 0), "STABILIZED": (7, 0),
})  # fmt: skip
# ArduPilot Copter flight mode numbers (ardupilot.org/copter/docs/parameters.html, FLTMODE1).
COPTER_MODES = MappingProxyType({
    "STABILIZE": 0, "ACRO": 1, "ALT_HOLD": 2, "AUTO": 3, "GUIDED": 4, "LOITER": 5, "RTL": 6, "CIRCLE": 7,
    "LAND": 9, "DRIFT": 11, "SPORT": 13, "FLIP": 14, "AUTOTUNE": 15, "POSHOLD": 16, "BRAKE": 17, "SMART_RTL": 21,
})  # fmt: skip
# Failsafe parameters at their documented defaults, with their MAV_PARAM_TYPE (common.xml):
# PX4 parameter reference (docs.px4.io/main/en/advanced_config/parameter_reference.html):
# COM_OF_LOSS_T 1.0 s (float), COM_OBL_RC_ACT 0 = Position mode, COM_RC_IN_MODE 3 = RC or
# joystick, keep the first (int32). ArduPilot Copter parameters (ardupilot.org/copter/docs/
# parameters.html): GUID_TIMEOUT 3 s (float), FS_GCS_ENABLE 0 = disabled (int8).
DEFAULT_PARAMS = MappingProxyType({
    PX4: {"COM_OF_LOSS_T": (1.0, mav.MAV_PARAM_TYPE_REAL32), "COM_OBL_RC_ACT": (0, mav.MAV_PARAM_TYPE_INT32),
          "COM_RC_IN_MODE": (3, mav.MAV_PARAM_TYPE_INT32)},
    ARDUPILOT: {"GUID_TIMEOUT": (3.0, mav.MAV_PARAM_TYPE_REAL32), "FS_GCS_ENABLE": (0, mav.MAV_PARAM_TYPE_INT8)},
})  # fmt: skip
RC_CENTRE_US = 1500
HOME_AMSL_M = 488.0
CLIMB_MPS = 5.0
DESCENT_MPS = 5.0
# Frames each autopilot's SET_POSITION_TARGET_LOCAL_NED handler accepts for velocity, per its docs.
ACCEPTED_FRAMES = MappingProxyType({
    PX4: frozenset({mav.MAV_FRAME_LOCAL_NED, mav.MAV_FRAME_BODY_NED}),
    ARDUPILOT: frozenset({mav.MAV_FRAME_LOCAL_NED, mav.MAV_FRAME_LOCAL_OFFSET_NED,
                          mav.MAV_FRAME_BODY_NED, mav.MAV_FRAME_BODY_OFFSET_NED}),
})  # fmt: skip
_VELOCITY_BITS = 0b111 << 3  # POSITION_TARGET_TYPEMASK bits 3-5: vx, vy, vz ignored
_YAW_RATE_IGNORE = 1 << 11


def custom_mode_of(autopilot: str, name: str) -> int:
    """The heartbeat's custom_mode for a mode name of this autopilot."""
    if autopilot == PX4:
        main, sub = PX4_MODES[name]
        return (main << 16) | (sub << 24)
    return COPTER_MODES[name]


def mode_called(autopilot: str, custom_mode: int) -> str:
    if autopilot == PX4:
        parts = ((custom_mode >> 16) & 0xFF, (custom_mode >> 24) & 0xFF)
        return next((n for n, p in PX4_MODES.items() if p == parts), f"PX4_{parts[0]}_{parts[1]}")
    return next((n for n, number in COPTER_MODES.items() if number == custom_mode), f"COPTER_{custom_mode}")


def encode_param(autopilot: str, value: float, param_type: int) -> float:
    """PARAM_VALUE.param_value as this autopilot fills it: PX4 bytewise, ArduPilot C-cast."""
    if autopilot == PX4 and param_type == mav.MAV_PARAM_TYPE_INT32:
        return struct.unpack("<f", struct.pack("<i", int(value)))[0]
    return float(value)


@dataclass
class Received:
    t: float
    msg: object


class FakeVehicle(LoopbackEndpoint):
    def __init__(
        self,
        autopilot: str,
        peers: list[tuple[str, int]] | None = None,
        heartbeat_hz: float = 1.0,
        telemetry_hz: float = 20.0,
        offboard_loss_s: float = 1.0,
        offboard_prime_s: float = 1.0,
        offboard_min_rate_hz: float = 2.0,
        guided_timeout_s: float = 3.0,
        px4_takeoff_alt_m: float = 1.5,
    ) -> None:
        super().__init__("fake-vehicle", poll_s=0.005)
        if autopilot not in (PX4, ARDUPILOT):
            raise ValueError(f"the fake flies {PX4!r} or {ARDUPILOT!r}, not {autopilot!r}")
        self.autopilot = autopilot
        self.mav_autopilot = MAV_AUTOPILOT[autopilot]
        self.deny: dict[int, int] = {}
        self.deny_modes: set[str] = set()
        self.unanswered: set[int] = set()
        self.ignore_first: dict[int, int] = {}
        self.ack_as: dict[int, int] = {}
        self.in_progress: set[int] = set()
        self.params: dict[str, tuple[float, int]] = dict(DEFAULT_PARAMS[autopilot])
        self.sticks_us = [RC_CENTRE_US] * 4  # roll, pitch, throttle, yaw (ArduPilot's default RCMAP)
        self.silent = False
        self.offboard_loss_s = offboard_loss_s
        self.offboard_prime_s = offboard_prime_s
        self.offboard_min_rate_hz = offboard_min_rate_hz
        self.stream_since = math.inf  # since when setpoints have come without a gap over 1/min rate
        self.failsafe_t: float | None = None
        self.guided_timeout_s = guided_timeout_s
        self.px4_takeoff_alt_m = px4_takeoff_alt_m
        self.armed = False
        # What each boots in: PX4 AUTO_LOITER (Hold), ArduPilot Copter LOITER here.
        self.custom_mode = custom_mode_of(autopilot, "AUTO_LOITER" if autopilot == PX4 else "LOITER")
        self.north_m = self.east_m = self.down_m = 0.0
        self.yaw_rad = 0.0
        self.target_down_m: float | None = None  # climbing to it while set
        self.velocity_ned = (0.0, 0.0, 0.0, 0.0)  # north, east, down m/s, yaw rate rad/s
        self.last_setpoint_t = -math.inf
        self.received: list[Received] = []
        self.heartbeats_sent: list[float] = []  # when each HEARTBEAT went out (time.monotonic)
        self.ignored_setpoints = 0
        self._peers = list(peers or [])
        self._lock = threading.Lock()
        self._mav = mav.MAVLink(None, srcSystem=1, srcComponent=mav.MAV_COMP_ID_AUTOPILOT1)
        self._mav.robust_parsing = True
        self._heartbeat_period_s = 1.0 / heartbeat_hz
        self._telemetry_period_s = 1.0 / telemetry_hz

    # -- what tests read and do ---------------------------------------------------------------

    @property
    def mode(self) -> str:
        with self._lock:
            return mode_called(self.autopilot, self.custom_mode)

    def switch_mode(self, name: str) -> None:
        """A pilot's mode switch on the RC, or a failsafe: the vehicle is in this mode now."""
        with self._lock:
            self.custom_mode = custom_mode_of(self.autopilot, name)

    def move_sticks(self, roll_us: int = RC_CENTRE_US, pitch_us: int = RC_CENTRE_US,
                    throttle_us: int = RC_CENTRE_US, yaw_us: int = RC_CENTRE_US) -> None:  # fmt: skip
        """The pilot's sticks as RC_CHANNELS shows them (1000-2000 us)."""
        with self._lock:
            self.sticks_us = [roll_us, pitch_us, throttle_us, yaw_us]

    @property
    def height_m(self) -> float:
        with self._lock:
            return -self.down_m

    def position(self) -> tuple[float, float, float, float]:
        """north, east, height m and yaw deg (clockwise from north)."""
        with self._lock:
            return self.north_m, self.east_m, -self.down_m, math.degrees(self.yaw_rad)

    def messages(self, kind: str) -> list[Received]:
        with self._lock:
            return [r for r in self.received if r.msg.get_type() == kind]  # type: ignore[attr-defined]

    def send_raw(self, data: bytes) -> None:
        for peer in self._targets():
            self._sock.sendto(data, peer)

    def send_message(self, msg: object) -> None:
        with self._lock:
            data = msg.pack(self._mav)  # type: ignore[attr-defined]
        self.send_raw(data)

    def set_heading(self, yaw_deg: float) -> None:
        with self._lock:
            self.yaw_rad = math.radians(yaw_deg)

    # -- the vehicle ------------------------------------------------------------------------------

    def add_peer(self, peer: tuple[str, int]) -> None:
        """Send to this address too (a client port chosen after the fake bound its own)."""
        with self._lock:
            if peer not in self._peers:
                self._peers.append(peer)

    def _targets(self) -> list[tuple[str, int]]:
        with self._lock:
            return list(self._peers)

    def _loop(self) -> None:
        last = time.monotonic()
        next_heartbeat = next_telemetry = last
        while not self._stop.is_set():
            try:
                datagram = self._receive_stamped()
            except OSError:
                return
            now = time.monotonic()
            outgoing: list[object] = []
            with self._lock:
                if datagram is not None:
                    data, source, arrived = datagram
                    if source not in self._peers:
                        self._peers.append(source)
                        # A new peer: the 1 Hz train (and the telemetry) start from its first word.
                        next_heartbeat = next_telemetry = now
                    for msg in self._mav.parse_buffer(data) or []:
                        outgoing.extend(self._handle(msg, now, arrived))
                self._integrate(now, now - last)
                last = now
                beat = now >= next_heartbeat
                if beat:
                    next_heartbeat = now + self._heartbeat_period_s
                    outgoing.append(self._heartbeat())
                if now >= next_telemetry:
                    next_telemetry = now + self._telemetry_period_s
                    outgoing.extend(self._telemetry(now))
                silent = self.silent  # read once: what is sent and what is recorded agree
                packed = [] if silent else [m.pack(self._mav) for m in outgoing]  # type: ignore[attr-defined]
                if beat and not silent:
                    self.heartbeats_sent.append(now)
            for data_out in packed:
                for peer in self._targets():
                    self._sock.sendto(data_out, peer)

    def _handle(self, msg: object, now: float, arrived: float) -> list[object]:
        kind = msg.get_type()  # type: ignore[attr-defined]
        if kind == "BAD_DATA":
            return []
        self.received.append(Received(arrived, msg))  # recorded at its arrival on the wire, not when read
        if kind == "COMMAND_LONG":
            return self._command(msg, now)
        if kind == "PARAM_REQUEST_READ":
            return self._param(msg)
        if kind == "SET_POSITION_TARGET_LOCAL_NED":
            self._setpoint(msg, now)
        return []

    def _param(self, msg: object) -> list[object]:
        name = msg.param_id  # type: ignore[attr-defined]
        if name not in self.params:
            return []  # both autopilots stay silent on a name they do not have
        value, param_type = self.params[name]
        index = list(self.params).index(name)
        return [mav.MAVLink_param_value_message(
            name.encode(), encode_param(self.autopilot, value, param_type), param_type, len(self.params), index
        )]  # fmt: skip

    def _ack(self, msg: object, result: int) -> list[object]:
        command = self.ack_as.get(msg.command, msg.command)  # type: ignore[attr-defined]
        return [mav.MAVLink_command_ack_message(
            command, result, 0, 0, msg.get_srcSystem(), msg.get_srcComponent()  # type: ignore[attr-defined]
        )]  # fmt: skip

    def _command(self, msg: object, now: float) -> list[object]:
        command = msg.command  # type: ignore[attr-defined]
        if command in self.unanswered:
            return []
        if self.ignore_first.get(command, 0) > 0:
            self.ignore_first[command] -= 1
            return []
        if command in self.in_progress:
            return self._ack(msg, mav.MAV_RESULT_IN_PROGRESS)
        if command in self.deny:
            return self._ack(msg, self.deny[command])
        if command == mav.MAV_CMD_COMPONENT_ARM_DISARM:
            return self._ack(msg, self._arm_disarm(msg))
        if command == mav.MAV_CMD_NAV_TAKEOFF:
            return self._ack(msg, self._takeoff(msg))
        if command == mav.MAV_CMD_DO_SET_MODE:
            return self._ack(msg, self._set_mode(msg, now))
        if command in (mav.MAV_CMD_SET_MESSAGE_INTERVAL, mav.MAV_CMD_REQUEST_MESSAGE):
            return self._ack(msg, mav.MAV_RESULT_ACCEPTED)
        return self._ack(msg, mav.MAV_RESULT_UNSUPPORTED)

    def _airborne(self) -> bool:
        return self.down_m < -0.05

    def _arm_disarm(self, msg: object) -> int:
        arm, force = msg.param1, msg.param2  # type: ignore[attr-defined]
        if arm == 1:
            self.armed = True
            return mav.MAV_RESULT_ACCEPTED
        if self._airborne() and force != FORCE_MAGIC:
            return mav.MAV_RESULT_DENIED  # both autopilots refuse a plain disarm in flight
        self._motors_off()
        return mav.MAV_RESULT_ACCEPTED

    def _motors_off(self) -> None:
        self.armed = False
        self.down_m = 0.0  # it falls; the fake does not model the crash
        self.target_down_m = None
        self.velocity_ned = (0.0, 0.0, 0.0, 0.0)

    def _in(self, name: str) -> bool:
        return self.custom_mode == custom_mode_of(self.autopilot, name)

    def _takeoff(self, msg: object) -> int:
        if not self.armed:
            return mav.MAV_RESULT_DENIED
        if self.autopilot == PX4:
            amsl = msg.param7  # type: ignore[attr-defined]
            height = amsl - HOME_AMSL_M if math.isfinite(amsl) else self.px4_takeoff_alt_m
        else:
            if not self._in("GUIDED"):
                return mav.MAV_RESULT_FAILED  # ArduPilot takes off by command only in GUIDED
            height = msg.param7  # type: ignore[attr-defined]
        if not height > 0:
            return mav.MAV_RESULT_DENIED
        if self.autopilot == PX4:
            self.custom_mode = custom_mode_of(PX4, "AUTO_TAKEOFF")
        self.target_down_m = -height
        return mav.MAV_RESULT_ACCEPTED

    def _set_mode(self, msg: object, now: float) -> int:
        if not int(msg.param1) & mav.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED:  # type: ignore[attr-defined]
            return mav.MAV_RESULT_UNSUPPORTED
        if self.autopilot == PX4:
            custom = (int(msg.param2) << 16) | (int(msg.param3) << 24)  # type: ignore[attr-defined]
        else:
            custom = int(msg.param2)  # type: ignore[attr-defined]
        name = mode_called(self.autopilot, custom)
        if name in self.deny_modes or name.startswith(("PX4_", "COPTER_")):
            return mav.MAV_RESULT_DENIED
        if name == "OFFBOARD" and not self._offboard_ready(now):
            return mav.MAV_RESULT_DENIED  # PX4: no offboard without a second of setpoint stream
        if name == "OFFBOARD" and not self.armed:
            return mav.MAV_RESULT_DENIED
        self.custom_mode = custom
        self.velocity_ned = (0.0, 0.0, 0.0, 0.0)
        return mav.MAV_RESULT_ACCEPTED

    def _offboard_ready(self, now: float) -> bool:
        gap_s = 1.0 / self.offboard_min_rate_hz
        return now - self.last_setpoint_t <= gap_s and now - self.stream_since > self.offboard_prime_s

    def _setpoint(self, msg: object, now: float) -> None:
        frame, mask = msg.coordinate_frame, msg.type_mask  # type: ignore[attr-defined]
        if now - self.last_setpoint_t > 1.0 / self.offboard_min_rate_hz:
            self.stream_since = now  # a gap: the stream starts again
        self.last_setpoint_t = now
        in_control = (
            self._in("OFFBOARD")
            if self.autopilot == PX4
            else self._in("GUIDED") and self._airborne() and self.target_down_m is None
        )
        if frame not in ACCEPTED_FRAMES[self.autopilot] or mask & _VELOCITY_BITS or not in_control:
            self.ignored_setpoints += 1
            return
        vx, vy, vz = msg.vx, msg.vy, msg.vz  # type: ignore[attr-defined]
        yaw_rate = 0.0 if mask & _YAW_RATE_IGNORE else msg.yaw_rate  # type: ignore[attr-defined]
        if frame in (mav.MAV_FRAME_LOCAL_NED, mav.MAV_FRAME_LOCAL_OFFSET_NED):
            north, east = vx, vy
        else:  # body frames: rotate by heading
            c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
            north, east = vx * c - vy * s, vx * s + vy * c
        self.velocity_ned = (north, east, vz, yaw_rate)

    def _integrate(self, now: float, dt: float) -> None:
        if self.target_down_m is not None:
            self.down_m = max(self.target_down_m, self.down_m - CLIMB_MPS * dt)
            if self.down_m <= self.target_down_m:
                self.target_down_m = None
                if self.autopilot == PX4:
                    self.custom_mode = custom_mode_of(PX4, "AUTO_LOITER")
            return
        if self._landing():
            self.down_m = min(0.0, self.down_m + DESCENT_MPS * dt)
            if self.down_m >= 0.0:
                self.armed = False  # both auto-disarm after touchdown
            return
        stale = now - self.last_setpoint_t
        if self.autopilot == PX4 and self._in("OFFBOARD"):
            if stale > self.offboard_loss_s:
                self.custom_mode = custom_mode_of(PX4, "AUTO_LOITER")  # offboard-loss failsafe
                self.velocity_ned = (0.0, 0.0, 0.0, 0.0)
                self.failsafe_t = now
        elif self.autopilot == ARDUPILOT and self._in("GUIDED"):
            if stale > self.guided_timeout_s and any(self.velocity_ned):
                self.velocity_ned = (0.0, 0.0, 0.0, 0.0)  # GUID_TIMEOUT: stop, stay GUIDED
                self.failsafe_t = now
        else:
            self.velocity_ned = (0.0, 0.0, 0.0, 0.0)
        if not self.armed:
            return
        north, east, down, yaw_rate = self.velocity_ned
        self.north_m += north * dt
        self.east_m += east * dt
        self.down_m = min(0.0, self.down_m + down * dt)
        self.yaw_rad = (self.yaw_rad + yaw_rate * dt + math.pi) % (2 * math.pi) - math.pi

    def _landing(self) -> bool:
        return self._in("AUTO_LAND" if self.autopilot == PX4 else "LAND")

    def _heartbeat(self) -> object:
        base = mav.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | (mav.MAV_MODE_FLAG_SAFETY_ARMED if self.armed else 0)
        return mav.MAVLink_heartbeat_message(
            mav.MAV_TYPE_QUADROTOR, self.mav_autopilot, base, self.custom_mode,
            mav.MAV_STATE_ACTIVE if self.armed else mav.MAV_STATE_STANDBY, 3,
        )  # fmt: skip

    def _telemetry(self, now: float) -> list[object]:
        airborne = self._airborne()
        if self._landing() and airborne:
            landed = mav.MAV_LANDED_STATE_LANDING
        elif self.target_down_m is not None:
            landed = mav.MAV_LANDED_STATE_TAKEOFF
        else:
            landed = mav.MAV_LANDED_STATE_IN_AIR if airborne else mav.MAV_LANDED_STATE_ON_GROUND
        boot_ms = int(now * 1000) & 0xFFFFFFFF
        north, east, down, _ = self.velocity_ned
        sticks = self.sticks_us + [RC_CENTRE_US] * 4 + [0] * 10  # 8 channels seen, 9-18 unused
        return [
            mav.MAVLink_sys_status_message(0, 0, 0, 500, 12100, -1, 76, 0, 0, 0, 0, 0, 0),
            mav.MAVLink_extended_sys_state_message(mav.MAV_VTOL_STATE_MC, landed),
            mav.MAVLink_local_position_ned_message(boot_ms, self.north_m, self.east_m, self.down_m, north, east, down),
            mav.MAVLink_global_position_int_message(
                boot_ms, 473977420, 85455940, int((HOME_AMSL_M - self.down_m) * 1000), int(-self.down_m * 1000),
                0, 0, 0, int(math.degrees(self.yaw_rad) % 360 * 100),
            ),
            mav.MAVLink_rc_channels_message(boot_ms, 8, *sticks, 255),
        ]  # fmt: skip
