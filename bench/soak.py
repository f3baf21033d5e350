"""Soak: the full app (simulated drone, HUD with a viewer, flight log) flown for a long time on
recorded frames of one person (gestures among them), with an operator who now and then flies
down by keyboard and hands back to follow+gesture mode. Every 10 s it samples the process's
RSS, threads and open file descriptors. Figures: peak RSS, RSS growth per 10 minutes after the
warm-up (least-squares slope), threads and descriptors at the end against the warm-up's, and the
warnings by kind. The simulated battery is swapped every minute so the whole run is flown.
Targets (issue 8): growth < 5 MB / 10 min, no thread or descriptor growth.

    .venv/bin/python bench/soak.py [--minutes 30] [--fps 15] [--json]
"""

from __future__ import annotations

import argparse
import http.client
import json
import os
import sys
import tempfile
import threading
import time
from collections import Counter
from pathlib import Path
from urllib.parse import urlsplit

import numpy as np

# Run as a script, bench/ comes first on sys.path and its files would shadow packages of the project.
_BENCH = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _BENCH]
sys.path.insert(0, str(_BENCH.parent))
sys.path.insert(0, str(_BENCH))

from app import Viewer, footage  # noqa: E402
from pose2drone.flight.flight import Flight, FlightOptions  # noqa: E402
from pose2drone.flightlog.reader import read_log  # noqa: E402
from pose2drone.flightlog.summary import summarize  # noqa: E402
from pose2drone.config import load_config  # noqa: E402
from pose2drone.control.modes import Mode  # noqa: E402
from pose2drone.sim.wall_clock import WallClockSim  # noqa: E402

SAMPLE_S = 10.0
OPERATOR_EVERY_S = 45.0
WARMUP_S = 120.0


def process_figures() -> tuple[float, int, int]:
    """RSS in MB, threads, open descriptors of this process."""
    status = Path("/proc/self/status").read_text()
    rss_kb = next(int(line.split()[1]) for line in status.splitlines() if line.startswith("VmRSS:"))
    return rss_kb / 1024.0, len(os.listdir("/proc/self/task")), len(os.listdir("/proc/self/fd"))


class Operator(threading.Thread):
    """Presses keys in the HUD as a person would: down for a second and a half, then 1 and 2 to
    hand back to follow+gesture mode; and swaps the simulated battery."""

    def __init__(self, flight: Flight, url: str, stop: threading.Event) -> None:
        super().__init__(daemon=True)
        parts = urlsplit(url)
        self.flight, self.stop = flight, stop
        self.host, self.port = parts.hostname or "127.0.0.1", parts.port or 80
        self.origin = f"http://{parts.hostname}:{parts.port}"
        self.presses = 0
        self.refused = 0

    def press(self, key: str) -> None:
        """One request on its own connection, as a page's fetch after a pause would open one (the
        HUD closes idle connections)."""
        connection = http.client.HTTPConnection(self.host, self.port, timeout=5)
        try:
            connection.request("POST", "/api/key", json.dumps({"key": key}).encode(),
                               {"Content-Type": "application/json", "Origin": self.origin})
            if connection.getresponse().status == 200:
                self.presses += 1
            else:
                self.refused += 1
        except (OSError, http.client.HTTPException):
            self.refused += 1  # the app closed the HUD: the flight is over
        finally:
            connection.close()

    def run(self) -> None:
        next_swap = time.monotonic() + 60.0
        while not self.stop.wait(OPERATOR_EVERY_S):
            for _ in range(15):
                self.press("s")
                time.sleep(0.1)
            self.press("1")
            self.press("2")
            if time.monotonic() >= next_swap:
                self.flight.backend.sim.battery_pct = 100.0  # type: ignore[attr-defined]
                next_swap += 60.0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--minutes", type=float, default=30.0)
    parser.add_argument("--fps", type=float, default=15.0, help="camera rate of the recording")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    samples: list[tuple[float, float, int, int]] = []
    stop = threading.Event()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "footage"
        folder.mkdir()
        footage(folder)
        options = FlightOptions(backend="sim", source=str(folder), out_dir=Path(tmp) / "flight",
                                mode=Mode.FOLLOW_GESTURE, takeoff=True, fps=args.fps, loops=0, hud_port=0,
                                drop_late=True, duration_s=args.minutes * 60.0)  # a camera's pace
        config = load_config()
        flight = Flight(config, options, backend=WallClockSim(config))
        started = time.monotonic()
        helpers: list[threading.Thread] = []

        def sample() -> None:
            while not stop.wait(SAMPLE_S):
                samples.append((time.monotonic() - started, *process_figures()))

        operators: list[Operator] = []

        def on_hud(url: str) -> None:
            operators.append(Operator(flight, url, stop))
            helpers.extend([Viewer(url), operators[0], threading.Thread(target=sample, daemon=True)])
            for helper in helpers:
                helper.start()

        result = flight.run(announce=on_hud)
        stop.set()
        helpers[0].stop.set()  # type: ignore[attr-defined]
        time.sleep(1.0)
        _, threads_end, fds_end = process_figures()
        flight_log = read_log(result.log_path)
        summary = summarize(flight_log)
        flown = [tick["telemetry"]["in_air"] for tick in flight_log.ticks]
    late = [s for s in samples if s[0] >= WARMUP_S] or samples
    t = np.array([s[0] for s in late])
    rss = np.array([s[1] for s in late])
    slope_mb_per_s = float(np.polyfit(t, rss, 1)[0]) if len(late) >= 2 else float("nan")
    warnings = Counter(w["text"] for w in summary["warnings"])
    figures = {
        "minutes": round(result.duration_s / 60.0, 1),
        "frames": result.frames,
        "rss_growth_mb_per_10min": round(slope_mb_per_s * 600.0, 2),
        "peak_rss_mb": round(max(s[1] for s in samples), 1),
        "rss_after_warmup_mb": round(float(rss[0]), 1),
        "threads_after_warmup": late[0][2],
        "threads_end_of_flight": samples[-1][2],
        "threads_end": threads_end,
        "fds_after_warmup": late[0][3],
        "fds_end_of_flight": samples[-1][3],
        "fds_end": fds_end,
        "warnings": len(summary["warnings"]),
        "warnings_by_text": dict(warnings),
        "faults": [f["text"] for f in summary["faults"]],
        "gestures_executed": summary["gestures_executed"],
        "key_presses": operators[0].presses if operators else 0,
        "key_presses_refused": operators[0].refused if operators else 0,
        "min_battery_pct": summary["min_battery_pct"],
        "air_share": round(sum(1 for tick in flown if tick) / max(1, len(flown)), 3),
        "exit_reason": result.reason,
        "targets": {"rss_growth_mb_per_10min": 5.0},
    }
    if args.json:
        print(json.dumps(figures))
    else:
        for key, value in figures.items():
            print(f"{key:26s} {value}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
