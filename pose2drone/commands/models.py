"""`pose2drone models fetch|status`."""

from __future__ import annotations

import argparse
import sys

from pose2drone.perception.models import FETCH_COMMAND, ModelError, fetch_models, model_status, models_dir


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("models")
    actions = parser.add_subparsers(dest="models_action", required=True)
    fetch = actions.add_parser("fetch", help="download the mediapipe wheel with pip and cache its pose models")
    fetch.add_argument("--force", action="store_true", help="fetch even when the cache is valid")
    fetch.set_defaults(run=_fetch)
    status = actions.add_parser("status", help="say which models are cached and valid")
    status.set_defaults(run=_status)


def _fetch(args: argparse.Namespace) -> int:
    try:
        directory = fetch_models(force=args.force)
    except ModelError as exc:  # a fetch that failed is a failed run (1), not a usage error (2)
        print(f"pose2drone: {exc}", file=sys.stderr)
        return 1
    print(f"pose models ready in {directory}")
    return 0


def _status(args: argparse.Namespace) -> int:
    status = model_status()
    print(f"models directory: {models_dir()}")
    for name, state in status.items():
        print(f"  {name}: {state}")
    if set(status.values()) == {"ok"}:
        return 0
    bad = ", ".join(f"{name} {state}" for name, state in status.items() if state != "ok")
    print(f"pose2drone: {bad}: run `{FETCH_COMMAND}` (or set POSE2DRONE_MODELS to a folder that holds them)",
          file=sys.stderr)
    return 1
