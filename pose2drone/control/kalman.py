"""A constant-velocity Kalman filter over several independent axes (filterpy underneath)."""

from __future__ import annotations

import numpy as np
from filterpy.kalman import KalmanFilter


class ConstantVelocityFilter:
    """State per axis: value and rate. `process_noise` is the rate's white-noise spectral density
    (units²/s³), `measurement_noise` the variance of one reading (units²), both per axis."""

    def __init__(self, process_noise: tuple[float, ...], measurement_noise: tuple[float, ...],
                 gate_sigmas: float = float("inf"), restart_after: int = 3) -> None:
        self.n = len(process_noise)
        self._q = np.asarray(process_noise, dtype=np.float64)
        self._r = np.diag(np.asarray(measurement_noise, dtype=np.float64))
        # A reading this many standard deviations off the prediction is an outlier and skipped;
        # restart_after of them in a row mean the truth moved (somebody else, a re-acquired user).
        self._gate_sigmas = gate_sigmas
        self._restart_after = restart_after
        self._outliers = 0
        self._kf = KalmanFilter(dim_x=2 * self.n, dim_z=self.n)
        self._kf.H = np.zeros((self.n, 2 * self.n))
        self._kf.H[np.arange(self.n), 2 * np.arange(self.n)] = 1.0
        self._kf.R = self._r.copy()
        self.initialised = False
        self._last_dt: float | None = None

    @property
    def values(self) -> np.ndarray:
        return self._kf.x[0::2, 0].copy()

    @property
    def rates(self) -> np.ndarray:
        return self._kf.x[1::2, 0].copy()

    def reset(self) -> None:
        self.initialised = False

    def start(self, z: np.ndarray) -> None:
        """Start afresh at a reading, at rest, with the reading's own uncertainty."""
        x = np.zeros((2 * self.n, 1))
        x[0::2, 0] = z
        self._kf.x = x
        variances = np.diag(self._r)
        self._kf.P = np.diag(np.ravel(np.column_stack([variances, 100.0 * variances])))
        self._outliers = 0
        self.initialised = True

    def predict(self, dt: float) -> None:
        if not self.initialised or not dt > 0:
            return
        if dt != self._last_dt:  # a fixed-rate loop builds F and Q once
            self._kf.F, self._kf.Q = self._transition(dt)
            self._last_dt = dt
        self._kf.predict()

    def _transition(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """Block-diagonal F and the continuous white-noise Q (filterpy's Q_continuous_white_noise
        for order 2), one 2×2 block per axis, built directly: this runs every control step."""
        values, rates = 2 * np.arange(self.n), 2 * np.arange(self.n) + 1
        f = np.eye(2 * self.n)
        f[values, rates] = dt
        q = np.zeros((2 * self.n, 2 * self.n))
        q[values, values] = self._q * dt**3 / 3
        q[values, rates] = q[rates, values] = self._q * dt**2 / 2
        q[rates, rates] = self._q * dt
        return f, q

    def update(self, z: np.ndarray, mask: np.ndarray | None = None) -> None:
        """Fold in a reading; `mask` picks the axes it has (the others are only predicted)."""
        z = np.asarray(z, dtype=np.float64)
        mask = np.isfinite(z) if mask is None else mask & np.isfinite(z)
        if not mask.any():
            return
        if not self.initialised:
            if not mask.all():
                return
            self.start(z)
            return
        h, r = self._kf.H[mask], self._r[np.ix_(mask, mask)]
        innovation = z[mask] - (h @ self._kf.x)[:, 0]
        spread = np.sqrt(np.diag(h @ self._kf.P @ h.T) + np.diag(r))
        if np.any(np.abs(innovation) > self._gate_sigmas * spread):
            self._outliers += 1
            if self._outliers >= self._restart_after and mask.all():
                self.start(z)
            return
        self._outliers = 0
        self._kf.update(z[mask].reshape(-1, 1), R=r, H=h)
