"""Faults of the Tello link (the fake Tello on loopback) under the whole app following a scripted
user: 30% datagram loss, a 2 s blackout, and a takeoff answered `error`."""

from __future__ import annotations

import time

import numpy as np

from app_support import SpyBackend
from fakes.harnesses import TelloHarness
from fault_support import SCHEDULING_SLACK_S, Injection, ScriptedCamera, ScriptedPerson, fault_config, fly
from pose2drone.flightlog.reader import read_log

CONFIG = fault_config()
# The bridge's default: ten state datagrams in a row must be lost before the link counts as lost.
LINK_TIMEOUT_S = 1.0
LOSS = 0.3


def rc_after(harness: TelloHarness, t: float) -> list[tuple[float, bytes]]:
    received = list(harness.fake.received)  # a copy: the fake appends as it runs
    return [(when, data) for when, data in received if data.startswith(b"rc ") and when > t]


def follow(harness: TelloHarness, tmp_path, duration_s: float, faults: tuple[Injection, ...] = ()):
    spy = SpyBackend(harness.backend)
    result = fly(tmp_path, CONFIG, spy, ScriptedCamera(), ScriptedPerson(), duration_s=duration_s,
                 backend="tello", faults=faults)
    return spy, result


def test_the_rc_stream_survives_30_percent_loss(tmp_path, record_property):
    with TelloHarness(drop_rate=LOSS, link_timeout_s=LINK_TIMEOUT_S) as harness:
        spy, result = follow(harness, tmp_path, duration_s=3.0)

        assert result.code == 0 and "duration" in result.reason  # no link fault in all that loss
        takeoff_t = spy.named("takeoff")[0][0]
        rc = rc_after(harness, takeoff_t)
        moving = [t for t, data in rc if data != b"rc 0 0 0 0"]
        # The stream while it flew, its hovers included: a loaded machine's stale frame makes the
        # supervisor hover (rc 0 0 0 0), and the stream must carry that through the loss as well.
        rc_times = np.array([t for t, _ in rc if moving[0] <= t <= moving[-1]])
        assert len(rc_times) >= 0.5 * harness.rate_hz * 2.0  # most of 20 Hz got through
        worst_gap = float(np.diff(rc_times).max())
        record_property("worst_rc_gap_s", round(worst_gap, 3))
        assert worst_gap <= 0.5
        assert abs(harness.fake.snapshot().yaw_deg) > 5.0  # it followed the user
        assert not harness.fake.flying  # landed at the end, through the loss


def flying_on_sticks_for(harness: TelloHarness, seconds: float):
    """Ready once the fake flies and has had rc sticks for `seconds` (waits for the first one)."""
    def ready() -> bool:
        rc_times = harness.fake.rc_times()
        return harness.fake.flying and bool(rc_times) and time.monotonic() - rc_times[0] > seconds
    return ready


def blackout(harness: TelloHarness, seconds: float) -> None:
    harness.fake.drop_rate = 1.0
    time.sleep(seconds)
    harness.fake.drop_rate = LOSS


def test_a_2_s_blackout_stops_the_flight_and_lands_once_the_link_is_back(tmp_path, record_property):
    with TelloHarness(drop_rate=LOSS, link_timeout_s=LINK_TIMEOUT_S) as harness:
        blackout_s = 2.0
        cut = Injection(flying_on_sticks_for(harness, 0.5), lambda: blackout(harness, blackout_s))
        spy, result = follow(harness, tmp_path, duration_s=20.0, faults=(cut,))

        assert cut.t is not None
        assert result.code == 1 and "was lost" in result.reason
        holds = spy.named("hold")
        # The link is lost LINK_TIMEOUT_S after the last state that got through, not after the cut
        # (under 30% loss the last one may have come well before it).
        heard_t = max(t for t in harness.fake.states_sent if t <= cut.t)
        to_hold = holds[0][0] - heard_t
        record_property("time_to_safe_s", round(holds[0][0] - cut.t, 3))
        assert to_hold >= LINK_TIMEOUT_S
        assert to_hold <= LINK_TIMEOUT_S + 1.0 / CONFIG.app.control_hz + SCHEDULING_SLACK_S
        back_t = cut.t + blackout_s
        assert all(data == b"rc 0 0 0 0" for _, data in rc_after(harness, back_t))  # only centred sticks after
        assert spy.named("land") and not harness.fake.flying
        landed_after = spy.named("land")[0][0] - back_t
        record_property("time_to_land_after_link_s", round(landed_after, 3))
        assert landed_after <= CONFIG.app.fault_hold_s + SCHEDULING_SLACK_S
        assert any(e["kind"] == "fault" and "was lost" in e["text"] for e in read_log(result.log_path).events)


def test_a_takeoff_answered_error_is_a_warning_and_no_motion(tmp_path):
    with TelloHarness() as harness:
        harness.refuse_takeoff()
        spy, result = follow(harness, tmp_path, duration_s=1.5)

        assert result.code == 0 and "duration" in result.reason  # still running on the ground until stopped
        assert result.duration_s >= 1.5
        assert rc_after(harness, 0.0) == []  # no stick ever sent
        assert not harness.fake.flying and not spy.named("land")
        warnings = [e["text"] for e in read_log(result.log_path).events if e["kind"] == "warning"]
        assert any("takeoff failed" in w and "denied" in w and "error" in w for w in warnings)


def test_a_low_battery_lands_at_once(tmp_path, record_property):
    with TelloHarness() as harness:
        floor = CONFIG.safety.battery_floor_pct
        drained = Injection(flying_on_sticks_for(harness, 0.5),
                            lambda: setattr(harness.fake, "battery_pct", int(floor) - 1))
        spy, result = follow(harness, tmp_path, duration_s=2.5, faults=(drained,))

        assert drained.t is not None
        lands = spy.named("land")
        assert lands
        to_land = lands[0][0] - drained.t
        record_property("time_to_safe_s", round(to_land, 3))
        state_period_s = 0.1  # the fake's state stream
        assert to_land <= state_period_s + 2.0 / CONFIG.app.control_hz + SCHEDULING_SLACK_S
        assert not harness.fake.flying
        commands = [e for e in read_log(result.log_path).events if e["kind"] == "command" and e["text"] == "land"]
        assert commands and "battery" in commands[0]["data"]["reason"]
        assert result.code == 0  # a supervisor's landing, not a fault: the app stays up on the ground
