from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import pytest
from flight_records import Flight, simulated_flight, write_flight

from pose2drone.flightlog.reader import LogError, read_log
from pose2drone.flightlog.replay import initial_mode, replay
from pose2drone.cli import main
from pose2drone.config import Config, overlay
from pose2drone.control.modes import Mode


@pytest.fixture(scope="module")
def flight() -> Flight:
    # Not the defaults: replay must fly the logged config.
    changed = {"follow": {"target_distance_cm": 230.0}, "smoother": {"gate_sigmas": 4.0}}
    return simulated_flight(overlay(Config(), changed))


@pytest.fixture(scope="module")
def log_path(flight: Flight, tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_flight(tmp_path_factory.mktemp("replay") / "flight.mcap", flight)


def _tampered(flight: Flight, index: int, **change: float) -> list:
    """The flight's ticks with one sent setpoint changed."""
    ticks = list(flight.ticks)
    output = ticks[index].output
    ticks[index] = dataclasses.replace(ticks[index], output=dataclasses.replace(
        output, setpoint=dataclasses.replace(output.setpoint, **change)))
    return ticks


def test_the_flight_has_what_replay_must_get_right(flight: Flight) -> None:
    ticks = flight.ticks
    assert any(t.keys for t in ticks) and any(t.output.started for t in ticks) and any(t.output.maneuver for t in ticks)
    assert any(math.isnan(t.telemetry.battery_pct) for t in ticks)
    assert any(t.observation and t.observation.distance_cm is not None and math.isnan(t.observation.distance_cm)
               for t in ticks)
    assert len({t.output.mode for t in ticks}) == 3


def test_replay_reproduces_every_tick_exactly(log_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    log = read_log(log_path)
    result = replay(log)
    assert (result.ticks, result.mismatches, result.first) == (240, 0, None)
    assert replay(dataclasses.replace(log, config_data={})).mismatches > 0  # the defaults fly otherwise
    assert main(["replay", str(log_path)]) == 0
    assert capsys.readouterr().out.strip() == "240 ticks reproduced exactly"
    assert main(["replay", str(log_path), "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == {"ticks": 240, "mismatches": 0, "first_mismatch": None}


def test_replay_catches_one_changed_setpoint(flight: Flight, tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    sent = flight.ticks[120].output.setpoint.right
    path = write_flight(tmp_path / "tampered.mcap", flight, _tampered(flight, 120, right=math.nextafter(sent, 1.0)))
    result = replay(read_log(path))
    assert result.mismatches == 1
    first = result.first
    assert (first.tick, first.setpoint, first.axis) == (120, "sent", "right")
    assert first.replayed == sent != first.logged
    assert main(["replay", str(path)]) == 1
    out = capsys.readouterr().out
    at = read_log(path).anchor.local(first.t).strftime("%H:%M:%S.%f")[:-4]  # the tick's local time of day
    assert f"tick 120 at {at} " in out and "sent.right" in out
    assert main(["replay", str(path), "--json"]) == 1
    figures = json.loads(capsys.readouterr().out)
    assert (figures["ticks"], figures["mismatches"], figures["first_mismatch"]["axis"]) == (240, 1, "right")


def test_replay_tells_a_signed_zero_apart(flight: Flight, tmp_path: Path) -> None:
    index = next(i for i, t in enumerate(flight.ticks) if t.output.setpoint.up == 0.0)
    flipped = math.copysign(0.0, -math.copysign(1.0, flight.ticks[index].output.setpoint.up))
    path = write_flight(tmp_path / "zero.mcap", flight, _tampered(flight, index, up=flipped))
    assert replay(read_log(path)).first.axis == "up"


def test_the_initial_mode_comes_from_the_meta_or_a_first_tick_without_keys(flight: Flight, tmp_path: Path) -> None:
    assert initial_mode(read_log(write_flight(tmp_path / "a.mcap", flight))) is Mode.GESTURE
    no_meta = dataclasses.replace(flight, meta={})
    assert initial_mode(read_log(write_flight(tmp_path / "b.mcap", no_meta))) is Mode.GESTURE
    keyed_first = dataclasses.replace(no_meta, ticks=[dataclasses.replace(flight.ticks[0], keys=("1",))])
    with pytest.raises(LogError, match="which mode"):
        initial_mode(read_log(write_flight(tmp_path / "c.mcap", keyed_first)))


def test_replay_of_a_log_without_ticks_or_with_a_bad_key_fails_clearly(flight: Flight, tmp_path: Path,
                                                                       capsys: pytest.CaptureFixture[str]) -> None:
    empty = write_flight(tmp_path / "empty.mcap", dataclasses.replace(flight, frames=[], events=[]), ticks=[])
    assert main(["replay", str(empty)]) == 1
    assert "nothing to replay" in capsys.readouterr().out
    bad_key = [dataclasses.replace(flight.ticks[0], keys=("no-such-key",)), *flight.ticks[1:]]
    assert main(["replay", str(write_flight(tmp_path / "bad.mcap", flight, bad_key))]) == 2
    assert "tick 0 cannot be replayed" in capsys.readouterr().err
