"""A pilot on the sticks gets the vehicle back at once, with heartbeats at the real 1 Hz: on
ArduPilot a stick off centre (RC_CHANNELS) or a mode switch away from GUIDED, on PX4 leaving
OFFBOARD; from then on the bridge sends no setpoint until the next takeoff."""

from __future__ import annotations

import time

import pytest
from fakes.harnesses import MavlinkHarness

from bridges.mavlink_protocol import Autopilot
from pose2drone.types import Setpoint

IN_FLIGHT = 1  # a setpoint already on its way when the bridge saw the pilot
HANG_GUARD_S = 10.0  # no timing rule rests on it: the times are recorded


def flying_with_motion(rig: MavlinkHarness) -> None:
    rig.backend.connect()
    rig.backend.takeoff()
    rig.backend.send(Setpoint(forward=0.5))
    assert rig.wait_for(lambda: any(rig.fake.velocity_ned))


def taken_over(rig: MavlinkHarness) -> str | None:
    return rig.backend.telemetry().taken_over


def assert_no_more_setpoints(rig: MavlinkHarness) -> None:
    seen = len(rig.wire_setpoints())
    rig.backend.send(Setpoint(forward=0.5))  # the app still asking
    time.sleep(5 / rig.rate_hz)  # five stream periods in which any would have gone
    assert len(rig.wire_setpoints()) <= seen + IN_FLIGHT


@pytest.mark.parametrize(("stick", "moved"), [("roll", dict(roll_us=1700)), ("pitch", dict(pitch_us=1380)),
                                              ("yaw", dict(yaw_us=1600))])  # fmt: skip
def test_ardupilot_a_stick_off_centre_is_a_pilot_taking_over(stick: str, moved: dict, record_property) -> None:  # type: ignore[no-untyped-def]
    with MavlinkHarness(Autopilot.ARDUPILOT) as rig:
        flying_with_motion(rig)
        moved_t = time.monotonic()
        rig.fake.move_sticks(**moved)
        assert rig.wait_for(lambda: taken_over(rig) is not None)
        record_property("time_to_taken_over_s", round(time.monotonic() - moved_t, 3))
        assert f"{stick} stick" in taken_over(rig) and "GUIDED" in taken_over(rig)
        assert_no_more_setpoints(rig)
        assert rig.fake.mode == "GUIDED" and rig.fake.armed  # we changed nothing: the pilot has it


def test_ardupilot_sticks_within_the_dead_zone_and_the_throttle_are_not_a_pilot() -> None:
    with MavlinkHarness(Autopilot.ARDUPILOT) as rig:
        flying_with_motion(rig)
        rig.fake.move_sticks(roll_us=1530, pitch_us=1470, throttle_us=1100, yaw_us=1520)  # hands resting
        rc_seen = lambda: rig.backend._link.status().sticks_us == (1530, 1470, 1100, 1520)  # noqa: E731
        assert rig.wait_for(rc_seen)
        seen = len(rig.wire_setpoints())
        assert rig.wait_for(lambda: len(rig.wire_setpoints()) >= seen + 5)  # still streaming
        assert taken_over(rig) is None


@pytest.mark.parametrize(("autopilot", "pilot_mode"), [(Autopilot.ARDUPILOT, "LOITER"), (Autopilot.PX4, "POSCTL")],
                         ids=["ardupilot", "px4"])  # fmt: skip
def test_a_mode_switch_away_from_ours_is_seen_from_the_1_hz_heartbeat(autopilot, pilot_mode, record_property) -> None:  # type: ignore[no-untyped-def]
    with MavlinkHarness(autopilot) as rig:
        flying_with_motion(rig)
        switched_t = time.monotonic()
        rig.fake.switch_mode(pilot_mode)
        assert rig.wait_for(lambda: taken_over(rig) is not None, HANG_GUARD_S)
        record_property("time_to_taken_over_s", round(time.monotonic() - switched_t, 3))  # within a heartbeat
        assert pilot_mode in taken_over(rig)
        assert_no_more_setpoints(rig)
        assert rig.fake.mode == pilot_mode


def test_px4_sticks_alone_change_nothing_while_it_stays_in_offboard() -> None:
    """PX4 itself decides whether sticks leave OFFBOARD (COM_RC_OVERRIDE); its mode is the signal."""
    with MavlinkHarness(Autopilot.PX4) as rig:
        flying_with_motion(rig)
        rig.fake.move_sticks(roll_us=1800)
        assert rig.wait_for(lambda: rig.backend._link.status().sticks_us[:1] == (1800,))
        seen = len(rig.wire_setpoints())
        assert rig.wait_for(lambda: len(rig.wire_setpoints()) >= seen + 5)
        assert taken_over(rig) is None
