"""One pass over a flight log's records (a stream: constant memory whatever the flight's length):
the counts, marks and, where asked, the numeric series that `log summary` and `log plot` show.
Times are kept as logged and counted from the log's start once the pass is over."""

from __future__ import annotations

from array import array
from collections import Counter
from dataclasses import dataclass, field
from collections.abc import Iterator
from pathlib import Path
from typing import Any, Protocol

from pose2drone.flightlog.reader import EVENT, FRAME, TICK
from pose2drone.flightlog.wall_clock import WallAnchor
from pose2drone.config import Config

AXES = ("forward", "right", "up", "yaw_rate_dps")


class FlightRecords(Protocol):
    """A log read back (log_reader's LoggedFlight or FlightStream)."""

    path: Path
    meta: dict[str, str]
    complete: bool
    anchor: WallAnchor | None

    def records(self) -> Iterator[tuple[str, dict[str, Any]]]: ...

    def config_or_default(self) -> Config: ...


@dataclass(frozen=True)
class Span:
    name: str
    start_s: float
    end_s: float


@dataclass(frozen=True)
class ModeChange:
    t_s: float
    before: str
    after: str


def _value(record: dict[str, Any] | None, key: str) -> float:
    v = None if record is None else record.get(key)
    return float("nan") if v is None else float(v)


@dataclass
class Series:
    """Numbers per tick and per frame with a distance, as compact arrays (8 bytes a value)."""

    tick_t: array = field(default_factory=lambda: array("d"))
    height_m: array = field(default_factory=lambda: array("d"))
    battery_pct: array = field(default_factory=lambda: array("d"))
    requested: dict[str, array] = field(default_factory=lambda: {a: array("d") for a in AXES})
    sent: dict[str, array] = field(default_factory=lambda: {a: array("d") for a in AXES})
    distance_t: array = field(default_factory=lambda: array("d"))
    distance_cm: array = field(default_factory=lambda: array("d"))
    spread_cm: array = field(default_factory=lambda: array("d"))

    def tick(self, tick: dict[str, Any]) -> None:
        self.tick_t.append(tick["t"])
        telemetry = tick.get("telemetry") or {}
        self.height_m.append(_value(telemetry, "height_m"))
        self.battery_pct.append(_value(telemetry, "battery_pct"))
        for axis in AXES:
            self.requested[axis].append(_value(tick.get("requested"), axis))
            self.sent[axis].append(_value(tick.get("sent"), axis))

    def frame(self, frame: dict[str, Any]) -> None:
        distance = frame.get("distance")
        if distance:
            self.distance_t.append(frame["t"])
            self.distance_cm.append(_value(distance, "distance_cm"))
            self.spread_cm.append(_value(distance, "spread_cm"))


@dataclass
class FlightScan:
    """What one pass found. Times in seconds from start_t (the earliest record), except series'."""

    start_t: float = 0.0
    end_t: float = 0.0
    frames: int = 0
    ticks: int = 0
    frame_span: tuple[float, float] | None = None
    tick_span: tuple[float, float] | None = None
    first_mode: str | None = None
    users: int = 0
    user_states: Counter = field(default_factory=Counter)
    user_names: Counter = field(default_factory=Counter)
    recognised: list[tuple[float, str]] = field(default_factory=list)
    executed: list[tuple[float, str]] = field(default_factory=list)
    maneuvers: list[Span] = field(default_factory=list)
    mode_changes: list[ModeChange] = field(default_factory=list)
    commands: list[dict[str, Any]] = field(default_factory=list)
    keys: list[tuple[float, str]] = field(default_factory=list)
    photos_asked: int = 0
    events: dict[str, list[dict[str, Any]]] = field(default_factory=dict)
    min_battery_pct: float | None = None
    max_height_m: float | None = None
    takeoff_height_m: float | None = None
    max_height_after_takeoff_m: float | None = None
    ended_on_ground: bool | None = None
    series: Series | None = None
    start_wall_ns: int | None = None  # start_t on the wall clock (None: a log without the clocks' anchor)


