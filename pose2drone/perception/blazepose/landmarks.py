"""The BlazePose full landmark model on a rotated 256×256 crop, projected back to the image."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from pose2drone.perception.blazepose.graph import prune_to_outputs
from pose2drone.perception.blazepose.litert import TfliteModel
from pose2drone.perception.blazepose.roi import Roi

NUM_LANDMARKS = 39  # 33 body points + 6 auxiliary (two of them place the next frame's ROI)
VALUES_PER_LANDMARK = 5  # x, y, z, visibility logit, presence logit
AUX_HIP_CENTER = 33
AUX_SCALE_POINT = 34
FACE_POINTS = 11  # 0 nose ... 10 mouth
CORE_POINTS = (0, 2, 5, 7, 8, 11, 12, 23, 24)  # nose, eyes, ears, shoulders, hips
# Output positions in the model: 0 landmarks (1×195), 1 pose flag (1×1, already a probability).
LANDMARK_OUTPUTS = (0, 1)


@dataclass(frozen=True, eq=False)
class Landmarks:
    xy: np.ndarray  # (39, 2) image pixels
    depth: np.ndarray  # (39,) image pixels on x's scale, from the hips' midpoint, smaller nearer the camera
    visibility: np.ndarray  # (39,) 0..1: in view and not occluded
    presence: np.ndarray  # (39,) 0..1: inside the frame
    pose_score: float  # 0..1: a person is in the crop at all

    def core_outline(self) -> np.ndarray:
        """Convex hull of head and torso, image pixels: what is surely this person. Arms are left
        out, since an arm around a neighbour would hide the neighbour too."""
        return cv2.convexHull(self.xy[list(CORE_POINTS)].astype(np.float32)).reshape(-1, 2)

    def face_center(self) -> np.ndarray:
        return self.xy[:FACE_POINTS].mean(axis=0)

    def next_roi(self, enlarge: float) -> Roi:
        """The ROI for the next frame from the auxiliary alignment points, as the tracker needs."""
        return Roi.from_alignment(self.xy[AUX_HIP_CENTER], self.xy[AUX_SCALE_POINT], enlarge)


def _sigmoid(x: np.ndarray) -> np.ndarray:
    return 1.0 / (1.0 + np.exp(-np.clip(x, -80.0, 80.0)))


class LandmarkModel:
    def __init__(self, model_bytes: bytes, num_threads: int) -> None:
        self._model = TfliteModel(prune_to_outputs(model_bytes, LANDMARK_OUTPUTS), num_threads)
        self.crop_size = self._model.input_size

    def crop(self, image_bgr: np.ndarray, roi: Roi) -> tuple[np.ndarray, np.ndarray]:
        """The model's input (RGB in [0, 1]) and the crop-to-image matrix used to make it."""
        to_image = roi.crop_to_image(self.crop_size)
        crop = cv2.warpAffine(
            image_bgr, to_image, (self.crop_size, self.crop_size),
            flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP, borderMode=cv2.BORDER_CONSTANT, borderValue=0,
        )
        rgb = cv2.cvtColor(crop, cv2.COLOR_BGR2RGB)
        return rgb.astype(np.float32) * (1.0 / 255.0), to_image

    def predict(self, image_bgr: np.ndarray, roi: Roi, others: tuple[np.ndarray, ...] = (),
                own: np.ndarray | None = None) -> Landmarks:
        """Landmarks of the person in `roi`. The `others` polygons (image pixels: people already
        known) are blacked out of the crop, except where they overlap `own` (this person's last
        outline), so a crop holding two people cannot lock onto the wrong one."""
        tensor, to_image = self.crop(image_bgr, roi)
        if others:
            self._black_out(tensor, cv2.invertAffineTransform(to_image), others, own)
        raw, flag = self._model.run(tensor)
        values = raw.reshape(NUM_LANDMARKS, VALUES_PER_LANDMARK)
        xy = values[:, :2].astype(np.float64) @ to_image[:, :2].T + to_image[:, 2]
        # z is in crop pixels like x: the crop-to-image matrix (a rotation and a scale) scales it.
        crop_to_image_scale = float(np.sqrt(abs(np.linalg.det(to_image[:, :2]))))
        return Landmarks(
            xy=xy,
            depth=values[:, 2].astype(np.float64) * crop_to_image_scale,
            visibility=_sigmoid(values[:, 3]),
            presence=_sigmoid(values[:, 4]),
            pose_score=float(flag.reshape(-1)[0]),
        )

    def _black_out(self, tensor: np.ndarray, to_crop: np.ndarray, others: tuple[np.ndarray, ...],
                   own: np.ndarray | None) -> None:
        def in_crop(polygon: np.ndarray) -> np.ndarray:
            return np.round(polygon @ to_crop[:, :2].T + to_crop[:, 2]).astype(np.int32)

        mask = np.zeros(tensor.shape[:2], dtype=np.uint8)
        cv2.fillPoly(mask, [in_crop(p) for p in others], 1)
        if own is not None:
            cv2.fillPoly(mask, [in_crop(own)], 0)
        tensor[mask.astype(bool)] = 0.0
