"""Faults of a MAVLink vehicle (the fake PX4 / ArduPilot on loopback) under the whole app following
a scripted user: the vehicle falls silent, reboots, refuses our mode, or a pilot takes it over."""

from __future__ import annotations

import time

import pytest
from pymavlink.dialects.v20 import ardupilotmega as mav

from app_support import SpyBackend
from bridges.mavlink_protocol import Autopilot
from fakes.fake_vehicle import custom_mode_of
from fakes.harnesses import MavlinkHarness
from fault_support import (SCHEDULING_SLACK_S, Injection, ScriptedCamera, ScriptedPerson, fault_config, fly, moving_for,
                           sends)
from pose2drone.flightlog.reader import read_log
from pose2drone.config import MavlinkConfig

CONFIG = fault_config()
# The harness's 0.3 s suits the bridge tests; a whole app on a loaded machine needs the slack of
# a real link, or a scheduling hiccup reads as a lost vehicle.
LINK_TIMEOUT_S = 1.0
# How long a stop waits for a lost link before leaving the vehicle to its own failsafe, as
# docs/safety.md states it (the test's own figure: it must not follow the code's constant).
LINK_WAIT_S = 5.0
# The fake's heartbeat period for a reboot: at 10 Hz the measured rate puts the link bound at its
# floor, LINK_TIMEOUT_S, so the silence before it is judged in 1 s of real time.
# How much later than docs/safety.md's figure a wall-clock wait may end before it reads as a hang.
HANG_GUARD_S = 1.0
HEARTBEAT_S = 0.1
# PX4's and ArduPilot's own rate, for the pilot taking over: the switch shows in the next one.
REAL_HEARTBEAT_S = 1.0
STREAM_S = 1.0 / MavlinkHarness.rate_hz
# A mode a pilot switches to with the RC: PX4's position control, ArduPilot's LOITER.
PILOT_MODE = {Autopilot.PX4: "POSCTL", Autopilot.ARDUPILOT: "LOITER"}
# What a freshly booted autopilot reports: PX4 AUTO_LOITER, ArduPilot STABILIZE.
BOOT_MODE = {Autopilot.PX4: "AUTO_LOITER", Autopilot.ARDUPILOT: "STABILIZE"}
AUTOPILOTS = [Autopilot.PX4, Autopilot.ARDUPILOT]


def setpoints_after(harness: MavlinkHarness, t: float) -> list[tuple[float, object]]:
    return [(r.t, r.msg) for r in harness.fake.messages("SET_POSITION_TARGET_LOCAL_NED") if r.t > t]


def commands_after(harness: MavlinkHarness, t: float) -> list[int]:
    """The COMMAND_LONG ids the vehicle got from us after t (mode changes, arming, ...)."""
    return [r.msg.command for r in harness.fake.messages("COMMAND_LONG") if r.t > t]  # type: ignore[attr-defined]


def is_zero(msg: object) -> bool:
    return msg.vx == msg.vy == msg.vz == msg.yaw_rate == 0.0  # type: ignore[attr-defined]


def under_control(harness: MavlinkHarness, spy: SpyBackend):
    """Ready once the vehicle has flown our setpoints for a while, in our mode (OFFBOARD / GUIDED)."""
    moving = moving_for(spy, 0.5)
    return lambda: moving() and harness.fake.mode in ("OFFBOARD", "GUIDED") and any(harness.fake.velocity_ned)


def follow(harness: MavlinkHarness, spy: SpyBackend, tmp_path, faults: tuple[Injection, ...] = (),
           duration_s: float = 20.0):
    return fly(tmp_path, CONFIG, spy, ScriptedCamera(), ScriptedPerson(), duration_s=duration_s,
               backend=harness.name, faults=faults)


def fault_texts(result) -> list[str]:
    return [e["text"] for e in read_log(result.log_path).events if e["kind"] == "fault"]


