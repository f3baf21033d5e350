"""What a fresh clone's install and git see: setuptools reads the licence as an SPDX expression
(a table is deprecated and warns), and the folders flights and demos write are ignored."""

from __future__ import annotations

import subprocess
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _pyproject() -> dict:
    return tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))


def test_the_licence_is_an_spdx_string_setuptools_reads_without_a_warning():
    project = _pyproject()
    assert project["project"]["license"] == "MIT"
    # setuptools 77 is the first to read an SPDX expression; an older one would reject it.
    assert any(r.replace(" ", "").startswith("setuptools>=77") for r in project["build-system"]["requires"])
    assert not any(c.startswith("License ::") for c in project["project"].get("classifiers", []))


def test_git_ignores_the_flights_and_the_demo_output():
    paths = ["flights/2026-01-01_12-00-00/flight.mcap", "out/demo/report.md", "demo_report/report.md"]
    result = subprocess.run(["git", "check-ignore", "--no-index", *paths], cwd=ROOT, capture_output=True, text=True)
    assert result.stdout.split() == paths


def test_plain_demo_writes_where_the_readme_says():
    from pose2drone.cli import build_parser

    args = build_parser(["demo"]).parse_args(["demo"])
    assert Path(args.out) == Path("out/demo")
    assert "`out/demo`" in (ROOT / "README.md").read_text(encoding="utf-8")
