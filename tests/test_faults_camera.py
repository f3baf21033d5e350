"""Faults of the camera and of perception, through the whole app on the simulated drone: a camera
that hangs or is unplugged, frames that arrive 2 s late, perception slowed to 3 FPS."""

from __future__ import annotations

import dataclasses

import pytest

from app_support import SpyBackend
from fault_support import (
    SCHEDULING_SLACK_S,
    Injection,
    ScriptedCamera,
    ScriptedPerson,
    fault_config,
    fly,
    make_flight,
    moving_for,
    run,
    sends,
    zero_from,
)
from pose2drone.flightlog.reader import read_log
from pose2drone.flightlog.summary import format_summary, summarize
from pose2drone.control.modes import Mode
from pose2drone.sim.drone import FlightPhase
from pose2drone.sim.wall_clock import WallClockSim

CONFIG = fault_config()
TICK_S = 1.0 / CONFIG.app.control_hz


def test_a_hung_camera_hovers_within_the_perception_timeout(tmp_path, record_property):
    spy, camera = SpyBackend(WallClockSim(CONFIG)), ScriptedCamera()
    stall = Injection(moving_for(spy, 0.5), camera.stall)
    result = fly(tmp_path, CONFIG, spy, camera, ScriptedPerson(), duration_s=3.0, faults=(stall,))

    assert stall.t is not None
    last_capture = camera.delivered[-1]
    hover_t = zero_from(spy, stall.t - 1.0)
    assert hover_t is not None
    assert any(not s.is_zero for t, s in sends(spy) if t > last_capture)  # it flew on the last fresh result
    time_to_hover = hover_t - last_capture
    record_property("time_to_safe_s", round(time_to_hover, 3))
    timeout = CONFIG.safety.perception_timeout_s
    assert timeout - TICK_S <= time_to_hover <= timeout + TICK_S + SCHEDULING_SLACK_S
    # One warning for the one hover, in /log and in the summary (each hover was once logged twice).
    log = read_log(result.log_path)
    warnings = [e["text"] for e in log.events if e["kind"] == "warning"]
    assert [w for w in warnings if "no fresh perception" in w] == ["safety: no fresh perception: hovering"]
    summary = format_summary(summarize(log)).splitlines()
    assert len([line for line in summary if "no fresh perception" in line]) == 1
    assert result.code == 0  # the flight ran to its end, hovering; then it landed
    assert spy.inner.sim.drone.phase is FlightPhase.GROUNDED


def test_an_unplugged_camera_holds_then_lands_and_exits_non_zero(tmp_path, record_property):
    spy, camera = SpyBackend(WallClockSim(CONFIG)), ScriptedCamera()
    unplug = Injection(moving_for(spy, 0.5), lambda: camera.fail("USB camera unplugged"))
    result = fly(tmp_path, CONFIG, spy, camera, ScriptedPerson(), duration_s=10.0, faults=(unplug,))

    assert result.code == 1 and "camera stopped" in result.reason and "unplugged" in result.reason
    holds, lands = spy.named("hold"), spy.named("land")
    assert holds and lands
    to_hold, to_land = holds[0][0] - unplug.t, lands[0][0] - unplug.t
    record_property("time_to_safe_s", round(to_hold, 3))
    record_property("time_to_land_s", round(to_land, 3))
    assert to_hold <= 2 * TICK_S + SCHEDULING_SLACK_S
    assert lands[0][0] - holds[0][0] == pytest.approx(CONFIG.app.fault_hold_s, abs=SCHEDULING_SLACK_S)
    assert all(s.is_zero for _, s in sends(spy, holds[0][0]))
    assert spy.inner.sim.drone.phase is FlightPhase.GROUNDED
    assert any(e["kind"] == "fault" and "camera stopped" in e["text"] for e in read_log(result.log_path).events)


def test_a_camera_two_seconds_late_is_no_camera_to_take_off_with(tmp_path):
    config = dataclasses.replace(CONFIG, app=dataclasses.replace(CONFIG.app, takeoff_wait_s=0.5))
    spy = SpyBackend(WallClockSim(config))
    result = fly(tmp_path, config, spy, ScriptedCamera(lag_s=2.0), ScriptedPerson(), duration_s=1.5)
    assert result.code == 0 and spy.named("takeoff") == []
    refusals = [e["text"] for e in read_log(result.log_path).events if e["kind"] == "refusal"]
    assert refusals and refusals[0].startswith("takeoff refused: the newest camera frame is 2.0 s old")


