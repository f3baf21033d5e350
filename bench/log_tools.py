"""The flight log's costs (issues 15 and 22), at 960×720 and the camera's 30 FPS, over two scenes:
`photos` (the shared gesture photos, each held 3 s while the view drifts 2 px a frame, as from a
hovering drone) and `moving` (a synthetic scene of shapes and gradients sliding 3 px a frame):
  flight_log_ms_per_frame: CPU time of writing one perceived frame with its camera image (H.264,
      the default [app] log_video), its annotations and its record (every thread: the images
      are encoded on the log's own), OpenCV's pool sized as a flight sizes it ([app]
      opencv_threads); the larger of the two scenes, and each;
  log_mb_per_min: the log's size per minute of flight, the larger of the two scenes, and each;
      log_mb_per_min_jpeg_photos: the photos scene with [app] log_video = "jpeg", to compare;
  summary_s, summary_peak_rss_mb: `pose2drone log summary --json` (its own process) on a
      30-minute synthetic flight log with video, written by the bench with the real writer:
      30 FPS frames (skeleton, user, distance), 50 Hz ticks, their plots, events;
  long_log_mb: that log's size.
Targets: flight_log_ms_per_frame <= 5, log_mb_per_min <= 15 (H.264), summary_s <= 30,
summary_peak_rss_mb <= 300.

The 30-minute log's video is two seconds of the moving scene encoded once and repeated (the
encoder is what flight_log_ms_per_frame measures; encoding 54 000 frames again would only slow
the bench; the summary never decodes the video).

    .venv/bin/python bench/log_tools.py [--minutes 30] [--json]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import cv2
import numpy as np

# Run as a script, bench/ comes first on sys.path and its files would shadow packages of the project.
_BENCH = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _BENCH]
sys.path.insert(0, str(_BENCH.parent))

from pose2drone.flight.opencv_threads import share_the_cores  # noqa: E402
from pose2drone.flightlog.h264 import H264Encoder  # noqa: E402
from pose2drone.flightlog.writer import FlightLog  # noqa: E402
from pose2drone.runtime.loop import ControlOutput  # noqa: E402
from pose2drone.runtime.records import Distance, Event, FrameRecord, TickRecord  # noqa: E402
from pose2drone.config import Config, overlay  # noqa: E402
from pose2drone.control.modes import Mode  # noqa: E402
from pose2drone.control.safety import Action  # noqa: E402
from pose2drone.types import Box, GestureEvent, IdentityState, Observation, Setpoint, Skeleton, Telemetry, User  # noqa: E402

DATA = _BENCH.parents[1] / "shared" / "data" / "gestures"
WIDTH, HEIGHT, FPS, CONTROL_HZ = 960, 720, 30, 50


def _frame(index: int, t: float, rng: np.random.Generator) -> FrameRecord:
    skeleton = Skeleton(rng.uniform(100, 700, (18, 2)), rng.uniform(0.5, 1.0, 18), track_id=1)
    user = User(skeleton, Box(400.0, 80.0, 470.0, 160.0), "alice", IdentityState.MATCHED, 0.9)
    gesture = "Up" if index % 900 < 10 else None
    distance_cm = 250.0 + 30.0 * math.sin(index / 40)
    observation = Observation(t, 0.05 * math.sin(index / 5), -0.02, distance_cm,
                              GestureEvent(gesture, t) if gesture else None)
    return FrameRecord(index, t, t + 0.04, WIDTH, HEIGHT, (skeleton,), user, "Front", ("raised", "down"), None, gesture,
                       Distance(distance_cm, 12.0, "fused"), observation)


def _tick(i: int, t: float, observation: Observation | None) -> TickRecord:
    sp = Setpoint(0.2 * math.sin(i / 50), 0.0, 0.0, 10.0 * math.cos(i / 70), t)
    telemetry = Telemetry(100.0 - i * 0.0005, 1.2 + 0.1 * math.sin(i / 100), True, True, True, "sim", t)
    return TickRecord(t, observation, (), telemetry, ControlOutput(sp, sp, Mode.FOLLOW, Action.FLY))


def synthetic_image() -> np.ndarray:
    """A 960×720 scene with some structure (gradients, shapes), so its JPEG is not trivially small."""
    y, x = np.mgrid[0:HEIGHT, 0:WIDTH]
    image = np.stack([(x * 255 // WIDTH), (y * 255 // HEIGHT), ((x + y) % 256)], axis=-1).astype(np.uint8)
    rng = np.random.default_rng(1)
    for _ in range(40):
        cx, cy, r = int(rng.integers(0, WIDTH)), int(rng.integers(0, HEIGHT)), int(rng.integers(10, 80))
        cv2.circle(image, (cx, cy), r, tuple(int(c) for c in rng.integers(0, 255, 3)), -1)
    return image


def write_long_log(path: Path, minutes: float) -> None:
    log = FlightLog(path, Config(), {"mode": "follow", "backend": "sim", "source": "synthetic"})
    encoder = H264Encoder()
    scene = moving_scene()
    clip = [unit for i in range(2 * FPS) if (unit := encoder.encode(scene(i), 1000.0 + i / FPS))]
    rng = np.random.default_rng(0)
    t0, frames, ticks = 1000.0, int(minutes * 60 * FPS), int(minutes * 60 * CONTROL_HZ)
    newest: Observation | None = None
    f = 0
    for i in range(ticks):
        t = t0 + i / CONTROL_HZ
        while f < frames and t0 + f / FPS <= t:
            record = _frame(f, t0 + f / FPS, rng)
            log.frame(record)
            log.video(record.t, clip[f % len(clip)][0])
            newest = record.observation
            f += 1
        log.tick(_tick(i, t, newest))
        if i % (CONTROL_HZ * 20) == 0:
            log.event(Event(t, "warning", "a warning every 20 s", {"i": i}))
        log.flush_if_due()
    log.close()


def photo_scene() -> Callable[[int], np.ndarray]:
    """Frame i of the photos scene: each photo held 3 s, the view drifting 2 px a frame."""
    photos = [cv2.resize(cv2.imread(str(p)), (WIDTH, HEIGHT)) for p in sorted((DATA / "follow").glob("*.jpg"))[:10]]
    held = 3 * FPS
    return lambda i: np.roll(photos[(i // held) % len(photos)], 2 * (i % held), axis=1)


def moving_scene() -> Callable[[int], np.ndarray]:
    """Frame i of the moving scene: the synthetic image sliding 3 px right and 1 px down a frame."""
    base = synthetic_image()
    return lambda i: np.roll(base, (i, 3 * i), axis=(0, 1))


def writing_costs(folder: Path, scene: Callable[[int], np.ndarray], config: Config,
                  frames: int = 300) -> tuple[float, float, int]:
    """CPU milliseconds (every thread of the process: the caller's record and annotations, the
    encoder's) per frame written at the camera's 30 FPS, the log's MB per minute of flight, and
    the images the log left out."""
    images = [scene(i) for i in range(frames)]
    path = folder / "frames.mcap"
    log = FlightLog(path, config, {"mode": "follow"})
    rng = np.random.default_rng(0)
    records = [_frame(i, 1000.0 + i / FPS, rng) for i in range(frames)]
    cpu, start = time.process_time(), time.monotonic()
    for i, record in enumerate(records):
        log.frame(record, images[i])
        log.flush_if_due()
        time.sleep(max(0.0, start + (i + 1) / FPS - time.monotonic()))  # the camera's pace
    log.close()
    per_frame = (time.process_time() - cpu) / frames * 1000.0
    mb_per_min = path.stat().st_size / 1e6 / (frames / FPS / 60.0)
    return per_frame, mb_per_min, log.images_dropped


def summary_cost(path: Path) -> tuple[float, float, dict]:
    """(seconds, peak RSS in MB, the figures) of `pose2drone log summary --json` in its own process."""
    start = time.perf_counter()
    child = subprocess.run([sys.executable, "-m", "pose2drone.cli", "log", "summary", str(path), "--json"],
                           capture_output=True, text=True, cwd=_BENCH.parent, check=True)
    elapsed = time.perf_counter() - start
    peak_kb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss  # the largest child so far: this one
    return elapsed, peak_kb / 1024.0, json.loads(child.stdout)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--minutes", type=float, default=30.0, help="length of the synthetic flight")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    jpeg = overlay(Config(), {"app": {"log_video": "jpeg"}})
    with tempfile.TemporaryDirectory(prefix="log_tools_") as tmp:
        folder = Path(tmp)
        path = folder / "long.mcap"
        started = time.perf_counter()
        write_long_log(path, args.minutes)
        written_s = time.perf_counter() - started
        # First, while this process is small: a forked child's peak RSS counts its parent's pages.
        summary_s, rss_mb, figures = summary_cost(path)
        size_mb = path.stat().st_size / 1e6
        path.unlink()
        scenes = {"photos": photo_scene(), "moving": moving_scene()}
        share_the_cores(Config().app)  # as a flight runs its log
        costs = {name: writing_costs(folder, scene, Config()) for name, scene in scenes.items()}
        _, jpeg_mb_per_min, _ = writing_costs(folder, scenes["photos"], jpeg, frames=90)
    out = {
        "flight_log_ms_per_frame": round(max(c[0] for c in costs.values()), 2),
        **{f"flight_log_ms_per_frame_{name}": round(c[0], 2) for name, c in costs.items()},
        "log_mb_per_min": round(max(c[1] for c in costs.values()), 1),
        **{f"log_mb_per_min_{name}": round(c[1], 1) for name, c in costs.items()},
        "log_mb_per_min_jpeg_photos": round(jpeg_mb_per_min, 1),
        "flight_log_images_dropped": sum(c[2] for c in costs.values()),
        "summary_s": round(summary_s, 2),
        "summary_peak_rss_mb": round(rss_mb, 1),
        "log_minutes": args.minutes,
        "long_log_mb": round(size_mb, 1),
        "log_write_s": round(written_s, 1),
        "summary_frames": figures["frames"],
        "summary_ticks": figures["ticks"],
        "load_average_1min": round(os.getloadavg()[0], 2),
    }
    print(json.dumps(out) if args.json else "\n".join(f"{k:26} {v}" for k, v in out.items()))


if __name__ == "__main__":
    main()
