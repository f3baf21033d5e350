"""SSD anchors of the BlazePose detector (224×224 input, 2254 anchors)."""

from __future__ import annotations

import math

import numpy as np

DETECTOR_INPUT_SIZE = 224
# The detector graph's anchor options: 5 layers, strides 8-16-32-32-32, one aspect ratio plus the
# interpolated scale, fixed anchor size, so every anchor is a unit box and only centres differ.
STRIDES = (8, 16, 32, 32, 32)
ANCHORS_PER_LAYER = 2


def ssd_anchor_centers(input_size: int = DETECTOR_INPUT_SIZE, strides: tuple[int, ...] = STRIDES) -> np.ndarray:
    """(N, 2) anchor centres (x, y) normalised to the input, in the model's output order."""
    centers: list[np.ndarray] = []
    layer = 0
    while layer < len(strides):
        stride = strides[layer]
        same = layer
        while same < len(strides) and strides[same] == stride:
            same += 1
        per_cell = ANCHORS_PER_LAYER * (same - layer)
        cells = math.ceil(input_size / stride)
        grid = (np.arange(cells) + 0.5) / cells
        ys, xs = np.meshgrid(grid, grid, indexing="ij")
        cell_centers = np.stack([xs.ravel(), ys.ravel()], axis=1)
        centers.append(np.repeat(cell_centers, per_cell, axis=0))
        layer = same
    return np.concatenate(centers).astype(np.float32)
