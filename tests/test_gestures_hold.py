"""Held, not passing: a gesture counts only while the elbows and wrists keep still; arm signals
that pass through a gesture's shape at 0.5-2 Hz never complete one."""

import math

import numpy as np
import pytest
from gesture_skeletons import skeleton

from pose2drone.config import GestureConfig
from pose2drone.gestures.hold import HoldCheck, body_size_px
from pose2drone.gestures.recognizer import GestureRecognizer
from pose2drone.types import Joint, Skeleton, View

UP = skeleton(right="forearm_up", left="forearm_up")
PROFILE = GestureConfig().default
# From arms that stop moving to a hold: their smoothing, then a whole window.
SETTLE_S = PROFILE.hold_window_s + PROFILE.hold_smoothing_s


def events(frames: list[Skeleton], fps: float) -> list[tuple[int, str]]:
    r = GestureRecognizer(GestureConfig())
    return [(k, e.name) for k, sk in enumerate(frames) if (e := r.update_skeleton(sk, View.FRONT, k / fps)) is not None]


def noisy(sk: Skeleton, rng: np.random.Generator, sigma_px: float) -> Skeleton:
    return Skeleton(xy=sk.xy + rng.normal(0.0, sigma_px, sk.xy.shape), confidence=sk.confidence)


def elevated(phi: float, alpha: float = 175.0) -> dict:
    """An arm raised phi degrees from the outward horizontal (negative: below)."""
    return dict(beta=180.0 - abs(phi), alpha=alpha, elbow_up=phi >= 0, wrist_up=phi >= 0)


def goodbye_wave(t: float, hz: float) -> Skeleton:
    """Both forearms up, swaying ±25° about square: Up's shape throughout, never still."""
    sway = 25.0 * math.sin(2 * math.pi * hz * t)
    return skeleton(right=dict(beta=175.0, alpha=90.0 + sway, elbow_up=True, wrist_up=True),
                    left=dict(beta=175.0, alpha=90.0 - sway, elbow_up=True, wrist_up=True))


def side_sweep(t: float, hz: float) -> Skeleton:
    """The left forearm up, the right arm flapping from 35° below to 55° above level: Right's
    shape for most of each cycle, and at the low turnaround."""
    return skeleton(right=elevated(10.0 + 45.0 * math.sin(2 * math.pi * hz * t)), left="forearm_up")


@pytest.mark.parametrize("fps", [15.0, 30.0])
def test_a_pose_held_still_counts_through_pose_noise(fps):
    """Pose noise of 0.5% of the height (the synthetic estimator's) does not break the hold."""
    rng = np.random.default_rng(0)
    height_px = np.nanmax(UP.xy[:, 1]) - np.nanmin(UP.xy[:, 1])
    frames = [noisy(UP, rng, 0.005 * height_px) for _ in range(round(3 * fps))]
    fired = events(frames, fps)
    assert fired and all(name == "Up" for _, name in fired)
    assert fired[0][0] <= round(SETTLE_S * fps) + 3
    repeats = math.floor((3 - fired[0][0] / fps) / GestureConfig().repeat_after_s)
    assert len(fired) >= repeats  # held on: every repeat comes


@pytest.mark.parametrize("signal", [goodbye_wave, side_sweep])
@pytest.mark.parametrize("hz", [0.5, 1.0, 2.0])
def test_an_arm_signal_through_a_gestures_shape_never_completes_it(signal, hz):
    frames = [signal(k / 30, hz) for k in range(300)]
    paper = GestureRecognizer(GestureConfig(profile="paper"))
    assert any(paper.update_skeleton(sk, View.FRONT, k / 30) for k, sk in enumerate(frames))  # the shape is there
    assert events(frames, 30.0) == []


@pytest.mark.parametrize("fps", [15.0, 30.0, 60.0])
@pytest.mark.parametrize("scale", [1.0, 2.0])
def test_the_threshold_is_body_sizes_per_second(fps, scale):
    """A wrist drifting a little under max_hold_speed is held, a little over it is not, whatever
    the frame rate and however large the person is in the image."""
    size = body_size_px([tuple(p) for p in UP.xy.tolist()])

    def held_throughout(speed: float) -> bool:
        hold = HoldCheck(PROFILE.hold_window_s, PROFILE.hold_smoothing_s, PROFILE.max_hold_speed)
        results = []
        for k in range(round(2 * fps)):
            xy = UP.xy.copy()
            xy[Joint.R_WRIST, 0] -= speed * size * k / fps
            results.append(hold.update(Skeleton(xy=scale * xy, confidence=UP.confidence), k / fps))
        return all(results[round(SETTLE_S * fps):])  # once watched for a whole window

    assert held_throughout(0.8 * PROFILE.max_hold_speed)
    assert not held_throughout(1.25 * PROFILE.max_hold_speed)


def test_the_whole_person_moving_in_the_image_is_still_held():
    """The drone yawing or climbing carries the person across the image: no arm motion."""
    size = body_size_px([tuple(p) for p in UP.xy.tolist()])
    frames = [Skeleton(xy=UP.xy + (2.0 * size * k / 30, -0.5 * size * k / 30), confidence=UP.confidence) for k in range(60)]
    fired = events(frames, 30.0)
    assert len(fired) >= 2 and fired[0][0] <= round(SETTLE_S * 30) + 3  # and held on: it repeats
