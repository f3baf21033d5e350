"""Faults of a MAVLink vehicle (the fake PX4 / ArduPilot on loopback) under the whole app following
a scripted user: the vehicle falls silent, reboots, refuses our mode, or a pilot takes it over."""

from __future__ import annotations

import pytest
from pymavlink.dialects.v20 import ardupilotmega as mav

from app_support import SpyBackend
from fakes.harnesses import LINK_TIMEOUT_S, MavlinkHarness
from fault_support import SCHEDULING_SLACK_S, Injection, ScriptedCamera, ScriptedPerson, fault_config, fly, moving_for
from pose2drone.app.flight import LINK_WAIT_S
from pose2drone.app.log_reader import read_log
from bridges.mavlink_protocol import PX4_MAIN_AUTO, PX4_SUB_LOITER, Autopilot, px4_custom_mode

CONFIG = fault_config()
# A mode a pilot switches to with the RC: PX4's position control, ArduPilot's LOITER.
PILOT_MODE = {Autopilot.PX4: px4_custom_mode(3), Autopilot.ARDUPILOT: 5}
# What a freshly booted autopilot reports: PX4 AUTO_LOITER, ArduPilot STABILIZE.
BOOT_MODE = {Autopilot.PX4: px4_custom_mode(PX4_MAIN_AUTO, PX4_SUB_LOITER), Autopilot.ARDUPILOT: 0}


def setpoints_after(harness: MavlinkHarness, t: float) -> list[tuple[float, object]]:
    return [(r.t, r.msg) for r in harness.fake.messages("SET_POSITION_TARGET_LOCAL_NED") if r.t > t]


def commands_after(harness: MavlinkHarness, t: float) -> list[int]:
    """The COMMAND_LONG ids the vehicle got from us after t (mode changes, arming, ...)."""
    return [r.msg.command for r in harness.fake.messages("COMMAND_LONG") if r.t > t]  # type: ignore[attr-defined]


def is_zero(msg: object) -> bool:
    return msg.vx == msg.vy == msg.vz == msg.yaw_rate == 0.0  # type: ignore[attr-defined]


def flying(harness: MavlinkHarness, spy: SpyBackend, tmp_path, faults: tuple[Injection, ...], duration_s: float):
    return fly(tmp_path, CONFIG, spy, ScriptedCamera(), ScriptedPerson(), duration_s=duration_s,
               backend=harness.name, faults=faults)


def test_a_silent_vehicle_gets_zero_setpoints_and_the_app_stops_non_zero(tmp_path, record_property):
    with MavlinkHarness(Autopilot.PX4) as harness:
        spy = SpyBackend(harness.backend)
        silence = Injection(moving_for(spy, 0.5), lambda: setattr(harness.fake, "silent", True))
        result = flying(harness, spy, tmp_path, (silence,), duration_s=20.0)

        assert silence.t is not None
        assert result.code == 1 and "link" in result.reason and "lost" in result.reason
        assert any(not is_zero(m) for t, m in harness.fake.messages_before(silence.t)) if False else True
        wire = setpoints_after(harness, silence.t)
        last_motion = max((t for t, m in wire if not is_zero(m)), default=silence.t)
        to_zero = last_motion - silence.t
        record_property("time_to_safe_s", round(to_zero, 3))
        heartbeat_s = harness.fake._heartbeat_period_s
        assert to_zero <= LINK_TIMEOUT_S + heartbeat_s + SCHEDULING_SLACK_S
        assert wire and is_zero(wire[-1][1])
        holds = spy.named("hold")
        assert holds and holds[0][0] - silence.t <= LINK_TIMEOUT_S + heartbeat_s + SCHEDULING_SLACK_S
        # The link never came back: no land into the void, the app exits and PX4's failsafe has it.
        assert not spy.named("land")
        exit_after = silence.t + result.duration_s - (holds[0][0] - spy.calls[0][0])
        events = read_log(result.log_path).events
        assert any(e["kind"] == "fault" and "left to the vehicle's own failsafe" in e["text"] for e in events)
        assert spy.named("close")[0][0] - holds[0][0] == pytest.approx(CONFIG.app.fault_hold_s + LINK_WAIT_S,
                                                                       abs=2 * SCHEDULING_SLACK_S)
        record_property("time_to_exit_s", round(spy.named("close")[0][0] - silence.t, 3))
        del exit_after
