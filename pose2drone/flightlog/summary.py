"""The figures of one flight log (`pose2drone log summary`), from one streaming pass (log_scan).
In the figures, times are seconds from the log's start; the text shows them as local wall-clock
times where the log has the clocks' anchor (every log since version 3), else as those seconds.
Gestures are counted as /log holds them: each recognition and each execution, named as such.
The flight's end is the reason its last stop event gives."""

from __future__ import annotations

from collections import Counter
from typing import Any

from pose2drone.flightlog.scan import FlightRecords, scan
from pose2drone.flightlog.wall_clock import local, time_of_day
from pose2drone.wording import plural


def _rate(span: tuple[float, float] | None, count: int) -> float:
    length = span[1] - span[0] if span is not None else 0.0
    return (count - 1) / length if length > 0 else 0.0


def _shares(counts: Any, total: int) -> dict[str, float]:
    return {str(k): n / total for k, n in sorted(counts.items(), key=lambda kv: str(kv[0]))} if total else {}


def _counts(names: list[str]) -> dict[str, int]:
    return dict(Counter(names))


def _ended(events: dict[str, list[dict[str, Any]]]) -> dict[str, Any] | None:
    """Why the flight ended and its exit code: the last stop event (None: the log was cut short)."""
    stops = events.get("stop", [])
    if not stops:
        return None
    last = stops[-1]
    return {"t_s": last["t_s"], "reason": last["text"], "code": last["data"].get("code")}


def _grouped(events: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Each distinct text once, at its first time, with how often it came."""
    seen: dict[str, dict[str, Any]] = {}
    for e in events:
        entry = seen.setdefault(e["text"], {"t_s": e["t_s"], "text": e["text"], "count": 0})
        entry["count"] += 1
    return list(seen.values())


def summarize(log: FlightRecords) -> dict[str, Any]:
    s = scan(log)
    events = s.events
    start_wall_ns = s.start_wall_ns
    return {
        "file": str(log.path),
        "complete": log.complete,  # known once the pass has run
        # Unix epoch ns of the log's start (None: a log from before the wall clock was in it).
        "start_wall_ns": start_wall_ns,
        "started_at": None if start_wall_ns is None else local(start_wall_ns).isoformat(timespec="seconds"),
        "ended": _ended(events),
        "initial_mode": log.meta.get("mode", s.first_mode),
        "duration_s": s.end_t - s.start_t,
        "frames": s.frames,
        "ticks": s.ticks,
        "frames_per_s": _rate(s.frame_span, s.frames),
        "ticks_per_s": _rate(s.tick_span, s.ticks),
        "user_tracked_share": s.users / s.frames if s.frames else 0.0,
        "user_share_by_state": _shares(s.user_states, s.frames),
        "user_share_by_name": _shares(s.user_names, s.frames),
        # As /log holds them: its "gesture" lines (recognitions) and "maneuver" lines (executions).
        "gestures_recognised": _counts([name for _, name in s.recognised]),
        "gestures_executed": _counts([name for _, name in s.executed]),
        "maneuvers": [vars(m) for m in s.maneuvers],
        "mode_changes": [{"t_s": c.t_s, "from": c.before, "to": c.after} for c in s.mode_changes],
        "commands": _counts([c["command"] for c in s.commands]),
        "commands_sent": s.commands,
        "keys": _counts([key for _, key in s.keys]),
        "photos": s.photos_asked,
        "photos_saved": len(events.get("photo", [])),
        "videos": sum(1 for e in events.get("recording", []) if e["text"].startswith("started")),
        "warnings": _grouped(events.get("warning", [])),
        "faults": _grouped(events.get("fault", [])),
        "min_battery_pct": s.min_battery_pct,
        "max_height_m": s.max_height_m,
        "takeoff_height_m": s.takeoff_height_m,
        # Climbed above the take-off height (the climbs gestures and keys asked for).
        "height_gained_m": (s.max_height_after_takeoff_m - s.takeoff_height_m
                            if s.takeoff_height_m is not None and s.max_height_after_takeoff_m is not None else None),
        "ended_on_ground": s.ended_on_ground,
    }


def _at(s: dict[str, Any]) -> Any:
    """A time from the log's start as the text shows it: local wall-clock time, or seconds."""
    start = s["start_wall_ns"]
    if start is None:
        return lambda t_s: f"{t_s:7.2f} s"
    return lambda t_s: time_of_day(start + round(t_s * 1e9))


def _figure(value: float | None, unit: str) -> str:
    return "-" if value is None else f"{value:.2f} {unit}"


def _listed(counts: dict[str, int]) -> str:
    return ", ".join(f"{k} {n}" for k, n in counts.items()) or "none"


def _end(ended: dict[str, Any] | None, at: Any) -> str:
    if ended is None:
        return "not in the log (it has no stop event: cut short, or not written by a flight)"
    code = "" if ended["code"] is None else f" (exit code {ended['code']})"
    return f"{at(ended['t_s'])}  {ended['reason']}{code}"


def _events(events: list[dict[str, Any]], at: Any) -> str:
    return "".join(f"\n  {at(e['t_s'])}  {e['text']}" + (f"  ({plural(e['count'], 'time')})" if e["count"] > 1 else "")
                   for e in events)


def format_summary(s: dict[str, Any]) -> str:
    at = _at(s)
    started = "" if s["started_at"] is None else f" at {s['started_at']}"
    lines = [
        f"{s['file']}{'' if s['complete'] else '  (cut short: no footer)'}",
        f"duration        {s['duration_s']:.1f} s, started{started} in {s['initial_mode']}",
        f"ended           {_end(s['ended'], at)}",
        f"frames          {s['frames']} ({s['frames_per_s']:.1f}/s), ticks {s['ticks']} ({s['ticks_per_s']:.1f}/s)",
        f"user tracked    {s['user_tracked_share']:.0%} of frames"
        + "".join(f", {k} {v:.0%}" for k, v in {**s["user_share_by_state"], **s["user_share_by_name"]}.items()),
        f"gestures        recognitions: {_listed(s['gestures_recognised'])}; "
        f"executions: {_listed(s['gestures_executed'])}",
        f"maneuvers       {len(s['maneuvers'])}"
        + "".join(f"\n  {at(m['start_s'])} to {at(m['end_s'])}  {m['name']}" for m in s["maneuvers"]),
        f"mode changes    {len(s['mode_changes'])}"
        + "".join(f"\n  {at(c['t_s'])}  {c['from']} -> {c['to']}" for c in s["mode_changes"]),
        f"commands        {_listed(s['commands'])}"
        + "".join(f"\n  {at(c['t_s'])}  {c['command']}" + (f": {c['cause']}" if c["cause"] else "")
                  for c in s["commands_sent"]),
        f"keys            {_listed(s['keys'])}",
        f"photos          {s['photos']} asked, {s['photos_saved']} saved",
        f"videos          {s['videos']} recorded",
        f"battery         min {_figure(s['min_battery_pct'], '%')}",
        f"height          max {_figure(s['max_height_m'], 'm')}, {_figure(s['takeoff_height_m'], 'm')} after the "
        f"take-off, height gained {_figure(s['height_gained_m'], 'm')} after it"
        + ("" if s["ended_on_ground"] is not False else "; the log ends with the vehicle in the air"),
    ]
    for kind in ("warnings", "faults"):
        lines.append(f"{kind:<16}{sum(e['count'] for e in s[kind])}" + _events(s[kind], at))
    return "\n".join(lines)
