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
`Telemetry.taken_over`, for the app to stop commanding too.
emergency() is MAV_CMD_COMPONENT_ARM_DISARM with the force value: motors off, in flight too.
Every command waits for its COMMAND_ACK with a timeout and retries; a refusal raises
CommandDenied carrying the MAV_RESULT. Setpoints are streamed at `setpoint_rate_hz` only while
flying under our control, and fall to zero as soon as the vehicle's heartbeat is `link_timeout_s` old.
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
from bridges.mavlink_link import MavlinkLink, VehicleStatus, telemetry_from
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
)
_LAND_MODE = MappingProxyType({Autopilot.PX4: "AUTO_LAND", Autopilot.ARDUPILOT: "LAND"})


class MavlinkBackend(BackendBase):
    def __init__(self, config: MavlinkConfig | None = None, clock: Callable[[], float] = time.monotonic) -> None:
        self._config = config or MavlinkConfig()
        self._clock = clock
        self._lock = threading.Lock()
        self._link: MavlinkLink | None = None
        self._autopilot: Autopilot | None = None
        self._flight_lock = threading.Lock()  # one takeoff or land at a time
        # A takeoff running when this count changes was overtaken by emergency(). Its own lock:
        # the setpoint emitter takes _lock, so stream changes must not happen under _lock.
        self._emergency_lock = threading.Lock()
        self._emergencies = 0
        self._cancels = 0  # cancel(): as the emergency's count, for the takeoff in progress only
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
            link = MavlinkLink(self._config.connect, self._config.source_system, self._config.source_component,
                               self._config.baud, self._clock)  # fmt: skip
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
        self._stream.start()

    def takeoff(self) -> None:
        link, autopilot = self._require("takeoff")
        with self._flight_lock:
            mark = self._emergency_mark()
            self._set_control(None)  # a takeoff the operator asked for: ours again
            for step in self._takeoff_steps(link, autopilot):
                self._check_not_overtaken("takeoff", mark)
                step()
            self._enable_stream_unless_overtaken("takeoff", mark)
            if autopilot is Autopilot.PX4:
                try:
                    self._prime_offboard(mark)
                    self._set_mode("OFFBOARD")
                except BaseException:
                    self._stream.disable()  # PX4 keeps loitering in AUTO_LOITER
                    raise
            self._set_control("OFFBOARD" if autopilot is Autopilot.PX4 else "GUIDED")

    def _takeoff_steps(self, link: MavlinkLink, autopilot: Autopilot) -> list[Callable[[], None]]:
        height = self._config.takeoff_height_m
        if autopilot is Autopilot.PX4:

            def px4_takeoff() -> None:
                # PX4 takes the altitude as AMSL; NaN (home unknown) means its MIS_TAKEOFF_ALT.
                home = link.status()
                amsl = home.home_amsl_m + height if home is not None else math.nan
                self._command("takeoff", mav.MAV_CMD_NAV_TAKEOFF, (0, 0, 0, math.nan, math.nan, math.nan, amsl))

            return [self._arm, px4_takeoff, self._wait_height]
        return [
            lambda: self._set_mode("GUIDED"),
            self._arm,
            lambda: self._command("takeoff", mav.MAV_CMD_NAV_TAKEOFF, (0, 0, 0, 0, 0, 0, height)),
            self._wait_height,
        ]

    def land(self) -> None:
        link, autopilot = self._require("land")
        with self._flight_lock:
            self._stream.disable()
            self._set_control(None, keep_taken_over=True)
            self._set_mode(_LAND_MODE[autopilot])
            landed = link.wait_until(
                lambda s: s.landed_state == mav.MAV_LANDED_STATE_ON_GROUND or not s.armed, self._config.land_timeout_s
            )
        if not landed:
            raise CommandTimeout(f"land: vehicle not on the ground after {self._config.land_timeout_s} s")

    def emergency(self) -> None:
        """Force-disarm at once, ahead of any takeoff or land under way (which then fail)."""
        link, _ = self._require_open()
        params = (0, FORCE_DISARM)
        # The latch first (a takeoff waiting for an ack stops at its next look), and the stream off
        # (a setpoint being sent finishes, microseconds), so nothing of ours follows the disarm.
        with self._emergency_lock:
            self._emergencies += 1
            self._stream.disable()
        link.send_command(mav.MAV_CMD_COMPONENT_ARM_DISARM, params)
        self._set_control(None, keep_taken_over=True)
        log.warning("mavlink: emergency force-disarm sent")
        self._command("emergency disarm", mav.MAV_CMD_COMPONENT_ARM_DISARM, params)

    def cancel(self) -> None:
        """A takeoff in progress stops at its next look between steps, in the offboard priming or
        in the climb (CommandInterrupted); an ack awaited runs to its deadline. Nothing is sent
        or latched."""
        with self._emergency_lock:
            self._cancels += 1

    def send(self, setpoint: Setpoint) -> None:
        self._require_open()
        with self._lock:
            ours = self._our_mode is not None
        self._stream.update(setpoint if ours else HOVER)  # PX4's OFFBOARD priming streams zeros

    def telemetry(self) -> Telemetry:
        with self._lock:
            link = self._link
        if link is None:
            return Telemetry(link_alive=False)
        telemetry = telemetry_from(link.status(), self._config.link_timeout_s, self._clock())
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

    # -- steps --------------------------------------------------------------------------------

    def _emit(self, setpoint: Setpoint) -> None:
        with self._lock:
            link, autopilot, ours, taken_over = self._link, self._autopilot, self._our_mode, self._taken_over
            since = self._ours_since
        if link is None or autopilot is None or taken_over is not None:
            return
        status = link.status()
        if (ours is not None and status is not None and self._clock() - status.heartbeat_age_s > since
                and (status.mode != ours or not status.armed)):
            why = f"the vehicle went to {status.mode}{'' if status.armed else ', disarmed'} (we had it in {ours})"
            with self._lock:
                self._taken_over, self._our_mode = why, None
            log.warning("mavlink: taken over: %s; no more setpoints until the next takeoff", why)
            return
        link.send_velocity(autopilot.body_frame, *body_velocity(setpoint))

    def _set_control(self, mode: str | None, keep_taken_over: bool = False) -> None:
        """`mode`: the vehicle is ours in that mode from now on (None: not under our control)."""
        with self._lock:
            self._our_mode, self._ours_since = mode, self._clock()
            if not keep_taken_over:
                self._taken_over = None

    def _arm(self) -> None:
        self._command("arm", mav.MAV_CMD_COMPONENT_ARM_DISARM, (1,))

    def _set_mode(self, mode: str) -> None:
        _, autopilot = self._require_open()
        self._command(f"set mode {mode}", mav.MAV_CMD_DO_SET_MODE, set_mode_params(autopilot, mode))

    def _command(self, name: str, command: int, params: tuple[float, ...]) -> None:
        link, _ = self._require_open()
        link.command(name, command, params, self._config.ack_timeout_s, self._config.retries)

    def _prime_offboard(self, mark: int) -> None:
        """Zero setpoints stream for offboard_prime_s: PX4 engages OFFBOARD only after more than a
        second of them (docs.px4.io, Offboard Mode). emergency() cuts it short."""
        deadline = self._clock() + self._config.offboard_prime_s
        while (remaining := deadline - self._clock()) > 0:
            self._check_not_overtaken("takeoff", mark)
            time.sleep(min(remaining, 0.02))
        self._check_not_overtaken("takeoff", mark)

    def _emergency_mark(self) -> int:
        """Changes on the next emergency() or cancel(): a takeoff holding it stops then."""
        with self._emergency_lock:
            return self._emergencies + self._cancels

    def _check_not_overtaken(self, action: str, mark: int) -> None:
        with self._emergency_lock:
            if self._emergencies + self._cancels != mark:
                raise CommandInterrupted(f"{action}: cut short by emergency() or cancel()")

    def _enable_stream_unless_overtaken(self, action: str, mark: int) -> None:
        with self._emergency_lock:  # emergency() counts and disables under the same lock
            if self._emergencies + self._cancels != mark:
                raise CommandInterrupted(f"{action}: cut short by emergency() or cancel()")
            self._stream.enable()

    def _wait_height(self) -> None:
        link, _ = self._require_open()
        mark = self._emergency_mark()
        target = 0.9 * self._config.takeoff_height_m

        def airborne(status: VehicleStatus) -> bool:
            # Both report TAKEOFF while their take-off runs; they ignore velocity until it ends.
            return status.height_m >= target and status.landed_state == mav.MAV_LANDED_STATE_IN_AIR

        reached = link.wait_until(
            lambda s: airborne(s) or self._emergency_mark() != mark, self._config.takeoff_timeout_s
        )
        self._check_not_overtaken("takeoff", mark)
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
            raise LinkLost(f"{action}: no vehicle heartbeat for over {self._config.link_timeout_s} s")
        return link, autopilot

    def _link_alive(self) -> bool:
        with self._lock:
            link = self._link
        status = link.status() if link is not None else None
        return status is not None and status.heartbeat_age_s <= self._config.link_timeout_s
