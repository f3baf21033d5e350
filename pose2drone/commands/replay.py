"""`pose2drone replay FILE`: runs the logged flight's controller again on the logged inputs and
checks that it sends, bit for bit, what the log says it sent."""

from __future__ import annotations

import argparse
import json

# Heavy imports wait in the functions that need them: `pose2drone --help` loads every command module.


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("replay")
    parser.add_argument("file", help="the flight log (.mcap)")
    parser.add_argument("--json", action="store_true", help="print one JSON object: ticks, mismatches, first_mismatch")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from pose2drone.flightlog.reader import open_log
    from pose2drone.flightlog.replay import replay
    from pose2drone.flightlog.wall_clock import time_of_day

    log = open_log(args.file)
    result = replay(log)  # a bad log raises LogError: one line, exit 2
    first = result.first
    if args.json:
        print(json.dumps({"ticks": result.ticks, "mismatches": result.mismatches,
                          "first_mismatch": None if first is None else vars(first)}))
    elif result.ticks == 0:
        print("the log holds no ticks: nothing to replay")
    elif first is None:
        print(f"{result.ticks} ticks reproduced exactly")
    else:
        at = f"at {time_of_day(log.anchor.wall_ns_at(first.t))} " if log.anchor is not None else ""
        print(f"{result.mismatches} of {result.ticks} ticks differ; first: tick {first.tick} {at}(t={first.t!r}) "
              f"{first.setpoint}.{first.axis} logged {first.logged!r}, replayed {first.replayed!r}")
    return 0 if result.ticks and first is None else 1
