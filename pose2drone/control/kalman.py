"""Kinematic Kalman filters over several independent axes (filterpy underneath): constant
velocity, or constant acceleration where a rate has to be predicted through a latency."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np


class OutlierGate(NamedTuple):
    """A reading `sigmas` standard deviations off the prediction is an outlier and skipped;
    `restart_after` of them in a row mean the truth moved (somebody else, a re-acquired user)."""

    sigmas: float
    restart_after: int


class KinematicFilter:
    """State per axis: value and rate (and with `derivatives=2` acceleration). `process_noise` is
    the white-noise spectral density of the highest derivative (units²/s³ for the rate, units²/s⁵
    for the acceleration), `measurement_noise` the variance of one reading (units²), both per axis."""

    def __init__(self, process_noise: tuple[float, ...], measurement_noise: tuple[float, ...],
                 gate: OutlierGate | None = None, derivatives: int = 1) -> None:
        self.n = len(process_noise)
        self._m = derivatives
        self._k = derivatives + 1  # state entries per axis
        self._q = np.asarray(process_noise, dtype=np.float64)
        self._r = np.diag(np.asarray(measurement_noise, dtype=np.float64))
        self._gate = gate
        self._outliers = 0
        # Here, not at the module's top: filterpy's package imports scipy.stats (a second of start-up
        # for `pose2drone --help` and every command that never filters).
        from filterpy.kalman import KalmanFilter

        self._kf = KalmanFilter(dim_x=self._k * self.n, dim_z=self.n)
        self._kf.H = np.zeros((self.n, self._k * self.n))
        self._kf.H[np.arange(self.n), self._k * np.arange(self.n)] = 1.0
        self._kf.R = self._r.copy()
        self.initialised = False
        self._last_dt: float | None = None

    @property
    def values(self) -> np.ndarray:
        return self._kf.x[0::self._k, 0].copy()

    @property
    def rates(self) -> np.ndarray:
        return self._kf.x[1::self._k, 0].copy()

    @property
    def accelerations(self) -> np.ndarray:
        """Zero for a constant-velocity filter."""
        return self._kf.x[2::self._k, 0].copy() if self._m >= 2 else np.zeros(self.n)

    def reset(self) -> None:
        self.initialised = False

    def start(self, z: np.ndarray) -> None:
        """Start afresh at a reading, at rest, with the reading's own uncertainty."""
        x = np.zeros((self._k * self.n, 1))
        x[0::self._k, 0] = z
        self._kf.x = x
        variances = np.diag(self._r)
        self._kf.P = np.diag(np.ravel(np.column_stack([variances] + [100.0 * variances] * self._m)))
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
        """Block-diagonal F and the continuous white-noise Q (filterpy's Q_continuous_white_noise),
        one block per axis, built directly: this runs every control step."""
        m, k = self._m, self._k
        f_block, q_block = np.zeros((k, k)), np.zeros((k, k))
        for i in range(k):
            for j in range(k):
                if j >= i:
                    f_block[i, j] = dt ** (j - i) / math.factorial(j - i)
                power = 2 * m - i - j + 1
                q_block[i, j] = dt**power / (math.factorial(m - i) * math.factorial(m - j) * power)
        return np.kron(np.eye(self.n), f_block), np.kron(np.diag(self._q), q_block)

    def update(self, z: np.ndarray, mask: np.ndarray | None = None) -> bool:
        """Fold in a reading; `mask` picks the axes it has (the others are only predicted).
        False where it was skipped (nothing usable, or an outlier)."""
        z = np.asarray(z, dtype=np.float64)
        mask = np.isfinite(z) if mask is None else mask & np.isfinite(z)
        if not mask.any():
            return False
        if not self.initialised:
            if not mask.all():
                return False
            self.start(z)
            return True
        h, r = self._kf.H[mask], self._r[np.ix_(mask, mask)]
        innovation = z[mask] - (h @ self._kf.x)[:, 0]
        spread = np.sqrt(np.diag(h @ self._kf.P @ h.T) + np.diag(r))
        if self._gate is not None and np.any(np.abs(innovation) > self._gate.sigmas * spread):
            self._outliers += 1
            if self._outliers >= self._gate.restart_after and mask.all():
                self.start(z)
                return True
            return False
        self._outliers = 0
        self._kf.update(z[mask].reshape(-1, 1), R=r, H=h)
        return True