@pytest.mark.parametrize("autopilot", AUTOPILOTS, ids=lambda a: a.value)
def test_a_silent_vehicle_is_lost_at_the_documented_bound_then_held_and_left_to_its_failsafe(
        tmp_path, autopilot, record_property):  # fmt: skip
    # The real 1 Hz heartbeat and the shipped link settings: docs/safety.md's 3.5 s bound.
    defaults = MavlinkConfig()
    with MavlinkHarness(autopilot, link_timeout_s=defaults.link_timeout_s,
                        link_missed_heartbeats=defaults.link_missed_heartbeats) as harness:  # fmt: skip
        spy = SpyBackend(harness.backend)
        silence = Injection(under_control(harness, spy), lambda: setattr(harness.fake, "silent", True))
        result = follow(harness, spy, tmp_path, (silence,))

        assert silence.t is not None
        last_beat = harness.fake.heartbeats_sent[-1]
        assert last_beat <= silence.t
        assert result.code == 1 and "was lost" in result.reason
        holds = spy.named("hold")
        assert holds
        record_property("time_to_safe_s", round(holds[0][0] - last_beat, 3))
        # Judged by what the app read, not by wall-clock slack: the bound itself, 3.5 periods of the
        # rate the bridge measures (3.5 s at 1 Hz), is pinned on a steered clock in
        # test_mavlink_link_loss.py; under load the measured period wanders by milliseconds, so here
        # the link is never lost before three beats were missed, and the tick that reads it lost
        # holds, before the next tick.
        reads = [(t, telemetry) for t, _, telemetry in spy.named("telemetry") if t > last_beat]
        seen = next(i for i, (_, telemetry) in enumerate(reads) if not telemetry.link_alive)  # type: ignore[attr-defined]
        seen_t = reads[seen][0]
        assert seen_t - last_beat >= defaults.link_missed_heartbeats * REAL_HEARTBEAT_S
        assert seen_t <= holds[0][0] < (reads[seen + 1][0] if seen + 1 < len(reads) else float("inf"))
        assert all(setpoint.is_zero for _, setpoint in sends(spy, seen_t))
        # On the wire: at most the one setpoint the stream had taken before the hold, then zeros.
        wire = setpoints_after(harness, holds[0][0])
        assert sum(not is_zero(m) for _, m in wire) <= 1 and wire and is_zero(wire[-1][1])
        # The link never came back: no land into the void; the app exits and the vehicle's failsafe has it.
        assert not spy.named("land") and commands_after(harness, silence.t) == []
        assert any("left to the vehicle's own failsafe" in text for text in fault_texts(result))
        to_exit = spy.named("close")[0][0] - holds[0][0]
        stated_s = CONFIG.app.fault_hold_s + LINK_WAIT_S
        assert stated_s <= to_exit <= stated_s + HANG_GUARD_S  # never sooner; later only by a starved tick
        record_property("time_to_exit_s", round(spy.named("close")[0][0] - last_beat, 3))


def reboot(harness: MavlinkHarness, autopilot: Autopilot, silent_s: float) -> None:
    """Heartbeats stop; the autopilot comes back on the ground, disarmed, in its boot mode."""
    fake = harness.fake
    fake.silent = True
    time.sleep(silent_s)
    with fake._lock:
        fake.armed, fake.down_m, fake.target_down_m = False, 0.0, None
        fake.velocity_ned = (0.0, 0.0, 0.0, 0.0)
        fake.custom_mode = custom_mode_of(autopilot.value, BOOT_MODE[autopilot])
    fake.silent = False


