"""Training the `learned` gesture profile: the table's built-in gestures on the synthetic
multi-view person (the rotating protocol, front and back, clean side views, and the foreshortened
views from above and below with the arms turned toward the camera), each joint's depth beside
its image point; everyday poses, everyday motion and the held moments of arm signals (waving,
beckoning, sweeping), at the standard views and from above and below, as the reject class. Its
seeds lie far from the evaluation's (0-4).

    python -m pose2drone.eval.gestures.profile_training pose2drone/gestures/learned_profile.npz
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pose2drone.config import Config, GestureProfile
from pose2drone.eval.gestures.learning import TrainSpec, train_model
from pose2drone.eval.gestures.synthetic import (FORESHORTENED_VIEWS, SyntheticProtocol, everyday_samples,
                                                everyday_stream, foreshortened, gesture_samples, signal_stream)
from pose2drone.gestures.hold import HoldCheck
from pose2drone.gestures.keypoints import with_depth
from pose2drone.gestures.learned import LearnedModel
from pose2drone.gestures.table import NO_GESTURE, GestureTable
from pose2drone.perception.view import ViewEstimator
from pose2drone.types import Skeleton

TRAINING_SEED = 1000
ELEVATED = SyntheticProtocol(views=FORESHORTENED_VIEWS)


@dataclass(frozen=True)
class ProfileSizes:
    per_gesture: int = 2000  # at the standard views, and as many foreshortened
    per_everyday_pose: int = 600
    per_elevated_everyday_pose: int = 300
    everyday_minutes: float = 60.0
    signal_minutes: float = 30.0
    elevated_minutes: float = 20.0  # of everyday motion, and of arm signals, from above and below
    # The hold check reads seconds, so a stream sampled at half the camera's rate holds the same poses.
    fps: float = 15.0


def held_moments(stream: Iterable[tuple[float, Skeleton]], profile: GestureProfile) -> Iterator[tuple[str, Skeleton]]:
    """The frames of a stream the hold check lets through, labelled no gesture: a waving arm passes
    through a gesture's shape on its way (the hold check's to reject), but where it pauses, held,
    only the classifier can."""
    hold = HoldCheck(profile.hold_window_s, profile.hold_smoothing_s, profile.max_hold_speed)
    return ((NO_GESTURE, s) for t, s in stream if hold.update(s, t))


def training_rows(config: Config, table: GestureTable, rng: np.random.Generator,
                  sizes: ProfileSizes) -> tuple[np.ndarray, np.ndarray, tuple[str, ...]]:
    labels = (*table.names, NO_GESTURE)
    index = {name: i for i, name in enumerate(labels)}
    views = ViewEstimator(config.view)
    samples = [*gesture_samples(table, sizes.per_gesture, rng),
               *gesture_samples(table, sizes.per_gesture, rng, foreshortened()),
               *everyday_samples(sizes.per_everyday_pose, rng),
               *everyday_samples(sizes.per_elevated_everyday_pose, rng, ELEVATED)]
    for protocol, minutes in ((SyntheticProtocol(), sizes.everyday_minutes), (ELEVATED, sizes.elevated_minutes)):
        samples += [(NO_GESTURE, s) for _, s in everyday_stream(minutes * 60.0, sizes.fps, rng, protocol)]
    for protocol, minutes in ((SyntheticProtocol(), sizes.signal_minutes), (ELEVATED, sizes.elevated_minutes)):
        samples += held_moments(signal_stream(minutes * 60.0, sizes.fps, rng, protocol), config.gestures.default)
    rows, targets = [], []
    for label, skeleton in samples:
        row = with_depth(skeleton, views.estimate(skeleton), config.gestures.joint_min_confidence)
        if row is not None:
            rows.append(row)
            targets.append(index[label])
    return np.array(rows, dtype=np.float32), np.array(targets, dtype=np.int64), labels


def train_learned_profile(config: Config, seed: int = TRAINING_SEED, sizes: ProfileSizes = ProfileSizes(),
                          spec: TrainSpec = TrainSpec(epochs=60, width=128, depth_dropout=0.3)) -> LearnedModel:
    table = GestureTable.load()  # the built-in vocabulary only
    rows, targets, labels = training_rows(config, table, np.random.default_rng(seed), sizes)
    return train_model(rows, targets, labels, spec)


def main() -> None:
    parser = argparse.ArgumentParser(description="train the learned gesture profile")
    parser.add_argument("out", type=Path)
    args = parser.parse_args()
    start = time.perf_counter()
    model = train_learned_profile(Config())
    np.savez_compressed(args.out, **model.to_arrays())
    print(f"wrote {args.out} (threshold {model.threshold:.3f}) in {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
