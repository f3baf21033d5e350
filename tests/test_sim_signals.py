"""Waving, beckoning and sweeping arms: the signals move the wrists, at 0.5-2 Hz, in the stream
of negatives the evaluation counts events over."""

import numpy as np
import pytest

from pose2drone.eval.gestures.synthetic import everyday_stream, signal_stream
from pose2drone.geometry.body import sample_body
from pose2drone.sim.kinematics import body_joints
from pose2drone.sim.signals import SIGNALS
from pose2drone.types import Joint

WRISTS = [Joint.R_WRIST, Joint.L_WRIST]
FPS = 30.0


@pytest.mark.parametrize("name", list(SIGNALS))
def test_each_signal_swings_a_wrist_once_a_cycle(name):
    rng = np.random.default_rng(4)
    phases = np.arange(64) / 64
    for _ in range(10):
        body = sample_body(rng)
        animation = SIGNALS[name](rng, body)
        wrists = np.array([body_joints(body, animation(p))[WRISTS] for p in phases]) / body.height_m  # (64, 2, 3)
        travel = np.ptp(wrists, axis=0).max(axis=1)  # per wrist, its widest swing
        moving = travel > 0.05
        assert moving.any()
        for k in np.flatnonzero(moving):
            spectrum = np.abs(np.fft.rfft(wrists[:, k] - wrists[:, k].mean(axis=0), axis=0)).sum(axis=1)
            assert np.argmax(spectrum) == 1  # the fundamental: one swing per cycle, not a jitter


def _wrist_spectrum(stream) -> tuple[np.ndarray, np.ndarray]:
    """Power per frequency of both wrists' image positions relative to the neck, in torso lengths."""
    xy = np.array([skeleton.xy for _, skeleton in stream])
    hips = np.nanmean(xy[:, [Joint.R_HIP, Joint.L_HIP]], axis=1)
    torso = np.nanmedian(np.linalg.norm(xy[:, Joint.NECK] - hips, axis=1))
    tracks = ((xy[:, WRISTS] - xy[:, [Joint.NECK]]) / torso).reshape(len(xy), -1)
    power = 0.0
    for track in tracks.T:
        seen = np.isfinite(track)
        track = np.interp(np.arange(len(track)), np.flatnonzero(seen), track[seen])
        power = power + np.abs(np.fft.rfft(track - track.mean())) ** 2 / len(track) ** 2
    return np.fft.rfftfreq(len(xy), 1 / FPS), power


def test_the_signal_stream_waves_the_wrists_at_half_to_two_hertz():
    hz, signals = _wrist_spectrum(signal_stream(60.0, FPS, np.random.default_rng(0)))
    _, everyday = _wrist_spectrum(everyday_stream(60.0, FPS, np.random.default_rng(0)))
    band, faster = (hz >= 0.5) & (hz <= 2.0), hz > 0.4
    # Of the motion quicker than a turn or a change of signal, most is in 0.5-2 Hz (the rest the
    # harmonics of a sweep), and there is much more of it than in everyday motion.
    assert signals[band].sum() > 0.75 * signals[faster].sum()
    assert signals[band].sum() > 2.5 * everyday[band].sum()


def test_the_signal_stream_is_timed_at_the_frame_rate():
    times = [t for t, _ in signal_stream(2.0, FPS, np.random.default_rng(5))]
    assert len(times) == 60 and np.allclose(np.diff(times), 1 / FPS)
