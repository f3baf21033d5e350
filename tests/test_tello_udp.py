"""Tello SDK 2.0 bridge: the texts it builds and reads, and its behaviour against the fake Tello."""

from __future__ import annotations

import math
import socket
import threading
import time

import pytest
from fakes.clock import SteerableClock
from fakes.loopback import LOOPBACK
from fakes.harnesses import TelloHarness

from bridges.base import CommandDenied, CommandInterrupted, CommandTimeout, LinkLost
from bridges.tello_protocol import FullScale, Reply, classify_reply, decode_reply, parse_state, rc_command, rc_values
from bridges.tello_udp import TelloBackend
from pose2drone.config import TelloConfig
from pose2drone.types import Setpoint

STATE = (
    b"mid:-1;x:0;y:0;z:0;mpry:0,0,0;pitch:1;roll:-2;yaw:-37;vgx:0;vgy:0;vgz:0;templ:63;temph:66;"
    b"tof:95;h:80;bat:64;baro:186.48;time:12;agx:-5.00;agy:1.00;agz:-998.00;\r\n"
)


# -- texts --------------------------------------------------------------------------------------


def test_rc_values_scale_round_half_away_and_clamp() -> None:
    scale = FullScale(horizontal_mps=2.0, vertical_mps=1.0, yaw_dps=100.0)
    assert rc_values(Setpoint(forward=1.0, right=-0.5, up=0.25, yaw_rate_dps=-30.0), scale) == (-25, 50, 25, -30)
    assert rc_values(Setpoint(forward=0.01, right=-0.01), scale) == (-1, 1, 0, 0)  # 0.5 rounds away from 0
    assert rc_values(Setpoint(forward=9.0, up=-7.0, yaw_rate_dps=500.0), scale) == (0, 100, -100, 100)


def test_rc_command_text_is_what_the_sdk_expects() -> None:
    assert rc_command((-25, 50, 0, 100)) == b"rc -25 50 0 100"


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf])
def test_full_scale_must_be_a_positive_number(bad: float) -> None:
    with pytest.raises(ValueError, match="full-scale"):
        FullScale(horizontal_mps=bad)


def test_state_string_parses_to_numbers_and_keeps_text_fields() -> None:
    state = parse_state(STATE)
    assert state is not None
    assert state["bat"] == 64 and state["h"] == 80 and state["yaw"] == -37
    assert state["baro"] == pytest.approx(186.48) and state["agz"] == pytest.approx(-998.0)
    assert state["mpry"] == "0,0,0"


@pytest.mark.parametrize(
    "bad",
    [
        b"",
        b"\xff\xfe\x00\x01",
        b"pitch:0;roll;yaw:1;bat:1;h:0;tof:1;",  # field without a value
        b"pitch:0;:3;bat:1;h:0;tof:1;",  # empty key
        b"pitch:0;yaw:1;",  # no battery / height
        b"bat:high;h:0;tof:1;",  # battery not a number
        b"bat:nan;h:0;tof:1;",
        STATE[:-2] + b"x" * 2000,  # oversized
        "bat:50;h:0;tof:1;é:1;".encode(),
    ],
)
def test_malformed_state_is_rejected_whole(bad: bytes) -> None:
    assert parse_state(bad) is None


@pytest.mark.parametrize(
    ("text", "kind"),
    [("ok", Reply.OK), ("OK", Reply.OK), ("error", Reply.ERROR), ("error Motor stop", Reply.ERROR),
     ("unknown command: flipx", Reply.UNKNOWN_COMMAND), ("87", Reply.OTHER), ("okay", Reply.OTHER)],
)  # fmt: skip
def test_replies_are_classified(text: str, kind: Reply) -> None:
    assert classify_reply(text) is kind


@pytest.mark.parametrize("bad", [b"\x00\x01ok", b"\xff", b"x" * 2000, b"   "])
def test_garbage_replies_do_not_decode(bad: bytes) -> None:
    assert decode_reply(bad) is None


# -- against the fake -----------------------------------------------------------------------------


@pytest.fixture
def tello():  # type: ignore[no-untyped-def]
    with TelloHarness() as harness:
        yield harness


