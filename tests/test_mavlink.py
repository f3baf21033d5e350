"""MAVLink bridge: protocol facts, each autopilot's sequence, acks, link and failover, vs the fake."""

from __future__ import annotations

import math
import selectors
import socket
import threading
import time

import pytest
from app_support import wait_until
from fakes.clock import SteerableClock
from fakes.loopback import LOOPBACK, free_udp_port
from fakes.fake_vehicle import ARDUPILOT, PX4, FakeVehicle, mode_called
from fakes.harnesses import MavlinkHarness
from pymavlink.dialects.v20 import ardupilotmega as mav

from bridges.base import CommandDenied, CommandInterrupted, CommandTimeout, ConnectFailed, LinkLost
from bridges.mavlink import MavlinkBackend
from bridges.mavlink_protocol import (
    VELOCITY_YAW_RATE_MASK,
    Autopilot,
    body_velocity,
    mode_name,
    px4_custom_mode,
    px4_mode_parts,
    set_mode_params,
)
from pose2drone.config import MavlinkConfig
from pose2drone.types import Setpoint

# -- protocol -----------------------------------------------------------------------------------


def test_type_mask_uses_only_velocity_and_yaw_rate() -> None:
    assert VELOCITY_YAW_RATE_MASK == 0b0000_0101_1100_0111
    ignore_bits = set(range(12)) - {9}  # bit 9 is "force", not an ignore flag
    used = {bit for bit in ignore_bits if not VELOCITY_YAW_RATE_MASK >> bit & 1}
    assert used == {3, 4, 5, 11}  # vx vy vz and yaw_rate


def test_body_velocity_is_forward_right_down_and_radians() -> None:
    vx, vy, vz, yaw_rate = body_velocity(Setpoint(forward=1.0, right=-0.5, up=0.25, yaw_rate_dps=90.0))
    assert (vx, vy, vz) == (1.0, -0.5, -0.25)
    assert yaw_rate == pytest.approx(math.pi / 2)


def test_each_autopilot_reads_its_own_body_frame() -> None:
    assert Autopilot.PX4.body_frame == mav.MAV_FRAME_BODY_NED
    assert Autopilot.ARDUPILOT.body_frame == mav.MAV_FRAME_BODY_OFFSET_NED
    assert Autopilot.from_heartbeat(mav.MAV_AUTOPILOT_PX4) is Autopilot.PX4
    assert Autopilot.from_heartbeat(mav.MAV_AUTOPILOT_ARDUPILOTMEGA) is Autopilot.ARDUPILOT
    assert Autopilot.from_heartbeat(mav.MAV_AUTOPILOT_GENERIC) is None


def test_px4_custom_modes_pack_main_and_sub_mode() -> None:
    assert px4_custom_mode(6) == 6 << 16
    assert px4_mode_parts(px4_custom_mode(4, 6)) == (4, 6)
    assert mode_name(Autopilot.PX4, px4_custom_mode(4, 3)) == "AUTO_LOITER"
    assert set_mode_params(Autopilot.PX4, "OFFBOARD") == (1.0, 6.0, 0.0)
    assert set_mode_params(Autopilot.PX4, "AUTO_LAND") == (1.0, 4.0, 6.0)
    assert set_mode_params(Autopilot.ARDUPILOT, "GUIDED") == (1.0, 4.0, 0.0)
    assert set_mode_params(Autopilot.ARDUPILOT, "LAND") == (1.0, 9.0, 0.0)
    with pytest.raises(ValueError, match="no mode"):
        set_mode_params(Autopilot.ARDUPILOT, "OFFBOARD")


# -- sequences ------------------------------------------------------------------------------------


def command_log(rig: MavlinkHarness) -> list[tuple[float, str]]:
    """(time, what) for every command the fake got, mode changes by name."""
    out = []
    for r in rig.fake.messages("COMMAND_LONG"):
        m = r.msg
        if m.command == mav.MAV_CMD_DO_SET_MODE:
            px4 = rig.fake.autopilot == PX4
            custom = (int(m.param2) << 16 | int(m.param3) << 24) if px4 else int(m.param2)
            out.append((r.t, "mode " + mode_called(rig.fake.autopilot, custom)))
        elif m.command != mav.MAV_CMD_SET_MESSAGE_INTERVAL:
            out.append((r.t, mav.enums["MAV_CMD"][m.command].name))
    return out


