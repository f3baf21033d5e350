"""A short synthetic flight for the flight-log tests: the real Loop's decisions on made-up
perception results and telemetry, with the records the app would log."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pose2drone.flightlog.writer import FlightLog
from pose2drone.runtime.records import Distance, Event, FrameRecord, TickRecord
from pose2drone.config import Config
from pose2drone.flightlog.replay import LoggedVehicle
from pose2drone.runtime.command_runner import CommandRunner
from pose2drone.runtime.loop import Loop
from pose2drone.control.modes import Key, Mode
from pose2drone.types import Box, GestureEvent, IdentityState, Observation, Skeleton, Telemetry, User

T0 = 1000.0
CONTROL_HZ = 30
TICKS = 240
# Tick index -> keys pressed: take off, start following, a photo, a motion key (back to MANUAL), land.
KEYS = {3: (Key.TAKEOFF,), 30: (Key.TOGGLE_FOLLOW,), 150: (Key.PHOTO,), 180: (Key.FORWARD,), 225: (Key.LAND,)}
LINK_TICK, TAKEOFF_TICK, LAND_TICK = 2, 6, 230
USER_LOST = range(40, 52)  # frame indexes without the user
GESTURES = (("Right", 2.0, 2.3), ("Cheese", 5.0, 5.2))  # held from..to, seconds after T0
START_MODE = Mode.GESTURE
LATENCY_S = 0.05


@dataclass(frozen=True)
class Flight:
    config: Config
    meta: dict[str, str]
    frames: list[FrameRecord]
    ticks: list[TickRecord]
    events: list[Event]


def _gesture(t: float) -> str | None:
    return next((name for name, start, end in GESTURES if start <= t - T0 <= end), None)


def _frame(index: int, t: float, rng: np.random.Generator) -> FrameRecord:
    skeleton = Skeleton(rng.uniform(100, 500, (18, 2)), rng.uniform(0.5, 1.0, 18), track_id=1)
    seen = index not in USER_LOST
    gesture = _gesture(t) if seen else None
    distance_cm = math.nan if index % 7 == 0 else 250.0 + 20.0 * math.sin(index / 10)  # NaN: no estimate
    user = User(skeleton, Box(300.0, 80.0, 340.0, 130.0), "alice",
                IdentityState.MATCHED if index % 3 else IdentityState.TRACKED, 0.9) if seen else None
    observation = Observation(t, 0.05 * math.sin(index / 5), -0.02, distance_cm,
                              GestureEvent(gesture, t) if gesture else None) if seen else Observation(t)
    arms = ("level", "down") if seen else None
    return FrameRecord(index, t, t + LATENCY_S, 640, 480, (skeleton,), user, "Front", arms, None, gesture,
                       Distance(distance_cm, 15.0, "regression") if seen else None, observation)


def _telemetry(i: int, t: float) -> Telemetry:
    if i < TAKEOFF_TICK:  # on the ground; before the first state packet nothing known yet, then no battery
        return Telemetry(t=t, vehicle="sim", link_alive=i >= LINK_TICK)
    in_air = i < LAND_TICK
    height = min(1.2, 0.02 * (i - TAKEOFF_TICK)) if in_air else 0.0
    return Telemetry(90.0 - 0.02 * i, height, True, in_air, True, "sim", t)


def simulated_flight(config: Config | None = None) -> Flight:
    config = config or Config()
    rng = np.random.default_rng(3)
    vehicle = LoggedVehicle()
    loop = Loop(config, vehicle, CommandRunner(vehicle), START_MODE)  # decide() only: the runner is never asked
    frames: list[FrameRecord] = []
    ticks: list[TickRecord] = []
    events = [Event(T0, "start", "synthetic flight", {"source": "test"})]
    newest: Observation | None = None
    mode = START_MODE
    for i in range(TICKS):
        t = T0 + i / CONTROL_HZ
        if i % 2 == 0:
            frames.append(_frame(len(frames), t - LATENCY_S, rng))
            if frames[-1].gesture is not None:  # as the app logs each recognition
                name = frames[-1].gesture
                events.append(Event(frames[-1].t, "gesture", f"recognised {name}", {"name": name}))
        done = [f for f in frames if f.done_t <= t]
        newest = done[-1].observation if done else newest
        keys = KEYS.get(i, ())
        telemetry = _telemetry(i, t)
        output = loop.decide(t, newest, keys, telemetry)
        ticks.append(TickRecord(t, newest, tuple(k.value for k in keys), telemetry, output))
        if output.mode is not mode:
            events.append(Event(t, "mode", f"{mode.value} -> {output.mode.value}"))
            mode = output.mode
        if output.started:  # as the app logs each execution
            events.append(Event(t, "maneuver", f"{output.started} started", {"gesture": output.started}))
        if output.command is not None:
            events.append(Event(t, "command", output.command.value))
        if output.photo:
            events.append(Event(t, "photo", "saved", {"path": f"photo_{i}.jpg"}))
        if i == 100:
            events.append(Event(t, "warning", "distance estimate lost", {"spread_cm": math.nan}))
        if i == 200:
            events.append(Event(t, "fault", "video stalled", {"stalled_s": 1.5}))
    return Flight(config, {"mode": START_MODE.value, "source": "synthetic"}, frames, ticks, events)


def write_flight(path: Path, flight: Flight, ticks: list[TickRecord] | None = None) -> Path:
    """Writes the flight (or other ticks in its place) in time order, as the app's threads would."""
    records = [*flight.frames, *(flight.ticks if ticks is None else ticks), *flight.events]
    log = FlightLog(path, flight.config, flight.meta)
    for record in sorted(records, key=lambda r: r.t):
        if isinstance(record, FrameRecord):
            log.frame(record)
        elif isinstance(record, TickRecord):
            log.tick(record)
        else:
            log.event(record)
    log.close()
    return path
