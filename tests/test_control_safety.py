"""The safety supervisor against a fake clock: watchdogs, clamps (the horizontal speed as a vector,
no climb at an unknown height), limits, the commander's phases, and its judgement of a takeoff."""

from __future__ import annotations

import dataclasses
import math

import pytest

from pose2drone.config import SafetyConfig
from pose2drone.control.commander import Phase, Request
from pose2drone.control.safety import Action, SafetySupervisor, Situation
from pose2drone.types import Setpoint, Telemetry

FLYING = Telemetry(battery_pct=80.0, height_m=1.5, armed=True, in_air=True, link_alive=True, vehicle="fake")
GROUNDED = Telemetry(battery_pct=80.0, height_m=0.0, armed=False, in_air=False, link_alive=True, vehicle="fake")
MOVE = Setpoint(forward=0.3, right=-0.2, up=0.1, yaw_rate_dps=20.0)


def situation(t: float, perception_t: float | None = None, user_t: float | None = None,
              telemetry: Telemetry = FLYING, autonomous: bool = True) -> Situation:
    """A fresh frame and user at t unless told otherwise."""
    return Situation(t, telemetry, autonomous, t if perception_t is None else perception_t,
                     t if user_t is None else user_t, t if perception_t is None else perception_t)


def flies(decision) -> bool:  # type: ignore[no-untyped-def]
    return decision.action is Action.FLY and not decision.setpoint.is_zero


def test_fresh_perception_lets_the_setpoint_through() -> None:
    d = SafetySupervisor(SafetyConfig()).decide(MOVE, situation(10.0))
    assert d.action is Action.FLY
    assert (d.setpoint.forward, d.setpoint.right, d.setpoint.up, d.setpoint.yaw_rate_dps) == (0.3, -0.2, 0.1, 20.0)


@pytest.mark.parametrize("age_s, hovers", [(0.0, False), (0.29, False), (0.299, False), (0.301, True), (5.0, True)])
def test_stale_perception_hovers_after_300_ms(age_s: float, hovers: bool) -> None:
    d = SafetySupervisor(SafetyConfig()).decide(MOVE, situation(10.0, perception_t=10.0 - age_s))
    assert (d.action is Action.HOVER and d.setpoint.is_zero) == hovers
    if hovers:
        assert "perception" in d.reason


def test_no_perception_ever_hovers() -> None:
    d = SafetySupervisor(SafetyConfig()).decide(MOVE, Situation(1.0, FLYING, True, None, None))
    assert d.action is Action.HOVER and d.setpoint.is_zero


@pytest.mark.parametrize("lost_s, action", [(2.9, Action.FLY), (3.1, Action.HOVER), (19.9, Action.HOVER),
                                            (20.1, Action.LAND)])
def test_user_lost_hovers_after_3_s_and_lands_after_20_s(lost_s: float, action: Action) -> None:
    d = SafetySupervisor(SafetyConfig()).decide(MOVE, situation(100.0, user_t=100.0 - lost_s))
    assert d.action is action
    if action is not Action.FLY:
        assert d.setpoint.is_zero and "user lost" in d.reason


def test_a_lost_user_asks_the_commander_to_land_and_the_landing_phase_hovers_without_asking_again() -> None:
    supervisor = SafetySupervisor(SafetyConfig())
    first = supervisor.decide(MOVE, situation(100.0, user_t=50.0))
    assert first.action is Action.LAND and first.land is Request.USER_LOST_LAND and first.setpoint.is_zero
    landing = dataclasses.replace(situation(101.0), phase=Phase.LANDING)  # the user is back: still landing
    again = supervisor.decide(MOVE, landing)
    assert again.action is Action.LAND and again.land is None and again.setpoint.is_zero
    assert flies(supervisor.decide(MOVE, situation(103.0)))  # in the air again (the commander's word)


@pytest.mark.parametrize(("telemetry", "frame_age_s", "why"), [
    (Telemetry(5.0, 0.0, False, False, True), 0.0, "battery 5% under the floor of 15%: charge or swap it"),
    (Telemetry(80.0, 0.0, False, False, False), 0.0, "no link to the vehicle"),
    (GROUNDED, None, "no camera frame yet"),
    (GROUNDED, 1.5, "the newest camera frame is 1.5 s old"),
    (GROUNDED, 0.0, None),
])
def test_takeoff_is_judged_on_battery_link_and_camera(telemetry: Telemetry, frame_age_s: float | None,
                                                     why: str | None) -> None:
    frame_t = None if frame_age_s is None else 10.0 - frame_age_s
    situation_now = Situation(10.0, telemetry, False, None, None, frame_t, Phase.GROUND)
    assert SafetySupervisor(SafetyConfig()).takeoff_refusal(situation_now) == why


def test_watchdogs_follow_the_configured_timings() -> None:
    config = SafetyConfig(perception_timeout_s=0.1, user_lost_hover_s=1.0, user_lost_land_s=2.0)
    assert SafetySupervisor(config).decide(MOVE, situation(5.0, perception_t=4.85)).action is Action.HOVER
    assert SafetySupervisor(config).decide(MOVE, situation(5.0, user_t=3.9)).action is Action.HOVER
    assert SafetySupervisor(config).decide(MOVE, situation(5.0, user_t=2.9)).action is Action.LAND


def test_manual_flying_does_not_need_perception() -> None:
    d = SafetySupervisor(SafetyConfig()).decide(MOVE, Situation(9.0, FLYING, False, None, None))
    assert flies(d)


@pytest.mark.parametrize("axis, value, limit", [("forward", 5.0, 1.0), ("right", -5.0, -1.0), ("up", 3.0, 0.8),
                                                ("yaw_rate_dps", -400.0, -90.0)])
