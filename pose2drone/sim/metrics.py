"""The figures of a closed-loop run: distance and centring in steady state, the circle's end,
gestures scripted against executed."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pose2drone.sim.closed_loop import Trace
from pose2drone.sim.script import Cue

# Steady state leaves out this long after each maneuver (the definition; a walk's start
# and stop count as steady: the follower has to keep up with them).
SETTLE_AFTER_S = 3.0
# An executed gesture matches a cue when it starts within the cue's hold or this soon after it.
MATCH_SLACK_S = 1.0


@dataclass(frozen=True)
class GestureTally:
    scripted: int
    executed: int  # cues acted on exactly once
    false_maneuvers: int  # acted on without a cue, or a cue acted on again


def steady_mask(trace: Trace, follow_from_s: float) -> np.ndarray:
    """Following (after follow_from_s), no maneuver now or in the last SETTLE_AFTER_S."""
    t = trace.column("t")
    busy = np.array([s.maneuver is not None for s in trace.samples])
    mask = (t >= follow_from_s) & ~busy & np.array([s.mode.follows for s in trace.samples])
    for end in (t[i] for i in range(1, len(t)) if busy[i - 1] and not busy[i]):
        mask &= ~((t >= end) & (t < end + SETTLE_AFTER_S))
    return mask


def tally_gestures(cues: list[Cue], executed: list[tuple[str, float]]) -> GestureTally:
    used = [0] * len(cues)
    false = 0
    for name, t in executed:
        match = next((i for i, c in enumerate(cues) if c.name == name and c.start_t <= t <= c.end_t + MATCH_SLACK_S), None)
        if match is None or used[match]:
            false += 1
        if match is not None:
            used[match] += 1
    return GestureTally(len(cues), sum(1 for n in used if n == 1), false)


@dataclass(frozen=True)
class CircleEnd:
    angle_deg: float  # between the user's facing and the direction from them to the drone
    distance_error_cm: float  # end distance against the start distance


def circle_end(trace: Trace, name_prefix: str = "Side-") -> CircleEnd | None:
    """The first circle-around: where the drone ended against the user's front."""
    samples = trace.samples
    start = next((i for i, s in enumerate(samples) if s.maneuver and s.maneuver.startswith(name_prefix)), None)
    if start is None:
        return None
    end = next((i for i in range(start, len(samples)) if samples[i].maneuver is None), len(samples) - 1)
    a, b = samples[start], samples[end]
    person, drone = b.person, b.drone
    bearing = math.degrees(math.atan2(drone.y - person.y, drone.x - person.x))
    angle = abs((bearing - person.heading_deg + 180.0) % 360.0 - 180.0)
    return CircleEnd(angle, abs(b.distance_cm - a.distance_cm))


def follow_figures(trace: Trace, mask: np.ndarray, target_cm: float) -> dict[str, float]:
    d, c = trace.column("distance_cm")[mask], trace.column("centring")[mask]
    if not len(d):
        return {"distance_cm_mean": math.nan, "distance_cm_steady_max_abs_error": math.nan,
                "centering_error_steady_frac": math.nan}
    return {
        "distance_cm_mean": float(np.mean(d)),
        "distance_cm_steady_max_abs_error": float(np.max(np.abs(d - target_cm))),
        # NaN (head not in front of the lens) counts as the worst: a full frame width.
        "centering_error_steady_frac": float(np.max(np.where(np.isfinite(c), np.abs(c), 1.0))),
    }
