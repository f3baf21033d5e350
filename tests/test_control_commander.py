"""The commander alone (pure: requests, confirmations and telemetry in, rulings out), row by row of
the transition table in docs/safety.md."""

from __future__ import annotations

import dataclasses

import pytest

from pose2drone.config import SafetyConfig
from pose2drone.control.commander import Commander, Confirmation, Phase, Request, Verdict
from pose2drone.control.modes import Command
from pose2drone.types import Telemetry

FLYING = Telemetry(battery_pct=80.0, height_m=1.5, armed=True, in_air=True, link_alive=True, vehicle="fake")
GROUNDED = Telemetry(battery_pct=80.0, height_m=0.0, armed=False, in_air=False, link_alive=True, vehicle="fake")
CLIMBING = dataclasses.replace(GROUNDED, armed=True)
LANDS = (Request.LAND, Request.QUIT, Request.LOW_BATTERY_LAND, Request.USER_LOST_LAND, Request.FAULT_LAND)


def in_phase(phase: Phase, config: SafetyConfig = SafetyConfig()) -> Commander:
    """A commander brought to phase by requests and confirmations, as the loop brings it."""
    c = Commander(config)
    c.observe(0.0, GROUNDED)
    if phase is Phase.GROUND:
        return c
    if phase is Phase.EMERGENCY:
        c.request(Request.EMERGENCY, 0.0)
        return c
    if phase is Phase.TAKEN_OVER:
        c.observe(0.0, dataclasses.replace(FLYING, taken_over="a pilot switched to POSCTL"))
        return c
    c.request(Request.TAKEOFF, 0.0)
    if phase is Phase.TAKING_OFF:
        return c
    c.confirm(Confirmation(Command.TAKEOFF, True), 1.0)
    c.observe(1.0, FLYING)
    if phase is Phase.LANDING:
        c.request(Request.LAND, 1.0)
    assert c.phase is phase
    return c


def test_a_takeoff_on_the_ground_is_accepted_and_the_air_comes_only_with_the_vehicles_word() -> None:
    c = in_phase(Phase.GROUND)
    ruling = c.request(Request.TAKEOFF, 0.0)
    assert (ruling.verdict, ruling.send, c.phase) == (Verdict.ACCEPT, Command.TAKEOFF, Phase.TAKING_OFF)
    c.observe(0.5, CLIMBING)
    assert c.phase is Phase.TAKING_OFF  # climbing, the call not back yet
    c.confirm(Confirmation(Command.TAKEOFF, True), 1.0)
    assert c.phase is Phase.AIR


def test_a_vetoed_takeoff_is_refused_with_the_supervisors_reason() -> None:
    c = in_phase(Phase.GROUND)
    ruling = c.request(Request.TAKEOFF, 0.0, veto="no camera frame yet")
    assert (ruling.verdict, ruling.send, c.phase) == (Verdict.REFUSE, None, Phase.GROUND)
    assert ruling.text == "takeoff refused: no camera frame yet"


@pytest.mark.parametrize(("phase", "why"), [(Phase.TAKING_OFF, "a takeoff is already in progress"),
                                            (Phase.AIR, "already in the air"), (Phase.LANDING, "landing in progress"),
                                            (Phase.EMERGENCY, "the emergency stop is latched"),
                                            (Phase.TAKEN_OVER, "a pilot has taken the vehicle over")])
def test_a_takeoff_is_refused_not_queued_outside_the_ground(phase: Phase, why: str) -> None:
    c = in_phase(phase)
    ruling = c.request(Request.TAKEOFF, 2.0)
    assert ruling.verdict is Verdict.REFUSE and ruling.send is None and why in ruling.reason
    assert c.phase is phase


