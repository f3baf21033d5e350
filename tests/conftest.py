"""Shared fixtures: the real photos beside the clone, and one pose estimator per test session."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest

DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"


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
