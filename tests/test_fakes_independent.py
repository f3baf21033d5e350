"""The fake endpoints are built from the vendors' documents, never from the bridges: no module
under tests/fakes imports bridges/ beyond the contract's data types (pose2drone.types). Read from
each module's parsed imports, every one, at any depth (a function's own import too)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

FAKES = Path(__file__).parent / "fakes"
# The two rigs that exist to hold a bridge: they wire each bridge to its fake, or feed garbage to
# the bridges themselves. They are where bridge and fake meet, so they may import both.
RIGS = frozenset({"harnesses.py", "garbage.py"})
ALLOWED = frozenset({"pose2drone.types"})


def imported_modules(source: str) -> set[str]:
    names: set[str] = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module is not None and node.level == 0:
            names.add(node.module)
            names.update(f"{node.module}.{alias.name}" for alias in node.names)
    return names


def from_bridges(names: set[str]) -> set[str]:
    return {n for n in names if (n == "bridges" or n.startswith("bridges.")) and n not in ALLOWED}


def fake_modules() -> list[pytest.param]:
    params = []
    for path in sorted(FAKES.glob("*.py")):
        if path.name in RIGS:
            continue
        params.append(pytest.param(path, id=path.name))
    return params


@pytest.mark.parametrize("path", fake_modules())
def test_no_fake_imports_the_bridges(path: Path) -> None:
    assert from_bridges(imported_modules(path.read_text())) == set()


def test_the_check_sees_every_form_of_import() -> None:
    source = (
        "import bridges.mavlink\n"
        "from bridges import base\n"
        "def f():\n    from bridges.mavlink_protocol import Autopilot\n"
        "from pose2drone.types import Setpoint\n"
        "import pymavlink\n"
    )
    assert from_bridges(imported_modules(source)) == {
        "bridges.mavlink", "bridges", "bridges.base", "bridges.mavlink_protocol", "bridges.mavlink_protocol.Autopilot",
    }  # fmt: skip


def test_the_rigs_are_the_only_exceptions_and_still_exist() -> None:
    assert RIGS <= {p.name for p in FAKES.glob("*.py")}
    assert {p.name for p in FAKES.glob("fake_*.py")} >= {"fake_vehicle.py", "fake_tello.py"}
