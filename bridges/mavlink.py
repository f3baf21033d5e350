"""PX4 and ArduPilot Copter flown by body-frame velocity over MAVLink.

PX4: arm, MAV_CMD_NAV_TAKEOFF (AUTO_TAKEOFF, then it loiters), stream zero setpoints for
`offboard_prime_s` (over 1 s: PX4 engages OFFBOARD only after more than a second of setpoint
stream at > 2 Hz, docs.px4.io "Offboard Mode"), then OFFBOARD through
MAV_CMD_DO_SET_MODE with PX4's custom main/sub mode. If setpoints stop, PX4's own offboard-loss
failsafe takes over (sitl_configs/px4/).
ArduPilot Copter: GUIDED, arm, MAV_CMD_NAV_TAKEOFF to `takeoff_height_m`, then velocity in
MAV_FRAME_BODY_OFFSET_NED; if setpoints stop, GUIDED stops the vehicle after GUID_TIMEOUT.
Both land by switching to their LAND mode and wait until the vehicle reports it is on the ground.
Once flying under our control (OFFBOARD / GUIDED), a heartbeat showing another mode or disarmed
that we did not ask for means someone else has the vehicle (a pilot on the RC, a failsafe, a
reboot): the bridge sends no more setpoints until the next takeoff and says so in
`Telemetry.taken_over`, for the app to stop commanding too. On ArduPilot the pilot's sticks say
it too: RC_CHANNELS showing roll, pitch or yaw off centre while GUIDED is ours (Copter obeys no
stick in GUIDED, so a pilot moving one wants the vehicle back).
emergency() is MAV_CMD_COMPONENT_ARM_DISARM with the force value: motors off, in flight too. It
latches the link first, so no takeoff, arm or mode change leaves after it, even one asked
before; it sends the disarm and returns, its ack awaited and logged on a thread of its own.
cancel() abandons the command in progress (CommandInterrupted) and sends nothing.
Every command waits for its COMMAND_ACK within one overall deadline, retrying lost acks; a
refusal raises CommandDenied carrying the MAV_RESULT. At connect the vehicle's failsafe
parameters are read and judged (bridges/mavlink_failsafe.py): `failsafe` holds them, the
telemetry carries their summary, and each unsafe one is a warning. Setpoints are streamed at
`setpoint_rate_hz` only while flying under our control, and fall to zero as soon as the
vehicle's heartbeat is older than `link_bound_s` (several missed beats at its own rate, with
`link_timeout_s` as the floor).
"""

from __future__ import annotations

import dataclasses
import logging
import math
import threading
import time
from types import MappingProxyType
from typing import Callable

from pymavlink.dialects.v20 import ardupilotmega as mav

from bridges.base import BackendBase, CommandDenied, CommandInterrupted, CommandTimeout, LinkLost, NotConnected
from bridges.mavlink_failsafe import FAILSAFE_PARAMS, FailsafeReport, assess
from bridges.mavlink_link import MavlinkLink, VehicleStatus, link_bound_s, telemetry_from
from bridges.mavlink_protocol import FORCE_DISARM, Autopilot, body_velocity, set_mode_params
from bridges.setpoint_stream import SetpointStream
from pose2drone.config import MavlinkConfig
from pose2drone.types import HOVER, Setpoint, Telemetry

log = logging.getLogger(__name__)

# Telemetry the bridge asks for (message id, Hz); PX4 streams most of it unasked, ArduPilot not.
_STREAMS = (
    (mav.MAVLINK_MSG_ID_SYS_STATUS, 2.0),
    (mav.MAVLINK_MSG_ID_EXTENDED_SYS_STATE, 5.0),
    (mav.MAVLINK_MSG_ID_LOCAL_POSITION_NED, 10.0),
    (mav.MAVLINK_MSG_ID_GLOBAL_POSITION_INT, 5.0),
    (mav.MAVLINK_MSG_ID_RC_CHANNELS, 10.0),
)
_LAND_MODE = MappingProxyType({Autopilot.PX4: "AUTO_LAND", Autopilot.ARDUPILOT: "LAND"})
# A stick this far from its 1500 us centre is a pilot flying (RCx_DZ, ArduPilot's dead zone, is
# 20-30 us by default; 10 % of the 500 us half-throw leaves receiver noise well inside).
_STICK_OFF_CENTRE_US = 50
_PILOT_STICKS = ((0, "roll"), (1, "pitch"), (3, "yaw"))  # RC_CHANNELS 1, 2, 4 (ArduPilot's default RCMAP)


