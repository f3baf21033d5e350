"""The commander: the one owner of the flight's phase, as PX4's commander is. Every command is a
request that it accepts, supersedes (a land or an emergency cuts short the command in progress)
or refuses, always with a reason. It moves to the air or the ground only on the vehicle's
confirmations: a bridge call that returned, or the telemetry. Pure: no threads, no clock of its
own; the loop feeds it requests, confirmations and telemetry, and carries out what it rules.
The table of its transitions, and the test pinning each, is in docs/safety.md."""

from __future__ import annotations

import enum
from dataclasses import dataclass

from pose2drone.config import SafetyConfig
from pose2drone.control.modes import Command
from pose2drone.types import Telemetry
from pose2drone.wording import plural


class Phase(enum.Enum):
    GROUND = "on the ground"
    TAKING_OFF = "taking off"
    AIR = "in the air"
    LANDING = "landing"
    EMERGENCY = "emergency"  # final for the run
    TAKEN_OVER = "taken over"  # a pilot switched modes: we send nothing more


class Request(enum.Enum):
    TAKEOFF = "takeoff"
    LAND = "land"
    QUIT = "quit"
    EMERGENCY = "emergency"
    LOW_BATTERY_LAND = "low-battery land"
    USER_LOST_LAND = "user-lost land"
    FAULT_LAND = "fault land"

    @property
    def lands(self) -> bool:
        return self not in (Request.TAKEOFF, Request.EMERGENCY)


class Verdict(enum.Enum):
    ACCEPT = "accepted"
    SUPERSEDE = "supersedes"  # accepted, and the command in progress is abandoned for it
    REFUSE = "refused"
    WARN = "warning"  # no request: the commander tells the operator something (a land refused)


@dataclass(frozen=True)
class Ruling:
    """What the commander made of a request (or of the time passing: a retry, a warning). send:
    the vehicle command to carry out (None: nothing goes to the vehicle)."""

    verdict: Verdict
    reason: str
    request: Request | None = None
    send: Command | None = None

    @property
    def text(self) -> str:
        """The one line for the console, the HUD and the log."""
        return f"{self.request.value} {self.verdict.value}: {self.reason}" if self.request else self.reason


@dataclass(frozen=True)
class Confirmation:
    """A vehicle call that returned: ok, or failed (detail says how), or interrupted (cancelled or
    cut short by the emergency: that says nothing about the vehicle)."""

    command: Command
    ok: bool
    interrupted: bool = False
    detail: str = ""


def grounded(tel: Telemetry) -> bool:
    return not (tel.in_air or tel.armed)