def test_px4_streams_setpoints_before_offboard_after_arm_and_takeoff() -> None:
    with MavlinkHarness(Autopilot.PX4) as rig:
        rig.backend.connect()
        rig.backend.takeoff()
        log = command_log(rig)
        names = [what for _, what in log]
        assert names == ["MAV_CMD_COMPONENT_ARM_DISARM", "MAV_CMD_NAV_TAKEOFF", "mode OFFBOARD"]
        t_offboard = log[-1][0]
        before = [t for t, _ in rig.wire_setpoints() if t < t_offboard]
        assert len(before) >= 2, "PX4 needs a setpoint stream before OFFBOARD"
        assert rig.fake.mode == "OFFBOARD"
        (takeoff,) = [r.msg for r in rig.fake.messages("COMMAND_LONG") if r.msg.command == mav.MAV_CMD_NAV_TAKEOFF]
        assert takeoff.param7 == pytest.approx(488.0 + rig.config.takeoff_height_m, abs=0.01)  # AMSL
        assert {r.msg.coordinate_frame for r in rig.fake.messages("SET_POSITION_TARGET_LOCAL_NED")} == {8}


def test_px4_refusing_offboard_raises_and_stops_the_stream() -> None:
    with MavlinkHarness(Autopilot.PX4) as rig:
        rig.fake.deny_modes.add("OFFBOARD")
        rig.backend.connect()
        with pytest.raises(CommandDenied, match="OFFBOARD") as denied:
            rig.backend.takeoff()
        assert denied.value.result == "MAV_RESULT_DENIED"
        rig.backend.send(Setpoint(forward=1.0))
        time.sleep(0.2)  # four stream periods in which it might go out
        assert all(sp.is_zero for _, sp in rig.wire_setpoints())  # the priming's zeros, never motion
        assert rig.fake.mode == "AUTO_LOITER"


def test_ardupilot_goes_guided_arms_and_takes_off_to_the_configured_height() -> None:
    with MavlinkHarness(Autopilot.ARDUPILOT, takeoff_height_m=1.2) as rig:
        rig.backend.connect()
        rig.backend.takeoff()
        names = [what for _, what in command_log(rig)]
        assert names == ["mode GUIDED", "MAV_CMD_COMPONENT_ARM_DISARM", "MAV_CMD_NAV_TAKEOFF"]
        assert rig.fake.messages("COMMAND_LONG")[-1].msg.param7 == pytest.approx(1.2)
        assert rig.fake.height_m == pytest.approx(1.2, abs=0.01)
        rig.backend.send(Setpoint(forward=0.5))
        assert rig.wait_for(lambda: any(sp.forward == 0.5 for _, sp in rig.wire_setpoints()))
        assert {r.msg.coordinate_frame for r in rig.fake.messages("SET_POSITION_TARGET_LOCAL_NED")} == {9}
        rig.backend.land()
        assert [what for _, what in command_log(rig)][-1] == "mode LAND"


@pytest.mark.parametrize("autopilot", list(Autopilot))
def test_body_frame_follows_the_heading(autopilot: Autopilot) -> None:
    with MavlinkHarness(autopilot) as rig:
        rig.backend.connect()
        rig.backend.takeoff()
        rig.fake.set_heading(yaw_deg=90.0)  # facing east
        rig.backend.send(Setpoint(forward=1.0))
        assert rig.wait_for(lambda: rig.fake.position()[1] > 0.2)
        north, east, _, _ = rig.fake.position()
        assert abs(north) < 0.05 * east


# -- commands and acks ---------------------------------------------------------------------------


def test_lost_acks_are_retried_with_rising_confirmation() -> None:
    with MavlinkHarness(Autopilot.ARDUPILOT) as rig:
        rig.fake.ignore_first[mav.MAV_CMD_COMPONENT_ARM_DISARM] = 2
        rig.backend.connect()
        rig.backend.takeoff()
        arms = [r.msg for r in rig.fake.messages("COMMAND_LONG") if r.msg.command == mav.MAV_CMD_COMPONENT_ARM_DISARM]
        assert [m.confirmation for m in arms] == [0, 1, 2]
        assert rig.fake.armed


