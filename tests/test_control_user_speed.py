"""The forward loop's feed-forward of the user's own walking speed: a walker receding at constant
speed is followed with a bounded lag, our own flying is not mistaken for the user walking, and a
noisy standing user gives no feed-forward."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from pose2drone.config import Config, FeedForwardConfig
from pose2drone.flightlog.replay import LoggedVehicle
from pose2drone.runtime.command_runner import CommandRunner
from pose2drone.runtime.loop import Loop
from pose2drone.control.modes import Mode
from pose2drone.control.user_speed import OwnOdometry, UserSpeedEstimator
from pose2drone.types import Observation, Telemetry

DT = 1 / 30  # control rate
FRAME_DT = 1 / 15  # perception rate
LATENCY_S = 0.1  # capture to result
TAU_S = 0.25  # the toy vehicle's velocity lag (the estimator's default assumes the same)
FLYING = Telemetry(battery_pct=100.0, height_m=1.5, armed=True, in_air=True, link_alive=True)


def follow_walker(config: Config, speed_mps: float, walk_s: float, noise_cm: float = 3.0) -> np.ndarray:
    """A drone on a line behind a user who walks away at speed_mps from t = 1 s; perception late
    and noisy. The true distance at each control step."""
    rng = np.random.default_rng(5)
    vehicle = LoggedVehicle()
    loop = Loop(config, vehicle, CommandRunner(vehicle), Mode.FOLLOW)  # decide() only: the runner is never asked
    drone_m, velocity, user_m = 0.0, 0.0, 2.0
    pending: list[tuple[float, Observation]] = []
    newest: Observation | None = None
    next_frame, distances = 0.0, []
    for k in range(int((1.0 + walk_s) / DT)):
        t = k * DT
        if t >= 1.0:
            user_m += speed_mps * DT
        if t + 1e-9 >= next_frame:
            measured = 100.0 * (user_m - drone_m) + noise_cm * float(rng.normal())
            pending.append((t + LATENCY_S, Observation(t, 0.0, 0.0, measured)))
            next_frame += FRAME_DT
        while pending and pending[0][0] <= t + 1e-9:
            newest = pending.pop(0)[1]
        forward = loop.decide(t, newest, [], FLYING).setpoint.forward
        velocity += (forward - velocity) * (1.0 - math.exp(-DT / TAU_S))
        drone_m += velocity * DT
        distances.append(100.0 * (user_m - drone_m))
    return np.array(distances)


def with_gain(gain: float) -> Config:
    c = Config()
    return dataclasses.replace(c, follow=dataclasses.replace(
        c.follow, feed_forward=dataclasses.replace(c.follow.feed_forward, gain=gain)))


def test_a_walker_receding_at_constant_speed_is_followed_with_a_bounded_lag() -> None:
    fed = follow_walker(Config(), 0.5, 8.0)
    plain = follow_walker(with_gain(0.0), 0.5, 8.0)
    target = Config().follow.target_distance_cm
    settled = slice(int(5.0 / DT), None)  # 4 s into the walk
    assert np.max(np.abs(fed[settled] - target)) < 10.0
    # Without the feed-forward the same loop trails further behind the walker.
    assert np.max(np.abs(plain - target)) > np.max(np.abs(fed - target)) + 5.0


def test_the_estimated_speed_is_the_users_not_ours() -> None:
    """We fly towards a standing user: the distance shrinks, but the user does not walk."""
    estimator = UserSpeedEstimator(FeedForwardConfig())
    late = round(LATENCY_S / DT)
    velocity, flown = 0.0, [0.0]  # flown[k]: how far the toy vehicle had come at step k
    for k in range(int(4.0 / DT)):
        estimator.note_own_forward(0.4, k * DT)
        velocity += (0.4 - velocity) * (1.0 - math.exp(-DT / TAU_S))
        flown.append(flown[-1] + velocity * DT)
        if k % 2 == 0 and k >= late:  # the frame captured LATENCY_S ago arrives now
            estimator.observe(100.0 * (3.0 - flown[k - late]), (k - late) * DT)
    assert estimator.feed_forward_mps(4.0) == pytest.approx(0.0, abs=0.05)


def test_a_noisy_standing_user_gives_no_drift() -> None:
    """Per-frame noise makes the estimated speed jitter; it must not carry the drone away."""
    distances = follow_walker(Config(), 0.0, 30.0, noise_cm=3.0)
    settled = distances[int(2.0 / DT):]
    assert np.max(np.abs(settled - 200.0)) < 10.0
    assert abs(float(np.mean(settled[-int(10.0 / DT):])) - 200.0) < 3.0


def test_a_gap_in_the_readings_restarts_the_estimate() -> None:
    estimator = UserSpeedEstimator(FeedForwardConfig())
    for k in range(90):
        estimator.note_own_forward(0.0, k * DT)
        if k % 2 == 0:
            estimator.observe(200.0 + 50.0 * k * DT, k * DT)  # walking away at 0.5 m/s
    assert estimator.feed_forward_mps(3.0) > 0.3
    estimator.note_own_forward(0.0, 5.0)
    estimator.observe(300.0, 5.0)  # seen again after 2 s: nothing known about their speed yet
    assert estimator.feed_forward_mps(5.0) == 0.0


def test_odometry_follows_the_vehicles_velocity_lag() -> None:
    odometry = OwnOdometry(TAU_S, memory_s=10.0)
    for k in range(int(3.0 / DT) + 1):
        odometry.note(0.4, k * DT)
    # From rest towards 0.4 m/s through a first-order lag: 0.4·(t − τ(1 − e^(−t/τ))).
    assert odometry.at(2.0) == pytest.approx(0.4 * (2.0 - TAU_S * (1.0 - math.exp(-2.0 / TAU_S))), abs=0.01)
    assert odometry.at(-1.0) is None
