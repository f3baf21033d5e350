"""The gesture table (a TOML data file): arm-state pairs and side arms, each with a name."""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from pose2drone.config import ConfigError
from pose2drone.wording import noun
from pose2drone.gestures.arm_state import ArmSide, ArmState

BUILTIN_TABLE = "table.toml"
# The label of "no gesture" (an evaluation's negative class); no gesture may take this name.
NO_GESTURE = "none"
# What a gesture can make the drone do (control/maneuvers.py carries each out): a table naming
# anything else would load a gesture that never acts.
ACTIONS = ("climb", "descend", "move_left", "move_right", "move_forward", "move_backward",
           "rotate_cw", "rotate_ccw", "circle", "photo", "record")


@dataclass(frozen=True)
class FrontalGesture:
    name: str
    right: ArmState
    left: ArmState
    action: str
    source: str = BUILTIN_TABLE  # the table that defined it


@dataclass(frozen=True)
class SideGesture:
    name: str
    arm: ArmSide
    action: str
    source: str = BUILTIN_TABLE


def _enum_value(enum_type: type, value: Any, where: str) -> Any:
    try:
        return enum_type(value)
    except ValueError:
        allowed = ", ".join(m.value for m in enum_type if m.value != "none")
        raise ConfigError(f"{where}: {value!r} is not one of {allowed}") from None


def _action(item: dict[str, Any], where: str) -> str:
    action = item.get("action")
    if action not in ACTIONS:
        raise ConfigError(f"{where}.action: {action!r} is not one of {', '.join(ACTIONS)}")
    return action


def _entries(data: dict[str, Any], source: str) -> list[FrontalGesture | SideGesture]:
    unknown = sorted(set(data) - {"frontal", "side"})
    if unknown:
        raise ConfigError(f"{source}: unknown {noun(len(unknown), 'table')} {', '.join(unknown)}")
    entries: list[FrontalGesture | SideGesture] = []
    for kind, keys in (("frontal", {"name", "right", "left", "action"}), ("side", {"name", "arm", "action"})):
        for i, item in enumerate(data.get(kind, [])):
            where = f"{source}: {kind}[{i}]"
            if not isinstance(item, dict) or set(item) - keys or not {"name"} <= set(item):
                raise ConfigError(f"{where}: expected keys {', '.join(sorted(keys))}")
            if not isinstance(item["name"], str) or not item["name"] or item["name"].lower() == NO_GESTURE:
                raise ConfigError(f"{where}: name must be a non-empty string other than {NO_GESTURE!r}")
            if kind == "frontal":
                right = _enum_value(ArmState, item.get("right"), f"{where}.right")
                left = _enum_value(ArmState, item.get("left"), f"{where}.left")
                if ArmState.NONE in (right, left):
                    raise ConfigError(f"{where}: an arm state of 'none' cannot make a gesture")
                entries.append(FrontalGesture(item["name"], right, left, _action(item, where), source))
            else:
                arm = _enum_value(ArmSide, item.get("arm"), f"{where}.arm")
                entries.append(SideGesture(item["name"], arm, _action(item, where), source))
    return entries


def _read_toml(path: Path | str, text: str | None = None) -> dict[str, Any]:
    try:
        return tomllib.loads(text if text is not None else Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"gesture table not found: {path}") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path}: not valid TOML ({exc})") from None


class GestureTable:
    """Built-in gestures plus any user tables; a later entry with a known name replaces it."""

    def __init__(self, entries: list[FrontalGesture | SideGesture]) -> None:
        by_name: dict[str, FrontalGesture | SideGesture] = {}
        for entry in entries:
            by_name.pop(entry.name, None)
            by_name[entry.name] = entry
        self.frontal: dict[tuple[ArmState, ArmState], str] = {}
        self.side: dict[ArmSide, str] = {}
        for entry in by_name.values():
            key: Any = (entry.right, entry.left) if isinstance(entry, FrontalGesture) else entry.arm
            claims = self.frontal if isinstance(entry, FrontalGesture) else self.side
            if key in claims:
                raise ConfigError(f"gestures {claims[key]!r} and {entry.name!r} claim the same arms")
            claims[key] = entry.name
        self.entries = tuple(by_name.values())

    @classmethod
    def load(cls, extra_tables: tuple[str, ...] = ()) -> GestureTable:
        text = resources.files("pose2drone.gestures").joinpath(BUILTIN_TABLE).read_text(encoding="utf-8")
        entries = _entries(_read_toml(BUILTIN_TABLE, text), BUILTIN_TABLE)
        for path in extra_tables:
            entries += _entries(_read_toml(path), str(path))
        return cls(entries)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(entry.name for entry in self.entries)

    def action(self, name: str) -> str:
        return next(entry.action for entry in self.entries if entry.name == name)

    def entry(self, name: str) -> FrontalGesture | SideGesture:
        return next(entry for entry in self.entries if entry.name == name)
