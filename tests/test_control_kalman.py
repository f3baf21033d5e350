"""The kinematic Kalman filter: constant velocity and constant acceleration per axis."""

from __future__ import annotations

import numpy as np
import pytest

from pose2drone.control.kalman import KinematicFilter


@pytest.mark.parametrize("derivatives", [1, 2])
def test_a_steady_motion_of_the_models_order_is_tracked_without_lag(derivatives: int) -> None:
    """A ramp for the constant-velocity filter, a parabola for the constant-acceleration one."""
    f = KinematicFilter((1.0, 1.0), (0.01, 0.01), derivatives=derivatives)
    dt, accel = 1 / 15, 0.8 if derivatives == 2 else 0.0
    for k in range(150):
        t = k * dt
        f.predict(dt)
        f.update(np.array([0.5 * t + 0.5 * accel * t * t, -0.2 * t]))
    t = 149 * dt
    assert f.rates == pytest.approx([0.5 + accel * t, -0.2], abs=0.02)
    assert f.accelerations == pytest.approx([accel, 0.0], abs=0.05)


def test_a_constant_velocity_filter_lags_an_acceleration_the_other_one_does_not() -> None:
    lag = {}
    for derivatives in (1, 2):
        f = KinematicFilter((1.0,), (0.01,), derivatives=derivatives)
        dt = 1 / 15
        for k in range(60):
            f.predict(dt)
            f.update(np.array([0.4 * (k * dt) ** 2]))
        lag[derivatives] = 0.8 * 59 * dt - float(f.rates[0])
    assert lag[1] > 0.1 and abs(lag[2]) < 0.02