class Commander:
    def __init__(self, config: SafetyConfig) -> None:
        self.config = config
        self.phase = Phase.GROUND
        self.quit_asked = False
        self._land_failures = 0
        self._retry_at: float | None = None

    @property
    def airborne(self) -> bool:
        return self.phase in (Phase.TAKING_OFF, Phase.AIR, Phase.LANDING)

    def request(self, request: Request, t: float, veto: str | None = None) -> Ruling:
        """veto: why the vehicle cannot take off (the supervisor's judgement of battery, link and
        camera), asked only for a takeoff the phase would allow."""
        if request is Request.EMERGENCY:
            return self._emergency("motors off, for the rest of the run")
        if request is Request.QUIT:
            self.quit_asked = True
            if self.phase in (Phase.EMERGENCY, Phase.TAKEN_OVER):  # nothing to land: only the run ends
                return Ruling(Verdict.ACCEPT, f"{self.phase.value}: sending nothing, ending the run", request)
        if self.phase is Phase.EMERGENCY:
            return Ruling(Verdict.REFUSE, "the emergency stop is latched: restart pose2drone to fly again", request)
        if self.phase is Phase.TAKEN_OVER:
            return Ruling(Verdict.REFUSE, "a pilot has taken the vehicle over: it is theirs to fly", request)
        if request is Request.TAKEOFF:
            return self._takeoff(veto)
        return self._land(request, t)

    def _takeoff(self, veto: str | None) -> Ruling:
        refusal = {Phase.TAKING_OFF: "a takeoff is already in progress", Phase.AIR: "already in the air",
                   Phase.LANDING: "landing in progress"}.get(self.phase, veto)
        if refusal is not None:
            return Ruling(Verdict.REFUSE, refusal, Request.TAKEOFF)
        self.phase = Phase.TAKING_OFF
        return Ruling(Verdict.ACCEPT, "taking off", Request.TAKEOFF, Command.TAKEOFF)

    def _land(self, request: Request, t: float) -> Ruling:
        if self.phase is Phase.GROUND:  # harmless there, and the phase may be wrong (a vehicle gone quiet)
            return Ruling(Verdict.ACCEPT, "on the ground already: sent anyway", request, Command.LAND)
        if self.phase is Phase.LANDING:
            if request is Request.QUIT:  # the land under way is the quit's: the run ends once down
                return Ruling(Verdict.ACCEPT, "landing already: the run ends once the vehicle is down", request)
            return Ruling(Verdict.REFUSE, "landing in progress", request)
        verdict = Verdict.SUPERSEDE if self.phase is Phase.TAKING_OFF else Verdict.ACCEPT
        self.phase = Phase.LANDING
        self._land_failures, self._retry_at = 0, None
        return Ruling(verdict, "landing" if verdict is Verdict.ACCEPT else "the takeoff is abandoned: landing",
                      request, Command.LAND)

    def _emergency(self, reason: str) -> Ruling:
        verdict = Verdict.SUPERSEDE if self.phase in (Phase.TAKING_OFF, Phase.LANDING) else Verdict.ACCEPT
        self.phase = Phase.EMERGENCY
        return Ruling(verdict, reason, Request.EMERGENCY, Command.EMERGENCY)

    def confirm(self, confirmation: Confirmation, t: float) -> list[Ruling]:
        """A vehicle call returned. Answers that no longer fit the phase (a takeoff's, after the
        land that superseded it) change nothing."""
        c = confirmation
        if c.interrupted:
            return []
        if c.command is Command.TAKEOFF and self.phase is Phase.TAKING_OFF:
            self.phase = Phase.AIR if c.ok else Phase.GROUND  # the telemetry corrects a takeoff that half-flew
            return [] if c.ok else [Ruling(Verdict.WARN, f"the takeoff failed: {c.detail}")]
        if c.command is Command.LAND and self.phase is Phase.LANDING and not c.ok:
            return [self._land_refused(c.detail, t)]
        return []

    def _land_refused(self, detail: str, t: float) -> Ruling:
        c = self.config
        self._land_failures += 1
        told = f"the vehicle did not land ({detail}), {plural(self._land_failures, 'time')}"
        if self._land_failures < c.land_attempts or c.on_land_refused == "retry":
            self._retry_at = t + c.land_retry_s
            return Ruling(Verdict.WARN, f"{told}: hovering and asking again in {c.land_retry_s:g} s; "
                                        "if it stays up, fly it clear and press Space to stop the motors")
        if c.on_land_refused == "emergency":
            return self._emergency(f"{told}: stopping the motors ([safety] on_land_refused = \"emergency\")")
        self.phase, self._retry_at = Phase.AIR, None
        return Ruling(Verdict.WARN, f"{told}: hovering, the vehicle is yours: fly it clear and press L again")

    def observe(self, t: float, telemetry: Telemetry, emergency_sent: bool = False) -> list[Ruling]:
        """Once a tick: the telemetry's word on the phase, and what time brings (a refused land
        asked again). emergency_sent: another thread already stopped the motors (the HUD's
        Space), so the phase is the emergency's now."""
        if emergency_sent and self.phase is not Phase.EMERGENCY:
            return [self._emergency("motors off, for the rest of the run")]
        if telemetry.taken_over and self.phase is not Phase.EMERGENCY and self.phase is not Phase.TAKEN_OVER:
            self.phase = Phase.TAKEN_OVER
            return [Ruling(Verdict.WARN, f"the vehicle was taken over: {telemetry.taken_over}")]
        down = grounded(telemetry)
        if down and self.phase in (Phase.AIR, Phase.LANDING):
            self.phase, self._retry_at, self._land_failures = Phase.GROUND, None, 0
        elif telemetry.in_air and self.phase is Phase.GROUND:
            self.phase = Phase.AIR  # it flew without us (started in the air, or a takeoff that timed out)
        if self.phase is Phase.LANDING and self._retry_at is not None and t >= self._retry_at:
            self._retry_at = None
            return [Ruling(Verdict.ACCEPT, f"asking again (refused {plural(self._land_failures, 'time')})", Request.LAND,
                           Command.LAND)]
        return []
