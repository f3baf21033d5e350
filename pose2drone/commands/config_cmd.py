"""`pose2drone config show`: the merged config as TOML, each value with where it came from, and
for a value the paper gives, where in the paper and the paper's value."""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from pose2drone.config import load_config, read_config_file
from pose2drone.config_fields import PAPER

DEFAULT = "default"
_HEADER = re.compile(r"^\s*\[\s*([^\[\]]+?)\s*\]\s*(#.*)?$")
_ASSIGNMENT = re.compile(r"^\s*([A-Za-z0-9_\-.\"' ]+?)\s*=")


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("config")
    actions = parser.add_subparsers(dest="config_action", required=True)
    show = actions.add_parser("show", help="print the defaults overlaid with --config, and where each value came from")
    show.add_argument("--json", action="store_true",
                      help='print {"key.path": {"value": ..., "source": ..., "paper": {"where": ..., "value": ...}}}, '
                           '"paper" only where the paper gives the default')
    show.set_defaults(run=_show)


def _show(args: argparse.Namespace) -> int:
    config = load_config(args.config)  # a bad file raises ConfigError: exit 2
    sources = _file_sources(Path(args.config)) if args.config else {}
    entries = list(_leaves(config, ()))
    if args.json:
        print(json.dumps({".".join(key): _json_entry(value, _source(key, sources), f) for key, value, f in entries},
                         indent=2))
    else:
        print(_as_toml(entries, sources), end="")
    return 0


Leaf = tuple[tuple[str, ...], Any, dataclasses.Field]


def _leaves(node: Any, key: tuple[str, ...]) -> Iterator[Leaf]:
    """(key path, value, field) for every setting, a table's plain values before its sub-tables."""
    fields = dataclasses.fields(node)
    for f in fields:
        if not dataclasses.is_dataclass(getattr(node, f.name)):
            yield key + (f.name,), getattr(node, f.name), f
    for f in fields:
        if dataclasses.is_dataclass(getattr(node, f.name)):
            yield from _leaves(getattr(node, f.name), key + (f.name,))


def _json_entry(value: Any, source: str, f: dataclasses.Field) -> dict[str, Any]:
    entry = {"value": _jsonable(value), "source": source}
    if PAPER in f.metadata:
        entry["paper"] = {"where": f.metadata[PAPER], "value": _jsonable(f.default)}
    return entry


def _paper_note(value: Any, f: dataclasses.Field) -> str:
    """` (paper: where)`, with the paper's value where this one differs; "" for a value the paper does not give."""
    if PAPER not in f.metadata:
        return ""
    differs = "" if value == f.default else f", which gives {_toml_value(f.default)}"
    return f" (paper: {f.metadata[PAPER]}{differs})"


def _file_sources(path: Path) -> dict[tuple[str, ...], str]:
    """Every key path the file sets, as `path:line` where its line is found, else `path`."""
    where = str(path)
    lines = _key_lines(path.read_text(encoding="utf-8"))
    sources: dict[tuple[str, ...], str] = {}

    def walk(table: dict[str, Any], key: tuple[str, ...]) -> None:
        for name, value in table.items():
            full = key + (name,)
            line = next((lines[full[:n]] for n in range(len(full), 0, -1) if full[:n] in lines), None)
            sources[full] = f"{where}:{line}" if line else where
            if isinstance(value, dict):
                walk(value, full)

    walk(read_config_file(path), ())
    return sources


def _key_lines(text: str) -> dict[tuple[str, ...], int]:
    """Line numbers of table headers and `key = ` lines, by full key path (best effort: TOML's
    multi-line strings are not followed, so a line inside one may be mistaken for a key)."""
    lines: dict[tuple[str, ...], int] = {}
    table: tuple[str, ...] = ()
    for number, line in enumerate(text.splitlines(), start=1):
        if header := _HEADER.match(line):
            table = _split_key(header.group(1))
            lines.setdefault(table, number)
        elif assignment := _ASSIGNMENT.match(line):
            lines.setdefault(table + _split_key(assignment.group(1)), number)
    return lines


def _split_key(text: str) -> tuple[str, ...]:
    return tuple(part.strip().strip("\"'") for part in text.split("."))


def _source(key: tuple[str, ...], sources: dict[tuple[str, ...], str]) -> str:
    return sources.get(key, DEFAULT)


def _as_toml(entries: list[Leaf], sources: dict[tuple[str, ...], str]) -> str:
    out: list[str] = []
    table: tuple[str, ...] | None = None
    for key, value, f in entries:
        if key[:-1] != table:
            table = key[:-1]
            out.append(f"\n[{'.'.join(table)}]")
        # TOML has no null: an unset value is shown commented out, so the output still parses.
        assignment = f"{key[-1]} = {_toml_value(value)}" if value is not None else f"# {key[-1]} is unset"
        out.append(f"{assignment}  # {_source(key, sources)}{_paper_note(value, f)}")
    return "\n".join(out).lstrip("\n") + "\n"


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float) and not math.isfinite(value):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)  # a JSON string is a TOML basic string
    if isinstance(value, (tuple, list)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise TypeError(f"no TOML form for {value!r}")


def _jsonable(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)  # JSON has no NaN or infinity
    return [_jsonable(v) for v in value] if isinstance(value, tuple) else value
