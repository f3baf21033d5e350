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
# By the subcommands each registers, with the line `pose2drone --help` lists for it: a command
# line names one, and only its module is imported (the others would pull in NumPy, OpenCV, the
# bridges and the rest); `--help` alone, or a word that is no command, imports none of them.
COMMAND_MODULES = {
    "pose2drone.commands.models": {"models": "fetch or inspect the pose models"},
    "pose2drone.commands.perceive": {"perceive": "print the people, views and joints of each frame"},
    "pose2drone.commands.register": {"register": "register a user's face (several templates) for following",
                                     "users": "list the registered users",
                                     "unregister": "remove a registered user"},
    "pose2drone.commands.distance": {"distance": "collect, train and evaluate the distance estimator"},
    "pose2drone.commands.sitl_check": {"sitl-check": "smoke-fly a PX4 / ArduPilot SITL vehicle"},
    "pose2drone.commands.demo": {"demo": "fly the scripted demo in the simulator and write a report"},
    "pose2drone.commands.eval_gestures": {"eval": "evaluations that print figures (--json for one JSON object)"},
    "pose2drone.commands.config_cmd": {"config": "inspect the configuration"},
    "pose2drone.commands.gestures": {"gestures": "list the gestures: arms, view, action and the table of each"},
    "pose2drone.commands.fly": {"fly": "fly with gestures and face following, with a web HUD and a flight log"},
    "pose2drone.commands.log": {"log": "summarise or plot a flight log (.mcap)"},
    "pose2drone.commands.replay": {"replay": "re-run a flight log's controller and compare its setpoints exactly"},
    "pose2drone.commands.calibrate": {"calibrate": "measure the Tello's speeds in flight and write them to the config"},
}
HELP = {name: line for commands in COMMAND_MODULES.values() for name, line in commands.items()}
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


class _Listed:
    """The subparsers as a command module sees them: a command it adds gets its line in
    `pose2drone --help` from COMMAND_MODULES."""

    def __init__(self, subparsers: argparse._SubParsersAction) -> None:
        self._subparsers = subparsers

    def add_parser(self, name: str, **kwargs: object) -> argparse.ArgumentParser:
        kwargs.setdefault("help", HELP[name])
        return self._subparsers.add_parser(name, **kwargs)  # type: ignore[arg-type]

    def __getattr__(self, name: str) -> object:
        return getattr(self._subparsers, name)


def build_parser(argv: list[str] | None = None) -> argparse.ArgumentParser:
    """The parser for this command line: only the named command's module; for help or a word
    that names no command, the list of commands alone (no module imported); argv None: every
    command's module."""
    parser = _Parser(prog="pose2drone", description=DESCRIPTION)
    _add_common(parser, None)
    parser.set_defaults(debug=False, verbose=False)
    subparsers = parser.add_subparsers(dest="command", required=True)
    named = None if argv is None else _named_command(argv)
    modules = [m for m, commands in COMMAND_MODULES.items() if named in commands]
    if argv is not None and not modules:
        for name, line in HELP.items():
            subparsers.add_parser(name, help=line, add_help=False)
        return parser
    for name in modules or COMMAND_MODULES:
        importlib.import_module(name).register(_Listed(subparsers))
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
