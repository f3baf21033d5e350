"""Multi-person BlazePose with tracking: the detector only looks for newcomers, tracks follow landmarks."""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pose2drone.config import PoseConfig
from pose2drone.perception.blazepose.coco18 import to_skeleton
from pose2drone.perception.blazepose.detector import Detection, PersonDetector
from pose2drone.perception.blazepose.landmarks import LandmarkModel, Landmarks
from pose2drone.perception.blazepose.regions import Region, detection_tiles
from pose2drone.perception.blazepose.roi import Roi
from pose2drone.perception.models import POSE_DETECTOR, POSE_LANDMARKS, load_model_bytes
from pose2drone.types import Frame, Skeleton

log = logging.getLogger(__name__)

# BlazePose landmark indices of the torso corners (shoulders, hips).
_SHOULDERS = (11, 12)
_HIPS = (23, 24)
# The smallest frame side worth looking at; below it nothing is estimated.
MIN_FRAME_SIDE = 32


@dataclass
class _Track:
    track_id: int
    roi: Roi
    landmarks: Landmarks


@dataclass(frozen=True)
class PoseStats:
    frames: int
    detector_runs: int
    landmark_runs: int
    tracks_started: int
    tracks_lost: int
    frames_rejected: int
    detector_seconds: float
    landmark_seconds: float


def _torso_anchor(hip_center: np.ndarray, shoulder_center: np.ndarray) -> tuple[np.ndarray, float]:
    """Torso midpoint and length: what tells two people apart when their ROIs overlap."""
    return (hip_center + shoulder_center) / 2.0, float(np.hypot(*(shoulder_center - hip_center)))


def _landmark_torso(landmarks: Landmarks) -> tuple[np.ndarray, np.ndarray]:
    xy = landmarks.xy
    return xy[list(_HIPS)].mean(axis=0), xy[list(_SHOULDERS)].mean(axis=0)


def _same_person(hip_a: np.ndarray, shoulder_a: np.ndarray, hip_b: np.ndarray, shoulder_b: np.ndarray,
                 tolerance: float) -> bool:
    """Same torso: shoulder and hip centres both closer than `tolerance` torso lengths."""
    _, length_a = _torso_anchor(hip_a, shoulder_a)
    _, length_b = _torso_anchor(hip_b, shoulder_b)
    scale = max(min(length_a, length_b), 1.0)
    return bool(np.hypot(*(hip_a - hip_b)) < tolerance * scale
                and np.hypot(*(shoulder_a - shoulder_b)) < tolerance * scale)


