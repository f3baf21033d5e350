"""We fly beside a ground station: our heartbeat says onboard controller (type 18) of system 245,
component 191, so QGroundControl (system 255) sees two partners, and what QGC sends or is sent
(its heartbeat, the vehicle's acks to it), as mavlink-router hands everything to everyone,
disturbs nothing of ours."""

from __future__ import annotations

import socket
import threading

from fakes.clock import SteerableClock
from fakes.harnesses import MavlinkHarness
from fakes.loopback import LOOPBACK
from pymavlink.dialects.v20 import ardupilotmega as mav

from bridges.mavlink_protocol import Autopilot

# common.xml: MAV_TYPE_ONBOARD_CONTROLLER 18, MAV_AUTOPILOT_INVALID 8 (not a flight controller),
# MAV_COMP_ID_ONBOARD_COMPUTER 191; QGroundControl: system 255, MAV_TYPE_GCS 6, component 190.
OURS = (245, 191, 18, 8)
QGC_SYSTEM, QGC_COMPONENT, GCS_TYPE = 255, 190, 6
HANG_GUARD_S = 10.0


class GroundStation:
    """QGroundControl's side of a router: its heartbeat reaches the vehicle and, forwarded, us."""

    def __init__(self) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind((LOOPBACK, 0))
        self.mav = mav.MAVLink(None, srcSystem=QGC_SYSTEM, srcComponent=QGC_COMPONENT)

    def heartbeat_to(self, *peers: tuple[str, int]) -> None:
        data = mav.MAVLink_heartbeat_message(GCS_TYPE, mav.MAV_AUTOPILOT_INVALID, 0, 0, mav.MAV_STATE_ACTIVE, 3)
        for peer in peers:
            self.sock.sendto(bytes(data.pack(self.mav)), peer)

    def close(self) -> None:
        self.sock.close()


def heartbeat_sources(rig: MavlinkHarness) -> set[tuple[int, int, int, int]]:
    return {(m.get_srcSystem(), m.get_srcComponent(), m.type, m.autopilot)  # type: ignore[attr-defined]
            for m in (r.msg for r in rig.fake.messages("HEARTBEAT"))}  # fmt: skip


def test_our_heartbeat_is_an_onboard_controller_of_system_245_component_191() -> None:
    with MavlinkHarness(Autopilot.PX4) as rig:
        rig.backend.connect()
        assert rig.wait_for(lambda: rig.fake.messages("HEARTBEAT"))
        assert heartbeat_sources(rig) == {OURS}


def test_a_ground_station_beside_us_disturbs_nothing() -> None:
    """While our takeoff waits for its ack (clock frozen), the vehicle's DENIED to QGC's own
    takeoff arrives; it is QGC's, not ours, and our takeoff flies once its own ack comes."""
    clock = SteerableClock()
    qgc = GroundStation()
    try:
        with MavlinkHarness(Autopilot.ARDUPILOT, clock=clock) as rig:
            rig.backend.connect()
            us = rig.backend._link._conn.port.getsockname()
            qgc.heartbeat_to((LOOPBACK, rig.fake.port), us)
            assert rig.wait_for(lambda: rig.backend.drops().get("foreign", 0) >= 1)  # QGC's heartbeat, not ours
            assert rig.wait_for(lambda: (QGC_SYSTEM, QGC_COMPONENT, GCS_TYPE, 8) in heartbeat_sources(rig))
            assert OURS in heartbeat_sources(rig)

            rig.fake.ignore_first[mav.MAV_CMD_NAV_TAKEOFF] = 1  # our first try waits
            t0 = clock.freeze()
            outcome: list[BaseException | None] = []
            flight = threading.Thread(target=lambda: outcome.append(_raised(rig.backend.takeoff)), daemon=True)
            flight.start()
            takeoffs = lambda: [r for r in rig.fake.messages("COMMAND_LONG")  # noqa: E731
                                if r.msg.command == mav.MAV_CMD_NAV_TAKEOFF]  # fmt: skip
            assert rig.wait_for(takeoffs, HANG_GUARD_S)
            # The vehicle answers QGC's takeoff; the router hands the answer to us too.
            rig.fake.send_message(mav.MAVLink_command_ack_message(
                mav.MAV_CMD_NAV_TAKEOFF, mav.MAV_RESULT_DENIED, 0, 0, QGC_SYSTEM, QGC_COMPONENT))  # fmt: skip
            clock.set(t0 + rig.config.ack_timeout_s / 2)  # a heartbeat after it, stamped anew, says it was read
            rig.fake.send_message(mav.MAVLink_heartbeat_message(
                mav.MAV_TYPE_QUADROTOR, rig.fake.mav_autopilot, mav.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | 128,
                rig.fake.custom_mode, mav.MAV_STATE_ACTIVE, 3))  # fmt: skip
            assert rig.wait_for(lambda: rig.link_age_s() == 0.0, HANG_GUARD_S)
            assert flight.is_alive() and not outcome  # QGC's DENIED was not taken as ours
            clock.set(t0 + rig.config.ack_timeout_s + 0.001)  # our retry, which the vehicle accepts
            flight.join(HANG_GUARD_S)
            assert outcome == [None]
            assert len(takeoffs()) == 2 and rig.backend.telemetry().in_air
            assert rig.backend.telemetry().taken_over is None
    finally:
        qgc.close()


def _raised(call) -> BaseException | None:  # type: ignore[no-untyped-def]
    try:
        call()
    except BaseException as exc:  # noqa: BLE001 - the test inspects it
        return exc
    return None