def test_handshake_is_command_then_streamon_and_state_fills_telemetry(tello: TelloHarness) -> None:
    tello.backend.connect()
    assert tello.fake.commands()[:2] == [b"command", b"streamon"]
    telemetry = tello.backend.telemetry()
    assert telemetry.battery_pct == tello.fake.battery_pct
    assert {"pitch", "roll", "yaw", "tof", "h", "bat", "baro", "agx"} <= set(telemetry.extra)


def test_error_and_unknown_replies_raise_denied_with_the_text(tello: TelloHarness) -> None:
    tello.backend.connect()
    tello.fake.error_replies.add("takeoff")
    with pytest.raises(CommandDenied, match="error") as denied:
        tello.backend.takeoff()
    assert denied.value.result == "error"
    assert tello.fake.commands().count(b"takeoff") == 1  # a refusal is not retried


def test_unanswered_command_times_out_after_its_retries(tello: TelloHarness) -> None:
    tello.backend.connect()
    tello.backend.takeoff()
    tello.fake.unanswered.add("land")
    with pytest.raises(CommandTimeout, match="land"):
        tello.backend.land()
    assert tello.fake.commands().count(b"land") == 1 + tello.config.retries  # each try bounded, then it gives up


def test_odd_reply_is_counted_and_never_taken_for_ok(tello: TelloHarness) -> None:
    tello.backend.connect()
    tello.fake.unanswered.add("takeoff")

    def answer_oddly() -> None:  # inside the takeoff's window: once the fake has it
        if tello.wait_for(lambda: b"takeoff" in tello.fake.commands()):
            tello.fake.send_raw_reply(b"87")

    threading.Thread(target=answer_oddly).start()
    with pytest.raises(CommandTimeout, match="'87'"):
        tello.backend.takeoff()
    assert tello.backend.drops()["unexpected_reply"] == 1


def test_lost_takeoff_reply_is_settled_by_the_state_not_a_second_takeoff() -> None:
    with TelloHarness() as tello:
        tello.backend.connect()
        tello.fake.unacknowledged.add("takeoff")  # it flies but the "ok" never comes
        tello.backend.takeoff()
        assert tello.fake.commands().count(b"takeoff") == 1
        assert tello.backend.telemetry().in_air


def test_thirty_percent_loss_commands_complete_and_rc_keeps_flowing() -> None:
    # 30% each way: one try succeeds with p = 0.49, so give it the retries a bad link needs;
    # the default 1 s link timeout (10 states) rides out the lost state packets.
    with TelloHarness(drop_rate=0.3, retries=12, command_timeout_s=0.08, motion_timeout_s=0.1,
                      link_timeout_s=TelloConfig().link_timeout_s) as tello:  # fmt: skip
        tello.backend.connect()
        tello.backend.takeoff()
        t0 = time.monotonic()
        tello.backend.send(Setpoint(forward=0.5))
        time.sleep(1.0)
        rc_received = [t for t in tello.fake.rc_times() if t >= t0]
        assert len(rc_received) >= 0.5 * tello.rate_hz  # 70% of 20 Hz arrives
        assert tello.fake.rc() == (0, 50, 0, 0)
        tello.backend.land()
        assert not tello.fake.flying


def test_keepalive_stops_the_tello_landing_itself() -> None:
    for keepalive_s, stays_up in ((0.1, True), (5.0, False)):
        with TelloHarness(keepalive_s=keepalive_s) as tello:
            tello.fake.auto_land_s = 1.0
            tello.backend.connect()
            tello.backend.takeoff()
            if stays_up:  # keep-alives well inside the Tello's patience, and it flies on through them
                sent = len(tello.fake.commands())
                assert tello.wait_for(lambda: tello.fake.commands()[sent:].count(b"command") >= 12, 5.0)
                assert tello.fake.flying
            else:
                assert tello.wait_for(lambda: not tello.fake.flying, 3.0)


