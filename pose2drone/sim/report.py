"""The demo's report folder: a top-down trajectory, distance and centring time series, the
gestures recognised and executed, and the figures as JSON."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from pose2drone.sim.closed_loop import Trace  # noqa: E402


def _shade_maneuvers(ax: plt.Axes, trace: Trace) -> None:
    t = trace.column("t")
    busy = np.array([s.maneuver is not None for s in trace.samples])
    edges = np.flatnonzero(np.diff(np.concatenate([[0], busy.astype(int), [0]])))
    for start, end in zip(edges[0::2], edges[1::2]):
        ax.axvspan(t[start], t[end - 1], color="orange", alpha=0.2, lw=0)
        ax.text(t[start], ax.get_ylim()[1], trace.samples[start].maneuver or "", fontsize=7, va="top")


def trajectory_png(trace: Trace, path: Path) -> None:
    fig, ax = plt.subplots(figsize=(7, 7))
    dx = np.array([s.drone.x for s in trace.samples])
    dy = np.array([s.drone.y for s in trace.samples])
    px = np.array([s.person.x for s in trace.samples])
    py = np.array([s.person.y for s in trace.samples])
    ax.plot(px, py, "-", color="tab:blue", label="person")
    ax.plot(dx, dy, "-", color="tab:red", label="drone")
    step = max(1, len(trace.samples) // 40)
    for s in trace.samples[::step]:
        yaw = np.radians(s.drone.yaw_deg)
        ax.arrow(s.drone.x, s.drone.y, 0.25 * np.cos(yaw), 0.25 * np.sin(yaw), color="tab:red", width=0.01,
                 alpha=0.5)
        head = np.radians(s.person.heading_deg)
        ax.arrow(s.person.x, s.person.y, 0.2 * np.cos(head), 0.2 * np.sin(head), color="tab:blue", width=0.01,
                 alpha=0.5)
    for name, t in trace.executed:
        i = min(range(len(trace.samples)), key=lambda k: abs(trace.samples[k].t - t))
        ax.annotate(name, (dx[i], dy[i]), fontsize=8, color="tab:red")
    ax.plot(dx[0], dy[0], "ks", label="takeoff")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("Top-down trajectory (arrows: where each faces)")
    ax.legend()
    ax.grid(True, alpha=0.3)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)


def distance_png(trace: Trace, path: Path, target_cm: float, steady: np.ndarray) -> None:
    t = trace.column("t")
    fig, ax = plt.subplots(figsize=(10, 4))
    ax.plot(t, trace.column("estimate_cm"), ".", ms=2, color="gray", label="estimate (perception)")
    ax.plot(t, trace.column("distance_cm"), "-", color="tab:blue", label="true distance")
    ax.plot(t[steady], trace.column("distance_cm")[steady], ".", ms=2, color="tab:green", label="steady state")
    ax.axhline(target_cm, color="k", lw=0.8)
    ax.axhspan(target_cm - 15, target_cm + 15, color="green", alpha=0.08)
    ax.set_ylim(100, 320)
    _shade_maneuvers(ax, trace)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("distance (cm)")
    ax.legend(loc="lower right", fontsize=8)
    ax.grid(True, alpha=0.3)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)


def centring_png(trace: Trace, path: Path, steady: np.ndarray) -> None:
    t, c = trace.column("t"), trace.column("centring")
    fig, ax = plt.subplots(figsize=(10, 4))
    ax.plot(t, c, "-", color="tab:purple", label="head offset from centre (fraction of width)")
    ax.plot(t[steady], c[steady], ".", ms=2, color="tab:green", label="steady state")
    for bound in (-0.1, 0.1):
        ax.axhline(bound, color="k", lw=0.8, ls="--")
    ax.set_ylim(-0.6, 0.6)
    _shade_maneuvers(ax, trace)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("centring error")
    ax.legend(loc="lower right", fontsize=8)
    ax.grid(True, alpha=0.3)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)


def write_report(out: Path, trace: Trace, figures: dict, steady: np.ndarray, target_cm: float) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / "trajectory.png", out / "distance.png", out / "centring.png", out / "gestures.json",
             out / "summary.json"]
    trajectory_png(trace, paths[0])
    distance_png(trace, paths[1], target_cm, steady)
    centring_png(trace, paths[2], steady)
    gestures = {
        "scripted": [{"name": c.name, "start_t": round(c.start_t, 2), "end_t": round(c.end_t, 2)} for c in trace.cues],
        "recognised": [{"name": g.name, "t": round(g.t, 2)} for g in trace.recognised],
        "executed": [{"name": n, "t": round(t, 2)} for n, t in trace.executed],
    }
    paths[3].write_text(json.dumps(gestures, indent=2), encoding="utf-8")
    paths[4].write_text(json.dumps(figures, indent=2), encoding="utf-8")
    return paths
