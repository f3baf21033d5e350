"""PNG time series of one flight log (`pose2drone log plot`), each with the flight's gestures,
maneuvers, mode changes, commands (take-off, hold, land, emergency) and key presses marked, over
the whole log. Figures are drawn off-screen (no pyplot, no display)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from pose2drone.flightlog.scan import FlightRecords, FlightScan, Series, scan
from pose2drone.flightlog.wall_clock import time_of_day

AXES = (("forward", "forward (m/s)"), ("right", "right (m/s)"), ("up", "up (m/s)"), ("yaw_rate_dps", "yaw (deg/s)"))
COMMAND_COLOURS = {"takeoff": "tab:green", "land": "tab:brown", "hold": "tab:olive", "emergency": "tab:red"}


def _mark_events(ax: Axes, s: FlightScan, label: bool) -> None:
    for i, span in enumerate(s.maneuvers):
        ax.axvspan(span.start_s, span.end_s, color="tab:orange", alpha=0.15,
                   label="maneuver" if label and i == 0 else None)
    for i, (t, _) in enumerate(s.executed):
        ax.axvline(t, color="tab:purple", linestyle="--", linewidth=1, label="gesture" if label and i == 0 else None)
    for i, change in enumerate(s.mode_changes):
        ax.axvline(change.t_s, color="tab:gray", linestyle=":", linewidth=1,
                   label="mode change" if label and i == 0 else None)
    labelled: set[str] = set()
    for command in s.commands:
        name = command["command"]
        if name in COMMAND_COLOURS:
            ax.axvline(command["t_s"], color=COMMAND_COLOURS[name], linewidth=1.5,
                       label=name if label and name not in labelled else None)
            labelled.add(name)
    if s.keys:  # a rug along the bottom: one tick per key press
        ax.plot([t for t, _ in s.keys], [0.0] * len(s.keys), "|", color="black", markersize=8,
                transform=ax.get_xaxis_transform(), label="key" if label else None)
    ax.set_xlim(0.0, max(s.end_t - s.start_t, 1e-3))


def _annotate(ax: Axes, s: FlightScan) -> None:
    """Names along the top of the first plot: which gesture, which mode."""
    top = ax.get_xaxis_transform()
    for t, name in s.executed:
        ax.text(t, 1.01, name, transform=top, rotation=60, fontsize=7, color="tab:purple")
    for change in s.mode_changes:
        ax.text(change.t_s, 1.01, change.after, transform=top, rotation=60, fontsize=7, color="tab:gray")
    for command in s.commands:
        if command["command"] in COMMAND_COLOURS:
            ax.text(command["t_s"], 1.01, command["command"], transform=top, rotation=60, fontsize=7,
                    color=COMMAND_COLOURS[command["command"]])
    for t, key in s.keys:
        ax.text(t, 0.02, key, transform=ax.get_xaxis_transform(), fontsize=6, rotation=90)


def _figure(rows: int, title: str) -> tuple[Figure, list[Axes]]:
    fig = Figure(figsize=(11, 2.4 * rows + 1), layout="constrained")
    axes = list(np.atleast_1d(fig.subplots(rows, 1, sharex=True)))
    fig.suptitle(title)
    return fig, axes


def time_label(s: FlightScan) -> str:
    """The time axis: seconds from the log's start, at its local time of day where the log says."""
    return "time (s)" if s.start_wall_ns is None else f"time (s) from {time_of_day(s.start_wall_ns)} local time"


def _finish(fig: Figure, axes: list[Axes], s: FlightScan, path: Path | None) -> Figure:
    """Marks the events on every plot, labels the time axis and saves the figure (unless path is None)."""
    axes[-1].set_xlabel(time_label(s))
    for i, ax in enumerate(axes):
        _mark_events(ax, s, label=i == 0)
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="upper right", fontsize=8)
    _annotate(axes[0], s)
    if path is not None:
        fig.savefig(path, dpi=100)
    return fig


def _scanned(log: FlightRecords | FlightScan) -> tuple[FlightScan, Series]:
    s = log if isinstance(log, FlightScan) else scan(log, series=True)
    assert s.series is not None
    return s, s.series


def _times(values: object, s: FlightScan) -> np.ndarray:
    return np.asarray(values, dtype=float) - s.start_t


def height_battery_figure(log: FlightRecords | FlightScan, path: Path | None = None) -> Figure:
    s, series = _scanned(log)
    fig, (height, battery) = _figure(2, "height and battery")
    t = _times(series.tick_t, s)
    height.plot(t, np.asarray(series.height_m), label="height")
    height.set_ylabel("height (m)")
    battery.plot(t, np.asarray(series.battery_pct), color="tab:green", label="battery")
    battery.set_ylabel("battery (%)")
    return _finish(fig, [height, battery], s, path)


def plot_setpoints(s: FlightScan, path: Path) -> Path:
    series = s.series
    assert series is not None
    fig, axes = _figure(len(AXES), "setpoints: requested (before the safety supervisor) and sent")
    t = _times(series.tick_t, s)
    for ax, (axis, label) in zip(axes, AXES):
        ax.plot(t, np.asarray(series.requested[axis]), linestyle="--", label="requested")
        ax.plot(t, np.asarray(series.sent[axis]), label="sent")
        ax.set_ylabel(label)
    _finish(fig, axes, s, path)
    return path


def plot_distance(s: FlightScan, target_cm: float, path: Path) -> Path:
    series = s.series
    assert series is not None
    fig, (ax,) = _figure(1, "distance to the user")
    t = _times(series.distance_t, s)
    distance, spread = np.asarray(series.distance_cm), np.asarray(series.spread_cm)
    ax.plot(t, distance, marker=".", markersize=3, linewidth=1, label="distance")
    ax.fill_between(t, distance - spread, distance + spread, alpha=0.25, label="± 1 sd")
    ax.axhline(target_cm, color="black", linewidth=0.8, linestyle="-.", label="target")
    ax.set_ylabel("distance (cm)")
    _finish(fig, [ax], s, path)
    return path


def plot_log(log: FlightRecords, out_dir: Path) -> list[Path]:
    """Writes the PNGs into out_dir, named after the log; returns their paths. One pass over the log."""
    out_dir.mkdir(parents=True, exist_ok=True)
    stem = log.path.stem
    s = scan(log, series=True)
    height_battery = out_dir / f"{stem}_height_battery.png"
    height_battery_figure(s, height_battery)
    return [height_battery,
            plot_setpoints(s, out_dir / f"{stem}_setpoints.png"),
            plot_distance(s, log.config_or_default().follow.target_distance_cm, out_dir / f"{stem}_distance.png")]
