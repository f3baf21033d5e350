"""The Kalman smoothers: the setpoint stream (delay, jitter) and the follow measurements (gating)."""

from __future__ import annotations

import math

import numpy as np

from pose2drone.config import SmootherConfig
from pose2drone.control.smoother import MeasurementFilter, SetpointSmoother
from pose2drone.types import Setpoint

DT = 1 / 30


def rise_time_63(smoother: SetpointSmoother, step: float = 0.5, at: float = 1.0) -> float:
    for k in range(int(4 / DT)):
        t = k * DT
        out = smoother.smooth(Setpoint(forward=step if t >= at else 0.0, t=t))
        if out.forward >= 0.63 * step:
            return t - at
    return math.inf


def jitter_ratio(smoother: SetpointSmoother, sigma: float = 0.1, n: int = 900) -> float:
    noise = np.random.default_rng(3).normal(0.0, sigma, n)
    out = np.array([smoother.smooth(Setpoint(right=0.3 + noise[k], t=k * DT)).right for k in range(n)])
    return float(np.std(out[30:]) / np.std(noise[30:]))


def test_default_smoother_adds_little_delay_and_removes_jitter() -> None:
    smoother = SetpointSmoother(SmootherConfig())
    assert 0.0 < rise_time_63(smoother) <= 0.1
    smoother.reset()
    assert jitter_ratio(smoother) < 0.6


def test_less_process_noise_means_more_smoothing_and_more_delay() -> None:
    soft, stiff = SmootherConfig(setpoint_process_noise=0.1), SmootherConfig(setpoint_process_noise=10.0)
    assert rise_time_63(SetpointSmoother(soft)) > rise_time_63(SetpointSmoother(stiff))
    assert jitter_ratio(SetpointSmoother(soft)) < jitter_ratio(SetpointSmoother(stiff))


def test_yaw_is_smoothed_in_its_own_units() -> None:
    smoother = SetpointSmoother(SmootherConfig())
    out = Setpoint()
    for k in range(90):
        out = smoother.smooth(Setpoint(yaw_rate_dps=60.0, t=k * DT))
    assert abs(out.yaw_rate_dps - 60.0) < 1.0


def test_a_non_finite_setpoint_comes_out_as_hover() -> None:
    smoother = SetpointSmoother(SmootherConfig())
    smoother.smooth(Setpoint(forward=0.5, t=0.0))
    assert smoother.smooth(Setpoint(forward=math.nan, t=DT)).is_zero


def test_measurement_filter_predicts_between_frames_and_gates_an_outlier() -> None:
    f = MeasurementFilter(SmootherConfig())
    assert f.estimate(0.0) is None
    rng = np.random.default_rng(0)
    for k in range(60):  # the head drifts right at 0.05 frame widths per second, 15 FPS
        t = k / 15
        f.update(0.05 * t, 0.0, 200.0 + rng.normal(0, 5), t)
    e = f.estimate(4.0 + 0.1)  # 0.1 s past the last frame: predicted forward
    assert abs(e.offset_x - 0.05 * 4.1) < 0.01
    assert abs(e.distance_cm - 200.0) < 5.0
    assert f.update(0.205, 0.0, 600.0, 4.1) is False  # one wild distance reading: skipped, and said so
    assert abs(f.estimate(4.1).distance_cm - 200.0) < 5.0
    assert f.update(0.21, 0.0, 201.0, 4.2) is True


def test_measurement_filter_restarts_on_a_lasting_jump() -> None:
    f = MeasurementFilter(SmootherConfig())
    for k in range(30):
        f.update(0.0, 0.0, 200.0, k / 15)
    for k in range(30, 34):
        f.update(0.3, 0.0, 200.0, k / 15)  # somebody else, or the user re-acquired elsewhere
    assert abs(f.estimate(34 / 15).offset_x - 0.3) < 0.02


def test_a_frame_without_distance_updates_the_head_only() -> None:
    f = MeasurementFilter(SmootherConfig())
    f.update(0.1, -0.05, None, 0.0)
    e = f.estimate(0.0)
    assert math.isnan(e.distance_cm) and abs(e.offset_x - 0.1) < 1e-6


def step_response(smoother: SetpointSmoother, step: float, on_s: float, off_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Forward through a step of `step` held on_s, then released for off_s: (while held, after)."""
    held = [smoother.smooth(Setpoint(forward=step, t=k * DT)).forward for k in range(int(on_s / DT))]
    start = len(held)
    after = [smoother.smooth(Setpoint(forward=0.0, t=(start + k) * DT)).forward for k in range(int(off_s / DT))]
    return np.array(held), np.array(after)


def test_a_step_is_never_overshot_and_its_release_never_reverses() -> None:
    held, after = step_response(SetpointSmoother(SmootherConfig()), 0.5, 3.0, 3.0)
    assert held.max() <= 0.51 and held[-1] > 0.49  # reached, within 2%
    assert after.min() >= 0.0 and after[-1] < 0.01


def test_an_axis_not_asked_to_move_stays_still_while_another_steps() -> None:
    smoother = SetpointSmoother(SmootherConfig())
    outs = [smoother.smooth(Setpoint(forward=0.5 if k < 60 else -0.5, right=0.2, t=k * DT)) for k in range(150)]
    assert all(o.right >= 0.0 and o.right <= 0.2 * 1.02 for o in outs)
    assert min(o.forward for o in outs) >= -0.51  # the reversal asked for, not past it