class _Scanner:
    def __init__(self, series: bool) -> None:
        self.s = FlightScan(start_t=float("inf"), end_t=float("-inf"), series=Series() if series else None)
        self._maneuver: list[Any] | None = None  # [name, start, end]
        self._mode: str | None = None

    def seen(self, t: float) -> None:
        self.s.start_t, self.s.end_t = min(self.s.start_t, t), max(self.s.end_t, t)

    def frame(self, frame: dict[str, Any]) -> None:
        s, t = self.s, frame["t"]
        s.frames += 1
        s.frame_span = (t, t) if s.frame_span is None else (s.frame_span[0], t)
        user = frame.get("user")
        if user:
            s.users += 1
            s.user_states[user.get("state")] += 1
            s.user_names[user.get("name")] += 1
        if s.series is not None:
            s.series.frame(frame)

    def tick(self, tick: dict[str, Any]) -> None:
        s, t = self.s, tick["t"]
        s.ticks += 1
        s.tick_span = (t, t) if s.tick_span is None else (s.tick_span[0], t)
        mode = tick.get("mode")
        if s.first_mode is None:
            s.first_mode = mode
        elif mode != self._mode:
            s.mode_changes.append(ModeChange(t, str(self._mode), str(mode)))
        self._mode = mode
        self._maneuver_tick(tick.get("maneuver"), t)
        s.keys += [(t, key) for key in tick.get("keys") or ()]
        s.photos_asked += bool(tick.get("photo"))
        self._telemetry(tick.get("telemetry") or {})
        if s.series is not None:
            s.series.tick(tick)

    def _maneuver_tick(self, name: str | None, t: float) -> None:
        current = self._maneuver
        if current is not None and name == current[0]:
            current[2] = t
            return
        if current is not None:
            self.s.maneuvers.append(Span(*current))
        self._maneuver = None if name is None else [name, t, t]

    def _telemetry(self, tm: dict[str, Any]) -> None:
        s = self.s
        battery, height, in_air = tm.get("battery_pct"), tm.get("height_m"), bool(tm.get("in_air"))
        if battery is not None:
            s.min_battery_pct = battery if s.min_battery_pct is None else min(s.min_battery_pct, battery)
        if height is not None:
            s.max_height_m = height if s.max_height_m is None else max(s.max_height_m, height)
            if s.takeoff_height_m is None and in_air:  # the height at the first tick in the air
                s.takeoff_height_m = height
            if s.takeoff_height_m is not None:
                s.max_height_after_takeoff_m = max(s.max_height_after_takeoff_m or height, height)
        s.ended_on_ground = not in_air

    def event(self, event: dict[str, Any]) -> None:
        kind, text, t = event.get("kind"), str(event.get("text")), event["t"]
        data = event.get("data") if isinstance(event.get("data"), dict) else {}
        self.s.events.setdefault(str(kind), []).append({"t_s": t, "text": text, "data": data})
        # What /log holds: each recognition ("recognised Up") and each execution ("Up started").
        if kind == "gesture":
            self.s.recognised.append((t, str(data.get("name") or text.removeprefix("recognised "))))
        elif kind == "maneuver":
            self.s.executed.append((t, str(data.get("gesture") or text.removesuffix(" started"))))
        elif kind == "command":
            name, _, aside = text.partition(" (")
            cause = data.get("reason") or aside.rstrip(")")
            self.s.commands.append({"t_s": event["t"], "command": name, "cause": str(cause or "")})

    def finish(self) -> FlightScan:
        s = self.s
        self._maneuver_tick(None, 0.0)
        if s.end_t < s.start_t:
            s.start_t = s.end_t = 0.0
        t0 = s.start_t
        s.recognised = [(t - t0, n) for t, n in s.recognised]
        s.executed = [(t - t0, n) for t, n in s.executed]
        s.keys = [(t - t0, k) for t, k in s.keys]
        s.maneuvers = [Span(m.name, m.start_s - t0, m.end_s - t0) for m in s.maneuvers]
        s.mode_changes = [ModeChange(c.t_s - t0, c.before, c.after) for c in s.mode_changes]
        for record in (*s.commands, *(e for events in s.events.values() for e in events)):
            record["t_s"] -= t0
        return s


def scan(log: FlightRecords, series: bool = False) -> FlightScan:
    """Reads the log once; series: also the numbers the plots draw."""
    scanner = _Scanner(series)
    handlers = {FRAME: scanner.frame, TICK: scanner.tick, EVENT: scanner.event}
    for kind, record in log.records():
        scanner.seen(record["t"])
        handlers[kind](record)
    s = scanner.finish()
    if log.anchor is not None:
        s.start_wall_ns = log.anchor.wall_ns_at(s.start_t)
    return s
