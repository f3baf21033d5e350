"""Identity cost: one registered user tracked at 30 FPS on 960×720 frames.

Registers Obama from faces/obama.jpg, follows him through 20 s of a drifting 960×720 view of
obama2.jpg (the pose estimator runs beforehand and is not counted), and prints the mean cost
of UserTracker.update per frame, how many embeddings ran, and the cost of one embedding (median
of 5). `--json` prints one JSON object instead: identity_ms_per_frame_mean, embedding_ms,
embeddings_run, frames.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import cv2
import numpy as np

from pose2drone.config import IdentityConfig, PoseConfig
from pose2drone.perception.identity.face import FaceEmbedder
from pose2drone.perception.identity.head_box import face_box
from pose2drone.perception.identity.templates import Templates
from pose2drone.perception.identity.tracker import UserTracker
from pose2drone.perception.pose import PoseEstimator
from pose2drone.types import Frame

FACES = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "faces"
WIDTH, HEIGHT, FPS = 960, 720, 30


def _photo(name: str) -> np.ndarray:
    image = cv2.imread(str(FACES / name))
    if image is None:
        sys.exit(f"bench: cannot read {FACES / name}")
    return image


def drifting_view(image: np.ndarray, count: int) -> list[np.ndarray]:
    """The photo letterboxed into 960×720, drifting a few pixels per frame as a hovering drone's view."""
    scale = min(WIDTH / image.shape[1], HEIGHT / image.shape[0])
    small = cv2.resize(image, (round(image.shape[1] * scale), round(image.shape[0] * scale)))
    base = np.zeros((HEIGHT, WIDTH, 3), np.uint8)
    y0, x0 = (HEIGHT - small.shape[0]) // 2, (WIDTH - small.shape[1]) // 2
    base[y0:y0 + small.shape[0], x0:x0 + small.shape[1]] = small
    frames = []
    for k in range(count):
        shift = np.array([[1, 0, 12 * np.sin(k / 15)], [0, 1, 6 * np.cos(k / 20)]])
        frames.append(cv2.warpAffine(base, shift, (WIDTH, HEIGHT), borderMode=cv2.BORDER_REPLICATE))
    return frames


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--seconds", type=float, default=20.0)
    args = parser.parse_args()
    config = IdentityConfig()
    pose = PoseEstimator(PoseConfig())
    embedder = FaceEmbedder()

    register_image = _photo("obama.jpg")
    (skeleton,) = pose.estimate(Frame(register_image, 0.0, 0))
    square = face_box(skeleton, register_image.shape[1], register_image.shape[0], config.min_face_px)
    template = embedder.embed(register_image, square)
    if template is None:
        sys.exit("bench: no face in obama.jpg")
    embedding_s = []
    for _ in range(5):
        start = time.perf_counter()
        embedder.embed(register_image, square)
        embedding_s.append(time.perf_counter() - start)

    frames = [Frame(image, k / FPS, k) for k, image in enumerate(drifting_view(_photo("obama2.jpg"), round(args.seconds * FPS)))]
    pose.reset()
    people = [pose.estimate(frame) for frame in frames]
    tracker = UserTracker(config, Templates().with_user("obama", template[None]), embedder)
    spent, followed = [], 0
    for frame, skeletons in zip(frames, people):
        start = time.perf_counter()
        user = tracker.update(frame, skeletons)
        spent.append(time.perf_counter() - start)
        followed += user is not None
    figures = {
        "identity_ms_per_frame_mean": round(1000 * statistics.fmean(spent), 3),
        "embedding_ms": round(1000 * statistics.median(embedding_s), 1),
        "embeddings_run": tracker.embeddings_run,
        "frames": len(frames),
        "frames_with_user": followed,
    }
    if args.json:
        print(json.dumps(figures))
    else:
        print(f"{len(frames)} frames at {FPS} FPS, user found in {followed}")
        print(f"identity: {figures['identity_ms_per_frame_mean']:.3f} ms per frame on average "
              f"({tracker.embeddings_run} embeddings)")
        print(f"one embedding (shape predictor + ResNet descriptor): {figures['embedding_ms']:.1f} ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())
