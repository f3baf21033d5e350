"""The log's one link between the two clocks: the records keep the monotonic time they were
made with (it never jumps), and the file's log times are that time on the wall clock (Unix epoch
ns, what Foxglove shows), through one anchor taken as the log opens. An NTP step during the flight
moves nothing: every time goes through the same anchor."""

from __future__ import annotations

import datetime as dt
import math
import time
from dataclasses import dataclass
from typing import Any

MONO_KEY, WALL_KEY = "anchor_monotonic_ns", "anchor_wall_ns"


def local(wall_ns: int) -> dt.datetime:
    """Unix epoch ns as the local time, with its offset."""
    return dt.datetime.fromtimestamp(wall_ns / 1e9).astimezone()


def time_of_day(wall_ns: int) -> str:
    """Unix epoch ns as the local time of day, to the hundredth of a second."""
    return local(wall_ns).strftime("%H:%M:%S.%f")[:-4]


@dataclass(frozen=True)
class WallAnchor:
    """One reading of both clocks: monotonic_ns and wall_ns were the same moment."""

    monotonic_ns: int
    wall_ns: int

    @classmethod
    def now(cls) -> WallAnchor:
        # The tightest pair of several: a thread preempted between the two reads gives a wide one.
        pairs = []
        for _ in range(3):
            before = time.monotonic_ns()
            wall = time.time_ns()
            pairs.append((time.monotonic_ns() - before, (before + time.monotonic_ns()) // 2, wall))
        _, mono, wall = min(pairs)
        return cls(mono, wall)

    def wall_ns_at(self, t: float) -> int:
        """A monotonic time (seconds) as Unix epoch ns; 0 for a time that is not a number."""
        if not math.isfinite(t):
            return 0
        return max(0, self.wall_ns + round(t * 1e9) - self.monotonic_ns)

    def monotonic_at(self, wall_ns: int) -> float:
        """The inverse: a log time back as the record's monotonic seconds."""
        return (wall_ns - self.wall_ns + self.monotonic_ns) / 1e9

    def local(self, t: float) -> dt.datetime:
        """A monotonic time as local wall-clock time (what a person reads)."""
        return local(self.wall_ns_at(t))

    def as_meta(self) -> dict[str, str]:
        """As strings (integer ns exceed what JSON readers keep exact as numbers)."""
        return {MONO_KEY: str(self.monotonic_ns), WALL_KEY: str(self.wall_ns)}

    @classmethod
    def from_meta(cls, meta: dict[str, Any]) -> WallAnchor | None:
        """The anchor as_meta wrote; None for a log written before the log had one."""
        try:
            return cls(int(meta[MONO_KEY]), int(meta[WALL_KEY]))
        except (KeyError, TypeError, ValueError):
            return None
