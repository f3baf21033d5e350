"""Bridge latency on loopback: setpoint to datagram, and emergency() to its datagram.

Each bridge flies its fake endpoint (tests/fakes, 127.0.0.1 only). A sample is the time from
calling send(setpoint) to the fake receiving the datagram that carries it (both on the monotonic
clock of this process), so it includes the fake's own receive path. Setpoints change every
sample so each one is new. Emergency: from calling emergency() to the fake receiving its
datagram, repeated. Figures: median and p99 in ms per bridge; `emergency_ms` is the worst p99
of the two bridges. Targets (issue 3): p99 <= 5 ms, emergency <= 20 ms.

    .venv/bin/python bench/bridges.py [--samples 200] [--json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

# Run as a script, bench/ comes first on sys.path and this file would shadow the `bridges` package.
_BENCH = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _BENCH]
sys.path[:0] = [str(_BENCH.parent), str(_BENCH.parent / "tests")]  # the project, and the fakes in tests/

from fakes.harnesses import Harness, MavlinkHarness, TelloHarness  # noqa: E402

from bridges.mavlink_protocol import Autopilot  # noqa: E402
from pose2drone.types import Setpoint  # noqa: E402

PACE_S = 0.01  # between samples: faster than the 20 Hz stream, so every sample is a fresh send


def percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(round(q * (len(ordered) - 1))))]


STEP = 0.01  # m/s; one Tello rc unit at the harness's 1 m/s full scale, exact for MAVLink floats
SPAN = 201  # rc values -100..100 per axis: forward and right together number 201 * 201 samples


def encode(i: int) -> Setpoint:
    return Setpoint(forward=(i % SPAN - 100) * STEP, right=(i // SPAN - 100) * STEP)


def decode(setpoint: Setpoint) -> int:
    return round(setpoint.forward / STEP) + 100 + SPAN * (round(setpoint.right / STEP) + 100)


def setpoint_latencies_ms(rig: Harness, samples: int) -> list[float]:
    """Each sample a new setpoint; its latency ends when it, or a newer one, arrives.

    The bridges keep only the newest setpoint, so one superseded before it left counts until its
    successor arrived: a stalled sender shows up as latency, never as a missing sample.
    """
    calls = []
    for i in range(1, samples + 1):  # 0 would be the hover already streaming
        calls.append(time.monotonic())
        rig.backend.send(encode(i))
        time.sleep(PACE_S)
    time.sleep(0.1)
    wire = [(t, decode(sp)) for t, sp in rig.wire_setpoints()]
    latencies = []
    for i, t_call in enumerate(calls, start=1):
        arrival = next((t for t, index in wire if t >= t_call and index >= i), None)
        if arrival is None:
            raise RuntimeError(f"{rig.name}: setpoint {i} never reached the wire")
        latencies.append((arrival - t_call) * 1000.0)
    return latencies


def emergency_latencies_ms(rig: Harness, repeats: int) -> list[float]:
    latencies = []
    for _ in range(repeats):
        seen = len(rig.emergency_times())
        t_call = time.monotonic()
        rig.backend.emergency()
        rig.wait_for(lambda: len(rig.emergency_times()) > seen, 1.0)
        latencies.append((rig.emergency_times()[seen] - t_call) * 1000.0)
        time.sleep(0.02)
    return latencies


def measure(rig: Harness, samples: int, repeats: int) -> dict[str, float]:
    with rig:
        rig.backend.connect()
        rig.backend.takeoff()
        time.sleep(0.1)
        latencies = setpoint_latencies_ms(rig, samples)
        rig.backend.hold()
        emergency = emergency_latencies_ms(rig, repeats)
    return {
        "median_ms": statistics.median(latencies),
        "p99_ms": percentile(latencies, 0.99),
        "emergency_p99_ms": percentile(emergency, 0.99),
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--samples", type=int, default=200)
    parser.add_argument("--emergencies", type=int, default=20)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    if not 1 <= args.samples < SPAN * SPAN or args.emergencies < 1:
        parser.error(f"--samples must be in 1..{SPAN * SPAN - 1} and --emergencies at least 1")
    tello = measure(TelloHarness(), args.samples, args.emergencies)
    mavlink = measure(MavlinkHarness(Autopilot.PX4), args.samples, args.emergencies)
    figures = {
        "tello_median_ms": round(tello["median_ms"], 3),
        "tello_p99_ms": round(tello["p99_ms"], 3),
        "mavlink_median_ms": round(mavlink["median_ms"], 3),
        "mavlink_p99_ms": round(mavlink["p99_ms"], 3),
        "tello_emergency_ms": round(tello["emergency_p99_ms"], 3),
        "mavlink_emergency_ms": round(mavlink["emergency_p99_ms"], 3),
        "emergency_ms": round(max(tello["emergency_p99_ms"], mavlink["emergency_p99_ms"]), 3),
        "samples": args.samples,
    }
    if args.json:
        print(json.dumps(figures))
    else:
        for key, value in figures.items():
            print(f"{key:22} {value}")
        ok = figures["tello_p99_ms"] <= 5 and figures["mavlink_p99_ms"] <= 5 and figures["emergency_ms"] <= 20
        print("targets (p99 <= 5 ms, emergency <= 20 ms):", "met" if ok else "NOT met")
    return 0


if __name__ == "__main__":
    sys.exit(main())
