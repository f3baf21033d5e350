"""Perception speed on 960×720 frames: one tracked person, and three real photos side by side.

Prints median and p95 milliseconds per frame, frames per second and the detector's share of the
time; with mediapipe importable (it is not a dependency) also its own single-person Pose on the
same frames and the ratio. `--json` prints one JSON object instead.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import cv2
import numpy as np

from pose2drone.config import PoseConfig
from pose2drone.perception.pose import PoseEstimator
from pose2drone.types import Frame, Joint

DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "gestures"
WIDTH, HEIGHT = 960, 720
ONE_PERSON_PHOTO = "video/083e9c89-3731-4832-b39b-f49bf13868ae_org.jpg"
THREE_PEOPLE_PHOTOS = (
    "land/16cce9ad-c182-4a31-8cc5-716d9253db20_org.jpg",
    "up/4dd0d200-c3ef-4f47-9faf-73c558673fac_org.jpg",
    "left/4c222cb9-2fce-434d-8c1e-de8e4fdba265_org.jpg",
)


def _photo(relative: str) -> np.ndarray:
    image = cv2.imread(str(DATA / relative))
    if image is None:
        sys.exit(f"bench: cannot read {DATA / relative}")
    return image


def panning(image: np.ndarray, count: int) -> list[np.ndarray]:
    """The photo at 960×720, drifting a few pixels per frame as a hovering drone's view does."""
    base = cv2.resize(image, (WIDTH, HEIGHT))
    frames = []
    for k in range(count):
        shift = np.array([[1, 0, 12 * np.sin(k / 15)], [0, 1, 6 * np.cos(k / 20)]])
        frames.append(cv2.warpAffine(base, shift, (WIDTH, HEIGHT), borderMode=cv2.BORDER_REPLICATE))
    return frames


def person_strip(image: np.ndarray, estimator: PoseEstimator) -> np.ndarray:
    """A 4:9 strip of the photo centred on its person, scaled to 320×720."""
    estimator.reset()
    (person,) = estimator.estimate(Frame(image, 0.0, 0))
    height, width = image.shape[:2]
    strip = round(height * 4 / 9)
    centre = float(person.xy[Joint.NECK, 0])
    x0 = int(np.clip(centre - strip / 2, 0, width - strip))
    return cv2.resize(image[:, x0:x0 + strip], (WIDTH // 3, HEIGHT))


def measure(estimator: PoseEstimator, frames: list[np.ndarray], warmup: int) -> dict:
    estimator.reset()
    times = []
    counts = []
    for index, image in enumerate(frames):
        if index == warmup:
            before = estimator.stats
        start = time.perf_counter()
        people = estimator.estimate(Frame(image, index / 30.0, index))
        if index >= warmup:
            times.append(time.perf_counter() - start)
            counts.append(len(people))
    after = estimator.stats
    total = sum(times)
    return {
        "median_ms": 1000 * float(np.median(times)),
        "p95_ms": 1000 * float(np.percentile(times, 95)),
        "fps": len(times) / total,
        "detector_share": (after.detector_seconds - before.detector_seconds) / total,
        "people_mean": float(np.mean(counts)),
    }


def mediapipe_pose(frames: list[np.ndarray]) -> dict | None:
    try:
        import mediapipe as mp  # noqa: PLC0415 - optional, only for the comparison
    except ImportError:
        return None
    times = []
    with mp.solutions.pose.Pose(model_complexity=1) as pose:
        for image in frames:
            start = time.perf_counter()
            pose.process(cv2.cvtColor(image, cv2.COLOR_BGR2RGB))
            times.append(time.perf_counter() - start)
    return {"median_ms": 1000 * float(np.median(times)), "fps": len(times) / sum(times)}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--frames", type=int, default=300, help="frames measured per scenario")
    parser.add_argument("--threads", type=int, default=PoseConfig().num_threads)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    estimator = PoseEstimator(PoseConfig(num_threads=args.threads))
    warmup = 10
    one_frames = panning(_photo(ONE_PERSON_PHOTO), args.frames + warmup)
    three = np.hstack([person_strip(_photo(p), estimator) for p in THREE_PEOPLE_PHOTOS])
    three_frames = panning(three, args.frames + warmup)
    one = measure(estimator, one_frames, warmup)
    many = measure(estimator, three_frames, warmup)
    reference = mediapipe_pose(one_frames[warmup:])
    result = {
        "fps_1_person": one["fps"], "median_ms_1_person": one["median_ms"], "p95_ms_1_person": one["p95_ms"],
        "detector_share_1_person": one["detector_share"], "people_found_1_person": one["people_mean"],
        "fps_3_people": many["fps"], "median_ms_3_people": many["median_ms"], "p95_ms_3_people": many["p95_ms"],
        "detector_share_3_people": many["detector_share"], "people_found_3_people": many["people_mean"],
        "threads": args.threads, "frames": args.frames,
    }
    if reference:
        result["mediapipe_fps_1_person"] = reference["fps"]
        result["ratio_fps_vs_mediapipe"] = one["fps"] / reference["fps"]
    if args.json:
        print(json.dumps(result))
        return 0
    print(f"960x720, {args.threads} threads, {args.frames} frames per scenario")
    for label, r in (("1 person (tracked)", one), ("3 people", many)):
        print(f"  {label:19s} median {r['median_ms']:6.1f} ms  p95 {r['p95_ms']:6.1f} ms  "
              f"{r['fps']:6.1f} FPS  detector {100 * r['detector_share']:4.1f}%  people/frame {r['people_mean']:.2f}")
    print("  targets: 1 person >= 30 FPS and p95 <= 45 ms; 3 people >= 15 FPS")
    if reference:
        print(f"  mediapipe Pose     median {reference['median_ms']:6.1f} ms  {reference['fps']:6.1f} FPS  "
              f"ratio {one['fps'] / reference['fps']:.2f}x")
    else:
        print("  mediapipe is not importable: no reference run (it is not a dependency)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
