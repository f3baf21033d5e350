"""A PID controller with output clamps and anti-windup, stepped with an explicit dt."""

from __future__ import annotations

import math

from pose2drone.config import PidGains


def clamp(value: float, limit: float) -> float:
    return max(-limit, min(limit, value))


class Pid:
    def __init__(self, gains: PidGains) -> None:
        self.gains = gains
        self.reset()

    def reset(self) -> None:
        self.integral = 0.0  # the integral term itself (ki already applied), so limits read in output units
        self._last_error: float | None = None

    def step(self, error: float, dt: float, error_rate: float | None = None) -> float:
        """The clamped output for this error; a non-finite error or dt gives 0 and keeps the state.
        error_rate: the error's rate where a filter knows it better than a difference of errors."""
        if not (math.isfinite(error) and math.isfinite(dt)) or dt <= 0:
            return 0.0
        g = self.gains
        if error_rate is not None and math.isfinite(error_rate):
            derivative = error_rate
        else:
            derivative = 0.0 if self._last_error is None else (error - self._last_error) / dt
        self._last_error = error
        unclamped = g.kp * error + self.integral + g.kd * derivative
        # Conditional integration: stop integrating while the output is saturated in the error's
        # direction, so the integral cannot wind up behind a clamp.
        saturated = abs(unclamped) >= g.output_limit and unclamped * error > 0
        if not saturated:
            self.integral = clamp(self.integral + g.ki * error * dt, g.integral_limit)
        return clamp(g.kp * error + self.integral + g.kd * derivative, g.output_limit)
