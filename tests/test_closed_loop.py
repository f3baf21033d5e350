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
def demo() -> Trace:
    return ClosedLoop(CONFIG, demo_scenario(CONFIG.sim.seed)).run()


def steady_figures(trace: Trace) -> dict[str, float]:
    mask = steady_mask(trace, FOLLOWING_FROM_S)
    assert mask.sum() > 300  # more than 10 s of steady following to judge
    return follow_figures(trace, mask, CONFIG.follow.target_distance_cm)


def test_steady_state_leaves_out_maneuvers_only_not_the_users_walks(demo: Trace) -> None:
    mask = steady_mask(demo, FOLLOWING_FROM_S)
    x, y = (np.array([getattr(s.person, axis) for s in demo.samples]) for axis in ("x", "y"))
    walking = np.hypot(np.gradient(x), np.gradient(y)) / np.gradient(demo.column("t")) > 0.05
    walking &= demo.column("t") >= FOLLOWING_FROM_S
    assert walking.sum() > 200 and mask[walking].all()
    assert not mask[[s.maneuver is not None for s in demo.samples]].any()


def test_steady_state_mean_distance_and_centring(demo: Trace) -> None:
    figures = steady_figures(demo)
    assert abs(figures["distance_cm_mean"] - 200.0) <= 15.0
    assert figures["centering_error_steady_frac"] <= 0.10


def test_steady_state_distance_stays_within_15_cm(demo: Trace) -> None:
    assert steady_figures(demo)["distance_cm_steady_max_abs_error"] <= 15.0


def test_circle_around_ends_in_front_of_the_user_at_the_start_distance(demo: Trace) -> None:
    end = circle_end(demo)
    assert end is not None
    assert end.angle_deg <= 15.0
    assert end.distance_error_cm <= 20.0


def test_every_scripted_gesture_is_executed_exactly_once(demo: Trace) -> None:
    tally = tally_gestures(demo.cues, demo.executed)
    assert [c.name for c in demo.cues] == ["Side-Right", "Up", "Cw", "Left", "Cheese"]
    assert tally.executed == tally.scripted == 5
    assert tally.false_maneuvers == 0
    assert [name for name, _ in demo.executed] == [c.name for c in demo.cues]


def test_the_drone_lands_at_the_end(demo: Trace) -> None:
    assert demo.samples[-1].drone.z == 0.0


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
