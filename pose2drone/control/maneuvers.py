"""Gesture maneuvers as timed velocity profiles with raised-cosine ramps, so each ends exactly
at its amount (the integral of the profile) without a jerk at either end; ProfileTracker flies one
to its amount however unevenly the control loop ticks."""

from __future__ import annotations

import math
from dataclasses import dataclass

from pose2drone.config import ManeuverConfig
from pose2drone.gestures.arm_state import ArmSide
from pose2drone.gestures.table import GestureTable, SideGesture
from pose2drone.types import Setpoint

PHOTO_ACTION = "photo"
RECORD_ACTION = "record"  # starts or stops a video: the app's, no motion


@dataclass(frozen=True)
class RampedProfile:
    """A rate rising to `peak` over `ramp_s`, held, falling over `ramp_s`; its integral is `amount`.
    An amount too small for the ramps lowers the peak instead."""

    amount: float
    peak: float
    ramp_s: float

    @property
    def top(self) -> float:
        return min(self.peak, self.amount / self.ramp_s) if self.ramp_s > 0 else self.peak

    @property
    def plateau_s(self) -> float:
        return self.amount / self.top - self.ramp_s

    @property
    def duration_s(self) -> float:
        return 2 * self.ramp_s + self.plateau_s

    def rate(self, t: float) -> float:
        r, top = self.ramp_s, self.top
        if t < 0 or t >= self.duration_s:
            return 0.0
        if t < r:
            return top * 0.5 * (1 - math.cos(math.pi * t / r))
        if t < r + self.plateau_s:
            return top
        return top * 0.5 * (1 + math.cos(math.pi * (t - r - self.plateau_s) / r))

    def area(self, t: float) -> float:
        """The integral of the rate from the start to t: the amount flown by then."""
        r, top = self.ramp_s, self.top
        t = min(max(t, 0.0), self.duration_s)

        def ramp(x: float) -> float:  # the integral over the first x s of a ramp
            return top * 0.5 * (x - r / math.pi * math.sin(math.pi * x / r)) if r > 0 else 0.0

        if t < r:
            return ramp(t)
        if t < r + self.plateau_s:
            return ramp(r) + top * (t - r)
        return self.amount - ramp(self.duration_s - t)  # the ramp down mirrors the ramp up


# How fast a shortfall (or excess) against the profile's integral is made up, and what is left of
# one, as a share of the amount, when the profile has ended and the maneuver with it.
TRACK_S = 0.25
TRACK_TOLERANCE = 0.01


class ProfileTracker:
    """A maneuver's progress: the profile's own clock, which runs only across ticks the supervisor
    let fly (neither the perception latency nor a hover eats into the amount), and the amount flown
    so far: each tick's rate as the supervisor let it out (after the smoother) times the time to
    the next tick, the time the vehicle held it. Each rate adds the shortfall against the
    profile's integral, made up over TRACK_S, and never asks more than the rest of the amount
    could take if the next tick came as late as the latest yet. Without this, a rate held past a
    late tick on a loaded machine (0.3 s on a ramp) put a 40 cm climb 3-7 cm off, either way."""

    def __init__(self, profile: RampedProfile) -> None:
        self.profile = profile
        self.t: float | None = None  # None before its first tick, which flies the profile from its start
        self.flown = 0.0
        self._held_rate = 0.0
        self._longest_gap = 0.0

    def flew(self, rate: float) -> None:
        """The rate the supervisor let out at the last tick (0 where it hovered)."""
        self._held_rate = rate

    def step(self, dt: float, last_flown: bool) -> float | None:
        """The rate for a tick dt after the last (last_flown: the supervisor let that one's rate
        out); None once the amount is flown."""
        if self.t is None:
            self.t = 0.0
        else:
            self.flown += self._held_rate * dt
            self.t += dt if last_flown else 0.0
            self._longest_gap = max(self._longest_gap, dt)
        amount = self.profile.amount
        shortfall = self.profile.area(self.t) - self.flown
        if self.t >= self.profile.duration_s and shortfall <= TRACK_TOLERANCE * amount:
            return None
        rate = self.profile.rate(self.t) + shortfall / max(TRACK_S, 2.0 * dt)
        rest = (amount - self.flown) / self._longest_gap if self._longest_gap > 0 else self.profile.peak
        return max(0.0, min(self.profile.peak, rest, rate))


