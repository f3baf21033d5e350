"""Runs a logged flight's loop again (`pose2drone replay`): the same Loop the flight ran, on the
logged vehicle, with the same config, initial mode and per-tick inputs, must give bit for bit
the setpoints the log holds. The log is read as a stream, one tick at a time."""

from __future__ import annotations

import struct
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

from bridges.base import BackendBase
from pose2drone.flightlog.reader import TICK, LogError
from pose2drone.flightlog.scan import FlightRecords
from pose2drone.runtime.command_runner import CommandRunner
from pose2drone.runtime.loop import Loop
from pose2drone.runtime.records import observation_from_json, setpoint_json, telemetry_from_json
from pose2drone.control.modes import Key, Mode
from pose2drone.types import Setpoint, Telemetry

SETPOINT_FIELDS = (("requested", "requested"), ("sent", "setpoint"))  # the log's name, ControlOutput's


@dataclass(frozen=True)
class Mismatch:
    tick: int  # index into the log's ticks
    t: float
    setpoint: str  # "requested" or "sent"
    axis: str
    logged: float | None
    replayed: float | None


@dataclass(frozen=True)
class ReplayResult:
    ticks: int
    mismatches: int  # ticks with any axis that differs
    first: Mismatch | None


def _ticks(log: FlightRecords) -> Iterator[dict[str, Any]]:
    return (record for kind, record in log.records() if kind == TICK)


def initial_mode(log: FlightRecords) -> Mode:
    """The mode the app started the controller in: the meta's `mode`, else that of a first tick
    that had no key (only keys change the mode)."""
    first = None if "mode" in log.meta else next(_ticks(log), None)
    if "mode" in log.meta:
        name = log.meta["mode"]
    elif first is not None and not first["keys"]:
        name = first["mode"]
    else:
        raise LogError(f"{log.path}: the log does not say which mode the flight started in")
    try:
        return Mode(name)
    except ValueError:
        raise LogError(f"{log.path}: unknown initial mode {name!r}") from None


class LoggedVehicle(BackendBase):
    """The vehicle as the log saw it: each tick's telemetry is the logged one; what the loop
    sends or commands goes nowhere."""

    def __init__(self) -> None:
        self.now = Telemetry()

    def connect(self) -> None:
        pass

    def takeoff(self) -> None:
        pass

    def land(self) -> None:
        pass

    def emergency(self) -> None:
        pass

    def cancel(self) -> None:
        pass  # its calls return at once: nothing is ever in progress to abandon

    def send(self, setpoint: Setpoint) -> None:
        pass

    def telemetry(self) -> Telemetry:
        return self.now

    def drops(self) -> dict[str, int]:
        return {}

    def close(self) -> None:
        pass


def same_bits(logged: Any, replayed: float | None) -> bool:
    if logged is None or replayed is None:
        return logged is None and replayed is None
    return struct.pack("<d", float(logged)) == struct.pack("<d", replayed)


def replay(log: FlightRecords) -> ReplayResult:
    vehicle = LoggedVehicle()
    runner = CommandRunner(vehicle)
    loop = Loop(log.config(), vehicle, runner, initial_mode(log))
    runner.start()
    try:
        return _replay(log, loop, vehicle)
    finally:
        runner.stop()


def _replay(log: FlightRecords, loop: Loop, vehicle: LoggedVehicle) -> ReplayResult:
    mismatches, first, replayed = 0, None, 0
    for index, tick in enumerate(_ticks(log)):
        if tick.get("stopping"):
            continue  # the stop sequence's hover, not the controller's
        replayed += 1
        try:
            vehicle.now = telemetry_from_json(tick["telemetry"])
            output, _ = loop.tick(tick["t"], observation_from_json(tick["observation"]), [Key(k) for k in tick["keys"]])
            found = _differences(index, tick, {name: setpoint_json(getattr(output, attr))
                                               for name, attr in SETPOINT_FIELDS})
        except (AttributeError, KeyError, TypeError, ValueError) as exc:
            raise LogError(f"{log.path}: tick {index} cannot be replayed ({type(exc).__name__}: {exc})") from None
        if found:
            mismatches += 1
            first = first or found[0]
    return ReplayResult(replayed, mismatches, first)


def _differences(index: int, tick: dict[str, Any], replayed: dict[str, dict[str, float | None]]) -> list[Mismatch]:
    return [Mismatch(index, tick["t"], name, axis, tick[name].get(axis), value)
            for name, values in replayed.items() for axis, value in values.items()
            if not same_bits(tick[name].get(axis), value)]
