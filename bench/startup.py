"""Start-up time: how long `pose2drone --help` and importing the flight take, each in a fresh
interpreter of this venv (the median of several runs): the wall time of the whole subprocess, and
beside it its CPU time (user + system), which a busy machine does not inflate.

`--help` lists the commands without importing their modules (pose2drone/cli.py), so it measures
the interpreter and the parser; `import pose2drone.flight.flight` is what `pose2drone fly` loads
before it flies. The project's bytecode is compiled first, as an installed package's is (pip
compiles at install): with PYTHONDONTWRITEBYTECODE set, as on this machine, every run would
otherwise compile the sources again, a third of a second of CPU. Targets (issue 22): help_s ≤ 0.3 s, import_flight_s ≤ 0.8 s. `--json` prints
one JSON object: help_s, help_cpu_s, import_flight_s, import_flight_cpu_s, runs.

    .venv/bin/python bench/startup.py [--runs 5] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# The console script of this venv, beside its interpreter.
ENTRY_POINT = Path(sys.executable).with_name("pose2drone")
COMMANDS = {
    "help_s": [str(ENTRY_POINT), "--help"],
    "import_flight_s": [sys.executable, "-c", "import pose2drone.flight.flight"],
}
TARGETS = {"help_s": 0.3, "import_flight_s": 0.8}


def timed(command: list[str]) -> tuple[float, float]:
    """The command's wall seconds and CPU seconds (its own, from wait4)."""
    start = time.perf_counter()
    child = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(child.pid, 0)
    wall = time.perf_counter() - start
    child.returncode = os.waitstatus_to_exitcode(status)
    if child.returncode != 0:
        raise SystemExit(f"startup: {' '.join(command)} exited {child.returncode}")
    return wall, usage.ru_utime + usage.ru_stime


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    runs = max(1, args.runs)
    subprocess.run([sys.executable, "-m", "compileall", "-q", str(ROOT / "pose2drone"), str(ROOT / "bridges")],
                   check=True)
    figures: dict[str, float | int] = {}
    for name, command in COMMANDS.items():
        walls, cpus = zip(*(timed(command) for _ in range(runs)))
        figures[name] = statistics.median(walls)
        figures[name.replace("_s", "_cpu_s")] = statistics.median(cpus)
    figures["runs"] = runs
    if args.json:
        print(json.dumps(figures))
        return
    print(f"pose2drone --help: {figures['help_s']:.2f} s, CPU {figures['help_cpu_s']:.2f} s "
          f"(target ≤ {TARGETS['help_s']} s)")
    print(f"import pose2drone.flight.flight: {figures['import_flight_s']:.2f} s, "
          f"CPU {figures['import_flight_cpu_s']:.2f} s (target ≤ {TARGETS['import_flight_s']} s)")
    print(f"median of {runs} runs each")


if __name__ == "__main__":
    main()
