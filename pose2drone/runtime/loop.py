"""The one control loop that flies: the newest perception result → controller → smoother →
supervisor → backend, and every command (takeoff, land, emergency) through the same supervisor.

`pose2drone fly` drives it on the wall clock with a camera, a bridge and the HUD; the closed-loop
simulator drives it on simulated time with rendered skeletons and the simulated vehicle; `replay`
drives it with a logged flight's inputs. All three run this class, so what the demo and the
replay prove is the code that flies.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

from bridges.base import Backend
from pose2drone.config import CameraProfile, Config
from pose2drone.control.controller import Controller
from pose2drone.control.modes import Command, Key, Mode
from pose2drone.control.safety import Action, SafetySupervisor, Situation
from pose2drone.types import Observation, Setpoint, Telemetry


@dataclass(frozen=True)
class ControlOutput:
    setpoint: Setpoint  # what goes to the backend, after the supervisor
    requested: Setpoint  # the smoothed setpoint before the supervisor, for the log and the HUD
    mode: Mode
    action: Action
    reason: str = ""
    command: Command | None = None  # carried out on the backend this step (let through by the supervisor)
    started: str | None = None  # the gesture acted on this step (a maneuver started, or a photo)
    photo: bool = False  # Cheese or P: the app saves the frame
    maneuver: str | None = None  # the maneuver in progress
    refused: str | None = None  # a command the supervisor refused this step, and why
    record: bool = False  # Video or V: the app starts or stops its video


def carry_directly(backend: Backend) -> Callable[[Command], None]:
    """Commands as plain calls on the backend (the simulator's return at once)."""

    def carry(command: Command) -> None:
        if command is Command.TAKEOFF:
            backend.takeoff()
        elif command in (Command.LAND, Command.QUIT):
            backend.land()
        elif command is Command.EMERGENCY:
            backend.emergency()

    return carry


class Loop:
    """carry(command) carries out a command the supervisor let through; by default a direct call
    on the backend (the app hands blocking calls to a thread of their own instead). camera: the
    `[camera]` profile behind the frames (None: the Tello's), for the follower's bearings."""

    def __init__(self, config: Config, backend: Backend, mode: Mode = Mode.MANUAL,
                 carry: Callable[[Command], None] | None = None, camera: CameraProfile | None = None) -> None:
        self.backend = backend
        self.controller = Controller(config, mode=mode, camera=camera)
        self.supervisor = SafetySupervisor(config.safety)
        self._carry = carry or carry_directly(backend)

    def emergency_now(self) -> None:
        """Motors off at once, from any thread, without waiting for a tick; the latch makes the
        supervisor refuse any takeoff for the rest of the run."""
        self.supervisor.emergency()
        self.backend.emergency()

    def decide(self, t: float, observation: Observation | None, keys: Sequence[Key], telemetry: Telemetry,
               asked: Command | None = None) -> ControlOutput:
        """One step on given telemetry, touching no vehicle. asked: a command from outside the keys
        (the headless --takeoff); a key's command wins over it."""
        intent = self.controller.step(t, observation, keys, telemetry)
        situation = Situation(t, telemetry, intent.mode.autonomous, intent.perception_t, intent.user_t,
                              None if observation is None else observation.t)
        command = intent.command or asked
        verdict = self.supervisor.admit(command, situation)
        decision = self.supervisor.decide(intent.setpoint, situation)
        self.controller.flown(decision.setpoint)
        refused = None if verdict.refusal is None or command is None else f"{command.value} refused: {verdict.refusal}"
        return ControlOutput(decision.setpoint, intent.setpoint, intent.mode, decision.action, decision.reason,
                             verdict.command or decision.command, intent.started, intent.photo, intent.maneuver,
                             refused, intent.record)

    def tick(self, t: float, observation: Observation | None, keys: Sequence[Key],
             asked: Command | None = None) -> tuple[ControlOutput, Telemetry]:
        """One step on the vehicle: read its telemetry, decide, carry out the command, send the setpoint."""
        telemetry = self.backend.telemetry()
        out = self.decide(t, observation, keys, telemetry, asked)
        if out.command is not None:
            self._carry(out.command)
        self.backend.send(out.setpoint)
        return out, telemetry
