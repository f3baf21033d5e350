"""How a config field is declared: its default, the rule every value must meet, and, for a value
the paper gives, where in the paper it comes from (`config show` marks those)."""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

PAPER = "paper"  # metadata key: where in the paper the default comes from
RULE = "rule"  # metadata key: the Rule a value must meet


@dataclass(frozen=True)
class Rule:
    """`accepts(value)`; `says` is what a refused value is told, `refused` one value it refuses."""

    accepts: Callable[[Any], bool]
    says: str
    refused: Any


def setting(default: Any = None, rule: Rule | None = None, *, paper: str | None = None,
            factory: Callable[[], Any] | None = None) -> Any:
    """A dataclass field with its rule and, if the paper gives the default, where (e.g. "Table II")."""
    metadata = {k: v for k, v in ((RULE, rule), (PAPER, paper)) if v is not None}
    if factory is not None:
        return field(default_factory=factory, metadata=metadata)
    return field(default=default, metadata=metadata)


POSITIVE = Rule(lambda v: v > 0, "must be > 0", 0)
NOT_NEGATIVE = Rule(lambda v: v >= 0, "must be >= 0", -1)


def at_least(low: int) -> Rule:
    return Rule(lambda v: v >= low, f"must be >= {low}", low - 1)


def between(low: float, high: float) -> Rule:
    return Rule(lambda v: low <= v <= high, f"must be within {low:g}..{high:g}", high + 1)


FRACTION = between(0, 1)
PORT = between(1, 65535)
PORT_OR_ANY = Rule(lambda v: 0 <= v <= 65535, "must be within 0..65535 (0: any free port)", 70000)


def one_of(*choices: str) -> Rule:
    return Rule(lambda v: v in choices, f"must be one of {', '.join(json.dumps(c) for c in choices)}", "no-such-choice")


def interval(low: float, high: float) -> Rule:
    """A [low, high] pair of angles, low < high, both within low..high."""
    return Rule(lambda v: len(v) == 2 and low <= v[0] < v[1] <= high,
                f"must be [low, high] with low < high, within {low:g}..{high:g}", (high, low))


EXISTING_FILE_OR_EMPTY = Rule(lambda v: v == "" or Path(v).is_file(),
                              'no such file: give an existing file or "" for the shipped one', "no/such/file.npz")
EXISTING_FILES = Rule(lambda v: all(Path(p).is_file() for p in v), "no such file among them: give existing files",
                      ("no/such/file.toml",))
PART = Rule(lambda v: 0 < v <= 1, "must be > 0 and <= 1", 0)
BELOW_ONE = Rule(lambda v: 0 <= v < 1, "must be >= 0 and < 1", 1)
INCREASING = Rule(lambda v: len(v) >= 2 and v[0] > 0 and all(a < b for a, b in zip(v, v[1:])),
                  "must be two or more increasing values > 0", (2.0, 1.0))
ANGLES = interval(0, 360)
ASCENDING_ANGLES = Rule(lambda v: len(v) >= 2 and 0 <= v[0] and all(a < b for a, b in zip(v, v[1:])) and v[-1] <= 180,
                        "must be two or more increasing angles within 0..180", (90.0, 45.0))