@pytest.mark.parametrize("request_", LANDS)
def test_any_land_supersedes_a_takeoff_in_progress(request_: Request) -> None:
    c = in_phase(Phase.TAKING_OFF)
    ruling = c.request(request_, 0.5)
    assert (ruling.verdict, ruling.send, c.phase) == (Verdict.SUPERSEDE, Command.LAND, Phase.LANDING)
    c.confirm(Confirmation(Command.TAKEOFF, False, interrupted=True), 0.6)  # the abandoned call's end
    assert c.phase is Phase.LANDING
    c.observe(3.0, GROUNDED)
    assert c.phase is Phase.GROUND


@pytest.mark.parametrize("request_", LANDS)
def test_any_land_in_the_air_is_accepted_and_the_ground_comes_with_the_telemetry(request_: Request) -> None:
    c = in_phase(Phase.AIR)
    ruling = c.request(request_, 2.0)
    assert (ruling.verdict, ruling.send, c.phase) == (Verdict.ACCEPT, Command.LAND, Phase.LANDING)
    c.confirm(Confirmation(Command.LAND, True), 3.0)
    c.observe(3.0, dataclasses.replace(FLYING, height_m=0.2))
    assert c.phase is Phase.LANDING
    c.observe(4.0, GROUNDED)
    assert c.phase is Phase.GROUND


@pytest.mark.parametrize("request_", [r for r in LANDS if r is not Request.QUIT])
def test_a_second_land_while_landing_is_refused(request_: Request) -> None:
    c = in_phase(Phase.LANDING)
    ruling = c.request(request_, 2.0)
    assert (ruling.verdict, ruling.send) == (Verdict.REFUSE, None) and ruling.reason == "landing in progress"


def test_a_quit_while_landing_is_accepted_and_the_run_ends_once_down() -> None:
    c = in_phase(Phase.LANDING)
    ruling = c.request(Request.QUIT, 2.0)
    assert (ruling.verdict, ruling.send, c.phase, c.quit_asked) == (Verdict.ACCEPT, None, Phase.LANDING, True)


@pytest.mark.parametrize("request_", [Request.LAND, Request.QUIT])
def test_a_land_on_the_ground_is_still_sent(request_: Request) -> None:
    """The phase could be wrong (a vehicle that says nothing): a land is harmless on the ground."""
    c = in_phase(Phase.GROUND)
    ruling = c.request(request_, 1.0)
    assert (ruling.verdict, ruling.send, c.phase) == (Verdict.ACCEPT, Command.LAND, Phase.GROUND)
    assert c.quit_asked is (request_ is Request.QUIT)


@pytest.mark.parametrize("phase", list(Phase))
def test_the_emergency_is_accepted_in_every_phase_and_is_final(phase: Phase) -> None:
    c = in_phase(phase)
    ruling = c.request(Request.EMERGENCY, 2.0)
    assert ruling.send is Command.EMERGENCY and c.phase is Phase.EMERGENCY
    assert ruling.verdict is (Verdict.SUPERSEDE if phase in (Phase.TAKING_OFF, Phase.LANDING) else Verdict.ACCEPT)
    c.observe(3.0, GROUNDED)
    c.confirm(Confirmation(Command.TAKEOFF, True), 3.0)
    for request_ in (Request.TAKEOFF, *LANDS):
        ruling = c.request(request_, 4.0)
        assert ruling.send is None and ruling.verdict is (Verdict.ACCEPT if request_ is Request.QUIT else Verdict.REFUSE)
    assert c.phase is Phase.EMERGENCY and c.quit_asked


def test_an_emergency_sent_by_another_thread_takes_the_phase_at_the_next_look() -> None:
    c = in_phase(Phase.TAKING_OFF)
    rulings = c.observe(1.0, CLIMBING, emergency_sent=True)
    assert c.phase is Phase.EMERGENCY and [r.send for r in rulings] == [Command.EMERGENCY]


