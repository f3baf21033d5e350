"""`pose2drone demo`: the scripted scenario on the closed-loop simulator, with a report folder."""

from __future__ import annotations

import argparse
import dataclasses
import json
import logging
import math
import time
from pathlib import Path

from pose2drone.commands.arg_types import positive_float
from pose2drone.config import Config, load_config

# Heavy imports wait in the functions that need them: `pose2drone --help` loads every command module.


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("demo")
    parser.add_argument("--json", action="store_true", help="print the figures as one JSON object")
    parser.add_argument("--out", default="out/demo", help="report folder (default: out/demo)")
    parser.add_argument("--fps", type=positive_float, help="perception frame rate (default: sim.perception_fps)")
    parser.add_argument("--seed", type=int, help="random seed (default: sim.seed)")
    parser.add_argument("--distance", choices=("regression", "paper", "geometric", "truth"),
                        help="distance: the estimator with this method (default: distance.method), or "
                             "'truth': the true distance with sim.distance_noise relative noise")
    parser.set_defaults(run=run)


def _config(args: argparse.Namespace) -> Config:
    config = load_config(args.config)
    if args.distance not in (None, "truth"):
        config = dataclasses.replace(config, distance=dataclasses.replace(config.distance, method=args.distance))
    sim = config.sim
    if args.fps is not None:
        sim = dataclasses.replace(sim, perception_fps=args.fps)
    if args.seed is not None:
        sim = dataclasses.replace(sim, seed=args.seed)
    return dataclasses.replace(config, sim=sim)


def _rounded(value: object) -> object:
    return round(value, 3) if isinstance(value, float) and math.isfinite(value) else value


def run(args: argparse.Namespace) -> int:
    import numpy as np

    from pose2drone.sim.closed_loop import ClosedLoop
    from pose2drone.sim.metrics import circle_end, follow_figures, steady_mask, tally_gestures
    from pose2drone.sim.perception import NoisyTruth
    from pose2drone.sim.report import write_report
    from pose2drone.sim.scenarios import ENGAGE_AT_S, SETTLE_S, demo_scenario

    config = _config(args)
    scenario = demo_scenario(config.sim.seed)
    distance: NoisyTruth | None = None  # the closed loop's own: the configured estimator
    if args.distance == "truth":
        distance = NoisyTruth(config.sim.distance_noise, np.random.default_rng(config.sim.seed + 1))
    started = time.perf_counter()
    package_log = logging.getLogger("pose2drone")
    level = package_log.level
    if args.json:
        package_log.setLevel(logging.ERROR)  # one JSON object on stdout, nothing else
    try:
        trace = ClosedLoop(config, scenario, distance).run()
    finally:
        package_log.setLevel(level)  # run in-process (tests), the caller's logging stays as it was
    wall_s = time.perf_counter() - started
    target = config.follow.target_distance_cm
    steady = steady_mask(trace, ENGAGE_AT_S + SETTLE_S)
    circle = circle_end(trace)
    tally = tally_gestures(trace.cues, trace.executed)
    figures = {
        **follow_figures(trace, steady, target),
        "circle_end_angle_deg": circle.angle_deg if circle else math.nan,
        "circle_end_distance_error_cm": circle.distance_error_cm if circle else math.nan,
        "gestures_scripted": tally.scripted,
        "gestures_executed": tally.executed,
        "false_maneuvers": tally.false_maneuvers,
        "gestures_recognised": len(trace.recognised),
        "perception_fps": config.sim.perception_fps,
        "distance_source": args.distance or config.distance.method,
        "sim_s": round(trace.samples[-1].t, 2),
        "wall_s": round(wall_s, 2),
    }
    figures = {k: _rounded(v) for k, v in figures.items()}
    out = Path(args.out)
    paths = write_report(out, trace, figures, steady, target)
    if args.json:
        print(json.dumps({**figures, "report_dir": str(out)}))
        return 0
    print(f"pose2drone demo: {figures['sim_s']} s simulated in {figures['wall_s']} s, "
          f"perception {config.sim.perception_fps:g} FPS, distance from {figures['distance_source']}")
    print(f"  distance (steady): mean {figures['distance_cm_mean']} cm, max error "
          f"{figures['distance_cm_steady_max_abs_error']} cm (target {target:g} ± 15)")
    print(f"  centring (steady): max {figures['centering_error_steady_frac']} of the frame width (limit 0.1)")
    print(f"  circle-around: ends {figures['circle_end_angle_deg']}° from the user's front, distance off by "
          f"{figures['circle_end_distance_error_cm']} cm")
    print(f"  gestures: {tally.scripted} scripted, {tally.executed} executed once, {tally.false_maneuvers} false")
    print("    recognised: " + ", ".join(f"{g.name}@{g.t:.1f}s" for g in trace.recognised))
    print("    executed:   " + ", ".join(f"{n}@{t:.1f}s" for n, t in trace.executed))
    print("  report: " + ", ".join(str(p) for p in paths))
    return 0
