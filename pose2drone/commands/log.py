"""`pose2drone log summary|plot FILE`: the figures and the time series of a recorded flight."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

# Heavy imports wait in the functions that need them: `pose2drone --help` loads every command module.


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("log")
    actions = parser.add_subparsers(dest="log_action", required=True)

    summary = actions.add_parser("summary", help="the flight's figures: duration, tracking, gestures, battery, ...")
    summary.add_argument("file", help="the flight log (.mcap), closed or cut short by a crash")
    summary.add_argument("--json", action="store_true", help="print one JSON object of the figures")
    summary.set_defaults(run=run_summary)

    plot = actions.add_parser("plot", help="PNG time series: height, battery, setpoints, distance")
    plot.add_argument("file", help="the flight log (.mcap)")
    plot.add_argument("--out", help="folder for the PNGs (default: the log's folder)")
    plot.set_defaults(run=run_plot)


def run_summary(args: argparse.Namespace) -> int:
    from pose2drone.flightlog.reader import open_log, with_records
    from pose2drone.flightlog.summary import format_summary, summarize

    figures = summarize(with_records(open_log(args.file)))  # a LogError is one line, exit 2
    print(json.dumps(figures) if args.json else format_summary(figures))
    return 0


def run_plot(args: argparse.Namespace) -> int:
    from pose2drone.flightlog.plot import plot_log  # matplotlib only where a plot is asked for
    from pose2drone.flightlog.reader import open_log, with_records

    for path in plot_log(with_records(open_log(args.file)), Path(args.out) if args.out else Path(args.file).parent):
        print(path)
    return 0