def test_link_lost_exactly_link_timeout_after_the_last_state_received() -> None:
    """On the bridge's clock, frozen: every state that still arrives is stamped at the freeze, so
    the bound is exact: alive at link_timeout_s after it, lost just past it, motion stopped."""
    clock = SteerableClock()
    with TelloHarness(link_timeout_s=1.0, clock=clock) as tello:
        tello.backend.connect()
        tello.backend.takeoff()
        tello.backend.send(Setpoint(forward=0.3))
        frozen = clock.freeze()
        assert tello.backend.next_state(timeout_s=1.0) is not None  # one stamped at the freeze
        tello.fake.silent = True
        clock.set(frozen + 1.0 - 1e-9)  # (less a rounding error of the sum)
        assert tello.backend.telemetry().link_alive
        clock.set(frozen + 1.001)
        assert not tello.backend.telemetry().link_alive
        sent = len(tello.fake.commands())
        sticks = lambda: [d for d in tello.fake.commands()[sent:] if d.startswith(b"rc ")]  # noqa: E731
        centred = lambda: sticks()[sticks().index(b"rc 0 0 0 0"):] if b"rc 0 0 0 0" in sticks() else []  # noqa: E731
        assert tello.wait_for(lambda: len(centred()) >= 4)  # one motion rc may have been on its way
        assert set(centred()) == {b"rc 0 0 0 0"}
        with pytest.raises(LinkLost):
            tello.backend.takeoff()


def test_emergency_overtakes_a_command_waiting_for_its_reply(tello: TelloHarness) -> None:
    """The race as reproduced: emergency's caller held right after its sends, so its "ok" reaches a
    waiting takeoff before anything else could happen. The latch is set before the sends: the
    takeoff sees it, whatever the scheduling, and raises."""
    tello.backend.connect()
    tello.fake.unanswered.add("takeoff")
    outcome: list[BaseException | None] = []

    def take_off() -> None:
        try:
            tello.backend.takeoff()
            outcome.append(None)
        except BaseException as exc:  # noqa: BLE001 - the test inspects it
            outcome.append(exc)

    pending = threading.Thread(target=take_off)
    real_sendto = tello.backend._sendto

    def sendto_then_hold(sock, data, what):  # type: ignore[no-untyped-def]
        real_sendto(sock, data, what)
        if data == b"emergency":
            pending.join(timeout=5.0)  # the waiting takeoff gets every chance to take the "ok"

    tello.backend._sendto = sendto_then_hold  # type: ignore[method-assign]
    pending.start()
    assert tello.wait_for(lambda: b"takeoff" in tello.fake.commands())  # it waits for its reply now
    tello.backend.emergency()
    pending.join()
    assert len(outcome) == 1 and isinstance(outcome[0], CommandInterrupted)
    repeats = tello.config.emergency_repeats
    assert tello.wait_for(lambda: tello.fake.commands().count(b"emergency") == repeats)
    assert tello.fake.commands().count(b"takeoff") == 1


def test_a_late_ok_after_a_timeout_never_completes_a_landing_in_the_air() -> None:
    """The race as reproduced: a keep-alive answered after its timeout, its "ok" arriving while land
    waits. The late reply is recognised and dropped, and land is done only when the state says the
    drone is down, not while it is still descending."""
    with TelloHarness(keepalive_s=0.3, motion_timeout_s=3.0) as tello:
        tello.backend.connect()
        tello.backend.takeoff()
        tello.fake.land_s = 0.6  # land now takes time and is answered when done, as a Tello's
        tello.fake.late["command"] = 2 * tello.config.command_timeout_s  # answered after its timeout
        sent = len(tello.fake.commands())
        assert tello.wait_for(lambda: b"command" in tello.fake.commands()[sent:])  # the keep-alive went
        tello.backend.land()
        assert not tello.fake.flying and tello.fake.snapshot().height_m == 0.0
        assert tello.backend.drops().get("late_reply") == 1
        assert tello.fake.commands().count(b"land") == 1


def repeats_dropped(tello: TelloHarness) -> int:
    drops = tello.backend.drops()  # before the waiter read the first, or after its window closed
    return drops.get("duplicate_reply", 0) + drops.get("unsolicited_reply", 0)


