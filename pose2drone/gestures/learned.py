"""A learned gesture classifier's forward pass in numpy: a small MLP over keypoints.py's features
with an explicit reject output (the last label, no gesture) and a threshold under which any
gesture is rejected too. Trained in torch by pose2drone/eval/gestures/learning.py."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from pose2drone.gestures.keypoints import FEATURES
from pose2drone.gestures.table import NO_GESTURE
from pose2drone.perception.distance.network import NumpyNet, weight_shapes

WIDTH, LAYERS = 64, 2


def _width(weights: Mapping[str, np.ndarray]) -> int:
    """From the first layer's weight (NumpyNet checks every other against it)."""
    first = weights.get("first.weight")
    return WIDTH if first is None else int(np.shape(first)[0])


@dataclass(frozen=True, eq=False)
class LearnedModel:
    """labels: the gestures, then NO_GESTURE (the reject output); weights as NumpyNet names them;
    inputs: the feature row's width (keypoints.py: FEATURES, or with the depth block after it); the
    hidden layers' width is the first weight's (a user's taught gesture is WIDTH wide, the profile wider)."""

    labels: tuple[str, ...]
    weights: Mapping[str, np.ndarray]
    threshold: float
    inputs: int = FEATURES

    def __post_init__(self) -> None:
        if not self.labels or self.labels[-1] != NO_GESTURE:
            raise ValueError(f"the last label must be {NO_GESTURE!r}")
        object.__setattr__(self, "_net", NumpyNet(self.weights, self.inputs, len(self.labels), _width(self.weights), LAYERS))

    @staticmethod
    def shapes(outputs: int) -> dict[str, tuple[int, ...]]:
        return weight_shapes(FEATURES, outputs, WIDTH, LAYERS)

    def probabilities(self, rows: np.ndarray) -> np.ndarray:
        logits = self._net(np.atleast_2d(rows))  # type: ignore[attr-defined]
        logits -= logits.max(axis=1, keepdims=True)
        p = np.exp(logits)
        return p / p.sum(axis=1, keepdims=True)

    def classify_rows(self, rows: np.ndarray) -> list[str | None]:
        """Each row's gesture, None where the reject output wins or no gesture reaches the threshold."""
        p = self.probabilities(rows)
        best = p[:, :-1].argmax(axis=1)
        sure = p[np.arange(len(p)), best] >= self.threshold
        return [self.labels[b] if ok else None for b, ok in zip(best.tolist(), sure.tolist())]

    def to_arrays(self) -> dict[str, np.ndarray]:
        """For np.savez: float16 weights are plenty for a net this small."""
        return {**{k: np.asarray(v, dtype=np.float16) for k, v in self.weights.items()},
                "labels": np.array(self.labels), "threshold": np.array(self.threshold)}

    @classmethod
    def from_arrays(cls, arrays: Mapping[str, np.ndarray]) -> LearnedModel:
        weights = {k: np.asarray(v, dtype=np.float32) for k, v in arrays.items() if k not in ("labels", "threshold")}
        return cls(tuple(str(x) for x in np.asarray(arrays["labels"]).tolist()), weights, float(arrays["threshold"]),
                   int(np.shape(arrays["first.weight"])[1]))
