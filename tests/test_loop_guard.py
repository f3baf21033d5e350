"""One loop, one guard: the app and the simulator fly the same Loop; the supervisor judges every
command through the whole loop on a fake clock; observations carry the frame's capture time; the
emergency key reaches the vehicle without waiting for a control tick."""

from __future__ import annotations

import dataclasses
import logging
import threading
from pathlib import Path

import numpy as np
import pytest

from app_support import SpyBackend
from bridges.base import CommandDenied
from fault_support import ScriptedPerson
from loop_support import WAIT_S, FakeClock, GatedFlight
from pose2drone.flightlog.reader import read_log
from pose2drone.runtime.command_runner import CommandRunner
from pose2drone.runtime.loop import Loop
from pose2drone.runtime.perception_pipeline import PerceptionPipeline
from pose2drone.config import Config
from pose2drone.control.commander import Commander, Phase
from pose2drone.control.modes import Key, Mode
from pose2drone.control.safety import Action
from pose2drone.perception.identity.templates import Templates
from pose2drone.sim.backend import SimBackend
from pose2drone.sim.closed_loop import ClosedLoop
from pose2drone.sim.drone import DroneState, SimDrone
from pose2drone.sim.metrics import circle_end, follow_figures, steady_mask, tally_gestures
from pose2drone.sim.observe import ObservationNoise
from pose2drone.sim.perception import RenderedPose
from pose2drone.sim.scenarios import ENGAGE_AT_S, SETTLE_S, demo_scenario
from pose2drone.sim.wall_clock import WallClockSim
from pose2drone.types import Frame, Telemetry


def refusals(log_path: Path) -> list[str]:
    return [e["text"] for e in read_log(log_path).events if e["kind"] == "refusal"]


