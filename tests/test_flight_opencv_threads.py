"""A flight sets OpenCV's thread pool for its process as [app] opencv_threads says: one by default
(the flight's own threads share the cores), 0 leaves OpenCV's default alone."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from pathlib import Path

import cv2
import pytest

from pose2drone.config import Config
from loop_support import GatedFlight


@pytest.fixture
def opencv_pool_of_three() -> Iterator[None]:
    before = cv2.getNumThreads()
    cv2.setNumThreads(3)
    try:
        yield
    finally:
        cv2.setNumThreads(before)


def flown_with(tmp_path: Path, opencv_threads: int | None) -> int:
    config = Config()
    if opencv_threads is not None:
        config = dataclasses.replace(config, app=dataclasses.replace(config.app, opencv_threads=opencv_threads))
    app = GatedFlight(tmp_path, config)  # returns once the flight has started and ticked
    threads = cv2.getNumThreads()
    app.finish()
    return threads


def test_a_flight_runs_opencv_on_one_thread_by_default(tmp_path: Path, opencv_pool_of_three: None) -> None:
    assert flown_with(tmp_path, None) == 1


def test_the_setting_sizes_the_pool_and_0_leaves_it_alone(tmp_path: Path, opencv_pool_of_three: None) -> None:
    assert flown_with(tmp_path / "two", 2) == 2
    cv2.setNumThreads(3)
    assert flown_with(tmp_path / "default", 0) == 3
