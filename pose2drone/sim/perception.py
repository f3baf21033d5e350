"""The simulator's camera as the app's perception pipeline sees it. Only the pose step differs:
the scripted person, projected through the drone's pinhole camera with the pose noise model,
stands in for BlazePose; everything after it (user tracker, view, gestures, distance) is the
app's own PerceptionPipeline."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from pose2drone.runtime.perception_pipeline import PerceptionPipeline
from pose2drone.runtime.records import FrameRecord
from pose2drone.config import Config
from pose2drone.geometry.camera import PinholeCamera
from pose2drone.perception.distance.estimator import DistanceEstimate
from pose2drone.perception.identity.templates import Templates
from pose2drone.sim.kinematics import Person3D
from pose2drone.sim.observe import ObservationNoise, observe
from pose2drone.types import Frame, Skeleton, Telemetry, User, View


class RenderedPose:
    """The pose step: the person in view, as a pose estimator would report them."""

    def __init__(self, noise: ObservationNoise, rng: np.random.Generator) -> None:
        self._noise = noise
        self._rng = rng
        self._scene: tuple[Person3D, PinholeCamera] | None = None

    def show(self, person: Person3D, camera: PinholeCamera) -> None:
        self._scene = (person, camera)

    def estimate(self, frame: Frame) -> list[Skeleton]:
        if self._scene is None:
            return []
        skeleton = observe(*self._scene, self._noise, self._rng)
        return [skeleton] if (skeleton.confidence > 0).any() else []


class NoisyTruth:
    """A distance step that knows the truth (set `true_cm` before each frame) and adds relative
    Gaussian noise: a stand-in for a trained distance model."""

    method = "truth"

    def __init__(self, relative_sigma: float, rng: np.random.Generator) -> None:
        self._sigma = relative_sigma
        self._rng = rng
        self.true_cm = math.nan

    def estimate(self, user: User, view: View, frame_width: int, height_cm: float | None = None, *,
                 camera_height_m: float | None = None, camera_pitch_deg: float | None = None) -> DistanceEstimate:
        return DistanceEstimate(self.true_cm * (1.0 + self._sigma * float(self._rng.normal())),
                                self._sigma * self.true_cm, self.method)


class SimCamera:
    """Frames of the drone's camera on simulated time, through the real pipeline from the pose on.
    Nobody is registered: the one person in view stands in as the user (FALLBACK)."""

    def __init__(self, config: Config, rng: np.random.Generator, distance: NoisyTruth | None = None,
                 noise: ObservationNoise = ObservationNoise(), templates: Templates = Templates()) -> None:
        """templates: nobody's face is matched here, but their taught gestures are read."""
        # The simulated camera looks straight ahead: its pitch is known, so the distance fuses the
        # drone's height as it does on a vehicle whose camera pitch is configured.
        config = dataclasses.replace(config, app=dataclasses.replace(config.app, camera_pitch_deg=0.0))
        self._truth = distance
        self._pose = RenderedPose(noise, rng)
        self._t = 0.0
        self._index = 0
        self._blank: np.ndarray | None = None
        self.pipeline = PerceptionPipeline(config, Templates(gestures=templates.gestures), None, pose=self._pose, distance=distance,
                                           clock=lambda: self._t, camera=config.camera.for_source("sim"))

    def _frame(self, camera: PinholeCamera, t: float) -> Frame:
        k = camera.intrinsics
        if self._blank is None or self._blank.shape[:2] != (k.height, k.width):
            # The tracker reads only the frame's size here (no face embedding): one read-only zero image.
            self._blank = np.broadcast_to(np.zeros(3, dtype=np.uint8), (k.height, k.width, 3))
        self._index += 1
        return Frame(self._blank, t, self._index)

    def capture(self, person: Person3D, camera: PinholeCamera, t: float, telemetry: Telemetry,
                true_cm: float) -> FrameRecord:
        self._t = t
        self._pose.show(person, camera)
        if self._truth is not None:
            self._truth.true_cm = true_cm
        return self.pipeline.process(self._frame(camera, t), telemetry)
