"""The closed loop on simulated time: scripted person → camera → the app's perception pipeline →
the app's Loop (controller → smoother → supervisor, commands through the commander and the
command runner's thread, as in the app) → simulator backend → vehicle, tick after tick. Only the
clock, the camera and the vehicle are the simulator's.

Determinism with a thread in the loop: before every tick and after every step of simulated time,
the loop waits (on the backend's `changed` event, never a sleep) until the runner is idle or its
call is parked waiting for simulated time, so each call starts and ends at the same tick every run."""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from pose2drone.runtime.command_runner import CommandRunner
from pose2drone.runtime.loop import ControlOutput, Loop
from pose2drone.config import Config
from pose2drone.control.modes import Key, Mode
from pose2drone.geometry.camera import Intrinsics, PinholeCamera
from pose2drone.perception.identity.templates import Templates
from pose2drone.sim.backend import SimBackend
from pose2drone.sim.drone import DroneState, SimDrone
from pose2drone.sim.kinematics import Person3D, Placement
from pose2drone.sim.perception import NoisyTruth, SimCamera
from pose2drone.sim.script import Cue, PersonScript
from pose2drone.types import GestureEvent, Joint, Observation, Setpoint

PHYSICS_SUBSTEPS = 2
# How long the loop waits for the runner thread to settle before it calls it a hang (a guard, not a pace).
SETTLE_GUARD_S = 10.0


class RunnerHung(RuntimeError):
    """The command runner neither finished nor parked on simulated time within SETTLE_GUARD_S."""


@dataclass(frozen=True)
class Scenario:
    script: PersonScript
    keys: tuple[tuple[float, Key], ...] = ()
    drone_start: DroneState = DroneState()
    duration_s: float | None = None  # the script's own by default
    # From this time on the perception pipeline delivers nothing more (a hung camera or model).
    freeze_perception_at: float | None = None


@dataclass(frozen=True)
class Sample:
    """One control tick: truths from the simulator and what the loop did."""

    t: float
    drone: DroneState
    person: Placement
    distance_cm: float  # true, drone to person on the ground plane
    estimate_cm: float  # the distance the controller last received (NaN: none)
    centring: float  # true head offset from the image centre, fraction of the width (NaN: not ahead)
    setpoint: Setpoint  # what reached the backend
    mode: Mode
    maneuver: str | None
    reason: str


@dataclass
class Trace:
    samples: list[Sample] = field(default_factory=list)
    recognised: list[GestureEvent] = field(default_factory=list)
    executed: list[tuple[str, float]] = field(default_factory=list)  # gestures acted on: (name, t)
    cues: list[Cue] = field(default_factory=list)
    outputs: list[ControlOutput] = field(default_factory=list)  # the loop's, tick by tick (commands, rulings)

    def column(self, name: str) -> np.ndarray:
        return np.array([getattr(s, name) for s in self.samples], dtype=np.float64)


def true_centring(person: Person3D, camera: PinholeCamera) -> float:
    head = person.joints[[Joint.NOSE, Joint.NECK]].mean(axis=0, keepdims=True)
    cam = camera.to_camera(head)
    if cam[0, 2] <= 0:
        return math.nan
    pixels, _ = camera.image_points(cam)
    return float(pixels[0, 0] / camera.intrinsics.width - 0.5)


class ClosedLoop:
    def __init__(self, config: Config, scenario: Scenario, distance: NoisyTruth | None = None,
                 templates: Templates = Templates(), vehicle: Callable[[SimDrone], SimBackend] = SimBackend) -> None:
        """distance: None for the configured estimator (the shipped regression network by default);
        templates: the users' taught gestures, read from the scripted person; vehicle: the backend
        around the simulated drone (tests give one that refuses or reports less)."""
        self.config = config
        self.scenario = scenario
        rng = np.random.default_rng(config.sim.seed)
        camera = config.camera.for_source("sim")
        self.drone = SimDrone(config.sim, scenario.drone_start, Intrinsics.of(camera))
        self.backend = vehicle(self.drone)
        self.runner = CommandRunner(self.backend, changed=self.backend.changed)
        self.loop = Loop(config, self.backend, self.runner, camera=camera)
        self.camera = SimCamera(config, rng, distance, templates=templates)

    def _capture(self, t: float, placement: Placement, person: Person3D, pending: deque[tuple[float, Observation]],
                 trace: Trace) -> None:
        s = self.drone.state
        true_cm = 100.0 * math.hypot(placement.x - s.x, placement.y - s.y)
        record = self.camera.capture(person, self.drone.camera, t, self.backend.telemetry(), true_cm)
        if record.observation.gesture is not None:
            trace.recognised.append(record.observation.gesture)
        pending.append((t + self.config.sim.perception_latency_s, record.observation))

    def run(self) -> Trace:
        c, sc = self.config.sim, self.scenario
        dt, frame_dt = 1.0 / c.control_hz, 1.0 / c.perception_fps
        duration = sc.duration_s if sc.duration_s is not None else sc.script.duration_s
        trace = Trace(cues=sc.script.cues)
        keys = sorted(sc.keys, key=lambda k: k[0])
        self.backend.connect()
        self.runner.start()
        try:
            self._run(trace, keys, duration, dt, frame_dt)
        finally:
            self.runner.stop()
        return trace

    def _settle(self) -> None:
        with self.backend.changed:
            if not self.backend.changed.wait_for(lambda: self.runner.idle or self.backend.parked, SETTLE_GUARD_S):
                raise RunnerHung(f"the command runner did not settle within {SETTLE_GUARD_S:g} s")

    def _run(self, trace: Trace, keys: list[tuple[float, Key]], duration: float, dt: float, frame_dt: float) -> None:
        sc = self.scenario
        pending: deque[tuple[float, Observation]] = deque()
        newest: Observation | None = None
        next_frame = 0.0
        for tick in range(int(round(duration / dt)) + 1):
            t = tick * dt
            pose = sc.script.at(t)
            person = pose.person(sc.script.body)
            if t + 1e-9 >= next_frame:
                if sc.freeze_perception_at is None or t < sc.freeze_perception_at:
                    self._capture(t, pose.placement, person, pending, trace)
                while next_frame <= t + 1e-9:
                    next_frame += frame_dt
            while pending and pending[0][0] <= t + 1e-9:
                newest = pending.popleft()[1]
            pressed = [key for when, key in keys if t - dt + 1e-9 < when <= t + 1e-9]  # each at one tick only
            self._settle()
            out, _ = self.loop.tick(t, newest, pressed)
            trace.outputs.append(out)
            if out.started is not None:
                trace.executed.append((out.started, t))
            trace.samples.append(self._sample(t, pose.placement, person, out, newest))
            for _ in range(PHYSICS_SUBSTEPS):
                self._settle()
                self.backend.advance(dt / PHYSICS_SUBSTEPS)

    def _sample(self, t: float, placement: Placement, person: Person3D, out: ControlOutput,
                newest: Observation | None) -> Sample:
        """Truths at the tick's start (the vehicle has not moved on yet)."""
        s = self.drone.state
        estimate = newest.distance_cm if newest is not None and newest.distance_cm is not None else math.nan
        return Sample(t, s, placement, 100.0 * math.hypot(placement.x - s.x, placement.y - s.y), estimate,
                      true_centring(person, self.drone.camera), out.setpoint, out.mode, out.maneuver, out.reason)
