"""One MAVLink connection to one autopilot: reading, our heartbeat, commands with acks.

Opens any pymavlink connection string (udpin:, udp:, udpout:, tcp:, tcpin:, serial device),
always speaking MAVLink 2 (PX4, ArduPilot and MAVSDK all do). A reader thread keeps the newest
message of each kind from the vehicle; a heartbeat thread announces us as an onboard
controller. The vehicle is the first component whose HEARTBEAT names PX4 or ArduPilot (not a
GCS or companion); messages from any other system or component, bad CRCs and unknown ids are
counted and dropped, so a second ground station beside us (QGroundControl, system 255, through
mavlink-router) disturbs nothing: its heartbeats, its acks and the vehicle's answers to it are not
ours. A heartbeat naming MAV_AUTOPILOT_GENERIC is a vehicle only when the configuration says
whose modes it speaks (`generic_as`). Acks are matched by command id, so two callers must not
wait on the same command at once (the backend's steps never do; emergency's force-disarm may
overtake an arm).
Every exchange has one overall deadline, (1 + retries) ack timeouts: MAV_RESULT_IN_PROGRESS stops
the resending (the vehicle has it) and extends nothing past it. Once `latch()` is called (the
emergency), no command leaves but the force-disarm, checked as each one is written.
The vehicle's heartbeat period is measured (the median of its recent intervals), so the link is
judged lost as a ground station judges it: after several missed heartbeats at the vehicle's own
rate, never before a floor (`link_bound_s`).
"""

from __future__ import annotations

import logging
import math
import statistics
import threading
import time
from collections import Counter, deque
from dataclasses import dataclass
from typing import Any, Callable, Sequence

from pymavlink import mavutil
from pymavlink.dialects.v20 import ardupilotmega as mav

from bridges.base import CommandDenied, CommandInterrupted, CommandTimeout, ConnectFailed, LinkLost, NotConnected
from bridges.mavlink_protocol import VELOCITY_YAW_RATE_MASK, Autopilot, decode_param, mode_name, result_name
from pose2drone.types import Telemetry

log = logging.getLogger(__name__)

_KEPT = ("SYS_STATUS", "EXTENDED_SYS_STATE", "LOCAL_POSITION_NED", "GLOBAL_POSITION_INT", "RC_CHANNELS")
# MAVLink's heartbeat microservice: 1 Hz unless a vehicle says otherwise; assumed until measured.
_ASSUMED_HEARTBEAT_S = 1.0
_PERIOD_SAMPLES = 9  # heartbeat intervals the median is taken over: a dropped beat or two cannot move it
_IN_AIR_STATES = (mav.MAV_LANDED_STATE_IN_AIR, mav.MAV_LANDED_STATE_TAKEOFF, mav.MAV_LANDED_STATE_LANDING)


@dataclass(frozen=True)
class VehicleStatus:
    autopilot: Autopilot
    mode: str
    armed: bool
    heartbeat_age_s: float
    landed_state: int  # MAV_LANDED_STATE; UNDEFINED until EXTENDED_SYS_STATE arrives
    height_m: float
    home_amsl_m: float  # NaN until GLOBAL_POSITION_INT arrives
    battery_pct: float
    north_m: float  # local position, NaN until LOCAL_POSITION_NED arrives
    east_m: float
    heading_deg: float  # clockwise from north, NaN until GLOBAL_POSITION_INT arrives
    heartbeat_period_s: float  # the vehicle's own, measured; MAVLink's 1 s until two have come
    sticks_us: tuple[int, ...]  # RC_CHANNELS 1-4 (roll, pitch, throttle, yaw), () until it arrives


def link_bound_s(status: VehicleStatus, floor_s: float, missed_heartbeats: int) -> float:
    """How old the last heartbeat may be before the link counts as lost: `missed_heartbeats` missed
    at the vehicle's measured rate, with half a period of grace for jitter, never under floor_s."""
    return max(floor_s, (missed_heartbeats + 0.5) * status.heartbeat_period_s)