def test_the_demo_flies_through_the_loop_class_the_app_flies(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    callers: list[tuple[str, threading.Thread]] = []  # (vehicle call, the thread it was made on)
    for cls in (SimBackend, WallClockSim):
        for name in ("takeoff", "land"):
            real = getattr(cls, name)
            monkeypatch.setattr(cls, name, lambda self, _real=real, _name=name: (
                callers.append((_name, threading.current_thread())), _real(self))[-1])
    app = GatedFlight(tmp_path, Config())  # `fly --backend sim`
    app.show_a_frame()
    app.press_and_tick("t")
    assert app.flight.runner.wait_idle(WAIT_S)
    app.finish()
    assert type(app.flight.loop.commander) is Commander and type(app.flight.runner) is CommandRunner
    assert app.flight.loop.runner is app.flight.runner
    assert [name for name, _ in callers] == ["takeoff", "land"] and {t for _, t in callers} == {app.flight.runner}  # T, Esc
    callers.clear()
    ticks: list[Loop] = []
    real_tick = Loop.tick

    def counted(self: Loop, *args: object) -> object:
        ticks.append(self)
        return real_tick(self, *args)  # type: ignore[arg-type]

    monkeypatch.setattr(Loop, "tick", counted)
    config = dataclasses.replace(Config(), sim=dataclasses.replace(Config().sim, perception_fps=15.0))
    closed_loop = ClosedLoop(config, demo_scenario(config.sim.seed))
    trace = closed_loop.run()
    assert type(closed_loop.loop) is type(app.flight.loop) is Loop
    # The same commander and runner thread as the app: the demo's takeoff and land went through them.
    assert type(closed_loop.loop.commander) is Commander and type(closed_loop.runner) is CommandRunner
    assert closed_loop.loop.runner is closed_loop.runner
    assert [name for name, _ in callers] == ["takeoff", "land"] and {t for _, t in callers} == {closed_loop.runner}
    assert len(ticks) == len(trace.samples) and set(ticks) == {closed_loop.loop}  # every tick, through it
    figures = follow_figures(trace, steady_mask(trace, ENGAGE_AT_S + SETTLE_S), config.follow.target_distance_cm)
    assert figures["distance_cm_steady_max_abs_error"] <= 15.0 and figures["centering_error_steady_frac"] <= 0.10
    circle = circle_end(trace)
    assert circle is not None and circle.angle_deg <= 15.0
    tally = tally_gestures(trace.cues, trace.executed)
    assert tally.executed == tally.scripted == 5 and tally.false_maneuvers == 0


def test_takeoff_is_refused_before_the_first_frame_on_a_low_battery_and_after_an_emergency(tmp_path: Path) -> None:
    app = GatedFlight(tmp_path, Config())
    app.press_and_tick("t")  # nothing seen yet
    app.show_a_frame()
    app.sim.sim.battery_pct = 5.0
    app.press_and_tick("t")
    app.sim.sim.battery_pct = 80.0
    app.press_and_tick("l")  # land always passes
    assert app.flight.runner.wait_idle(WAIT_S)
    app.press_and_tick("space")
    app.press_and_tick("t")
    result = app.finish()
    assert app.vehicle.named("takeoff") == []
    assert len(app.vehicle.named("land")) == 1  # L on the ground passes; Esc after the emergency only quits
    assert refusals(result.log_path) == [
        "takeoff refused: no camera frame yet",
        "takeoff refused: battery 5% under the floor of 15%: charge or swap it",
        "takeoff refused: the emergency stop is latched: restart pose2drone to fly again",
    ]


def test_a_fresh_frame_and_a_good_battery_take_off(tmp_path: Path) -> None:
    app = GatedFlight(tmp_path, Config())
    app.show_a_frame()
    app.press_and_tick("t")
    assert app.flight.runner.wait_idle(WAIT_S)
    result = app.finish()
    assert len(app.vehicle.named("takeoff")) == 1
    assert refusals(result.log_path) == []


def test_space_reaches_the_vehicle_without_waiting_for_a_tick_at_1_hz(tmp_path: Path) -> None:
    config = Config()
    config = dataclasses.replace(config, app=dataclasses.replace(config.app, control_hz=1.0))
    app = GatedFlight(tmp_path, config)
    ticks = app.gate.ticks
    assert app.vehicle.named("emergency") == []
    app.flight.press("space")  # from this thread, as the HUD's request thread does
    assert len(app.vehicle.named("emergency")) == 1
    assert app.gate.ticks == ticks  # no tick ran in between: the loop is parked in its 1 s sleep
    app.gate.step()
    assert app.flight.loop.commander.phase is Phase.EMERGENCY  # the tick took the phase, sent nothing again
    assert len(app.vehicle.named("emergency")) == 1
    app.finish()


def test_a_gesture_whose_frame_is_overwritten_before_a_tick_reads_it_is_still_flown_once(tmp_path: Path) -> None:
    # A slow frame (its face check) and a quick one after it: both land between two ticks.
    app = GatedFlight(tmp_path, Config(), mode=Mode.GESTURE)
    app.climb()
    app.perceive("Up")
    app.perceive(None)
    newest = app.flight.worker.newest()
    assert newest is not None and newest[1].gesture is None  # the newer frame, as perceived
    assert newest[1].observation.gesture is not None and newest[1].observation.gesture.name == "Up"
    app.gate.step()
    app.perceive(None)
    newest = app.flight.worker.newest()
    assert newest is not None and newest[1].observation.gesture is None  # read once, carried no further
    app.gate.step()
    log = read_log(app.finish().log_path)
    assert [e["text"] for e in log.events if e["kind"] == "maneuver"] == ["Up started"]
    assert [e["text"] for e in log.events if e["kind"] == "gesture"] == ["recognised Up"]


class RefusesToLand(WallClockSim):
    """Denies every land, as a vehicle does (PX4: MAV_RESULT_DENIED; Tello: "error")."""

    def land(self) -> None:
        raise CommandDenied("land", "error")


def test_a_land_the_vehicle_refuses_is_told_on_the_console_the_hud_and_the_log(
        tmp_path: Path, caplog: pytest.LogCaptureFixture) -> None:
    caplog.set_level(logging.WARNING, "pose2drone")
    app = GatedFlight(tmp_path, Config(), RefusesToLand)
    app.climb()
    app.press_and_tick("l")
    assert app.flight.runner.wait_idle(WAIT_S)
    app.gate.step()  # the runner's word reaches the commander
    told = "the vehicle did not land (CommandDenied: land denied by the vehicle: error), 1 time"
    assert app.flight.loop.commander.phase is Phase.LANDING  # it hovers and asks again
    assert any(told in r.getMessage() for r in caplog.records)
    assert any(told in w["text"] for w in app.flight._warnings.as_json())
    app.press_and_tick("space")  # the vehicle stays up: the operator stops the motors
    result = app.finish()
    assert any(told in e["text"] for e in read_log(result.log_path).events if e["kind"] == "warning")


class LinkDown(SimBackend):
    def telemetry(self) -> Telemetry:
        return dataclasses.replace(super().telemetry(), link_alive=False)


def test_takeoff_without_a_link_is_refused_and_land_still_passes() -> None:
    config = Config()
    vehicle = SpyBackend(LinkDown(SimDrone(config.sim)))
    vehicle.connect()
    runner = CommandRunner(vehicle)  # type: ignore[arg-type]
    loop = Loop(config, vehicle, runner)  # type: ignore[arg-type]
    runner.start()
    frame_t = 1.0
    out, _ = loop.tick(1.02, ScriptedPerson()(Frame(np.zeros((48, 64, 3), np.uint8), frame_t, 1), None).observation,
                       [Key.TAKEOFF])
    assert out.command is None and out.refused == "takeoff refused: no link to the vehicle"
    loop.tick(1.04, None, [Key.LAND])
    assert runner.wait_idle(WAIT_S)
    runner.stop()
    assert vehicle.named("takeoff") == []
    assert len(vehicle.named("land")) == 1


@pytest.mark.parametrize(("lag_s", "acts"), [(0.05, True), (0.5, False)])
def test_observations_carry_the_capture_time_so_a_late_camera_is_not_acted_on(lag_s: float, acts: bool) -> None:
    """Through the real perception pipeline (its pose step rendered) and the loop: frames that
    reach perception lag_s after their capture. Perception itself is instant, so only the
    capture time can tell a late camera from a live one."""
    config = Config()
    clock = FakeClock(0.0)
    scenario = demo_scenario(config.sim.seed)
    person = scenario.script.at(0.0).person(scenario.script.body)
    drone = SimDrone(config.sim, DroneState(x=0.0, y=0.4, z=1.3))  # off to one side: following must turn
    vehicle = SimBackend(drone)
    vehicle.connect()
    pose = RenderedPose(ObservationNoise(), np.random.default_rng(1))
    pipeline = PerceptionPipeline(config, Templates(), None, pose=pose, clock=clock.now)
    loop = Loop(config, vehicle, CommandRunner(vehicle), Mode.FOLLOW)  # in the air: no command asked
    outputs = []
    for k in range(150):
        now = clock.t = k / 50.0
        pose.show(person, drone.camera)
        frame = Frame(np.zeros((720, 960, 3), np.uint8), now - lag_s, k)
        record = pipeline.process(frame, vehicle.telemetry())
        assert record.observation.t == frame.t and record.done_t == now
        assert record.observation.sees_user
        outputs.append(loop.tick(now, record.observation, [])[0])
    settled = outputs[25:]
    if acts:
        assert any(o.action is Action.FLY and abs(o.setpoint.yaw_rate_dps) > 1.0 for o in settled)
    else:
        assert all(o.setpoint.is_zero and o.reason == "no fresh perception: hovering" for o in settled)
