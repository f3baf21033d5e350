"""The closed loop on simulated time (person walking at 0.5 m/s, perception at 15 FPS, distance from
the shipped regression estimator): following, circle-around, gestures executed once, no false
maneuvers in a long walk, the frozen-perception watchdog."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from pose2drone.config import Config
from pose2drone.sim.closed_loop import ClosedLoop, Trace
from pose2drone.sim.metrics import circle_end, follow_figures, steady_mask, tally_gestures
from pose2drone.sim.scenarios import ENGAGE_AT_S, SETTLE_S, demo_scenario, long_walk_scenario

CONFIG = dataclasses.replace(Config(), sim=dataclasses.replace(Config().sim, perception_fps=15.0))
FOLLOWING_FROM_S = ENGAGE_AT_S + SETTLE_S


@pytest.fixture(scope="module")
def demo() -> tuple[Trace, list[float]]:
    scenario = demo_scenario(CONFIG.sim.seed)
    return ClosedLoop(CONFIG, scenario).run(), scenario.script.motion_changes


def steady_figures(demo: tuple[Trace, list[float]]) -> dict[str, float]:
    trace, changes = demo
    mask = steady_mask(trace, FOLLOWING_FROM_S, changes)
    assert mask.sum() > 300  # more than 10 s of steady following to judge
    return follow_figures(trace, mask, CONFIG.follow.target_distance_cm)


def test_steady_state_mean_distance_and_centring(demo: tuple[Trace, list[float]]) -> None:
    figures = steady_figures(demo)
    assert abs(figures["distance_cm_mean"] - 200.0) <= 15.0
    assert figures["centering_error_steady_frac"] <= 0.10


def test_steady_state_distance_stays_within_15_cm(demo: tuple[Trace, list[float]]) -> None:
    assert steady_figures(demo)["distance_cm_steady_max_abs_error"] <= 15.0


def test_circle_around_ends_in_front_of_the_user_at_the_start_distance(demo: tuple[Trace, list[float]]) -> None:
    end = circle_end(demo[0])
    assert end is not None
    assert end.angle_deg <= 15.0
    assert end.distance_error_cm <= 20.0


def test_every_scripted_gesture_is_executed_exactly_once(demo: tuple[Trace, list[float]]) -> None:
    trace = demo[0]
    tally = tally_gestures(trace.cues, trace.executed)
    assert [c.name for c in trace.cues] == ["Side-Right", "Up", "Cw", "Left", "Cheese"]
    assert tally.executed == tally.scripted == 5
    assert tally.false_maneuvers == 0
    assert [name for name, _ in trace.executed] == [c.name for c in trace.cues]


def test_the_drone_lands_at_the_end(demo: tuple[Trace, list[float]]) -> None:
    assert demo[0].samples[-1].drone.z == 0.0


def test_five_minutes_of_walking_without_gestures_give_no_maneuver() -> None:
    scenario = long_walk_scenario(CONFIG.sim.seed + 1, duration_s=300.0)
    assert scenario.script.duration_s >= 300.0 and not scenario.script.cues
    trace = ClosedLoop(CONFIG, scenario).run()
    assert trace.executed == []
    assert all(s.maneuver is None for s in trace.samples)
    # And it kept following throughout: the user never left the frame for long.
    t = trace.column("t")
    following = (t > FOLLOWING_FROM_S) & (t < scenario.script.duration_s)
    assert np.nanmax(np.abs(trace.column("centring")[following])) < 0.5


def test_frozen_perception_zeroes_the_setpoint_within_350_ms_and_the_vehicle_stops() -> None:
    walking = demo_scenario(CONFIG.sim.seed)
    freeze_at = 13.0  # mid-walk, the drone following at speed
    trace = ClosedLoop(CONFIG, dataclasses.replace(walking, freeze_perception_at=freeze_at,
                                                   duration_s=freeze_at + 4.0)).run()
    before = [s for s in trace.samples if freeze_at - 1.0 <= s.t < freeze_at]
    assert max(s.drone.speed_mps for s in before) > 0.3  # it was moving
    after = [s for s in trace.samples if s.t >= freeze_at + 0.35]
    assert after and all(s.setpoint.is_zero for s in after)
    assert all(s.reason == "no fresh perception: hovering" for s in after)
    assert after[-1].drone.speed_mps < 0.01
    assert trace.samples[-1].drone.z > 0.5  # hovering, not dropped
