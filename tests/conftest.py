"""Shared fixtures: the real photos beside the clone, and one pose estimator per test session."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest

DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"


def pytest_sessionstart(session: pytest.Session) -> None:
    if not DATA.is_dir():  # one line, not an error from every test that reads a photo
        pytest.exit(f"the test photos are not at {DATA}: the suite needs the shared/ folder beside this "
                    "clone, as CI has it (see shared/data/README.md)", returncode=2)


def read_image(relative: str) -> np.ndarray:
    image = cv2.imread(str(DATA / relative))
    assert image is not None, f"cannot read {DATA / relative}"
    return image


@pytest.fixture(scope="session")
def gesture_labels() -> list[dict]:
    return json.loads((DATA / "gestures" / "labels.json").read_text())["items"]


@pytest.fixture(scope="session")
def pose_estimator_factory():
    from pose2drone.config import PoseConfig
    from pose2drone.perception.pose import PoseEstimator

    def make(**overrides) -> PoseEstimator:
        return PoseEstimator(PoseConfig(**overrides))

    return make


@pytest.fixture(autouse=True)
def nobody_registered(tmp_path, monkeypatch):
    """No test reads the templates of whoever runs the suite; a test registers whom it needs."""
    monkeypatch.setenv("POSE2DRONE_USERS", str(tmp_path / "users.json"))


@pytest.fixture(scope="session")
def registered_user(tmp_path_factory) -> tuple[str, Path]:
    """The person of the gesture photos registered from the three `Up` photos: (name, templates file).
    Tests that fly point POSE2DRONE_USERS at the file."""
    from pose2drone.cli import main

    path = tmp_path_factory.mktemp("users") / "users.json"
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("POSE2DRONE_USERS", str(path))
        assert main(["register", "gesturer", "--images", str(DATA / "gestures" / "video")]) == 0
    return "gesturer", path
