"""The two Kalman smoothers: over the setpoint stream, and over the follow loop's measurements."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pose2drone.config import SmootherConfig
from pose2drone.control.kalman import KinematicFilter, OutlierGate
from pose2drone.types import Setpoint


class SetpointSmoother:
    """Between the controller and the supervisor: each axis through a constant-velocity filter,
    so steps become ramps and frame-to-frame jitter is removed. That filter alone overshoots a
    step (0.59 m/s on a 0.5 m/s step) and swings past zero on release, so each output is kept
    between the last output and the newest request: it moves towards what is asked, never past
    it, and never changes sign unless asked to. A hover in goes through too: the supervisor, not
    the smoother, is what makes a stop exact."""

    def __init__(self, config: SmootherConfig) -> None:
        q, r = config.setpoint_process_noise, config.setpoint_measurement_noise
        self._yaw_scale = 100.0  # deg/s against m/s: one set of noise figures serves all axes
        self._filter = KinematicFilter((q,) * 4, (r,) * 4)
        self._t: float | None = None
        self._out: np.ndarray | None = None

    def reset(self) -> None:
        self._filter.reset()
        self._t = None
        self._out = None

    def smooth(self, setpoint: Setpoint) -> Setpoint:
        z = np.array([setpoint.forward, setpoint.right, setpoint.up, setpoint.yaw_rate_dps / self._yaw_scale])
        if not np.isfinite(z).all():
            return Setpoint(t=setpoint.t)
        if self._t is not None:
            self._filter.predict(setpoint.t - self._t)
        self._t = setpoint.t
        self._filter.update(z)
        out = self._filter.values if self._out is None else np.clip(
            self._filter.values, np.minimum(self._out, z), np.maximum(self._out, z))
        self._out = out
        f, r, u, y = out
        return Setpoint(float(f), float(r), float(u), float(y) * self._yaw_scale, setpoint.t)


@dataclass(frozen=True)
class FollowEstimate:
    """Head-box centre as fractions of the frame from its centre (x right, y down), distance in cm."""

    offset_x: float
    offset_y: float
    distance_cm: float  # NaN while no distance was ever measured
    distance_rate_cm_s: float = 0.0


class MeasurementFilter:
    """Head centre and distance between frames. A result arrives a latency after its frame was
    taken, so the filters stand at the frame's capture time and the estimate for now is their
    constant-velocity extrapolation (a late reading folded in as if current would drag the
    estimate a latency behind). Outliers are gated out, a lasting jump restarts a filter. Head
    and distance are separate filters: a frame may give a head box without a distance."""

    def __init__(self, config: SmootherConfig) -> None:
        c = config
        gate = OutlierGate(c.gate_sigmas, c.restart_after_outliers)
        self._head = KinematicFilter((c.head_process_noise,) * 2, (c.head_measurement_noise,) * 2, gate)
        self._distance = KinematicFilter((c.distance_process_noise,), (c.distance_measurement_noise,), gate)
        self._t: float | None = None  # capture time of the newest reading

    def reset(self) -> None:
        self._head.reset()
        self._distance.reset()
        self._t = None

    def update(self, offset_x: float, offset_y: float, distance_cm: float | None, t: float) -> bool:
        """Fold in one frame's reading; True where its distance was taken (not an outlier)."""
        if self._t is not None:
            if t <= self._t:
                return False  # not newer than what the filters hold
            self._head.predict(t - self._t)
            self._distance.predict(t - self._t)
        self._t = t
        self._head.update(np.array([offset_x, offset_y]))
        return distance_cm is not None and self._distance.update(np.array([distance_cm]))

    def estimate(self, t: float) -> FollowEstimate | None:
        """The filtered values extrapolated to t; None before any reading."""
        if not self._head.initialised or self._t is None:
            return None
        ahead = max(0.0, t - self._t)
        x, y = self._head.values + self._head.rates * ahead
        if not self._distance.initialised:
            return FollowEstimate(float(x), float(y), float("nan"))
        rate = float(self._distance.rates[0])
        return FollowEstimate(float(x), float(y), float(self._distance.values[0]) + rate * ahead, rate)
