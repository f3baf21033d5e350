"""The safety supervisor: the last box before the backend, through which every setpoint goes."""

from __future__ import annotations

import enum
import logging
import math
from dataclasses import dataclass

from pose2drone.config import SafetyConfig
from pose2drone.control.pid import clamp
from pose2drone.types import Setpoint, Telemetry

log = logging.getLogger(__name__)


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


@dataclass(frozen=True)
class Situation:
    """What the supervisor needs besides the setpoint, all on one clock.

    perception_t: capture time of the newest perception result (None: none yet);
    user_t: last time the user was seen, or when autonomy was engaged if not since."""

    t: float
    telemetry: Telemetry
    autonomous: bool
    perception_t: float | None
    user_t: float | None


class SafetySupervisor:
    """Clamps every axis and stops climbing at the ceiling; in an autonomous mode hovers on stale
    perception or a lost user and lands when the user stays lost; lands on a low battery; nothing
    moves before takeoff is confirmed; emergency latches from any state until reset()."""

    def __init__(self, config: SafetyConfig) -> None:
        self.config = config
        self.reset()

    def reset(self) -> None:
        self._emergency = False
        self._landing = False
        self._last_reason = ""

    def emergency(self) -> None:
        self._emergency = True

    def landed(self) -> None:
        """The vehicle is down: a new takeoff may fly again."""
        self._landing = False

    def decide(self, setpoint: Setpoint, s: Situation) -> Decision:
        decision = self._decide(setpoint, s)
        if decision.reason != self._last_reason:
            if decision.reason:
                log.warning("safety: %s", decision.reason)
            self._last_reason = decision.reason
        return decision

    def _decide(self, setpoint: Setpoint, s: Situation) -> Decision:
        c, hover = self.config, Setpoint(t=s.t)
        if self._emergency:
            return Decision(hover, Action.EMERGENCY, "emergency stop")
        if self._landing:
            return Decision(hover, Action.LAND, "landing")
        tel = s.telemetry
        if not (tel.in_air and tel.link_alive):
            return Decision(hover, Action.HOVER, "" if tel.link_alive else "no link to the vehicle")
        if tel.battery_pct < c.battery_floor_pct:  # NaN (not reported) compares False
            return self._land(f"battery {tel.battery_pct:.0f}% under the floor of {c.battery_floor_pct:.0f}%", s.t)
        if s.autonomous:
            # Perception dead as long as a user would be lost lands too; none known yet only hovers.
            blind_s = math.inf if s.perception_t is None else s.t - s.perception_t
            lost_s = math.inf if s.user_t is None else s.t - s.user_t
            known = s.perception_t is not None and s.user_t is not None
            if known and max(lost_s, blind_s) > c.user_lost_land_s:
                return self._land(f"user lost for {c.user_lost_land_s:.0f} s: landing", s.t)
            if blind_s > c.perception_timeout_s:
                return Decision(hover, Action.HOVER, "no fresh perception: hovering")
            if lost_s > c.user_lost_hover_s:
                return Decision(hover, Action.HOVER, f"user lost for {c.user_lost_hover_s:.0f} s: hovering")
        axes = (setpoint.forward, setpoint.right, setpoint.up, setpoint.yaw_rate_dps)
        if not all(math.isfinite(v) for v in axes):
            return Decision(hover, Action.HOVER, "invalid setpoint")
        up = clamp(setpoint.up, c.max_vertical_mps)
        if tel.height_m >= c.height_ceiling_m:
            up = min(up, 0.0)
        clamped = Setpoint(clamp(setpoint.forward, c.max_horizontal_mps), clamp(setpoint.right, c.max_horizontal_mps),
                           up, clamp(setpoint.yaw_rate_dps, c.max_yaw_rate_dps), s.t)
        return Decision(clamped, Action.FLY)

    def _land(self, reason: str, t: float) -> Decision:
        self._landing = True
        return Decision(Setpoint(t=t), Action.LAND, reason)
