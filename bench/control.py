"""Control cost: one safety-supervisor decision, and one whole control step (controller, both
Kalman filters, smoother, supervisor) in FOLLOW+GESTURE with a fresh perception result every
second step, as at 15 FPS of perception and 30 Hz of control. Figures: median and p99 in ms.
Targets (issue 6): supervisor < 0.1 ms, control step < 1 ms. Also what the setpoint smoother
costs in delay (63% rise time of a 0.5 m/s step, at 30 Hz) and what it removes in jitter
(output / input standard deviation of a 0.3 m/s setpoint with 0.1 m/s white noise on it).

    .venv/bin/python bench/control.py [--steps 20000] [--json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

# Run as a script, bench/ comes first on sys.path and its files would shadow packages of the project.
_BENCH = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _BENCH]
sys.path.insert(0, str(_BENCH.parent))

from pose2drone.config import Config  # noqa: E402
from pose2drone.flightlog.replay import LoggedVehicle  # noqa: E402
from pose2drone.runtime.command_runner import CommandRunner  # noqa: E402
from pose2drone.runtime.loop import Loop  # noqa: E402
from pose2drone.control.modes import Mode  # noqa: E402
from pose2drone.control.safety import SafetySupervisor, Situation  # noqa: E402
from pose2drone.control.smoother import SetpointSmoother  # noqa: E402
from pose2drone.types import GestureEvent, Observation, Setpoint, Telemetry  # noqa: E402

DT = 1 / 30
FLYING = Telemetry(battery_pct=80.0, height_m=1.5, armed=True, in_air=True, link_alive=True, vehicle="bench")


def percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(round(q * (len(ordered) - 1))))]


def time_supervisor(steps: int) -> list[float]:
    supervisor = SafetySupervisor(Config().safety)
    samples = []
    for k in range(steps):
        t = k * DT
        setpoint = Setpoint(0.3 + 0.01 * (k % 7), -0.2, 0.1, 20.0 * ((k % 5) - 2), t)
        situation = Situation(t, FLYING, True, t - 0.05, t - 0.05)
        start = time.perf_counter()
        supervisor.decide(setpoint, situation)
        samples.append(time.perf_counter() - start)
    return samples


def time_control_step(steps: int) -> list[float]:
    vehicle = LoggedVehicle()
    loop = Loop(Config(), vehicle, CommandRunner(vehicle), Mode.FOLLOW_GESTURE)  # decide() only
    samples = []
    for k in range(steps):
        t = k * DT
        observation = None
        if k % 2 == 0:  # a new perception result every other step; a gesture now and then
            gesture = GestureEvent("Up", t) if k % 600 == 0 else None
            observation = Observation(t, 0.05 * ((k // 40) % 3 - 1), -0.02, 200.0 + 10.0 * ((k // 30) % 3 - 1), gesture)
        start = time.perf_counter()
        loop.decide(t, observation, [], FLYING)
        samples.append(time.perf_counter() - start)
    return samples


def smoother_rise_63_s(step: float = 0.5, at_s: float = 1.0) -> float:
    smoother = SetpointSmoother(Config().smoother)
    for k in range(int(5 / DT)):
        t = k * DT
        if smoother.smooth(Setpoint(forward=step if t >= at_s else 0.0, t=t)).forward >= 0.63 * step:
            return t - at_s
    return float("inf")


def smoother_jitter_ratio(samples: int = 3000) -> float:
    smoother = SetpointSmoother(Config().smoother)
    noise = np.random.default_rng(0).normal(0.0, 0.1, samples)
    out = np.array([smoother.smooth(Setpoint(forward=0.3 + noise[k], t=k * DT)).forward for k in range(samples)])
    return float(np.std(out[30:]) / np.std(noise[30:]))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    time_control_step(200)  # warm up
    supervisor = [s * 1e3 for s in time_supervisor(args.steps)]
    step = [s * 1e3 for s in time_control_step(args.steps)]
    figures = {
        "supervisor_decision_ms": round(statistics.median(supervisor), 5),
        "supervisor_decision_p99_ms": round(percentile(supervisor, 0.99), 5),
        "control_step_ms": round(statistics.median(step), 4),
        "control_step_p99_ms": round(percentile(step, 0.99), 4),
        "smoother_rise_63_ms": round(smoother_rise_63_s() * 1e3, 1),
        "smoother_jitter_ratio": round(smoother_jitter_ratio(), 3),
        "steps": args.steps,
    }
    if args.json:
        print(json.dumps(figures))
    else:
        print(f"supervisor decision: median {figures['supervisor_decision_ms']} ms, "
              f"p99 {figures['supervisor_decision_p99_ms']} ms (target < 0.1 ms)")
        print(f"control step:        median {figures['control_step_ms']} ms, "
              f"p99 {figures['control_step_p99_ms']} ms (target < 1 ms)")
        print(f"setpoint smoother:   63% rise of a step in {figures['smoother_rise_63_ms']} ms at 30 Hz, "
              f"jitter kept {figures['smoother_jitter_ratio']:.0%}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
