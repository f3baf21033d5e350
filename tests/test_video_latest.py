"""The newest-frame slot between a reader thread and its consumer."""

from __future__ import annotations

import threading
import time

import numpy as np

from pose2drone.video.latest import LatestFrameSlot


def image(value: int) -> np.ndarray:
    return np.full((2, 2, 3), value, dtype=np.uint8)


def test_the_newest_frame_wins_and_the_stale_ones_are_counted():
    slot = LatestFrameSlot()
    for value in (10, 20, 30):
        slot.put(image(value), t=float(value))
    frame = slot.take(0.0)
    assert frame is not None and frame.index == 2 and frame.t == 30.0
    assert int(frame.image[0, 0, 0]) == 30
    assert slot.take(0.0) is None
    assert slot.counts() == (3, 1, 2)


def test_take_returns_none_after_its_timeout():
    slot = LatestFrameSlot()
    start = time.monotonic()
    assert slot.take(0.05) is None
    assert 0.04 <= time.monotonic() - start < 10.0  # it waited; the upper bound is a hang guard
    assert slot.take(-1.0) is None  # a negative timeout is a poll, not an error


def test_a_waiting_consumer_wakes_for_a_frame_and_for_close():
    slot = LatestFrameSlot()
    results = []
    # Timeouts far beyond the join's guard: only a wake-up can end each take in time.
    consumer = threading.Thread(target=lambda: results.extend([slot.take(60.0), slot.take(60.0)]))
    consumer.start()
    time.sleep(0.05)
    slot.put(image(1), t=1.0)
    time.sleep(0.05)
    slot.close()
    consumer.join(10.0)
    assert not consumer.is_alive()
    assert results[0] is not None and results[0].index == 0 and results[1] is None


def test_a_frame_held_at_close_can_still_be_taken():
    slot = LatestFrameSlot()
    slot.put(image(5), t=0.0)
    slot.close()
    assert not slot.exhausted
    assert slot.take(0.0) is not None
    assert slot.exhausted and slot.take(1.0) is None