class MavlinkBackend(BackendBase):
    def __init__(self, config: MavlinkConfig | None = None, clock: Callable[[], float] = time.monotonic) -> None:
        self._config = config or MavlinkConfig()
        self._clock = clock
        self._lock = threading.Lock()
        self._link: MavlinkLink | None = None
        self._autopilot: Autopilot | None = None
        self._failsafe = FailsafeReport()
        self._flight_lock = threading.Lock()  # one takeoff or land at a time
        # emergency() and cancel() count here; a job that began at another count was cut short. Read
        # without the lock (one int) inside the link's waits, which hold the link's own lock.
        self._interrupt_lock = threading.Lock()
        self._interrupts = 0
        self._emergency = False
        self._our_mode: str | None = None  # the mode we flew it into, while it is under our control
        self._ours_since = 0.0  # only heartbeats after this can say it left our mode
        self._taken_over: str | None = None  # why the vehicle is no longer ours to command
        self._stream = SetpointStream(
            self._emit, self._config.setpoint_rate_hz, self._link_alive, "mavlink-setpoints"
        )

    # -- contract ---------------------------------------------------------------------------

    def connect(self) -> None:
        with self._lock:
            if self._link is not None:
                return
            generic_as = None if self._config.autopilot == "auto" else Autopilot(self._config.autopilot)
            link = MavlinkLink(self._config.connect, self._config.source_system, self._config.source_component,
                               self._config.baud, self._clock, generic_as)  # fmt: skip
            link.start(self._config.heartbeat_hz)
            try:
                autopilot = link.wait_vehicle(self._config.connect_timeout_s)
            except BaseException:
                link.close()
                raise
            self._link, self._autopilot = link, autopilot
        for message_id, rate_hz in _STREAMS:
            try:
                self._command("SET_MESSAGE_INTERVAL", mav.MAV_CMD_SET_MESSAGE_INTERVAL, (message_id, 1e6 / rate_hz))
            except CommandTimeout as exc:
                log.warning("mavlink: telemetry stream %d not set up: %s", message_id, exc)
            except CommandDenied as exc:  # only means the autopilot streams it its own way
                log.info("mavlink: telemetry stream %d: %s", message_id, exc)
        self._read_failsafe(link, autopilot)
        self._stream.start()

    def _read_failsafe(self, link: MavlinkLink, autopilot: Autopilot) -> None:
        values = link.read_params(FAILSAFE_PARAMS[autopilot], autopilot, self._config.ack_timeout_s,
                                  self._config.retries)  # fmt: skip
        report = assess(autopilot, values)
        with self._lock:
            self._failsafe = report
        log.info("mavlink: %s failsafe settings: %s", autopilot.value, report.summary())
        for warning in report.warnings:
            log.warning("mavlink: unsafe if the link is lost: %s", warning)

    def takeoff(self) -> None:
        link, autopilot = self._require("takeoff")
        with self._flight_lock:
            mark = self._interrupt_mark()
            with self._lock:
                ours = self._our_mode
            if ours is not None:  # already flying under our control: nothing to ask, nothing to lose
                log.info("mavlink: takeoff asked while flying in %s under our control; nothing sent", ours)
                return
            self._set_control(None)  # a takeoff the operator asked for: ours again
            for step in self._takeoff_steps(link, autopilot, mark):
                self._check_not_interrupted("takeoff", mark)
                step()
            self._check_not_interrupted("takeoff", mark, then=self._stream.enable)
            if autopilot is Autopilot.PX4:
                try:
                    self._prime_offboard(mark)
                    self._set_mode("OFFBOARD", mark)
                except BaseException:
                    self._stream.disable()  # PX4 keeps loitering in AUTO_LOITER
                    raise
            self._set_control("OFFBOARD" if autopilot is Autopilot.PX4 else "GUIDED")

    def _takeoff_steps(self, link: MavlinkLink, autopilot: Autopilot, mark: int) -> list[Callable[[], None]]:
        height = self._config.takeoff_height_m
        arm = lambda: self._command("arm", mav.MAV_CMD_COMPONENT_ARM_DISARM, (1,), mark)  # noqa: E731
        climb = lambda: self._wait_height(mark)  # noqa: E731
        if autopilot is Autopilot.PX4:

            def px4_takeoff() -> None:
                # PX4 takes the altitude as AMSL; NaN (home unknown) means its MIS_TAKEOFF_ALT.
                home = link.status()
                amsl = home.home_amsl_m + height if home is not None else math.nan
                self._command("takeoff", mav.MAV_CMD_NAV_TAKEOFF, (0, 0, 0, math.nan, math.nan, math.nan, amsl), mark)

            return [arm, px4_takeoff, climb]
        return [
            lambda: self._set_mode("GUIDED", mark),
            arm,
            lambda: self._command("takeoff", mav.MAV_CMD_NAV_TAKEOFF, (0, 0, 0, 0, 0, 0, height), mark),
            climb,
        ]

    def land(self) -> None:
        link, autopilot = self._require("land")
        with self._flight_lock:
            mark = self._interrupt_mark()
            self._stream.disable()
            self._set_control(None, keep_taken_over=True)
            self._set_mode(_LAND_MODE[autopilot], mark)
            landed = link.wait_until(
                lambda s: s.landed_state == mav.MAV_LANDED_STATE_ON_GROUND or not s.armed or self._interrupts != mark,
                self._config.land_timeout_s,
            )
            self._check_not_interrupted("land", mark)
        if not landed:
            raise CommandTimeout(f"land: vehicle not on the ground after {self._config.land_timeout_s} s")

    def emergency(self) -> None:
        """Force-disarm at once, ahead of any takeoff or land under way (which then fail); returns
        as soon as the disarm is written, its ack awaited and logged on a thread of its own."""
        link, _ = self._require_open()
        params = (0, FORCE_DISARM)
        # The latch first: from here no command of ours but the disarm can leave, whoever asked it.
        link.latch()
        with self._interrupt_lock:
            self._emergency = True
            self._interrupts += 1
        link.wake()  # a command waiting for its ack looks at the count now
        self._stream.disable()  # (a setpoint being sent finishes, microseconds; the latch drops any later)
        link.send_command(mav.MAV_CMD_COMPONENT_ARM_DISARM, params, even_latched=True)
        self._set_control(None, keep_taken_over=True)
        log.warning("mavlink: emergency force-disarm sent")
        threading.Thread(target=self._await_disarm_ack, args=(link, params), name="mavlink-emergency-ack",
                         daemon=True).start()  # fmt: skip

    def _await_disarm_ack(self, link: MavlinkLink, params: tuple[float, ...]) -> None:
        try:
            link.command("emergency disarm", mav.MAV_CMD_COMPONENT_ARM_DISARM, params, self._config.ack_timeout_s,
                         self._config.retries, even_latched=True)  # fmt: skip
        except (CommandTimeout, CommandDenied, LinkLost, NotConnected) as exc:
            log.error("mavlink: emergency disarm not confirmed: %s", exc)
        else:
            log.warning("mavlink: emergency disarm acknowledged")

    def cancel(self) -> None:
        """Abandon the command in progress, if any: its call raises CommandInterrupted at once.
        Sends nothing and latches nothing, so a land asked next reaches the vehicle at once."""
        with self._interrupt_lock:
            self._interrupts += 1
        with self._lock:
            link = self._link
        if link is not None:
            link.wake()

    def send(self, setpoint: Setpoint) -> None:
        self._require_open()
        with self._lock:
            ours = self._our_mode is not None
        self._stream.update(setpoint if ours else HOVER)  # PX4's OFFBOARD priming streams zeros

    def telemetry(self) -> Telemetry:
        with self._lock:
            link, failsafe = self._link, self._failsafe
        if link is None:
            return Telemetry(link_alive=False)
        status = link.status()
        telemetry = telemetry_from(status, self._bound_s(status), self._clock())
        telemetry.extra["failsafe"] = failsafe.summary()
        telemetry.extra["failsafe_warnings"] = list(failsafe.warnings)
        with self._lock:
            taken_over = self._taken_over
        if taken_over is None:
            return telemetry
        return dataclasses.replace(telemetry, taken_over=taken_over)

    def drops(self) -> dict[str, int]:
        with self._lock:
            link = self._link
        counts = link.drops() if link is not None else {}
        counts["rejected_setpoints"] = self._stream.rejected
        return counts

    def close(self) -> None:
        self._stream.stop()
        with self._lock:
            link, self._link = self._link, None
        if link is not None:
            link.close()

    @property
    def autopilot(self) -> Autopilot | None:
        return self._autopilot

    @property
    def failsafe(self) -> FailsafeReport:
        """The vehicle's failsafe settings as read at connect, with a warning for each unsafe one."""
        with self._lock:
            return self._failsafe

    # -- steps --------------------------------------------------------------------------------

    def _emit(self, setpoint: Setpoint) -> None:
        with self._lock:
            link, autopilot, ours, taken_over = self._link, self._autopilot, self._our_mode, self._taken_over
            since = self._ours_since
        if link is None or autopilot is None or taken_over is not None:
            return
        status = link.status()
        why = self._pilot_has_it(status, ours, since) if status is not None and ours is not None else None
        if why is not None:
            with self._lock:
                self._taken_over, self._our_mode = why, None
            log.warning("mavlink: taken over: %s; no more setpoints until the next takeoff", why)
            return
        link.send_velocity(autopilot.body_frame, *body_velocity(setpoint))

    def _pilot_has_it(self, status: VehicleStatus, ours: str, since: float) -> str | None:
        """Why the vehicle is someone else's now, or None: a heartbeat since we took it showing
        another mode or disarmed; on ArduPilot also a pilot's stick off centre."""
        if self._clock() - status.heartbeat_age_s > since and (status.mode != ours or not status.armed):
            return f"the vehicle went to {status.mode}{'' if status.armed else ', disarmed'} (we had it in {ours})"
        if status.autopilot is Autopilot.ARDUPILOT:
            for channel, stick in _PILOT_STICKS:
                if channel < len(status.sticks_us) and abs(status.sticks_us[channel] - 1500) > _STICK_OFF_CENTRE_US:
                    return f"a pilot moved the {stick} stick ({status.sticks_us[channel]} us) while we had it in {ours}"
        return None

    def _set_control(self, mode: str | None, keep_taken_over: bool = False) -> None:
        """`mode`: the vehicle is ours in that mode from now on (None: not under our control)."""
        with self._lock:
            self._our_mode, self._ours_since = mode, self._clock()
            if not keep_taken_over:
                self._taken_over = None

    def _set_mode(self, mode: str, mark: int | None = None) -> None:
        _, autopilot = self._require_open()
        self._command(f"set mode {mode}", mav.MAV_CMD_DO_SET_MODE, set_mode_params(autopilot, mode), mark)

    def _command(self, name: str, command: int, params: tuple[float, ...], mark: int | None = None) -> None:
        """mark: the interrupt count the job began at (None: not cancellable, the connect's setup)."""
        link, _ = self._require_open()
        if mark is None:
            link.command(name, command, params, self._config.ack_timeout_s, self._config.retries)
            return
        try:
            link.command(name, command, params, self._config.ack_timeout_s, self._config.retries,
                         lambda: self._interrupts != mark)  # fmt: skip
        except CommandInterrupted:
            self._check_not_interrupted(name, mark)  # says by whom: emergency() or cancel()
            raise

    def _prime_offboard(self, mark: int) -> None:
        """Zero setpoints stream for offboard_prime_s: PX4 engages OFFBOARD only after more than a
        second of them (docs.px4.io, Offboard Mode). emergency() and cancel() cut it short."""
        link, _ = self._require_open()
        link.wait_until(lambda _: self._interrupts != mark, self._config.offboard_prime_s)
        self._check_not_interrupted("takeoff", mark)

    def _interrupt_mark(self) -> int:
        with self._interrupt_lock:
            return self._interrupts

    def _check_not_interrupted(self, action: str, mark: int, then: Callable[[], None] = lambda: None) -> None:
        """Raise CommandInterrupted if emergency() or cancel() came since `mark`, else do `then`
        under the same lock (emergency() counts under it before it disables the stream)."""
        with self._interrupt_lock:
            if self._interrupts != mark:
                raise CommandInterrupted(f"{action}: cut short by {'emergency()' if self._emergency else 'cancel()'}")
            then()

    def _wait_height(self, mark: int) -> None:
        link, _ = self._require_open()
        target = 0.9 * self._config.takeoff_height_m

        def airborne(status: VehicleStatus) -> bool:
            # Both report TAKEOFF while their take-off runs; they ignore velocity until it ends.
            return status.height_m >= target and status.landed_state == mav.MAV_LANDED_STATE_IN_AIR

        reached = link.wait_until(lambda s: airborne(s) or self._interrupts != mark, self._config.takeoff_timeout_s)
        self._check_not_interrupted("takeoff", mark)
        if not reached:
            raise CommandTimeout(
                f"takeoff: vehicle not hovering above {target:.2f} m after {self._config.takeoff_timeout_s} s"
            )

    def _require_open(self) -> tuple[MavlinkLink, Autopilot]:
        with self._lock:
            link, autopilot = self._link, self._autopilot
        if link is None or autopilot is None:
            raise NotConnected("MAVLink bridge is not connected: call connect() first")
        return link, autopilot

    def _require(self, action: str) -> tuple[MavlinkLink, Autopilot]:
        link, autopilot = self._require_open()
        if not self._link_alive():
            raise LinkLost(f"{action}: no vehicle heartbeat for over {self._bound_s(link.status()):g} s")
        return link, autopilot

    def _bound_s(self, status: VehicleStatus | None) -> float:
        floor_s = self._config.link_timeout_s
        return floor_s if status is None else link_bound_s(status, floor_s, self._config.link_missed_heartbeats)

    def _link_alive(self) -> bool:
        with self._lock:
            link = self._link
        status = link.status() if link is not None else None
        return status is not None and status.heartbeat_age_s <= self._bound_s(status)