@dataclass(frozen=True)
class Maneuver:
    """One profile driving a fixed direction: each setpoint axis is `direction` × the profile's rate.
    keeps_distance: the follow loop keeps holding distance and height meanwhile (the orbit)."""

    name: str
    start_t: float
    profile: RampedProfile
    direction: tuple[float, float, float, float]  # forward, right, up, yaw_rate_dps per unit of rate
    keeps_distance: bool = False

    def done(self, t: float) -> bool:
        return t - self.start_t >= self.profile.duration_s

    def setpoint(self, t: float) -> Setpoint:
        return self.at_rate(self.profile.rate(t - self.start_t), t)

    def at_rate(self, rate: float, t: float) -> Setpoint:
        f, r, u, y = (rate * k for k in self.direction)
        return Setpoint(f, r, u, y, t)

    def own_axes(self, smoothed: Setpoint, planned: Setpoint) -> Setpoint:
        """smoothed, but on the axes this maneuver drives as planned: its profile is smooth already,
        and the smoother's lag would hold a rate on past a late tick, beyond the amount."""
        axes = zip(_axes(smoothed), _axes(planned), self.direction)
        f, r, u, y = (p if k else s for s, p, k in axes)
        return Setpoint(f, r, u, y, smoothed.t)

    def rate_of(self, setpoint: Setpoint) -> float:
        """The profile rate a setpoint flies along this maneuver's direction (its projection)."""
        return sum(a * k for a, k in zip(_axes(setpoint), self.direction)) / sum(k * k for k in self.direction)


def _axes(setpoint: Setpoint) -> tuple[float, float, float, float]:
    return setpoint.forward, setpoint.right, setpoint.up, setpoint.yaw_rate_dps


# Linear moves in the drone's body frame, per unit of speed. The drone faces the user, so the
# user's right is the drone's left; Forward brings the drone towards the user.
LINEAR = {
    "climb": (0.0, 0.0, 1.0, 0.0),
    "descend": (0.0, 0.0, -1.0, 0.0),
    "move_right": (0.0, -1.0, 0.0, 0.0),
    "move_left": (0.0, 1.0, 0.0, 0.0),
    "move_forward": (1.0, 0.0, 0.0, 0.0),
    "move_backward": (-1.0, 0.0, 0.0, 0.0),
}
TURNS = {"rotate_cw": 1.0, "rotate_ccw": -1.0}


class ManeuverPlanner:
    """A gesture to its maneuver; None for Cheese (a photo, no motion) and unknown actions."""

    def __init__(self, config: ManeuverConfig, table: GestureTable) -> None:
        self.config = config
        self.table = table

    def action(self, gesture: str, taught_action: str | None = None) -> str | None:
        """The table's action, else a taught gesture's own (its event carries it)."""
        return self.table.action(gesture) if gesture in self.table.names else taught_action

    def plan(self, gesture: str, t: float, distance_m: float, taught_action: str | None = None) -> Maneuver | None:
        c, action = self.config, self.action(gesture, taught_action)
        if action in LINEAR:
            return Maneuver(gesture, t, RampedProfile(c.move_cm / 100.0, c.speed_mps, c.ramp_s), LINEAR[action])
        if action in TURNS:
            return Maneuver(gesture, t, RampedProfile(c.rotate_deg, c.yaw_rate_dps, c.ramp_s),
                            (0.0, 0.0, 0.0, TURNS[action]))
        if action == "circle" and math.isfinite(distance_m) and distance_m > 0:
            return self.circle(gesture, t, distance_m)
        return None

    def circle(self, gesture: str, t: float, distance_m: float) -> Maneuver:
        """A quarter orbit at radius d: lateral speed v with yaw rate v/d keeps the user ahead.
        The user shows us the side of the pointing arm and points where they face, so for
        Side-Right they face our right: we slide right and turn left (counter-clockwise). The
        vehicle's lag turns a commanded circle into an outward spiral, so the follow loop's
        distance axis stays on to hold the radius."""
        entry = self.table.entry(gesture) if gesture in self.table.names else None
        side = 1.0 if isinstance(entry, SideGesture) and entry.arm is ArmSide.RIGHT else -1.0
        c = self.config
        arc_m = distance_m * math.radians(c.circle_turn_deg)
        yaw_per_mps = math.degrees(1.0 / distance_m)
        return Maneuver(gesture, t, RampedProfile(arc_m, c.circle_speed_mps, c.ramp_s),
                        (0.0, side, 0.0, -side * yaw_per_mps), keeps_distance=True)
