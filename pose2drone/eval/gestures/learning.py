"""Training a learned gesture classifier (pose2drone/gestures/learned.py runs it in numpy): a
small MLP with dropout over keypoint features, plain cross-entropy (every reject row counts as
much as a gesture's: false events are the costlier mistake), and the threshold that keeps the negatives' false readings under a target rate. torch is
imported here only, so only training needs it. Rows with keypoints.py's depth block lose it in a
share of each batch, so the model reads skeletons without depth (OpenPose's) as well."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pose2drone.gestures.keypoints import FEATURES
from pose2drone.gestures.learned import LAYERS, WIDTH, LearnedModel


@dataclass(frozen=True)
class TrainSpec:
    epochs: int = 40
    batch_size: int = 256
    learning_rate: float = 3e-3
    dropout: float = 0.1
    seed: int = 0
    width: int = WIDTH
    # The share of each batch's rows whose depth block (any columns past FEATURES) is zeroed.
    depth_dropout: float = 0.0
    # The share of reject rows (no gesture) a gesture may be read in, at N = 1: the N-frame
    # stability and the hold check make an event of far fewer.
    false_rate: float = 0.0005
    # The threshold stays in this range: over half sure, and never so strict that a held pose flickers.
    threshold_range: tuple[float, float] = (0.5, 0.95)


def choose_threshold(model: LearnedModel, negatives: np.ndarray, spec: TrainSpec) -> float:
    """The lowest threshold at which at most false_rate of the negative rows read as a gesture."""
    lo, hi = spec.threshold_range
    if not len(negatives):
        return lo
    best = model.probabilities(negatives)[:, :-1].max(axis=1)
    wanted = float(np.quantile(best, 1.0 - spec.false_rate))
    return float(min(hi, max(lo, np.nextafter(wanted, 1.0))))


def train_model(rows: np.ndarray, targets: np.ndarray, labels: tuple[str, ...], spec: TrainSpec = TrainSpec()) -> LearnedModel:
    """rows: (n, FEATURES), or (n, FEATURES + DEPTH_FEATURES) with the depth block; targets: an
    index into labels per row, the last label the reject class. The threshold is chosen on the
    reject rows."""
    import torch

    from pose2drone.eval.distance.network import DistanceNet, numpy_weights

    # A net this small gains nothing from threads; on a busy CPU they cost it ten times over.
    torch.set_num_threads(1)
    torch.manual_seed(spec.seed)
    rng = np.random.default_rng(spec.seed)
    net = DistanceNet(rows.shape[1], len(labels), spec.width, LAYERS, spec.dropout)
    x, y = torch.from_numpy(rows.astype(np.float32)), torch.from_numpy(targets.astype(np.int64))
    optimiser = torch.optim.Adam(net.parameters(), lr=spec.learning_rate)
    schedule = torch.optim.lr_scheduler.CosineAnnealingLR(optimiser, spec.epochs)
    net.train()
    for _ in range(spec.epochs):
        order = torch.from_numpy(rng.permutation(len(rows)))
        for start in range(0, len(rows), spec.batch_size):
            batch = order[start:start + spec.batch_size]
            inputs = x[batch]  # a copy (indexed by a tensor)
            if spec.depth_dropout:  # drawn only then: a taught gesture's training stays as it was
                inputs[torch.from_numpy(rng.random(len(batch)) < spec.depth_dropout), FEATURES:] = 0.0
            loss = torch.nn.functional.cross_entropy(net(inputs), y[batch])
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
        schedule.step()
    net.eval()
    model = LearnedModel(labels, numpy_weights(net), spec.threshold_range[0], rows.shape[1])
    threshold = choose_threshold(model, rows[targets == len(labels) - 1], spec)
    return LearnedModel(labels, model.weights, threshold, rows.shape[1])