def test_a_vehicle_that_never_answers_times_out_after_the_retries() -> None:
    with MavlinkHarness(Autopilot.PX4) as rig:
        rig.fake.unanswered.add(mav.MAV_CMD_COMPONENT_ARM_DISARM)
        rig.backend.connect()
        with pytest.raises(CommandTimeout, match="arm"):
            rig.backend.takeoff()
        arms = [r for r in rig.fake.messages("COMMAND_LONG") if r.msg.command == mav.MAV_CMD_COMPONENT_ARM_DISARM]
        assert len(arms) == 1 + rig.config.retries  # asked once and retried, then given up
        assert not rig.fake.messages("SET_POSITION_TARGET_LOCAL_NED")


def test_an_ack_for_another_command_is_not_taken() -> None:
    with MavlinkHarness(Autopilot.PX4) as rig:
        rig.fake.ack_as[mav.MAV_CMD_COMPONENT_ARM_DISARM] = mav.MAV_CMD_NAV_LAND
        rig.backend.connect()
        with pytest.raises(CommandTimeout):
            rig.backend.takeoff()
        assert not [m for _, m in command_log(rig) if m == "MAV_CMD_NAV_TAKEOFF"]


def test_denial_carries_the_result_code() -> None:
    with MavlinkHarness(Autopilot.ARDUPILOT) as rig:
        rig.fake.deny[mav.MAV_CMD_COMPONENT_ARM_DISARM] = mav.MAV_RESULT_TEMPORARILY_REJECTED
        rig.backend.connect()
        with pytest.raises(CommandDenied) as denied:
            rig.backend.takeoff()
        assert denied.value.result == "MAV_RESULT_TEMPORARILY_REJECTED"
        assert "result code 1" in str(denied.value)


def test_emergency_is_a_forced_disarm_even_in_flight() -> None:
    with MavlinkHarness(Autopilot.PX4) as rig:
        rig.backend.connect()
        rig.backend.takeoff()
        rig.backend.emergency()
        # Written when emergency() returns, not yet read by the fake: wait for it there (a hang guard).
        assert rig.wait_for(lambda: rig.emergency_times(), 10.0)
        disarms = [r.msg for r in rig.fake.messages("COMMAND_LONG") if r.msg.command == mav.MAV_CMD_COMPONENT_ARM_DISARM]
        assert (disarms[-1].param1, disarms[-1].param2) == (0.0, 21196.0)
        assert rig.wait_for(lambda: not rig.fake.armed)  # emergency() does not wait for the ack


def test_emergency_during_takeoff_cuts_it_short_and_nothing_streams_after() -> None:
    with MavlinkHarness(Autopilot.PX4, takeoff_timeout_s=5.0) as rig:
        rig.backend.connect()
        outcome: list[BaseException] = []

        def take_off() -> None:
            try:
                rig.backend.takeoff()
            except BaseException as exc:  # noqa: BLE001 - the test inspects it
                outcome.append(exc)

        flight = threading.Thread(target=take_off)
        flight.start()
        assert rig.wait_for(lambda: rig.fake.target_down_m is not None, 1.0)  # climbing
        rig.backend.emergency()
        flight.join(timeout=10.0)  # a hang guard: the outcome says what ended the takeoff
        assert not flight.is_alive(), "takeoff kept waiting after the emergency"
        assert len(outcome) == 1 and isinstance(outcome[0], CommandInterrupted)
        assert rig.wait_for(lambda: not rig.fake.armed) and not rig.wire_setpoints()


# -- link, garbage, failover ---------------------------------------------------------------------


def test_our_heartbeat_announces_an_onboard_controller() -> None:
    with MavlinkHarness(Autopilot.PX4, heartbeat_hz=10.0) as rig:
        rig.backend.connect()
        # Ours go at [mavlink] heartbeat_hz (1 Hz): three take two seconds; 10 s is a hang guard.
        assert rig.wait_for(lambda: len(rig.fake.messages("HEARTBEAT")) >= 3, 10.0)
        beats = [r.msg for r in rig.fake.messages("HEARTBEAT")]
        assert {(b.type, b.autopilot) for b in beats} == {(mav.MAV_TYPE_ONBOARD_CONTROLLER, mav.MAV_AUTOPILOT_INVALID)}
        assert {b.get_srcComponent() for b in beats} == {mav.MAV_COMP_ID_ONBOARD_COMPUTER}


