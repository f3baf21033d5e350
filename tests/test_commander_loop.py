"""The commander and the command runner through the whole closed loop on the sim backend (the
issue's acceptance 1-4, 6, 8, 9): scripted keys, the real perception pipeline after the pose step,
the Loop, the commander, the runner thread, a simulated vehicle whose takeoff and land take
simulated time. Every time is the simulated clock's; the loop waits for the runner by events."""

from __future__ import annotations

import dataclasses
import logging
import math

import numpy as np
import pytest

from bridges.base import CommandDenied
from pose2drone.config import Config
from pose2drone.control.commander import Verdict
from pose2drone.control.modes import Command, Key
from pose2drone.geometry.body import BodyParams
from pose2drone.sim.backend import SimBackend
from pose2drone.sim.closed_loop import ClosedLoop, Scenario, Trace
from pose2drone.sim.drone import DroneState, FlightPhase, SimDrone
from pose2drone.sim.kinematics import Placement
from pose2drone.sim.script import PersonScript, Stand
from pose2drone.types import Telemetry

CONFIG = Config()
IN_THE_AIR = DroneState(z=1.3)


class Recorded(SimBackend):
    """The sim vehicle, each command noted with the simulated time it was called at."""

    def __init__(self, drone: SimDrone) -> None:
        super().__init__(drone)
        self.calls: list[tuple[float, str]] = []

    def named(self, name: str) -> list[float]:
        return [t for t, n in self.calls if n == name]

    def takeoff(self) -> None:
        self.calls.append((self.t, "takeoff"))
        super().takeoff()

    def land(self) -> None:
        self.calls.append((self.t, "land"))
        super().land()

    def emergency(self) -> None:
        self.calls.append((self.t, "emergency"))
        super().emergency()

    def cancel(self) -> None:
        self.calls.append((self.t, "cancel"))
        super().cancel()


class RefusesToLand(Recorded):
    """Denies the first `refusals` lands as a vehicle does (PX4: MAV_RESULT_DENIED; Tello: "error")."""

    refusals = 2

    def land(self) -> None:
        if len(self.named("land")) < self.refusals:
            self.calls.append((self.t, "land"))
            raise CommandDenied("land", "error")
        super().land()


class NoHeight(Recorded):
    """Reports no height, as MAVLink does until a position estimate arrives (NaN)."""

    def telemetry(self) -> Telemetry:
        return dataclasses.replace(super().telemetry(), height_m=math.nan)


def fly(keys: tuple[tuple[float, Key], ...], seconds: float, vehicle: type[Recorded] = Recorded,
        start: DroneState = DroneState(), config: Config = CONFIG) -> tuple[Trace, Recorded]:
    script = PersonScript([Stand(seconds)], Placement(2.0, 0.0, 180.0), BodyParams(),
                          np.random.default_rng(config.sim.seed))
    closed = ClosedLoop(config, Scenario(script, keys, drone_start=start, duration_s=seconds), vehicle=vehicle)
    trace = closed.run()
    assert isinstance(closed.backend, Recorded)
    return trace, closed.backend


def rulings(trace: Trace, verdict: Verdict) -> list[tuple[float, str]]:
    return [(o.setpoint.t, r.text) for o in trace.outputs for r in o.rulings if r.verdict is verdict]


def test_t_then_space_while_a_takeoff_is_in_progress_never_flies() -> None:
    trace, vehicle = fly(((0.5, Key.TAKEOFF), (0.8, Key.TAKEOFF), (1.0, Key.EMERGENCY), (1.5, Key.TAKEOFF)), 4.0)
    [emergency_t, *_] = vehicle.named("emergency")
    assert vehicle.named("takeoff") == [pytest.approx(0.5)]  # one, before the emergency: nothing after it
    assert all(t < emergency_t for t in vehicle.named("takeoff"))
    assert vehicle.drone.phase is FlightPhase.OFF and vehicle.drone.state.z == 0.0
    assert all(s.drone.z < CONFIG.sim.takeoff_height_m for s in trace.samples)  # it never reached the air
    refused = [text for _, text in rulings(trace, Verdict.REFUSE)]
    assert refused == ["takeoff refused: a takeoff is already in progress",
                       "takeoff refused: the emergency stop is latched: restart pose2drone to fly again"]


def test_t_t_sends_exactly_one_takeoff() -> None:
    trace, vehicle = fly(((0.5, Key.TAKEOFF), (0.6, Key.TAKEOFF), (4.0, Key.TAKEOFF)), 5.0)
    assert len(vehicle.named("takeoff")) == 1
    assert [text for _, text in rulings(trace, Verdict.REFUSE)] == [
        "takeoff refused: a takeoff is already in progress", "takeoff refused: already in the air"]
    assert vehicle.drone.phase is FlightPhase.FLYING