@pytest.mark.parametrize("autopilot", AUTOPILOTS, ids=lambda a: a.value)
def test_a_rebooted_vehicle_is_neither_rearmed_nor_commanded(tmp_path, autopilot, record_property):
    with MavlinkHarness(autopilot, heartbeat_hz=1 / HEARTBEAT_S, link_timeout_s=LINK_TIMEOUT_S) as harness:
        spy = SpyBackend(harness.backend)
        silent_s = 2 * LINK_TIMEOUT_S  # well past the bound: a heartbeat read late cannot bridge the gap
        rebooting = Injection(under_control(harness, spy), lambda: reboot(harness, autopilot, silent_s))
        result = follow(harness, spy, tmp_path, (rebooting,))

        assert rebooting.t is not None
        back_t = rebooting.t + silent_s
        assert result.code == 1 and "was lost" in result.reason
        assert commands_after(harness, back_t) == []  # no arming, no mode change, no land
        late = setpoints_after(harness, back_t + HEARTBEAT_S + STREAM_S + SCHEDULING_SLACK_S)
        assert late == []
        assert not harness.fake.armed and harness.fake.height_m == 0.0
        assert not spy.named("land")
        stopped = max((t for t, _ in setpoints_after(harness, back_t)), default=back_t) - back_t
        record_property("time_to_safe_s", round(stopped, 3))


@pytest.mark.parametrize("autopilot", AUTOPILOTS, ids=lambda a: a.value)
def test_a_refused_mode_is_a_warning_and_no_motion(tmp_path, autopilot):
    """PX4 refusing OFFBOARD (it has taken off and loiters on its own), ArduPilot refusing GUIDED
    (nothing happens): a warning, never a motion setpoint; the app lands PX4 at its stop."""
    refused = "OFFBOARD" if autopilot is Autopilot.PX4 else "GUIDED"
    with MavlinkHarness(autopilot, link_timeout_s=LINK_TIMEOUT_S) as harness:
        harness.fake.deny_modes.add(refused)
        spy = SpyBackend(harness.backend)
        result = follow(harness, spy, tmp_path, duration_s=2.0)

        assert result.code == 0
        events = read_log(result.log_path).events
        assert any(e["kind"] == "warning" and "takeoff failed" in e["text"] and "denied" in e["text"]
                   for e in events)
        assert all(is_zero(m) for _, m in setpoints_after(harness, 0.0))
        assert not harness.fake.armed and harness.fake.height_m == 0.0
        if autopilot is Autopilot.ARDUPILOT:
            arms = [c for c in commands_after(harness, 0.0) if c == mav.MAV_CMD_COMPONENT_ARM_DISARM]
            assert arms == []  # never armed
            assert setpoints_after(harness, 0.0) == []


@pytest.mark.parametrize("autopilot", AUTOPILOTS, ids=lambda a: a.value)
def test_a_pilot_taking_over_gets_no_more_commands_from_us(tmp_path, autopilot, record_property):
    name = PILOT_MODE[autopilot]
    with MavlinkHarness(autopilot, link_timeout_s=LINK_TIMEOUT_S) as harness:  # heartbeats at the real 1 Hz
        spy = SpyBackend(harness.backend)
        pilot = Injection(under_control(harness, spy), lambda: harness.fake.switch_mode(name))
        result = follow(harness, spy, tmp_path, (pilot,))

        assert pilot.t is not None
        assert result.code == 1 and "taken over" in result.reason and name in result.reason
        last = max((t for t, _ in setpoints_after(harness, pilot.t)), default=pilot.t) - pilot.t
        record_property("time_to_safe_s", round(last, 3))
        assert last <= REAL_HEARTBEAT_S + STREAM_S + SCHEDULING_SLACK_S
        assert commands_after(harness, pilot.t) == []  # no land, no mode change of ours
        assert not spy.named("land") and not spy.named("hold")
        assert harness.fake.mode == name and harness.fake.armed
        assert any("taken over" in text for text in fault_texts(result))
        to_exit = spy.named("close")[0][0] - pilot.t
        record_property("time_to_exit_s", round(to_exit, 3))
        assert to_exit <= REAL_HEARTBEAT_S + STREAM_S + SCHEDULING_SLACK_S + 0.1
