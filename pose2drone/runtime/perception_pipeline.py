"""One frame through the whole perception stack: pose → the user → view → gesture and distance.
No threads here (pose2drone/flight/workers.py runs it); one FrameRecord out per frame. The app runs it on
camera frames; the simulator on its rendered skeletons, handing in its own pose step."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Protocol

from pose2drone.runtime.records import Distance, Forming, FrameRecord
from pose2drone.config import CameraProfile, Config
from pose2drone.gestures.recognizer import GestureRecognizer
from pose2drone.gestures.taught import TaughtGesture
from pose2drone.perception.distance.estimator import DistanceEstimate, DistanceEstimator
from pose2drone.perception.identity.face import Embedder
from pose2drone.perception.identity.templates import Templates
from pose2drone.perception.identity.tracker import UserTracker
from pose2drone.perception.pose import PoseEstimator
from pose2drone.perception.view import ViewEstimator
from pose2drone.types import Frame, Observation, Skeleton, Telemetry, User, View


class PoseStep(Protocol):
    def estimate(self, frame: Frame) -> list[Skeleton]: ...


class DistanceStep(Protocol):
    def estimate(self, user: User, view: View, frame_width: int, height_cm: float | None = None, *,
                 camera_height_m: float | None = None,
                 camera_pitch_deg: float | None = None) -> DistanceEstimate | None: ...


class PerceptionPipeline:
    def __init__(self, config: Config, templates: Templates, embedder: Embedder | None,
                 pose: PoseStep | None = None, distance: DistanceStep | None = None,
                 clock: Callable[[], float] = time.monotonic, camera: CameraProfile | None = None) -> None:
        """camera: the `[camera]` profile behind the frames (None: the Tello's), for the distance."""
        self._config = config
        self._clock = clock
        self.pose = pose or PoseEstimator(config.pose)
        self.tracker = UserTracker(config.identity, templates, embedder)
        self.views = ViewEstimator(config.view)
        taught = templates.taught(config.identity.user)
        self.gestures = GestureRecognizer(config.gestures, taught=[TaughtGesture.from_data(name, data)
                                                                   for name, data in taught.items()])
        self.distance = distance or DistanceEstimator(config.distance, config.identity.head_box_margin,
                                                      camera or config.camera.tello)
        self._user_height_cm = templates.heights_cm.get(config.identity.user) if config.identity.user else None

    def _camera_height(self, telemetry: Telemetry | None) -> tuple[float | None, float | None]:
        """The drone's height and the camera's pitch for the distance fusion, when both are known."""
        pitch = self._config.app.camera_pitch_deg
        if telemetry is None or pitch is None or not telemetry.in_air or not math.isfinite(telemetry.height_m):
            return None, None
        return telemetry.height_m, pitch

    def process(self, frame: Frame, telemetry: Telemetry | None = None) -> FrameRecord:
        skeletons = self.pose.estimate(frame)
        user = self.tracker.update(frame, skeletons)
        view = self.views.estimate(user.skeleton) if user is not None else View.AMBIGUOUS
        event = self.gestures.update(user, view, frame.t, frame.index)
        arms, distance = None, None
        # The frame's capture time, not now: the controller's age rules must see the picture's age.
        observation = Observation(frame.t, gesture=event)
        if user is not None:
            if self.gestures.arms is not None:
                right, left = self.gestures.arms
                arms = (right.value, left.value)
            height_m, pitch_deg = self._camera_height(telemetry)
            estimate = self.distance.estimate(user, view, frame.width, self._user_height_cm,
                                              camera_height_m=height_m, camera_pitch_deg=pitch_deg)
            if estimate is not None:
                distance = Distance(estimate.distance_cm, estimate.spread_cm, estimate.method)
            observation = Observation.of_user(frame.t, user.head_box, frame.width, frame.height,
                                              None if distance is None else distance.distance_cm, event,
                                              self.gestures.read_as)
        progress = self.gestures.progress
        forming = Forming(progress.name, progress.count, progress.needed) if progress.name else None
        return FrameRecord(frame.index, frame.t, self._clock(), frame.width, frame.height, tuple(skeletons), user,
                           view.value, arms, forming, None if event is None else event.name, distance, observation)