def test_bad_crc_and_unknown_ids_are_counted_as_bad_data() -> None:
    with MavlinkHarness(Autopilot.PX4) as rig:
        rig.backend.connect()
        rig.send_garbage()
        assert rig.wait_for(lambda: rig.backend.drops().get("bad_data", 0) >= 2)
        assert rig.backend.telemetry().link_alive


def test_udpout_connection_string_reaches_a_vehicle_that_waits_to_be_called() -> None:
    with FakeVehicle(ARDUPILOT) as fake:  # no peers: it answers whoever writes
        config = MavlinkConfig(connect=f"udpout:{LOOPBACK}:{fake.port}", connect_timeout_s=2.0, heartbeat_hz=5.0)
        with MavlinkBackend(config) as backend:
            assert backend.autopilot is Autopilot.ARDUPILOT
            assert backend.telemetry().link_alive


class TcpToUdpRelay:
    """A TCP port on loopback whose one client is joined to a UDP endpoint (the fake vehicle)."""

    def __init__(self, udp_port: int) -> None:
        self.server = socket.create_server((LOOPBACK, 0))
        self.udp = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.udp.bind((LOOPBACK, 0))
        self.target = (LOOPBACK, udp_port)
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)

    @property
    def port(self) -> int:
        return self.server.getsockname()[1]

    def _run(self) -> None:
        client, _ = self.server.accept()
        with client, selectors.DefaultSelector() as selector:
            selector.register(client, selectors.EVENT_READ, "tcp")
            selector.register(self.udp, selectors.EVENT_READ, "udp")
            while not self.stop.is_set():
                for key, _ in selector.select(timeout=0.05):
                    try:
                        if key.data == "tcp":
                            data = client.recv(65535)
                            if not data:
                                return
                            self.udp.sendto(data, self.target)
                        else:
                            client.sendall(self.udp.recvfrom(65535)[0])
                    except (ConnectionResetError, BrokenPipeError):
                        return  # the bridge closed its end: the relay's work is over


def test_tcp_connection_string_reaches_the_vehicle() -> None:
    with FakeVehicle(PX4) as fake:
        relay = TcpToUdpRelay(fake.port)
        relay.thread.start()
        try:
            config = MavlinkConfig(connect=f"tcp:{LOOPBACK}:{relay.port}", connect_timeout_s=2.0)
            with MavlinkBackend(config) as backend:
                assert backend.autopilot is Autopilot.PX4
                # Waits on the condition; the bound only stops a hang.
                assert wait_until(lambda: not math.isnan(backend.telemetry().battery_pct), 10.0)
                assert backend.telemetry().battery_pct == pytest.approx(76.0)  # SYS_STATUS came through
        finally:
            relay.stop.set()
            relay.thread.join(timeout=1.0)
            relay.server.close()
            relay.udp.close()


@pytest.mark.parametrize("url", ["/dev/no-such-serial-port", "tcp:127.0.0.1:notaport"])
def test_an_unusable_connection_string_fails_clearly(url: str) -> None:
    with pytest.raises(ConnectFailed, match="cannot open"):
        MavlinkBackend(MavlinkConfig(connect=url)).connect()


def test_nothing_on_the_other_end_fails_connect_after_the_timeout() -> None:
    config = MavlinkConfig(connect=f"udpin:{LOOPBACK}:{free_udp_port()}", connect_timeout_s=0.3)
    t0 = time.monotonic()
    with pytest.raises(ConnectFailed, match="no PX4 or ArduPilot heartbeat"):
        MavlinkBackend(config).connect()
    assert time.monotonic() - t0 < MavlinkConfig().connect_timeout_s / 2  # its own 0.3 s, not the default 10 s


