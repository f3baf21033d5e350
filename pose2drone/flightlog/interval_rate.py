"""The log video's rate control: one constant QP per keyframe interval, the next interval's
chosen from the bit rate of the last. An H.264 picture's size roughly halves for every 6 QP, so
the step is 6·log2(rate / target). A busy scene (a noisy webcam, a fast pan) overshoots for at
most one interval, then is brought back; an easy one is kept at min_qp, whose pictures are small
anyway. A dead band keeps the QP (and the encoder, reopened for each new QP) from hunting."""

from __future__ import annotations

import math
from dataclasses import dataclass

MAX_QP = 51  # H.264's largest


@dataclass
class IntervalRate:
    target_kbps: float = 600.0
    min_qp: int = 26
    qp: int = 36  # the first interval's, before any rate is known
    dead_band: float = 1.4  # a rate within target ÷/× this keeps the QP

    def __post_init__(self) -> None:
        self._bytes = 0

    def add(self, size: int) -> None:
        """An access unit of this interval, of size bytes."""
        self._bytes += size

    def interval_ended(self, seconds: float) -> None:
        """The span since the last choice lasted this long: choose the next interval's QP."""
        ratio = self._bytes * 8 / 1000 / max(seconds, 1e-3) / self.target_kbps
        self._bytes = 0
        if ratio > 0 and not 1 / self.dead_band <= ratio <= self.dead_band:
            self.qp = min(MAX_QP, max(self.min_qp, self.qp + round(6.0 * math.log2(ratio))))
