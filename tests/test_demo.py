"""`pose2drone demo --json`: the figures the issue names, and a report folder whose PNGs show the run."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from pose2drone.cli import main

KEYS = ("distance_cm_mean", "distance_cm_steady_max_abs_error", "centering_error_steady_frac",
        "circle_end_angle_deg", "circle_end_distance_error_cm", "gestures_scripted", "gestures_executed",
        "false_maneuvers")


@pytest.fixture(scope="module")
def demo_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict, Path]:
    out = tmp_path_factory.mktemp("demo")
    capture = pytest.MonkeyPatch()
    lines: list[str] = []
    capture.setattr("builtins.print", lambda *a, **k: lines.append(" ".join(str(x) for x in a)))
    try:
        assert main(["demo", "--json", "--out", str(out)]) == 0
    finally:
        capture.undo()
    assert len(lines) == 1, "--json prints one JSON object and nothing else"
    return json.loads(lines[0]), out


def test_json_has_the_issues_figures(demo_run: tuple[dict, Path]) -> None:
    figures, _ = demo_run
    for key in KEYS:
        assert key in figures and isinstance(figures[key], (int, float)), key
    assert figures["gestures_scripted"] == 5
    assert figures["gestures_executed"] == 5
    assert figures["false_maneuvers"] == 0
    assert figures["circle_end_angle_deg"] <= 15.0
    assert figures["circle_end_distance_error_cm"] <= 20.0
    assert figures["centering_error_steady_frac"] <= 0.10
    assert abs(figures["distance_cm_mean"] - 200.0) <= 15.0


def test_report_folder_holds_the_plots_and_the_gesture_log(demo_run: tuple[dict, Path]) -> None:
    figures, out = demo_run
    for name in ("trajectory.png", "distance.png", "centring.png"):
        image = cv2.imread(str(out / name))
        assert image is not None, name
        assert image.shape[0] > 300 and image.shape[1] > 500
        # Something is drawn: many distinct colours, not a blank canvas.
        assert len(np.unique(image.reshape(-1, 3), axis=0)) > 50, name
    gestures = json.loads((out / "gestures.json").read_text())
    assert [g["name"] for g in gestures["scripted"]] == ["Side-Right", "Up", "Cw", "Left", "Cheese"]
    assert [g["name"] for g in gestures["executed"]] == ["Side-Right", "Up", "Cw", "Left", "Cheese"]
    assert len(gestures["recognised"]) >= 5
    assert json.loads((out / "summary.json").read_text()) == {k: v for k, v in figures.items() if k != "report_dir"}


def test_without_json_it_prints_a_readable_summary(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["demo", "--out", str(tmp_path), "--distance", "truth"]) == 0
    text = capsys.readouterr().out
    assert "distance (steady)" in text and "circle-around" in text
    assert "gestures: 5 scripted, 5 executed once, 0 false" in text
    assert (tmp_path / "trajectory.png").is_file()