def test_fake_px4_falls_back_to_loiter_when_setpoints_stop() -> None:
    with MavlinkHarness(Autopilot.PX4) as rig:
        rig.backend.connect()
        rig.backend.takeoff()
        rig.backend.close()
        assert rig.wait_for(lambda: rig.fake.mode == "AUTO_LOITER", rig.fake.offboard_loss_s + 2.0)
        assert rig.fake.failsafe_t - rig.fake.last_setpoint_t >= rig.fake.offboard_loss_s  # COM_OF_LOSS_T


def test_fake_ardupilot_stops_in_guided_when_setpoints_stop() -> None:
    with MavlinkHarness(Autopilot.ARDUPILOT) as rig:
        rig.backend.connect()
        rig.backend.takeoff()
        rig.backend.send(Setpoint(forward=1.0))
        assert rig.wait_for(lambda: rig.fake.velocity_ned[0] > 0)
        rig.backend.close()
        assert rig.wait_for(lambda: rig.fake.failsafe_t is not None, rig.fake.guided_timeout_s + 2.0)
        assert rig.fake.failsafe_t - rig.fake.last_setpoint_t >= rig.fake.guided_timeout_s  # the docs' 3 s
        assert rig.fake.velocity_ned == (0.0, 0.0, 0.0, 0.0) and rig.fake.mode == "GUIDED"


def test_fake_ardupilot_ignores_a_frame_its_docs_do_not_list() -> None:
    with MavlinkHarness(Autopilot.ARDUPILOT) as rig:
        rig.backend.connect()
        rig.backend.takeoff()
        before = rig.fake.ignored_setpoints
        rig.backend._link.send_velocity(mav.MAV_FRAME_GLOBAL, 1.0, 0.0, 0.0, 0.0)  # frame 0
        assert rig.wait_for(lambda: rig.fake.ignored_setpoints > before)
        assert rig.fake.velocity_ned[0] == 0.0


def stream_setpoints(rig: MavlinkHarness, until) -> None:  # type: ignore[no-untyped-def]
    """Zero body-velocity setpoints at 20 Hz, as the bridge primes, until until() holds."""
    link = rig.backend._link
    while not until():
        link.send_velocity(mav.MAV_FRAME_BODY_NED, 0.0, 0.0, 0.0, 0.0)
        time.sleep(0.05)  # the stream's own pace, not a synchronisation


def test_fake_px4_refuses_offboard_after_half_a_second_of_priming_and_the_bridge_primes_enough() -> None:
    """PX4 engages OFFBOARD only after more than a second of setpoints at > 2 Hz (docs.px4.io)."""
    with MavlinkHarness(Autopilot.PX4) as rig:
        rig.backend.connect()
        link = rig.backend._link
        link.command("arm", mav.MAV_CMD_COMPONENT_ARM_DISARM, (1,), 0.5, 2)
        streamed_s = lambda: time.monotonic() - rig.fake.stream_since  # noqa: E731 - the fake's own count
        stream_setpoints(rig, lambda: streamed_s() >= 0.5)
        assert streamed_s() < rig.fake.offboard_prime_s
        with pytest.raises(CommandDenied, match="DENIED"):
            rig.backend._set_mode("OFFBOARD")
        stream_setpoints(rig, lambda: streamed_s() > rig.fake.offboard_prime_s + 0.1)
        rig.backend._set_mode("OFFBOARD")
        assert rig.fake.mode == "OFFBOARD"
    with MavlinkHarness(Autopilot.PX4) as rig:  # the bridge's own takeoff primes long enough
        rig.backend.connect()
        rig.backend.takeoff()
        assert rig.fake.mode == "OFFBOARD" and rig.backend.telemetry().in_air


def test_priming_for_a_second_or_less_is_refused_up_front() -> None:
    with pytest.raises(ValueError, match="offboard_prime_s"):
        MavlinkBackend(MavlinkConfig(offboard_prime_s=0.5))


@pytest.mark.parametrize("bad", [dict(setpoint_rate_hz=0.0), dict(link_timeout_s=math.nan), dict(retries=-1),
                                 dict(source_system=0), dict(takeoff_height_m=-1.0)])  # fmt: skip
def test_bad_config_is_refused_up_front(bad: dict) -> None:
    with pytest.raises(ValueError):
        MavlinkBackend(MavlinkConfig(**bad))
