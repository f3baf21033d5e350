"""Start-up time: how long `pose2drone --help` and importing the flight take, each in a fresh
interpreter of this venv (the median of several runs, wall time of the whole subprocess).

`--help` builds the parser from every command module, so it measures what the commands import
before they run; `import pose2drone.flight.flight` is what `pose2drone fly` loads before it flies.
Targets (issue 12): help_s ≤ 1.0 s, import_flight_s ≤ 1.5 s. `--json` prints one JSON object:
help_s, import_flight_s, runs.

    .venv/bin/python bench/startup.py [--runs 5] [--json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

# The console script of this venv, beside its interpreter.
ENTRY_POINT = Path(sys.executable).with_name("pose2drone")
COMMANDS = {
    "help_s": [str(ENTRY_POINT), "--help"],
    "import_flight_s": [sys.executable, "-c", "import pose2drone.flight.flight"],
}


def wall_s(command: list[str]) -> float:
    start = time.perf_counter()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    figures: dict[str, float | int] = {name: statistics.median(wall_s(command) for _ in range(max(1, args.runs)))
                                       for name, command in COMMANDS.items()}
    figures["runs"] = max(1, args.runs)
    if args.json:
        print(json.dumps(figures))
        return
    print(f"pose2drone --help: {figures['help_s']:.2f} s (target ≤ 1.0 s)")
    print(f"import pose2drone.flight.flight: {figures['import_flight_s']:.2f} s (target ≤ 1.5 s)")
    print(f"median of {figures['runs']} runs each")


if __name__ == "__main__":
    main()
