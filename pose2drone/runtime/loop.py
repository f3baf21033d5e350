"""The one control loop that flies: the newest perception result → controller → smoother →
supervisor → backend, and every command (takeoff, land, quit, emergency, the automatic lands) a
request to the commander, whose rulings the command runner carries out on its own thread.

`pose2drone fly` drives it on the wall clock with a camera, a bridge and the HUD; the closed-loop
simulator drives it on simulated time with rendered skeletons and the simulated vehicle; `replay`
drives it with a logged flight's inputs. All three run this class, with the same commander and
runner, so what the demo and the replay prove is the code that flies.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from dataclasses import dataclass, replace

from bridges.base import Backend
from pose2drone.config import CameraProfile, Config
from pose2drone.control.commander import Commander, Request, Ruling, Verdict
from pose2drone.control.controller import Controller
from pose2drone.control.modes import Command, Key, Mode
from pose2drone.control.safety import Action, SafetySupervisor, Situation
from pose2drone.runtime.command_runner import CommandRunner
from pose2drone.types import Observation, Setpoint, Telemetry

log = logging.getLogger(__name__)

REQUESTS = {Command.TAKEOFF: Request.TAKEOFF, Command.LAND: Request.LAND, Command.QUIT: Request.QUIT,
            Command.EMERGENCY: Request.EMERGENCY}


@dataclass(frozen=True)
class ControlOutput:
    setpoint: Setpoint  # what goes to the backend, after the supervisor
    requested: Setpoint  # the smoothed setpoint before the supervisor, for the log and the HUD
    mode: Mode
    action: Action
    reason: str = ""
    command: Command | None = None  # the vehicle command the commander ruled this step
    started: str | None = None  # the gesture acted on this step (a maneuver started, or a photo)
    photo: bool = False  # Cheese or P: the app saves the frame
    maneuver: str | None = None  # the maneuver in progress
    refused: str | None = None  # a request the commander refused this step, and why
    record: bool = False  # Video or V: the app starts or stops its video
    rulings: tuple[Ruling, ...] = ()  # all the commander ruled this step, for the console, the HUD and the log


class Loop:
    """runner: the command runner carrying the commander's rulings to the backend (its thread
    started by whoever drives the loop). camera: the `[camera]` profile behind the frames (None:
    the Tello's), for the follower's bearings."""

    def __init__(self, config: Config, backend: Backend, runner: CommandRunner, mode: Mode = Mode.MANUAL,
                 camera: CameraProfile | None = None) -> None:
        self.backend = backend
        self.runner = runner
        self.controller = Controller(config, mode=mode, camera=camera)
        self.supervisor = SafetySupervisor(config.safety)
        self.commander = Commander(config.safety)

    def emergency_now(self) -> None:
        """Motors off at once, from any thread, without waiting for a tick; the commander takes
        the emergency's phase at the next tick."""
        self.runner.emergency()

    def request(self, request: Request, t: float) -> Ruling:
        """A request from outside the tick (a fault's land, a key while stopping), carried out at once."""
        ruling = self.commander.request(request, t)
        self.carry(ruling)
        return ruling

    def follow(self, t: float, telemetry: Telemetry) -> list[Ruling]:
        """Between ticks (the stop sequence's hover): the vehicle's confirmations and telemetry to
        the commander, and what it rules (a land asked again) carried out."""
        rulings = self._confirmations(t, telemetry)
        for ruling in rulings:
            self.carry(ruling)
        return rulings

    def _confirmations(self, t: float, telemetry: Telemetry) -> list[Ruling]:
        rulings = [r for c in self.runner.drain() for r in self.commander.confirm(c, t)]
        return rulings + self.commander.observe(t, telemetry, self.runner.emergency_sent)

    def carry(self, ruling: Ruling) -> None:
        """A ruling told (a refusal or a warning as a warning: the console, and the app's HUD and
        log through its warning tap) and its vehicle command handed to the runner."""
        (log.warning if ruling.verdict in (Verdict.REFUSE, Verdict.WARN) else log.info)("%s", ruling.text)
        if ruling.send is Command.EMERGENCY:
            if not self.runner.emergency_sent:  # Space on the HUD's thread has sent it already
                self.runner.emergency()
        elif ruling.send is not None and ruling.verdict is Verdict.SUPERSEDE:
            self.runner.supersede(ruling.send)
        elif ruling.send is not None:
            self.runner.carry(ruling.send)

    def decide(self, t: float, observation: Observation | None, keys: Sequence[Key], telemetry: Telemetry,
               asked: Command | None = None) -> ControlOutput:
        """One step on given telemetry; what the commander rules is in the output, for tick() to
        carry out. asked: a command from outside the keys (the headless --takeoff); a key's
        command wins over it."""
        commander = self.commander
        rulings = self._confirmations(t, telemetry)
        intent = self.controller.step(t, observation, keys, telemetry)
        situation = Situation(t, telemetry, intent.mode.autonomous, intent.perception_t, intent.user_t,
                              None if observation is None else observation.t, commander.phase)
        command = intent.command or asked
        if command in REQUESTS:
            request = REQUESTS[command]
            veto = self.supervisor.takeoff_refusal(situation) if request is Request.TAKEOFF else None
            rulings.append(commander.request(request, t, veto))
        decision = self.supervisor.decide(intent.setpoint, replace(situation, phase=commander.phase))
        if decision.land is not None:  # the supervisor already hovers for it
            rulings.append(commander.request(decision.land, t))
        self.controller.flown(decision.setpoint, held=decision.action is not Action.FLY)
        sent = next((r.send for r in reversed(rulings) if r.send is not None), None)
        refused = next((r.text for r in rulings if r.verdict is Verdict.REFUSE), None)
        return ControlOutput(decision.setpoint, intent.setpoint, intent.mode, decision.action, decision.reason,
                             sent, intent.started, intent.photo, intent.maneuver, refused, intent.record,
                             tuple(rulings))

    def tick(self, t: float, observation: Observation | None, keys: Sequence[Key],
             asked: Command | None = None) -> tuple[ControlOutput, Telemetry]:
        """One step on the vehicle: read its telemetry, decide, carry out the rulings, send the setpoint."""
        telemetry = self.backend.telemetry()
        out = self.decide(t, observation, keys, telemetry, asked)
        for ruling in out.rulings:
            self.carry(ruling)
        self.backend.send(out.setpoint)
        return out, telemetry
