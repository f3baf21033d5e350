"""The shared `pose2drone eval <what>` parent: each evaluation module adds its own <what>."""

from __future__ import annotations

import argparse


def eval_subparsers(subparsers: argparse._SubParsersAction) -> argparse._SubParsersAction:
    """The `eval` parser's subcommands, creating `eval` on first use."""
    parser = subparsers.choices.get("eval")
    if parser is None:
        parser = subparsers.add_parser("eval")
        parser.set_defaults(eval_actions=parser.add_subparsers(dest="evaluation", required=True))
    return parser.get_default("eval_actions")