class MavlinkLink:
    def __init__(
        self, url: str, source_system: int, source_component: int, baud: int = 57600,
        clock: Callable[[], float] = time.monotonic, generic_as: Autopilot | None = None,
    ) -> None:  # fmt: skip
        """generic_as: take a heartbeat naming MAV_AUTOPILOT_GENERIC for this autopilot's (None: no vehicle)."""
        self._clock = clock
        self._generic_as = generic_as
        self._generic_heard = False  # a MAV_AUTOPILOT_GENERIC heartbeat came (for the connect's error)
        try:
            conn = mavutil.mavlink_connection(
                url, baud=baud, source_system=source_system, source_component=source_component
            )
        except Exception as exc:  # pymavlink raises whatever its transport raises
            raise ConnectFailed(f"cannot open MAVLink connection {url!r}: {exc}") from exc
        # Speak MAVLink 2 from the first byte instead of pymavlink's v1 default.
        conn.mav = mav.MAVLink(conn, srcSystem=source_system, srcComponent=source_component)
        conn.mav.robust_parsing = True
        conn.WIRE_PROTOCOL_VERSION = "2.0"
        conn.first_byte = False
        self._conn = conn
        self._url = url
        self._source = (source_system, source_component)
        self._send_lock = threading.Lock()
        self._changed = threading.Condition()  # guards everything below
        self._vehicle: tuple[int, int] | None = None
        self._autopilot: Autopilot | None = None
        self._heartbeat: Any = None
        self._heartbeat_t = 0.0
        self._intervals: deque[float] = deque(maxlen=_PERIOD_SAMPLES)
        self._latched = False  # emergency: only the force-disarm may leave from now on
        self._params: dict[str, tuple[float, int]] = {}  # PARAM_VALUE by name: (raw value, type)
        self._latest: dict[str, Any] = {}
        self._acks: dict[int, tuple[int, int]] = {}  # command -> (how many acks so far, last result)
        self._drops: Counter[str] = Counter()
        self._garbage_raised = False  # whether an unforeseen exception has been logged yet
        self._stop = threading.Event()
        self._threads: list[threading.Thread] = []
        self._boot = self._clock()

    # -- life -------------------------------------------------------------------------------

    def start(self, heartbeat_hz: float) -> None:
        loops = ((self._read_loop, "mavlink-read"), (lambda: self._heartbeat_loop(heartbeat_hz), "mavlink-heartbeat"))
        for target, name in loops:
            thread = threading.Thread(target=target, name=name, daemon=True)
            self._threads.append(thread)
            thread.start()

    def close(self) -> None:
        self._stop.set()
        self.wake()  # a command still waiting for its ack (the emergency's, on its thread) ends now
        for thread in self._threads:
            thread.join(timeout=1.0)
        self._threads.clear()
        try:
            self._conn.close()
        except OSError:
            pass

    def wait_vehicle(self, timeout_s: float) -> Autopilot:
        deadline = self._clock() + timeout_s
        with self._changed:
            while self._autopilot is None:
                remaining = deadline - self._clock()
                if remaining <= 0:
                    hint = ("; a MAV_AUTOPILOT_GENERIC one came: set [mavlink] autopilot to the modes it speaks, "
                            '"px4" or "ardupilot"') if self._generic_heard and self._generic_as is None else ""
                    raise ConnectFailed(f"no PX4 or ArduPilot heartbeat on {self._url} within {timeout_s} s{hint}")
                self._changed.wait(remaining)
            return self._autopilot

    # -- reading ----------------------------------------------------------------------------

    def _read_loop(self) -> None:
        while not self._stop.is_set():
            try:
                msg = self._conn.recv_match(blocking=True, timeout=0.02)
            except (OSError, ValueError) as exc:
                if self._stop.is_set():
                    return
                self._count("read_error")
                log.warning("mavlink: read failed: %s", exc)
                time.sleep(0.05)
                continue
            except mav.MAVError:
                self._count("bad_data")
                continue
            except Exception:  # pymavlink's parser has more ways to fail on garbage than MAVError
                self._failed_on_garbage()
                continue
            if msg is not None:
                try:
                    self._on_message(msg)
                except Exception:  # a message our handling did not foresee must not end the reading
                    self._failed_on_garbage()

    def _failed_on_garbage(self) -> None:
        """Counts an unforeseen exception as bad data; the first is logged in full, for it may be our bug."""
        if not self._garbage_raised:
            self._garbage_raised = True
            log.exception("mavlink: reading raised on unforeseen input, counted as bad data from now on")
        self._count("bad_data")

    def _on_message(self, msg: Any) -> None:
        kind = msg.get_type()
        if kind == "BAD_DATA":
            self._count("bad_data")  # bad CRC, unknown message id, garbage bytes
            return
        source = (msg.get_srcSystem(), msg.get_srcComponent())
        with self._changed:
            if self._vehicle is None and kind == "HEARTBEAT":
                autopilot = Autopilot.from_heartbeat(msg.autopilot)
                if msg.autopilot == mav.MAV_AUTOPILOT_GENERIC:
                    autopilot, self._generic_heard = self._generic_as, True
                if autopilot is not None and msg.type not in (mav.MAV_TYPE_GCS, mav.MAV_TYPE_ONBOARD_CONTROLLER):
                    self._vehicle, self._autopilot = source, autopilot
            foreign = source != self._vehicle  # other systems, and the vehicle's camera, gimbal, ...
        if foreign:
            self._count("foreign")
            return
        with self._changed:
            if kind == "HEARTBEAT":
                now = self._clock()
                if self._heartbeat is not None and now > self._heartbeat_t:  # (0 on a frozen test clock)
                    self._intervals.append(now - self._heartbeat_t)
                self._heartbeat, self._heartbeat_t = msg, now
            elif kind == "PARAM_VALUE":
                self._params[msg.param_id] = (msg.param_value, msg.param_type)
            elif kind == "COMMAND_ACK":
                if getattr(msg, "target_system", 0) in (0, self._source[0]):
                    count, _ = self._acks.get(msg.command, (0, 0))
                    self._acks[msg.command] = (count + 1, msg.result)
            elif kind in _KEPT:
                self._latest[kind] = msg
            self._changed.notify_all()

    # -- writing ----------------------------------------------------------------------------

    def _send(self, msg: Any) -> None:
        with self._send_lock:
            self._conn.mav.send(msg)

    def _heartbeat_loop(self, rate_hz: float) -> None:
        period_s = 1.0 / rate_hz
        while not self._stop.is_set():
            try:
                self._send(mav.MAVLink_heartbeat_message(
                    mav.MAV_TYPE_ONBOARD_CONTROLLER, mav.MAV_AUTOPILOT_INVALID, 0, 0, mav.MAV_STATE_ACTIVE, 3
                ))  # fmt: skip
            except OSError as exc:
                log.warning("mavlink: heartbeat not sent: %s", exc)
            self._stop.wait(period_s)

    def latch(self) -> None:
        """The emergency: from now on no command leaves but the force-disarm, and no setpoint."""
        with self._send_lock:
            self._latched = True
        self.wake()

    def wake(self) -> None:
        """Every wait looks again at once (at its deadline, its interruption, the status)."""
        with self._changed:
            self._changed.notify_all()

    def send_velocity(self, frame: int, vx: float, vy: float, vz: float, yaw_rate: float) -> None:
        target = self._require_vehicle()
        msg = mav.MAVLink_set_position_target_local_ned_message(
            self._time_boot_ms(), target[0], target[1], frame, VELOCITY_YAW_RATE_MASK,
            0.0, 0.0, 0.0, vx, vy, vz, 0.0, 0.0, 0.0, 0.0, yaw_rate,
        )  # fmt: skip
        with self._send_lock:
            if not self._latched:
                self._conn.mav.send(msg)

    def send_command(self, command: int, params: Sequence[float], confirmation: int = 0,
                     even_latched: bool = False) -> None:  # fmt: skip
        """One COMMAND_LONG, not waiting. After latch() only one sent `even_latched` (the
        force-disarm) leaves; any other raises CommandInterrupted, decided as it is written."""
        target = self._require_vehicle()
        p = [float(v) for v in params] + [0.0] * (7 - len(params))
        msg = mav.MAVLink_command_long_message(target[0], target[1], command, confirmation, *p)
        try:
            with self._send_lock:
                if self._latched and not even_latched:
                    raise CommandInterrupted(f"command {command} not sent: the emergency stop is latched")
                self._conn.mav.send(msg)
        except OSError as exc:  # serial unplugged, TCP peer gone, no route
            raise LinkLost(f"command {command}: cannot write to {self._url}: {exc}") from exc

    def command(
        self, name: str, command: int, params: Sequence[float], timeout_s: float, retries: int,
        interrupted: Callable[[], bool] = lambda: False, even_latched: bool = False,
    ) -> None:  # fmt: skip
        """Send a command until it is acknowledged, within one overall deadline of (1 + retries) ×
        timeout_s; a refusal raises CommandDenied with its code, `interrupted()` turning true
        CommandInterrupted at once (call wake() after making it true)."""
        overall_s = (1 + retries) * timeout_s
        overall = self._clock() + overall_s
        with self._changed:
            seen, _ = self._acks.get(command, (0, 0))
        progressing = False  # the vehicle said IN_PROGRESS: it has the command, resending is no use
        for attempt in range(1 + retries):
            self.send_command(command, params, confirmation=attempt, even_latched=even_latched)
            deadline = min(overall, self._clock() + timeout_s)
            with self._changed:
                while True:
                    if interrupted():
                        raise CommandInterrupted(f"{name}: cut short while waiting for its COMMAND_ACK")
                    if self._stop.is_set():
                        raise NotConnected(f"{name}: the link was closed while it waited for its COMMAND_ACK")
                    count, result = self._acks.get(command, (0, 0))
                    if count > seen:
                        seen = count
                        if result == mav.MAV_RESULT_IN_PROGRESS:
                            progressing, deadline = True, overall
                        elif result == mav.MAV_RESULT_ACCEPTED:
                            return
                        else:
                            raise CommandDenied(name, result_name(result), f"result code {result}")
                    remaining = deadline - self._clock()
                    if remaining <= 0:
                        break
                    self._changed.wait(remaining)
            if progressing or self._clock() >= overall:
                break
        if progressing:
            raise CommandTimeout(f"{name}: still MAV_RESULT_IN_PROGRESS at its overall deadline of {overall_s:g} s")
        raise CommandTimeout(f"{name}: no COMMAND_ACK after {1 + retries} tries of {timeout_s} s on {self._url}")

    def read_params(self, names: Sequence[str], autopilot: Autopilot, timeout_s: float,
                    retries: int) -> dict[str, float | None]:  # fmt: skip
        """Each named parameter's value (None: not answered; both autopilots stay silent on a name
        they do not have), asked by PARAM_REQUEST_READ, the missing ones again each timeout_s."""
        target = self._require_vehicle()
        for _ in range(1 + retries):
            with self._changed:
                missing = [n for n in names if n not in self._params]
            if not missing:
                break
            for name in missing:
                self._send(mav.MAVLink_param_request_read_message(target[0], target[1], name.encode(), -1))
            deadline = self._clock() + timeout_s
            with self._changed:
                while any(n not in self._params for n in names) and (remaining := deadline - self._clock()) > 0:
                    self._changed.wait(remaining)
        with self._changed:
            answered = {n: self._params[n] for n in names if n in self._params}
        return {n: decode_param(autopilot, *answered[n]) if n in answered else None for n in names}

    # -- state --------------------------------------------------------------------------------

    def status(self) -> VehicleStatus | None:
        with self._changed:
            if self._autopilot is None or self._heartbeat is None:
                return None
            hb = self._heartbeat
            ext = self._latest.get("EXTENDED_SYS_STATE")
            local = self._latest.get("LOCAL_POSITION_NED")
            glob = self._latest.get("GLOBAL_POSITION_INT")
            sys_status = self._latest.get("SYS_STATUS")
            rc = self._latest.get("RC_CHANNELS")
            age = self._clock() - self._heartbeat_t
            period = statistics.median(self._intervals) if self._intervals else _ASSUMED_HEARTBEAT_S
            autopilot = self._autopilot
        if local is not None:
            height = -float(local.z)
        elif glob is not None:
            height = glob.relative_alt / 1000.0
        else:
            height = math.nan
        battery = float(sys_status.battery_remaining) if sys_status is not None else math.nan
        return VehicleStatus(
            autopilot=autopilot,
            mode=mode_name(autopilot, hb.custom_mode),
            armed=bool(hb.base_mode & mav.MAV_MODE_FLAG_SAFETY_ARMED),
            heartbeat_age_s=age,
            landed_state=ext.landed_state if ext is not None else mav.MAV_LANDED_STATE_UNDEFINED,
            height_m=height,
            home_amsl_m=(glob.alt - glob.relative_alt) / 1000.0 if glob is not None else math.nan,
            battery_pct=battery if battery >= 0 else math.nan,  # -1 = autopilot does not know
            north_m=float(local.x) if local is not None else math.nan,
            east_m=float(local.y) if local is not None else math.nan,
            heading_deg=glob.hdg / 100.0 if glob is not None and glob.hdg != 65535 else math.nan,
            heartbeat_period_s=period,
            sticks_us=(rc.chan1_raw, rc.chan2_raw, rc.chan3_raw, rc.chan4_raw) if rc is not None else (),
        )

    def wait_until(self, predicate: Any, timeout_s: float) -> bool:
        """Block until predicate(status) holds or the time runs out; True if it held."""
        deadline = self._clock() + timeout_s
        while True:
            status = self.status()
            if status is not None and predicate(status):
                return True
            remaining = deadline - self._clock()
            if remaining <= 0:
                return False
            with self._changed:
                self._changed.wait(min(remaining, 0.05))

    def drops(self) -> dict[str, int]:
        with self._changed:
            return dict(self._drops)

    def _count(self, reason: str) -> None:
        with self._changed:
            self._drops[reason] += 1
            first = self._drops[reason] == 1
        # Warn once per kind so a babbling endpoint cannot flood the log; drops() has the counts.
        log.log(logging.WARNING if first else logging.DEBUG, "mavlink: dropped a message: %s", reason)

    def _require_vehicle(self) -> tuple[int, int]:
        with self._changed:
            if self._vehicle is None:
                raise NotConnected(f"no vehicle seen on {self._url} yet")
            return self._vehicle

    def _time_boot_ms(self) -> int:
        return int((self._clock() - self._boot) * 1000) & 0xFFFFFFFF


def telemetry_from(status: VehicleStatus | None, bound_s: float, t: float) -> Telemetry:
    """bound_s: link_bound_s for this status."""
    if status is None:
        return Telemetry(link_alive=False, t=t)
    in_air = status.landed_state in _IN_AIR_STATES
    if status.landed_state == mav.MAV_LANDED_STATE_UNDEFINED:
        in_air = status.armed and status.height_m > 0.2  # no EXTENDED_SYS_STATE: best guess
    return Telemetry(
        battery_pct=status.battery_pct,
        height_m=status.height_m,
        armed=status.armed,
        in_air=in_air,
        link_alive=status.heartbeat_age_s <= bound_s,
        vehicle=status.autopilot.value,
        t=t,
        extra={
            "mode": status.mode,
            "landed_state": status.landed_state,
            "heartbeat_age_s": status.heartbeat_age_s,
            "heartbeat_period_s": status.heartbeat_period_s,
            "link_bound_s": bound_s,
            "north_m": status.north_m,
            "east_m": status.east_m,
            "heading_deg": status.heading_deg,
        },
    )
