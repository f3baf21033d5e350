"""The BlazePose person detector: letterboxed 224×224 input, SSD decoding, weighted NMS."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from pose2drone.perception.blazepose.anchors import DETECTOR_INPUT_SIZE, ssd_anchor_centers
from pose2drone.perception.blazepose.litert import TfliteModel
from pose2drone.perception.blazepose.regions import Region
from pose2drone.perception.blazepose.roi import Roi

NUM_KEYPOINTS = 4  # hip centre, full-body scale point, shoulder centre, upper-body scale point
SCORE_CLIP = 100.0
# In a second look, the hip centre of the person meant lies this close to the crop's centre.
CENTRED_FRACTION = 0.2


@dataclass(frozen=True, eq=False)
class Detection:
    """A detected person in image pixels: box (x0, y0, x1, y1), 4 keypoints (4, 2), score."""

    box: np.ndarray
    keypoints: np.ndarray
    score: float

    @property
    def hip_center(self) -> np.ndarray:
        return self.keypoints[0]

    @property
    def body_scale_point(self) -> np.ndarray:
        return self.keypoints[1]

    @property
    def shoulder_center(self) -> np.ndarray:
        return self.keypoints[2]


def _iou_one_to_many(box: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    x0 = np.maximum(box[0], boxes[:, 0])
    y0 = np.maximum(box[1], boxes[:, 1])
    x1 = np.minimum(box[2], boxes[:, 2])
    y1 = np.minimum(box[3], boxes[:, 3])
    inter = np.clip(x1 - x0, 0, None) * np.clip(y1 - y0, 0, None)
    area = (box[2] - box[0]) * (box[3] - box[1])
    areas = (boxes[:, 2] - boxes[:, 0]) * (boxes[:, 3] - boxes[:, 1])
    union = area + areas - inter
    return np.where(union > 0, inter / np.where(union > 0, union, 1), 0.0)


def weighted_nms(boxes: np.ndarray, keypoints: np.ndarray, scores: np.ndarray, iou_threshold: float,
                 max_count: int) -> list[tuple[np.ndarray, np.ndarray, float]]:
    """Cluster overlapping candidates and average each cluster's geometry by score.

    The cluster keeps its best score; averaging (rather than keeping the best box) is what the
    BlazePose graphs do and steadies the keypoints that place the ROI.
    """
    order = np.argsort(-scores)
    boxes, keypoints, scores = boxes[order], keypoints[order], scores[order]
    remaining = np.ones(len(scores), dtype=bool)
    kept = []
    for i in range(len(scores)):
        if not remaining[i]:
            continue
        cluster = remaining & (_iou_one_to_many(boxes[i], boxes) > iou_threshold)
        cluster[i] = True
        weights = scores[cluster] / scores[cluster].sum()
        kept.append((
            (boxes[cluster] * weights[:, None]).sum(axis=0),
            (keypoints[cluster] * weights[:, None, None]).sum(axis=0),
            float(scores[i]),
        ))
        remaining &= ~cluster
        if len(kept) == max_count:
            break
    return kept


class PersonDetector:
    def __init__(self, model_bytes: bytes, num_threads: int, min_score: float, nms_iou: float) -> None:
        self._model = TfliteModel(model_bytes, num_threads)
        if self._model.input_size != DETECTOR_INPUT_SIZE:
            raise ValueError(f"detector input is {self._model.input_size}, expected {DETECTOR_INPUT_SIZE}")
        self._anchors = ssd_anchor_centers()
        self._min_score = min_score
        self._nms_iou = nms_iou

    def detect(self, image_bgr: np.ndarray, max_count: int, regions: tuple[Region, ...] = ()) -> list[Detection]:
        """People in the whole frame, or in the given regions of it, merged into one list."""
        regions = regions or (Region(0, 0, image_bgr.shape[1], image_bgr.shape[0]),)
        found = [self._candidates(image_bgr, region) for region in regions]
        found = [f for f in found if f is not None]
        if not found:
            return []
        boxes, keypoints, scores = (np.concatenate(parts) for parts in zip(*found))
        clusters = weighted_nms(boxes, keypoints, scores, self._nms_iou, max_count)
        return [Detection(box, kps, score) for box, kps, score in clusters]

    def score_in(self, image_bgr: np.ndarray, roi: Roi) -> float:
        """The best score of a person whose hip centre lies near the middle of this ROI, looked at
        upright and filling the input: a second look that clutter seldom survives."""
        to_image = roi.crop_to_image(DETECTOR_INPUT_SIZE)
        crop = cv2.warpAffine(image_bgr, to_image, (DETECTOR_INPUT_SIZE, DETECTOR_INPUT_SIZE),
                              flags=cv2.INTER_AREA | cv2.WARP_INVERSE_MAP, borderMode=cv2.BORDER_CONSTANT)
        found = self._candidates(crop, Region(0, 0, DETECTOR_INPUT_SIZE, DETECTOR_INPUT_SIZE))
        if found is None:
            return 0.0
        _, keypoints, scores = found
        off_centre = np.hypot(*(keypoints[:, 0] - DETECTOR_INPUT_SIZE / 2.0).T)
        centred = off_centre < CENTRED_FRACTION * DETECTOR_INPUT_SIZE
        return float(scores[centred].max()) if centred.any() else 0.0

    def _candidates(self, image_bgr: np.ndarray, region: Region) -> tuple[np.ndarray, ...] | None:
        """Boxes, keypoints and scores above threshold in one region, in image pixels."""
        tensor, scale, pad = self._letterbox(image_bgr[region.y0:region.y1, region.x0:region.x1])
        raw_boxes, raw_scores = self._model.run(tensor)
        if raw_boxes.shape[0] != len(self._anchors):
            raise ValueError(f"detector gave {raw_boxes.shape[0]} boxes for {len(self._anchors)} anchors")
        logits = np.clip(raw_scores[:, 0], -SCORE_CLIP, SCORE_CLIP).astype(np.float64)
        scores = 1.0 / (1.0 + np.exp(-logits))
        keep = scores >= self._min_score
        if not keep.any():
            return None
        boxes, keypoints = self._decode(raw_boxes[keep], self._anchors[keep])
        offset = pad - scale * np.array([region.x0, region.y0], dtype=np.float32)
        boxes = (boxes * DETECTOR_INPUT_SIZE - np.tile(offset, 2)) / scale
        keypoints = (keypoints * DETECTOR_INPUT_SIZE - offset) / scale
        return boxes, keypoints, scores[keep]

    @staticmethod
    def _decode(raw: np.ndarray, anchors: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Offsets in input pixels relative to unit anchors -> normalised boxes and keypoints."""
        center = raw[:, 0:2] / DETECTOR_INPUT_SIZE + anchors
        half = raw[:, 2:4] / DETECTOR_INPUT_SIZE / 2.0
        boxes = np.concatenate([center - half, center + half], axis=1)
        keypoints = raw[:, 4:4 + 2 * NUM_KEYPOINTS].reshape(-1, NUM_KEYPOINTS, 2) / DETECTOR_INPUT_SIZE
        return boxes, keypoints + anchors[:, None, :]

    @staticmethod
    def _letterbox(image_bgr: np.ndarray) -> tuple[np.ndarray, float, np.ndarray]:
        """Fit the image into 224×224 keeping its aspect ratio; pixels scaled to [-1, 1]."""
        h, w = image_bgr.shape[:2]
        scale = DETECTOR_INPUT_SIZE / max(h, w)
        new_w, new_h = max(1, round(w * scale)), max(1, round(h * scale))
        resized = cv2.resize(image_bgr, (new_w, new_h), interpolation=cv2.INTER_AREA)
        pad = np.array([(DETECTOR_INPUT_SIZE - new_w) // 2, (DETECTOR_INPUT_SIZE - new_h) // 2], dtype=np.float32)
        canvas = np.zeros((DETECTOR_INPUT_SIZE, DETECTOR_INPUT_SIZE, 3), dtype=np.uint8)
        canvas[int(pad[1]):int(pad[1]) + new_h, int(pad[0]):int(pad[0]) + new_w] = resized
        rgb = cv2.cvtColor(canvas, cv2.COLOR_BGR2RGB)
        return rgb.astype(np.float32) / 127.5 - 1.0, scale, pad
