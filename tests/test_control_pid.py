"""PID: step response on a plant, anti-windup behind a clamp, output clamps, bad input."""

from __future__ import annotations

import math

from pose2drone.config import PidGains
from pose2drone.control.pid import Pid

DT = 1 / 30


def run_first_order_plant(pid: Pid, setpoint: float, seconds: float, tau: float = 0.3,
                          plant_limit: float = math.inf) -> list[float]:
    """A velocity-commanded plant: position integrates a first-order-lagged command."""
    position, velocity, positions = 0.0, 0.0, []
    for _ in range(int(seconds / DT)):
        command = pid.step(setpoint - position, DT)
        velocity += (max(-plant_limit, min(plant_limit, command)) - velocity) * DT / tau
        position += velocity * DT
        positions.append(position)
    return positions


def test_step_response_settles_on_the_setpoint_without_large_overshoot() -> None:
    # The plant integrates already (a velocity command moves a position): P and D suffice.
    pid = Pid(PidGains(kp=1.5, kd=0.1, output_limit=5.0))
    positions = run_first_order_plant(pid, 1.0, 10.0)
    assert abs(positions[-1] - 1.0) < 0.01
    assert max(positions) < 1.15
    rise_index = next(i for i, p in enumerate(positions) if p >= 0.63)
    assert rise_index * DT < 1.5


def test_integral_removes_a_constant_disturbance_that_p_alone_leaves() -> None:
    def settle(gains: PidGains) -> float:
        pid, position = Pid(gains), 0.0
        for _ in range(600):
            position += (pid.step(1.0 - position, DT) - 0.2) * DT  # a steady drift of -0.2 per second
        return position

    assert abs(1.0 - settle(PidGains(kp=1.0, output_limit=5.0))) > 0.15
    assert abs(1.0 - settle(PidGains(kp=1.0, ki=1.0, output_limit=5.0, integral_limit=1.0))) < 0.01


def test_output_is_clamped_both_ways() -> None:
    pid = Pid(PidGains(kp=10.0, ki=0.0, output_limit=0.5))
    assert pid.step(3.0, DT) == 0.5
    assert pid.step(-3.0, DT) == -0.5


def test_integral_does_not_wind_up_behind_the_clamp() -> None:
    gains = PidGains(kp=1.0, ki=2.0, output_limit=1.0, integral_limit=5.0)
    pid = Pid(gains)
    for _ in range(300):  # 10 s of a large error the output cannot follow
        assert pid.step(5.0, DT) == 1.0
    assert pid.integral < 0.5  # it stopped integrating once saturated
    # When the error reverses, the output follows within a few steps, not after unwinding.
    outputs = [pid.step(-0.5, DT) for _ in range(3)]
    assert outputs[-1] < 0.0


def test_integral_limit_bounds_the_integral_term() -> None:
    pid = Pid(PidGains(kp=0.0, ki=1.0, output_limit=10.0, integral_limit=0.3))
    for _ in range(300):
        pid.step(1.0, DT)
    assert math.isclose(pid.integral, 0.3)


def test_derivative_uses_a_given_rate_when_the_filter_knows_it() -> None:
    pid = Pid(PidGains(kp=0.0, kd=2.0, output_limit=10.0))
    assert math.isclose(pid.step(1.0, DT, error_rate=0.25), 0.5)


def test_bad_input_gives_zero_and_keeps_the_state() -> None:
    pid = Pid(PidGains(kp=1.0, ki=1.0, output_limit=10.0, integral_limit=10.0))
    pid.step(1.0, 1.0)
    before = pid.integral
    for error, dt in ((math.nan, DT), (math.inf, DT), (1.0, 0.0), (1.0, -1.0), (1.0, math.nan)):
        assert pid.step(error, dt) == 0.0
    assert pid.integral == before