@pytest.mark.parametrize("twice", ["streamon", "takeoff"])
def test_a_repeated_reply_is_dropped_and_counted_never_taken_for_the_next_command(tello, twice) -> None:  # type: ignore[no-untyped-def]
    tello.fake.twice.add(twice)
    tello.backend.connect()
    tello.backend.takeoff()
    assert tello.wait_for(lambda: repeats_dropped(tello) == 1)
    tello.fake.unanswered.add("sn?")  # a repeat taken for its answer would come back as "ok"
    with pytest.raises(CommandTimeout):
        tello.backend.query("sn?")
    assert repeats_dropped(tello) == 1


def test_takeoff_waits_for_the_state_not_the_ok(tello: TelloHarness) -> None:
    """An "ok" with a state that still shows the drone on the ground is not a takeoff."""
    tello.backend.connect()
    tello.fake.unanswered.add("takeoff")

    def stray_ok() -> None:  # an "ok" inside the takeoff's window, but the drone never rose
        if tello.wait_for(lambda: b"takeoff" in tello.fake.commands()):
            tello.fake.send_raw_reply(b"ok")

    threading.Thread(target=stray_ok).start()
    with pytest.raises(CommandTimeout, match="not confirmed by the state"):
        tello.backend.takeoff()
    assert not tello.backend.telemetry().in_air


def test_commands_keep_their_distance_from_rc_and_are_all_heard() -> None:
    """The rc stream pauses so that every command follows the last datagram by command_gap_s; the
    fake does not hear a command closer than that, so none may have gone unheard."""
    with TelloHarness(keepalive_s=0.2) as tello:
        tello.backend.connect()
        tello.backend.takeoff()
        tello.backend.send(Setpoint(forward=0.3))
        sent = len(tello.fake.commands())
        assert tello.wait_for(lambda: tello.fake.commands()[sent:].count(b"command") >= 3)
        tello.backend.land()
        assert tello.fake.not_heard == []
        assert not tello.fake.flying and tello.fake.commands().count(b"land") == 1


def test_the_fake_does_not_hear_a_command_too_close_after_rc(tello: TelloHarness) -> None:
    """The fake's own rule, which the test above relies on: measured on the kernel's arrival times."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as client:
        client.bind((LOOPBACK, 0))
        client.settimeout(2.0)
        fake = (LOOPBACK, tello.fake.port)
        client.sendto(b"command", fake)
        assert client.recv(64) == b"ok"
        client.sendto(b"rc 0 0 0 0", fake)
        client.sendto(b"takeoff", fake)  # microseconds after the rc
        assert tello.wait_for(lambda: len(tello.fake.not_heard) == 1)
        assert tello.fake.not_heard[0][1] == b"takeoff" and not tello.fake.flying


def test_read_commands_return_their_value(tello: TelloHarness) -> None:
    tello.backend.connect()
    assert tello.backend.query("sn?") == tello.fake.serial


def test_state_from_another_address_is_ignored(tello: TelloHarness) -> None:
    tello.backend.connect()
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as stranger:
        stranger.bind(("127.0.0.2", 0))
        stranger.sendto(b"bat:1;h:500;tof:510;", (LOOPBACK, tello.backend.state_port))
        assert tello.wait_for(lambda: tello.backend.drops().get("foreign_datagram") == 1)
    assert tello.backend.telemetry().battery_pct == tello.fake.battery_pct


@pytest.mark.parametrize(
    "bad",
    [dict(command_port=0), dict(state_port=70000), dict(link_timeout_s=0.0), dict(rc_rate_hz=-1.0),
     dict(retries=-1), dict(emergency_repeats=0), dict(full_scale_yaw_dps=0.0)],
)  # fmt: skip
def test_bad_config_is_refused_up_front(bad: dict) -> None:
    with pytest.raises(ValueError):
        TelloBackend(TelloConfig(**bad))


def test_defaults_point_at_a_real_tello() -> None:
    config = TelloConfig()
    assert (config.host, config.command_port, config.state_port) == ("192.168.10.1", 8889, 8890)
    assert config.rc_rate_hz >= 20 and config.keepalive_s < 15 and config.link_timeout_s == 1.0