def test_every_axis_is_clamped(axis: str, value: float, limit: float) -> None:
    d = SafetySupervisor(SafetyConfig()).decide(Setpoint(**{axis: value}), situation(1.0))
    assert getattr(d.setpoint, axis) == limit


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_a_non_finite_setpoint_hovers(bad: float) -> None:
    d = SafetySupervisor(SafetyConfig()).decide(Setpoint(forward=0.2, up=bad), situation(1.0))
    assert d.action is Action.HOVER and d.setpoint.is_zero


def test_nothing_moves_before_takeoff_is_confirmed() -> None:
    supervisor = SafetySupervisor(SafetyConfig())
    for autonomous in (True, False):
        d = supervisor.decide(MOVE, situation(1.0, telemetry=GROUNDED, autonomous=autonomous))
        assert d.setpoint.is_zero


def test_lost_link_hovers_and_says_so() -> None:
    lost = Telemetry(battery_pct=80.0, height_m=1.0, armed=True, in_air=True, link_alive=False)
    d = SafetySupervisor(SafetyConfig()).decide(MOVE, situation(1.0, telemetry=lost))
    assert d.setpoint.is_zero and "link" in d.reason


def test_low_battery_lands() -> None:
    low = Telemetry(battery_pct=10.0, height_m=1.0, armed=True, in_air=True, link_alive=True)
    d = SafetySupervisor(SafetyConfig()).decide(MOVE, situation(1.0, telemetry=low))
    assert d.action is Action.LAND and d.setpoint.is_zero and "battery" in d.reason


def test_unknown_battery_is_no_reason_to_land() -> None:
    unknown = Telemetry(height_m=1.0, armed=True, in_air=True, link_alive=True)
    assert flies(SafetySupervisor(SafetyConfig()).decide(MOVE, situation(1.0, telemetry=unknown)))


def test_height_ceiling_stops_climbing_but_not_descending() -> None:
    high = Telemetry(battery_pct=80.0, height_m=3.2, armed=True, in_air=True, link_alive=True)
    supervisor = SafetySupervisor(SafetyConfig(height_ceiling_m=3.0))
    assert supervisor.decide(Setpoint(up=0.5, forward=0.2), situation(1.0, telemetry=high)).setpoint.up == 0.0
    assert supervisor.decide(Setpoint(up=-0.5), situation(1.0, telemetry=high)).setpoint.up == -0.5


def test_an_unknown_height_is_no_room_to_climb() -> None:
    unknown = dataclasses.replace(FLYING, height_m=math.nan)
    d = SafetySupervisor(SafetyConfig()).decide(Setpoint(up=0.8, forward=0.2), situation(1.0, telemetry=unknown))
    assert d.action is Action.FLY and d.setpoint.up == 0.0 and d.setpoint.forward == 0.2
    assert SafetySupervisor(SafetyConfig()).decide(Setpoint(up=-0.3), situation(1.0, telemetry=unknown)).setpoint.up == -0.3


@pytest.mark.parametrize("bearing_deg", [0.0, 30.0, 45.0, 135.0, 200.0, 315.0])
def test_the_horizontal_speed_is_clamped_as_a_vector(bearing_deg: float) -> None:
    limit = SafetyConfig().max_horizontal_mps
    forward, right = 5.0 * math.cos(math.radians(bearing_deg)), 5.0 * math.sin(math.radians(bearing_deg))
    d = SafetySupervisor(SafetyConfig()).decide(Setpoint(forward, right), situation(1.0))
    assert math.hypot(d.setpoint.forward, d.setpoint.right) == pytest.approx(limit, rel=1e-12)
    assert math.atan2(d.setpoint.right, d.setpoint.forward) == pytest.approx(math.atan2(right, forward))


def test_a_diagonal_at_the_limit_stays_under_it() -> None:
    limit = SafetyConfig().max_horizontal_mps
    d = SafetySupervisor(SafetyConfig()).decide(Setpoint(limit, limit), situation(1.0))
    assert math.hypot(d.setpoint.forward, d.setpoint.right) <= limit + 1e-12


def _state_grounded(s: SafetySupervisor) -> Situation:
    return situation(1.0, telemetry=GROUNDED)


def _state_flying(s: SafetySupervisor) -> Situation:
    return situation(1.0)


def _state_stale_hover(s: SafetySupervisor) -> Situation:
    return situation(1.0, perception_t=0.0)


def _state_user_lost(s: SafetySupervisor) -> Situation:
    return situation(10.0, user_t=5.0)


def _state_manual(s: SafetySupervisor) -> Situation:
    return situation(1.0, autonomous=False)


@pytest.mark.parametrize("state", [_state_grounded, _state_flying, _state_stale_hover, _state_user_lost,
                                   _state_manual])
def test_the_emergency_phase_stops_everything_in_every_state(state) -> None:  # type: ignore[no-untyped-def]
    s = state(SafetySupervisor(SafetyConfig()))
    supervisor = SafetySupervisor(SafetyConfig())
    for t in (s.t, s.t + 1.0):
        d = supervisor.decide(MOVE, dataclasses.replace(s, t=t, phase=Phase.EMERGENCY))
        assert d.action is Action.EMERGENCY and d.setpoint.is_zero and d.land is None


def test_taken_over_sends_only_zeros() -> None:
    d = SafetySupervisor(SafetyConfig()).decide(MOVE, dataclasses.replace(situation(1.0), phase=Phase.TAKEN_OVER))
    assert d.setpoint.is_zero and d.land is None


def test_perception_dead_as_long_as_a_lost_user_lands() -> None:
    d = SafetySupervisor(SafetyConfig()).decide(MOVE, situation(30.0, perception_t=5.0, user_t=5.0))
    assert d.action is Action.LAND