def test_on_fault_hold_hovers_on_past_the_fault_hold_until_the_operator_lands(tmp_path):
    """app.on_fault = "hold": the same unplugged camera, but no land of the app's own; the vehicle
    hovers until the operator presses L, however long that takes."""
    config = dataclasses.replace(CONFIG, app=dataclasses.replace(CONFIG.app, on_fault="hold"))
    spy, camera = SpyBackend(WallClockSim(config)), ScriptedCamera()
    flight = make_flight(tmp_path, config, spy, camera, ScriptedPerson(), duration_s=30.0)
    unplug = Injection(moving_for(spy, 0.5), lambda: camera.fail("USB camera unplugged"))
    waited_s = 2 * config.app.fault_hold_s  # "land" would have landed after fault_hold_s

    def hovered_long_enough() -> bool:
        holds = spy.named("hold")
        return unplug.t is not None and bool(holds) and holds[-1][0] - holds[0][0] >= waited_s

    operator = Injection(hovered_long_enough, lambda: flight.press("l"))
    result = run(flight, (unplug, operator))

    assert unplug.t is not None and operator.t is not None
    assert result.code == 1 and "camera stopped" in result.reason
    lands = spy.named("land")
    assert len(lands) == 1 and lands[0][0] >= operator.t  # the operator's land, nothing before it
    assert all(s.is_zero for _, s in sends(spy, unplug.t + 2 * TICK_S + SCHEDULING_SLACK_S))
    # run() returns once the land is under way (it does not wait for the touchdown here).
    assert spy.inner.sim.drone.phase in (FlightPhase.LANDING, FlightPhase.GROUNDED)


@pytest.mark.parametrize("lag_s", [0.0, 2.0])
def test_frames_two_seconds_late_are_never_acted_on(tmp_path, lag_s, record_property):
    """On time (the control), the user's Up starts its maneuver and the follower moves; 2 s late,
    neither the gesture nor the user's position moves the vehicle. (The takeoff's own frame-age
    check is widened here so that the late camera is judged in the air.)"""
    config = dataclasses.replace(CONFIG, safety=dataclasses.replace(CONFIG.safety, takeoff_frame_max_age_s=5.0))
    spy = SpyBackend(WallClockSim(config))
    result = fly(tmp_path, config, spy, ScriptedCamera(lag_s=lag_s), ScriptedPerson(gesture="Up"),
                 duration_s=2.0, mode=Mode.FOLLOW_GESTURE)

    assert result.code == 0
    ticks = read_log(result.log_path).ticks
    started = [tick["started"] for tick in ticks if tick["started"]]
    moved = any(not s.is_zero for _, s in sends(spy))
    if lag_s == 0.0:
        assert started == ["Up"] and moved
        return
    assert started == [] and not moved
    assert all(tick["maneuver"] is None for tick in ticks)
    flying = [tick for tick in ticks if tick["telemetry"]["in_air"]]
    assert flying and all(tick["action"] == "hover" for tick in flying)
    record_property("time_to_safe_s", 0.0)  # hovering from the first tick in the air


@pytest.mark.parametrize("perception_fps", [20.0, 3.0])
def test_slow_perception_never_moves_on_a_stale_result(tmp_path, perception_fps, record_property):
    """Every motion sent comes from a result younger than the perception timeout; at 3 FPS every
    result is older than that when it arrives, so the vehicle hovers (the design's choice: slow
    perception is no perception)."""
    spy = SpyBackend(WallClockSim(CONFIG))
    result = fly(tmp_path, CONFIG, spy, ScriptedCamera(), ScriptedPerson(work_s=1.0 / perception_fps),
                 duration_s=2.5)

    assert result.code == 0
    ticks = [tick for tick in read_log(result.log_path).ticks if tick["telemetry"]["in_air"] and not tick["stopping"]]
    moving = [tick for tick in ticks if any(tick["sent"][axis] for axis in ("forward", "right", "up", "yaw_rate_dps"))]
    ages = [tick["t"] - tick["observation"]["t"] for tick in moving]
    assert all(age <= CONFIG.safety.perception_timeout_s for age in ages)
    if perception_fps == 20.0:
        assert len(moving) > 0.5 * len(ticks)  # the control: fresh enough results fly
        return
    assert ticks and not moving
    assert all(tick["reason"] == "no fresh perception: hovering" for tick in ticks)
    record_property("time_to_safe_s", 0.0)