def test_a_land_during_a_takeoff_reaches_the_vehicle_at_once_and_brings_it_down() -> None:
    trace, vehicle = fly(((0.5, Key.TAKEOFF), (1.0, Key.LAND)), 6.0)
    [land_t] = vehicle.named("land")
    assert land_t - 1.0 <= 0.5
    assert vehicle.named("cancel") == [land_t]  # the takeoff was cut short for it
    assert [text for _, text in rulings(trace, Verdict.SUPERSEDE)] == ["land supersedes: the takeoff is abandoned: landing"]
    assert vehicle.drone.phase is FlightPhase.GROUNDED
    assert max(s.drone.z for s in trace.samples) < CONFIG.sim.takeoff_height_m


def test_a_land_denied_twice_is_asked_again_with_a_warning_each_time_and_lands(caplog: pytest.LogCaptureFixture) -> None:
    caplog.set_level(logging.WARNING, "pose2drone")
    trace, vehicle = fly(((6.0, Key.LAND),), 14.0, RefusesToLand, IN_THE_AIR)
    lands = vehicle.named("land")
    assert len(lands) == 3 and lands[0] == pytest.approx(6.0)
    assert np.diff(lands) == pytest.approx([CONFIG.safety.land_retry_s] * 2, abs=0.05)
    warned = [text for _, text in rulings(trace, Verdict.WARN)]
    assert len(warned) == 2 and all("did not land" in w for w in warned)
    assert sum("did not land" in r.getMessage() for r in caplog.records) == 2  # on the console
    assert vehicle.drone.phase is FlightPhase.GROUNDED


@pytest.mark.parametrize("escalation", ["emergency", "hover"])
def test_a_land_refused_for_good_escalates_as_configured(escalation: str) -> None:
    config = dataclasses.replace(CONFIG, safety=dataclasses.replace(CONFIG.safety, land_attempts=2,
                                                                    on_land_refused=escalation))
    vehicle = type("RefusesForGood", (RefusesToLand,), {"refusals": 99})
    trace, backend = fly(((6.0, Key.LAND),), 16.0, vehicle, IN_THE_AIR, config)
    assert len(backend.named("land")) == 2
    if escalation == "emergency":
        assert len(backend.named("emergency")) == 1 and backend.drone.phase is FlightPhase.OFF
    else:
        assert backend.named("emergency") == [] and backend.drone.phase is FlightPhase.FLYING
        assert "the vehicle is yours" in rulings(trace, Verdict.WARN)[-1][1]


def test_a_land_refused_for_good_is_asked_again_and_warned_about_every_few_seconds_by_default() -> None:
    vehicle = type("RefusesForGood", (RefusesToLand,), {"refusals": 99})
    trace, backend = fly(((6.0, Key.LAND),), 20.0, vehicle, IN_THE_AIR)
    warned = [t for t, _ in rulings(trace, Verdict.WARN)]
    assert len(backend.named("land")) >= 6 and backend.drone.phase is FlightPhase.FLYING  # still asking, hovering
    assert max(np.diff([6.0, *warned, 20.0])) <= CONFIG.safety.land_retry_s + 0.05


def held(key: Key, start_s: float, end_s: float) -> tuple[tuple[float, Key], ...]:
    """A key held down, as the HUD repeats it (5 times a second)."""
    return tuple((start_s + k * 0.2, key) for k in range(int(round((end_s - start_s) / 0.2))))


def test_an_unknown_height_and_full_climb_never_climbs() -> None:
    trace, vehicle = fly(held(Key.UP, 1.0, 5.0), 6.0, NoHeight, IN_THE_AIR)
    assert all(o.setpoint.up <= 0.0 for o in trace.outputs)
    assert max(s.drone.z for s in trace.samples) <= IN_THE_AIR.z + 1e-9


def test_a_climb_at_full_stick_never_rises_past_the_ceiling() -> None:
    """From the ground with the default config: the ceiling is 3 m, by behaviour."""
    trace, _ = fly(((0.5, Key.TAKEOFF), *held(Key.UP, 3.0, 20.0)), 21.0)
    top = max(s.drone.z for s in trace.samples)
    assert 2.9 <= top <= 3.0


def test_a_forward_step_through_the_loop_never_overshoots_and_its_release_never_reverses() -> None:
    trace, _ = fly(held(Key.FORWARD, 1.0, 4.0), 6.0, start=IN_THE_AIR)
    forward = np.array([o.setpoint.forward for o in trace.outputs])
    assert forward.max() <= 1.02 * CONFIG.manual.speed_mps and forward.max() > 0.98 * CONFIG.manual.speed_mps
    assert forward.min() >= 0.0
    assert [o.command for o in trace.outputs if o.command is not None] == []  # nothing but the velocity
    assert Command.LAND not in [o.command for o in trace.outputs]