def test_a_takeover_is_final_and_refuses_every_land() -> None:
    c = in_phase(Phase.TAKEN_OVER)
    assert c.phase is Phase.TAKEN_OVER
    for request_ in LANDS:
        ruling = c.request(request_, 1.0)
        assert ruling.send is None and ruling.verdict is (Verdict.ACCEPT if request_ is Request.QUIT else Verdict.REFUSE)
    c.observe(2.0, GROUNDED)
    assert c.phase is Phase.TAKEN_OVER


def test_a_failed_takeoff_goes_back_to_the_ground_and_the_telemetry_corrects_one_that_flew() -> None:
    c = in_phase(Phase.TAKING_OFF)
    [warning] = c.confirm(Confirmation(Command.TAKEOFF, False, detail="CommandTimeout: no answer"), 20.0)
    assert warning.verdict is Verdict.WARN and "takeoff failed" in warning.reason and c.phase is Phase.GROUND
    c.observe(20.1, FLYING)
    assert c.phase is Phase.AIR


def refused_land(c: Commander, t: float) -> str:
    [ruling] = c.confirm(Confirmation(Command.LAND, False, detail="CommandDenied: error"), t)
    assert ruling.verdict is Verdict.WARN or ruling.send is Command.EMERGENCY
    return ruling.reason


def ticks(c: Commander, start: float, end: float) -> list[tuple[float, str, Command | None]]:
    out = []
    for k in range(int(round(start * 10)), int(round(end * 10))):
        out += [(k / 10, r.reason, r.send) for r in c.observe(k / 10, FLYING)]
    return out


def test_a_refused_land_is_asked_again_with_a_warning_each_time_for_ever_by_default() -> None:
    c = in_phase(Phase.LANDING, SafetyConfig(land_retry_s=2.0, land_attempts=3))
    t = 10.0
    for attempt in range(1, 7):  # past land_attempts: "retry", the default, keeps asking
        times = "1 time" if attempt == 1 else f"{attempt} times"
        assert f"{times}: hovering and asking again in 2 s" in refused_land(c, t)
        retries = ticks(c, t, t + 3.0)
        assert [(when, send) for when, _, send in retries] == [(t + 2.0, Command.LAND)]
        assert f"refused {times}" in retries[0][1]
        t += 3.0
    assert c.phase is Phase.LANDING


def test_a_refused_land_escalates_to_hover_and_hands_the_vehicle_back() -> None:
    c = in_phase(Phase.LANDING, SafetyConfig(land_attempts=2, on_land_refused="hover"))
    refused_land(c, 10.0)
    ticks(c, 10.0, 12.5)
    assert "the vehicle is yours" in refused_land(c, 12.5)
    assert c.phase is Phase.AIR and ticks(c, 12.5, 30.0) == []  # asked no more
    assert c.request(Request.LAND, 30.0).send is Command.LAND  # the operator's L asks again


def test_a_refused_land_escalates_to_the_emergency_when_configured() -> None:
    c = in_phase(Phase.LANDING, SafetyConfig(land_attempts=2, on_land_refused="emergency"))
    refused_land(c, 10.0)
    ticks(c, 10.0, 12.5)
    [ruling] = c.confirm(Confirmation(Command.LAND, False, detail="CommandDenied: error"), 12.5)
    assert ruling.send is Command.EMERGENCY and c.phase is Phase.EMERGENCY


def test_a_land_cut_short_by_a_cancel_is_no_refusal() -> None:
    c = in_phase(Phase.LANDING)
    assert c.confirm(Confirmation(Command.LAND, False, interrupted=True), 2.0) == []
    assert ticks(c, 2.0, 20.0) == []


def test_a_vehicle_found_in_the_air_is_in_the_air_and_one_that_came_down_alone_is_on_the_ground() -> None:
    c = Commander(SafetyConfig())
    c.observe(0.0, FLYING)
    assert c.phase is Phase.AIR
    c.observe(1.0, GROUNDED)  # a Tello lands itself after 15 s without a command
    assert c.phase is Phase.GROUND
