"""How large the synthetic gesture evaluation is (its own module: `eval gestures --help` shows
the defaults without loading the evaluation)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class SyntheticSizes:
    per_gesture: int = 300
    per_everyday_pose: int = 100  # 15 poses
    noise_levels: tuple[float, ...] = (0.0, 0.005, 0.01, 0.015, 0.02, 0.03)
    per_gesture_per_noise: int = 60
    everyday_minutes: float = 10.0
    signal_minutes: float = 10.0  # waving, beckoning, sweeping arms
    fps: float = 30.0

    @classmethod
    def scaled(cls, per_gesture: int, everyday_minutes: float) -> SyntheticSizes:
        """The default proportions around another sample count."""
        return cls(per_gesture=per_gesture, per_everyday_pose=max(1, per_gesture // 3),
                   per_gesture_per_noise=max(1, per_gesture // 5), everyday_minutes=everyday_minutes,
                   signal_minutes=everyday_minutes)
