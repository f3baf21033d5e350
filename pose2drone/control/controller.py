"""One control step: keys, the newest perception result and telemetry in; the smoothed setpoint
and the command the keys ask for out, as an Intent. The supervisor is not in here: the loop
(pose2drone/runtime/loop.py) puts every intent through it before anything reaches the vehicle."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from pose2drone.config import CameraProfile, Config
from pose2drone.control.follow import FaceFollower
from pose2drone.control.maneuvers import PHOTO_ACTION, RECORD_ACTION, Maneuver, ManeuverPlanner, ProfileTracker
from pose2drone.control.modes import Command, Key, Mode, ModeMachine
from pose2drone.control.smoother import MeasurementFilter, SetpointSmoother
from pose2drone.control.user_speed import UserSpeedEstimator
from pose2drone.gestures.table import GestureTable
from pose2drone.types import Observation, Setpoint, Telemetry


@dataclass(frozen=True)
class Intent:
    """What the controller asks for this step, before the supervisor has had its say."""

    setpoint: Setpoint  # smoothed
    mode: Mode
    command: Command | None = None  # what the keys ask of the vehicle (emergency wins over the others)
    photo: bool = False  # Cheese or P: the app saves the frame
    record: bool = False  # Video or V: the app starts or stops its video
    started: str | None = None  # the gesture acted on this step (a maneuver started, or a photo)
    maneuver: str | None = None  # the maneuver in progress
    perception_t: float | None = None  # capture time of the newest perception result taken in
    user_t: float | None = None  # the user last seen, or when autonomy was engaged if not since


class Controller:
    def __init__(self, config: Config, table: GestureTable | None = None, mode: Mode = Mode.MANUAL,
                 camera: CameraProfile | None = None) -> None:
        """camera: the `[camera]` profile behind the frames (None: the Tello's)."""
        self.config = config
        self.modes = ModeMachine(config.manual, mode)
        self.follower = FaceFollower(config.follow, camera or config.camera.tello)
        self.planner = ManeuverPlanner(config.maneuvers, table or GestureTable.load(config.gestures.extra_tables))
        self.measurements = MeasurementFilter(config.smoother)
        self.user_speed = UserSpeedEstimator(config.follow.feed_forward)
        self.smoother = SetpointSmoother(config.smoother)
        self.maneuver: Maneuver | None = None
        self._progress: ProfileTracker | None = None  # the maneuver's (maneuvers.py)
        self._last_flown = True
        self._cooldown_until = -math.inf
        self._last_gesture: tuple[str, float] | None = None
        self._t: float | None = None
        self._dt = 0.0
        self._perception_t: float | None = None
        self._user_t: float | None = None
        self._engaged_t: float | None = None  # when autonomy began (started autonomous: the first step)

    def step(self, t: float, observation: Observation | None, keys: Sequence[Key], telemetry: Telemetry) -> Intent:
        if self._t is None and self.modes.mode.autonomous:
            self._engaged_t = t
        dt = 0.0 if self._t is None else max(0.0, t - self._t)
        self._t = t
        command, asked = self._keys(keys, t)
        started, acted = None, None
        if observation is not None and (self._perception_t is None or observation.t > self._perception_t):
            started, acted = self._observe(observation, t, telemetry.in_air)
        photo = acted == PHOTO_ACTION or Command.PHOTO in asked
        record = acted == RECORD_ACTION or Command.RECORD in asked
        if not telemetry.in_air:
            self.smoother.reset()
            self.follower.forget()
            self.maneuver = None
        self._dt = dt
        raw = self._raw_setpoint(t, dt)
        setpoint = self.smoother.smooth(raw)
        if self.maneuver is not None:
            setpoint = self.maneuver.own_axes(setpoint, raw)
        return Intent(setpoint, self.modes.mode, command, photo, record,
                      started, self.maneuver.name if self.maneuver else None, self._perception_t,
                      self._user_t if self._user_t is not None else self._engaged_t)

    def flown(self, setpoint: Setpoint, held: bool = False) -> None:
        """What the supervisor let out this step: the follower and the user's speed estimate
        account for the drone's own motion with it, not with what was asked. held: it hovered
        instead (the maneuver in progress waits)."""
        self._last_flown = not held
        if self.maneuver is not None and self._progress is not None:
            self._progress.flew(0.0 if held else self.maneuver.rate_of(setpoint))
        self.follower.note_own_yaw(setpoint.yaw_rate_dps, self._dt)
        self.user_speed.note_own_forward(setpoint.forward, setpoint.t)

    def _keys(self, keys: Sequence[Key], t: float) -> tuple[Command | None, set[Command]]:
        """The command to carry out (emergency wins over any other pressed with it) and the app's
        own commands asked for (photo, record)."""
        command, asked = None, set()
        for key in keys:
            was_autonomous = self.modes.mode.autonomous
            result = self.modes.press(key, t)
            if result.took_over:
                self.maneuver = None
                self.follower.reset()
            if result.mode.autonomous and not was_autonomous:
                self._engaged_t, self._user_t = t, None
            if result.command in (Command.PHOTO, Command.RECORD):
                asked.add(result.command)
            elif result.command is not None and command is not Command.EMERGENCY:
                command = result.command
        return command, asked

    def _observe(self, obs: Observation, t: float, in_air: bool) -> tuple[str | None, str | None]:
        """The gesture acted on, if any, and the app's action it asked for (photo, record)."""
        self._perception_t = obs.t
        # A stale frame (a lagging camera): the user in it does not count, so a camera that stays
        # late ends, as a lost user does, in a landing.
        if t - obs.t <= self.config.safety.perception_timeout_s:
            self._take_fresh_frame(obs)
        gesture = obs.gesture
        if gesture is None or not self.modes.mode.takes_gestures:
            return None, None
        # A gesture is what the user asked, and its maneuver flies only on fresh perception (the
        # supervisor hovers it otherwise): one perceived slowly still counts, one a lagging
        # camera shows long after does not.
        if t - gesture.t > self.config.safety.gesture_max_age_s:
            return None, None
        return self._gesture(gesture.name, gesture.t, in_air, gesture.action)

    def _take_fresh_frame(self, obs: Observation) -> None:
        """The user in a fresh frame, and what its arms form (a gesture still held)."""
        if obs.sees_user:
            self._user_t = obs.t
            # The speed filter is quick, so it takes only the readings the distance filter's gate passed.
            if self.measurements.update(obs.offset_x, obs.offset_y, obs.distance_cm, obs.t):  # type: ignore[arg-type]
                self.user_speed.observe(obs.distance_cm, obs.t)  # type: ignore[arg-type]
        if obs.gesture is None and self._last_gesture is not None and obs.reading == self._last_gesture[0]:
            self._last_gesture = (obs.reading, obs.t)  # still held: a slow camera's events come far apart

    def _gesture(self, name: str, t: float, in_air: bool, taught_action: str | None = None) -> tuple[str | None, str | None]:
        action = self.planner.action(name, taught_action)
        if not in_air and action not in (PHOTO_ACTION, RECORD_ACTION):
            return None, None  # a maneuver on the ground would be dropped; a gesture held on counts once airborne
        last, self._last_gesture = self._last_gesture, (name, t)
        if last is not None and last[0] == name and t - last[1] < self.config.maneuvers.held_gap_s:
            return None, None  # the same gesture still held
        if action == PHOTO_ACTION:
            self.maneuver = None  # the one gesture that interrupts a maneuver: hold still for the photo
            return name, PHOTO_ACTION
        if action == RECORD_ACTION:
            return name, RECORD_ACTION  # no motion: a maneuver in progress flies on
        if self.maneuver is not None or t < self._cooldown_until:
            return None, None
        estimate = self.measurements.estimate(t)
        distance_cm = estimate.distance_cm if estimate is not None else math.nan
        if not math.isfinite(distance_cm):
            distance_cm = self.config.follow.target_distance_cm
        self.maneuver = self.planner.plan(name, t, distance_cm / 100.0, taught_action)
        if self.maneuver is None:
            return None, None
        self._progress, self._last_flown = ProfileTracker(self.maneuver.profile), True
        self.follower.reset()
        return name, None

    def _follow(self, t: float, dt: float) -> Setpoint:
        seen = self._user_t is not None and t - self._user_t <= self.config.follow.hold_estimate_s
        if not seen:
            return self.follower.step(None, t, dt)
        return self.follower.step(self.measurements.estimate(t), t, dt, self.user_speed.feed_forward_mps(t))

    def _raw_setpoint(self, t: float, dt: float) -> Setpoint:
        maneuver = self.maneuver
        if maneuver is not None and self._progress is not None:
            rate = self._progress.step(dt, self._last_flown)
            if rate is not None:
                planned = maneuver.at_rate(rate, t)
                if not maneuver.keeps_distance:
                    return planned
                held = self._follow(t, dt)
                return Setpoint(held.forward, planned.right, held.up, planned.yaw_rate_dps, t)
            self._cooldown_until = t + self.config.maneuvers.cooldown_s
            self.maneuver = None
        mode = self.modes.mode
        if mode.follows:
            return self._follow(t, dt)
        if mode is Mode.MANUAL:
            return self.modes.manual_setpoint(t)
        return Setpoint(t=t)
