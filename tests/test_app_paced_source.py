"""A recording played as a camera: by default it waits for a slow reader (every frame perceived,
the recording stretched); with drop_late it drops what the reader was too slow for, as a camera."""

from __future__ import annotations

import numpy as np
import pytest

from pose2drone.flight.paced_source import PacedSource
from pose2drone.types import Frame
from pose2drone.video.source import FrameSource, SourceStats


class Recording(FrameSource):
    """Five frames whose pixels carry their number."""

    def __init__(self, count: int = 5) -> None:
        self._frames = [Frame(np.full((2, 2, 3), n, np.uint8), 0.0, n) for n in range(count)]
        self._next = 0

    def read(self, timeout: float = 0.0) -> Frame | None:
        if self._next >= len(self._frames):
            return None
        self._next += 1
        return self._frames[self._next - 1]

    @property
    def ended(self) -> bool:
        return self._next >= len(self._frames)

    def stats(self) -> SourceStats:
        return SourceStats()

    def close(self) -> None:
        self._next = len(self._frames)


class Clock:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def shown(frame: Frame | None) -> int | None:
    return None if frame is None else int(frame.image[0, 0, 0])


def test_a_slow_reader_gets_every_frame_and_the_recording_waits_for_it() -> None:
    clock = Clock()
    source = PacedSource(Recording, fps=10, clock=clock)
    assert shown(source.read(0.0)) == 0
    clock.now = 0.35  # perception took 3.5 frame periods
    frame = source.read(0.0)
    assert shown(frame) == 1 and frame.t == pytest.approx(0.35)  # the next image, captured now: not stale
    assert source.read(0.0) is None  # the one after is due a period later, not at once
    clock.now = 0.45
    assert shown(source.read(0.0)) == 2
    seen = []
    for now in (10.0, 10.15, 10.3):  # late again, then on time: a period apart
        clock.now = now
        seen.append(shown(source.read(0.0)))
    assert seen == [3, 4, None]
    assert source.ended and source.stats().frames_dropped_stale == 0 and source.stats().frames_delivered == 5


def test_with_drop_late_a_slow_reader_gets_the_newest_frame_as_from_a_camera() -> None:
    clock = Clock()
    source = PacedSource(Recording, fps=10, clock=clock, drop_late=True)
    assert shown(source.read(0.0)) == 0
    clock.now = 0.35
    frame = source.read(0.0)
    assert shown(frame) == 3 and frame.t == pytest.approx(0.3)  # captured at 0.3, waiting since
    assert source.stats().frames_dropped_stale == 2