class PoseEstimator:
    """`estimate(frame) -> list[Skeleton]`, one per person, each with a stable track id."""

    def __init__(self, config: PoseConfig, models_dir: Path | None = None) -> None:
        self._config = config
        self._detector = PersonDetector(
            load_model_bytes(POSE_DETECTOR, models_dir), config.num_threads,
            config.detection_min_score, config.nms_iou,
        )
        self._landmarks = LandmarkModel(load_model_bytes(POSE_LANDMARKS, models_dir), config.num_threads)
        self._tracks: list[_Track] = []
        self._next_id = 0
        self._frames_since_detection = 0
        self._sweep_step = 0
        self._new_scene = True
        self._stats = dict(frames=0, detector_runs=0, landmark_runs=0, tracks_started=0, tracks_lost=0,
                           frames_rejected=0, detector_seconds=0.0, landmark_seconds=0.0)

    @property
    def stats(self) -> PoseStats:
        return PoseStats(**self._stats)

    def reset(self) -> None:
        """Forget all tracks: the next frame is a new scene (e.g. the next photo of a folder)."""
        self._tracks = []
        self._frames_since_detection = 0
        self._new_scene = True

    def estimate(self, frame: Frame) -> list[Skeleton]:
        image = frame.image
        self._stats["frames"] += 1
        if not self._usable(image):
            self._stats["frames_rejected"] += 1
            log.warning("frame %d rejected: shape %s", frame.index, getattr(image, "shape", None))
            return []
        lost = self._follow_tracks(image)
        self._frames_since_detection += 1
        room = self._config.max_people - len(self._tracks)
        due = lost or not self._tracks or self._frames_since_detection >= self._config.detect_every
        if due and room > 0:
            self._find_newcomers(image, room)
        return [to_skeleton(t.landmarks, image.shape, self._config.joint_min_visibility, t.track_id)
                for t in self._tracks]

    @staticmethod
    def _usable(image: object) -> bool:
        return (isinstance(image, np.ndarray) and image.dtype == np.uint8 and image.ndim == 3
                and image.shape[2] == 3 and min(image.shape[:2]) >= MIN_FRAME_SIDE)

    def _predict(self, image: np.ndarray, roi: Roi, others: tuple[np.ndarray, ...] = (),
                 own: np.ndarray | None = None) -> Landmarks | None:
        if not roi.usable:
            return None
        self._stats["landmark_runs"] += 1
        start = time.perf_counter()
        landmarks = self._landmarks.predict(image, roi, others, own)
        self._stats["landmark_seconds"] += time.perf_counter() - start
        if landmarks.pose_score < self._config.presence_min or not np.isfinite(landmarks.xy).all():
            return None
        return landmarks

    def _follow_tracks(self, image: np.ndarray) -> bool:
        """Re-run landmarks in each track's ROI; drop tracks that lost their person or merged."""
        kept: list[_Track] = []
        outlines = [t.landmarks.core_outline() for t in self._tracks]
        for k, track in enumerate(self._tracks):
            others = tuple(outlines[:k] + outlines[k + 1:])
            landmarks = self._predict(image, track.roi, others, outlines[k])
            if landmarks is None:
                continue
            if any(self._same_landmarks(landmarks, other.landmarks) for other in kept):
                continue  # two tracks slid onto one person: the older one stays
            track.landmarks = landmarks
            track.roi = landmarks.next_roi(self._config.roi_scale)
            kept.append(track)
        lost = len(self._tracks) - len(kept)
        self._stats["tracks_lost"] += lost
        self._tracks = kept
        return lost > 0

    def _search_regions(self, image: np.ndarray) -> tuple[Region, ...]:
        """Every tile and the whole frame on a new scene; while tracking, one region per search,
        the whole frame and the next tile in turn, so that no frame pays for two detector runs."""
        height, width = image.shape[:2]
        tiles = detection_tiles(width, height, self._config.detection_tile_fraction,
                                self._config.detection_tile_overlap)
        whole = Region(0, 0, width, height)
        if self._new_scene or not tiles:
            self._new_scene = False
            return (whole, *tiles)
        self._sweep_step = (self._sweep_step + 1) % (2 * len(tiles))
        return (tiles[self._sweep_step // 2],) if self._sweep_step % 2 else (whole,)

    def _find_newcomers(self, image: np.ndarray, room: int) -> None:
        self._stats["detector_runs"] += 1
        self._frames_since_detection = 0
        start = time.perf_counter()
        detections = self._detector.detect(image, self._config.max_people, self._search_regions(image))
        self._stats["detector_seconds"] += time.perf_counter() - start
        for detection in detections:
            if room == 0:
                break
            if self._is_tracked(detection):
                continue
            known = tuple(t.landmarks.core_outline() for t in self._tracks)
            landmarks = self._predict(image, self._roi_from_detection(detection), known)
            if landmarks is None:
                continue
            # A second pass from the landmarks' own ROI, as the next frame of a track would get:
            # the detector's ROI is coarse, and a new person's first skeleton should not be.
            refined = self._predict(image, landmarks.next_roi(self._config.roi_scale), known)
            if refined is None or not self._same_landmarks(refined, landmarks):
                continue  # it slid onto a neighbour or vanished: no stable person there
            if not self._confirmed(image, refined) or any(
                    self._same_landmarks(refined, t.landmarks) for t in self._tracks):
                continue
            landmarks = refined
            self._tracks.append(_Track(self._next_id, landmarks.next_roi(self._config.roi_scale), landmarks))
            self._next_id += 1
            self._stats["tracks_started"] += 1
            room -= 1

    def _confirmed(self, image: np.ndarray, landmarks: Landmarks) -> bool:
        if landmarks.pose_score < self._config.newcomer_min_presence:
            return False
        start = time.perf_counter()
        score = self._detector.score_in(image, landmarks.next_roi(self._config.roi_scale))
        self._stats["detector_seconds"] += time.perf_counter() - start
        return score >= self._config.newcomer_min_second_look

    def _roi_from_detection(self, detection: Detection) -> Roi:
        return Roi.from_alignment(detection.hip_center, detection.body_scale_point, self._config.roi_scale)

    def _is_tracked(self, detection: Detection) -> bool:
        """The detection's torso keypoints match a track's, or its head box sits on a track's face."""
        box_center = (detection.box[:2] + detection.box[2:]) / 2.0
        box_width = float(detection.box[2] - detection.box[0])
        return any(
            _same_person(detection.hip_center, detection.shoulder_center, *_landmark_torso(t.landmarks),
                         self._config.same_person_tolerance)
            or np.hypot(*(t.landmarks.face_center() - box_center)) < 0.5 * box_width
            for t in self._tracks
        )

    def _same_landmarks(self, a: Landmarks, b: Landmarks) -> bool:
        return _same_person(*_landmark_torso(a), *_landmark_torso(b), self._config.same_person_tolerance)
