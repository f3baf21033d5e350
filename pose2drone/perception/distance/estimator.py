"""DistanceEstimator: the user's distance in one frame, with its spread (smoothing over time is
the control stack's Kalman filter)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pose2drone.config import DistanceConfig
from pose2drone.perception.distance.features import distance_features
from pose2drone.perception.distance.methods import Estimates, GeometricBaseline
from pose2drone.perception.distance.model import DistanceModel, load_model, shipped_model_path
from pose2drone.types import User, View


@dataclass(frozen=True)
class DistanceEstimate:
    distance_cm: float
    spread_cm: float  # one standard deviation, as the method sees it (NaN where it cannot say)
    method: str


class DistanceEstimator:
    """`estimate(user, view, frame_width) -> DistanceEstimate | None`; None where the user's
    features cannot be read (no head box, NaN)."""

    def __init__(self, config: DistanceConfig, head_box_margin: float = 0.1) -> None:
        self.method = config.method
        self._baseline = GeometricBaseline(head_box_margin)
        self._model: DistanceModel | None = None
        if config.method != "geometric":
            self._model = load_model(Path(config.model) if config.model else shipped_model_path(config.method))

    def estimate_features(self, features: np.ndarray, height_cm: float | None = None) -> Estimates:
        if self._model is None:
            return self._baseline.estimate(np.atleast_2d(features))
        return self._model.estimate(features, height_cm)

    def estimate(self, user: User, view: View, frame_width: int, height_cm: float | None = None) -> DistanceEstimate | None:
        """height_cm: the user's height where registered (sharpens the regression; see methods)."""
        features = distance_features(user.skeleton, user.head_box, view, frame_width)
        if features is None:
            return None
        result = self.estimate_features(features[None, :], height_cm)
        distance, spread = float(result.distance_cm[0]), float(result.spread_cm[0])
        if not (math.isfinite(distance) and distance > 0):
            return None
        return DistanceEstimate(distance, spread, self.method)
