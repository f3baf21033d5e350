"""The safety supervisor: the last box before the backend. Every setpoint goes through it, judged
against the vehicle's telemetry and the flight's phase, which it asks of the commander
(control/commander.py); it judges whether the vehicle can take off, and asks the commander to
land on a low battery or a lost user."""

from __future__ import annotations

import enum
import logging
import math
from dataclasses import dataclass

from pose2drone.config import SafetyConfig
from pose2drone.control.commander import Phase, Request
from pose2drone.control.pid import clamp
from pose2drone.types import Setpoint, Telemetry

log = logging.getLogger(__name__)

# The climb under the ceiling is at most the room left over this long: it slows to a stop there
# (with a vehicle whose speed follows in a quarter second, critically damped: no overshoot).
CEILING_APPROACH_S = 1.0


class Action(enum.Enum):
    FLY = "fly"  # the setpoint goes out (clamped)
    HOVER = "hover"
    LAND = "land"
    EMERGENCY = "emergency"


@dataclass(frozen=True)
class Decision:
    setpoint: Setpoint
    action: Action
    reason: str = ""
    land: Request | None = None  # the supervisor asks the commander to land (a low battery, a lost user)


@dataclass(frozen=True)
class Situation:
    """What the supervisor needs besides the setpoint, all on one clock.

    perception_t: capture time of the newest perception result taken in (None: none yet);
    user_t: last time the user was seen, or when autonomy was engaged if not since;
    frame_t: capture time of the newest camera frame perceived (None: none yet);
    phase: the commander's."""

    t: float
    telemetry: Telemetry
    autonomous: bool
    perception_t: float | None
    user_t: float | None
    frame_t: float | None = None
    phase: Phase = Phase.AIR


class SafetySupervisor:
    """Clamps the horizontal speed as a vector and every other axis alone, and stops climbing at
    the ceiling or at an unknown height; in an autonomous mode hovers on stale perception or a lost
    user and asks to land when the user stays lost; asks to land on a low battery; nothing moves
    before the vehicle is in the air, while it lands, after an emergency or once taken over.
    A takeoff needs a link, a battery over the floor and a fresh camera frame."""

    def __init__(self, config: SafetyConfig) -> None:
        self.config = config
        self._last_reason = ""

    def takeoff_refusal(self, s: Situation) -> str | None:
        """Why the vehicle cannot take off now (None: it can); the phase is the commander's to judge."""
        c, tel = self.config, s.telemetry
        if not tel.link_alive:
            return "no link to the vehicle"
        if tel.battery_pct < c.battery_floor_pct:  # NaN (not reported) compares False
            return f"battery {tel.battery_pct:.0f}% under the floor of {c.battery_floor_pct:.0f}%: charge or swap it"
        if s.frame_t is None:
            return "no camera frame yet"
        if s.t - s.frame_t > c.takeoff_frame_max_age_s:
            return f"the newest camera frame is {s.t - s.frame_t:.1f} s old"
        return None

    def decide(self, setpoint: Setpoint, s: Situation) -> Decision:
        decision = self._decide(setpoint, s)
        if decision.reason != self._last_reason:
            if decision.reason:
                log.warning("safety: %s", decision.reason)
            self._last_reason = decision.reason
        return decision

    def _decide(self, setpoint: Setpoint, s: Situation) -> Decision:
        c, hover = self.config, Setpoint(t=s.t)
        if s.phase is Phase.EMERGENCY:
            return Decision(hover, Action.EMERGENCY, "emergency stop")
        if s.phase is Phase.LANDING:
            return Decision(hover, Action.LAND, "landing")
        if s.phase is Phase.TAKEN_OVER:
            return Decision(hover, Action.HOVER, "taken over by a pilot")
        tel = s.telemetry
        if not (tel.in_air and tel.link_alive):
            return Decision(hover, Action.HOVER, "" if tel.link_alive else "no link to the vehicle")
        if tel.battery_pct < c.battery_floor_pct:
            return Decision(hover, Action.LAND, f"battery {tel.battery_pct:.0f}% under the floor of "
                            f"{c.battery_floor_pct:.0f}%", Request.LOW_BATTERY_LAND)
        if s.autonomous:
            # Perception dead as long as a user would be lost lands too; none known yet only hovers.
            blind_s = math.inf if s.perception_t is None else s.t - s.perception_t
            lost_s = math.inf if s.user_t is None else s.t - s.user_t
            known = s.perception_t is not None and s.user_t is not None
            if known and max(lost_s, blind_s) > c.user_lost_land_s:
                return Decision(hover, Action.LAND, f"user lost for {c.user_lost_land_s:.0f} s: landing",
                                Request.USER_LOST_LAND)
            if blind_s > c.perception_timeout_s:
                return Decision(hover, Action.HOVER, "no fresh perception: hovering")
            if lost_s > c.user_lost_hover_s:
                return Decision(hover, Action.HOVER, f"user lost for {c.user_lost_hover_s:.0f} s: hovering")
        axes = (setpoint.forward, setpoint.right, setpoint.up, setpoint.yaw_rate_dps)
        if not all(math.isfinite(v) for v in axes):
            return Decision(hover, Action.HOVER, "invalid setpoint")
        # Under the ceiling the climb slows as it nears it, so that the vehicle's own lag does not carry
        # it through; an unknown height (NaN, nothing reported yet) is no room to climb at all.
        up = clamp(setpoint.up, c.max_vertical_mps)
        room_m = c.height_ceiling_m - tel.height_m
        up = min(up, room_m / CEILING_APPROACH_S) if room_m > 0 else min(up, 0.0)
        forward, right = horizontal_clamp(setpoint.forward, setpoint.right, c.max_horizontal_mps)
        return Decision(Setpoint(forward, right, up, clamp(setpoint.yaw_rate_dps, c.max_yaw_rate_dps), s.t), Action.FLY)


def horizontal_clamp(forward: float, right: float, limit: float) -> tuple[float, float]:
    """The horizontal velocity scaled down to |v| <= limit, its direction kept (an axis clamped
    alone would let a diagonal reach 1.41 x the limit)."""
    speed = math.hypot(forward, right)
    if speed <= limit:
        return forward, right
    return forward * limit / speed, right * limit / speed
