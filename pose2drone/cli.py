"""The `pose2drone` command. Each subcommand lives in its own module under pose2drone/commands/."""

from __future__ import annotations

import argparse
import importlib
import logging
import sys
from collections.abc import Iterator

from pose2drone.errors import UserError

DESCRIPTION = "Fly a drone with arm gestures and face following, from its own camera."

# Each module has register(subparsers); its parser sets `run` to a function(args) -> exit code.
# By the subcommands each registers: a command line names one, and only its module is imported
# (the others would pull in torch, OpenCV and the rest: seconds before anything happens).
COMMAND_MODULES = {
    "pose2drone.commands.models": ("models",),
    "pose2drone.commands.perceive": ("perceive",),
    "pose2drone.commands.register": ("register", "users", "unregister"),
    "pose2drone.commands.distance": ("distance",),
    "pose2drone.commands.sitl_check": ("sitl-check",),
    "pose2drone.commands.demo": ("demo",),
    "pose2drone.commands.eval_gestures": ("eval",),
    "pose2drone.commands.config_cmd": ("config",),
    "pose2drone.commands.gestures": ("gestures",),
    "pose2drone.commands.fly": ("fly",),
    "pose2drone.commands.log": ("log",),
    "pose2drone.commands.replay": ("replay",),
    "pose2drone.commands.calibrate": ("calibrate",),
}
# The main parser's options that take a value (so that value is not taken for the command).
VALUE_OPTIONS = ("--config",)


def _add_common(parser: argparse.ArgumentParser, default: object) -> None:
    """The options every command takes. On subcommands their default is SUPPRESS, so that one given
    before the subcommand is not overwritten by the subcommand's default."""
    parser.add_argument("--config", metavar="FILE", default=default, help="TOML file overlaid on the defaults")
    parser.add_argument("--debug", action="store_true", default=default, help="show the full trace of an error")
    parser.add_argument("-v", "--verbose", action="store_true", default=default, help="log debug messages")


def _subcommands(parser: argparse.ArgumentParser) -> Iterator[argparse.ArgumentParser]:
    """Every parser below this one, each once (aliases share a parser)."""
    seen: set[int] = set()
    stack = [parser]
    while stack:
        for action in stack.pop()._actions:
            if isinstance(action, argparse._SubParsersAction):
                for child in action.choices.values():
                    if id(child) not in seen:
                        seen.add(id(child))
                        stack.append(child)
                        yield child


class _Parser(argparse.ArgumentParser):
    """A usage mistake is one line naming it and where help is, not the whole usage block."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: {message} (see {self.prog} --help)\n")


def _named_command(argv: list[str]) -> str | None:
    words = iter(argv)
    for word in words:
        if word in VALUE_OPTIONS:
            next(words, None)
        elif not word.startswith("-"):
            return word
    return None


def build_parser(argv: list[str] | None = None) -> argparse.ArgumentParser:
    """The parser for this command line: only the named command's module, else (help, a typo,
    argv None) every command."""
    parser = _Parser(prog="pose2drone", description=DESCRIPTION)
    _add_common(parser, None)
    parser.set_defaults(debug=False, verbose=False)
    subparsers = parser.add_subparsers(dest="command", required=True)
    named = None if argv is None else _named_command(argv)
    modules = [m for m, commands in COMMAND_MODULES.items() if named in commands] or list(COMMAND_MODULES)
    for name in modules:
        importlib.import_module(name).register(subparsers)
    for child in _subcommands(parser):
        _add_common(child, argparse.SUPPRESS)
    return parser


def configure_logging(verbose: bool) -> None:
    """The console: at the default level the message alone (a pilot has no use for module names);
    with -v every message with the logger that wrote it."""
    logging.basicConfig(level=logging.DEBUG if verbose else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s" if verbose else "%(levelname)s: %(message)s")


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    args = build_parser(argv).parse_args(argv)
    configure_logging(args.verbose)
    try:
        return int(args.run(args) or 0)
    except UserError as exc:
        if args.debug:
            raise
        print(f"pose2drone: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        if args.debug:
            raise
        print("pose2drone: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - a fault of the program itself: one line, the trace on --debug
        if args.debug:
            raise
        print(f"pose2drone: internal error: {type(exc).__name__}: {exc} (run again with --debug for the trace)",
              file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
