"""The whole app end to end: `fly` with the simulated drone on 960×720 footage of one person
played at 30 FPS, the HUD serving with a viewer connected (the MJPEG stream read as fast as it
comes, the state polled at 10 Hz), the flight log on, the camera in it (JPEG, every frame) unless
--no-images. Figures after a warm-up:
  fps: frames perceived per second (of the camera's 30), from the flight log;
  latency: camera to setpoint, from a frame's capture to the control tick that sent its result
           (median, p95), which includes waiting for the next tick of the 50 Hz loop;
  hud_fps: JPEGs the viewer received per second.
Targets (issue 7): fps >= 25, latency p95 <= 80 ms.

    .venv/bin/python bench/app.py [--seconds 30] [--json]
"""

from __future__ import annotations

import argparse
import dataclasses
import http.client
import json
import os
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path
from urllib.parse import urlsplit

import cv2
import numpy as np

# Run as a script, bench/ comes first on sys.path and its files would shadow packages of the project.
_BENCH = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _BENCH]
sys.path.insert(0, str(_BENCH.parent))

from pose2drone.flight.flight import Flight, FlightOptions  # noqa: E402
from pose2drone.flightlog.reader import read_log  # noqa: E402
from pose2drone.config import load_config  # noqa: E402
from pose2drone.control.modes import Mode  # noqa: E402
from pose2drone.sim.wall_clock import WallClockSim  # noqa: E402

DATA = _BENCH.parents[1] / "shared" / "data" / "gestures"
ONE_PERSON = ("follow", "video", "land")  # photos of one person, none of them with anyone else
WIDTH, HEIGHT, FPS = 960, 720, 30.0
FRAMES_PER_PHOTO = 20


def footage(folder: Path) -> Path:
    """The photos at 960×720, each drifting for FRAMES_PER_PHOTO frames as a hovering drone's view does."""
    count = 0
    for cls in ONE_PERSON:
        for photo in sorted((DATA / cls).glob("*.jpg")):
            base = cv2.resize(cv2.imread(str(photo)), (WIDTH, HEIGHT))
            for k in range(FRAMES_PER_PHOTO):
                shift = np.array([[1, 0, 10 * np.sin(k / 6)], [0, 1, 5 * np.cos(k / 8)]])
                frame = cv2.warpAffine(base, shift, (WIDTH, HEIGHT), borderMode=cv2.BORDER_REPLICATE)
                cv2.imwrite(str(folder / f"{count:05d}.jpg"), frame, [cv2.IMWRITE_JPEG_QUALITY, 90])
                count += 1
    return folder


class Viewer(threading.Thread):
    """A browser's share of the HUD: the MJPEG stream and the state, over loopback HTTP."""

    def __init__(self, url: str) -> None:
        super().__init__(daemon=True)
        parts = urlsplit(url)
        self.host, self.port = parts.hostname or "127.0.0.1", parts.port or 80
        self.jpegs: list[float] = []
        self.states = 0
        self.stop = threading.Event()

    def run(self) -> None:
        threading.Thread(target=self._poll_state, daemon=True).start()
        try:
            self._watch()
        except (OSError, http.client.HTTPException):
            pass  # the app closed the HUD: the flight is over

    def _watch(self) -> None:
        stream = http.client.HTTPConnection(self.host, self.port, timeout=5)
        stream.request("GET", "/video.mjpg")
        response = stream.getresponse()
        buffer = b""
        while not self.stop.is_set():
            chunk = response.read1(65536)
            if not chunk:
                return
            buffer += chunk
            while (end := buffer.find(b"\xff\xd9")) >= 0:  # one JPEG done
                self.jpegs.append(time.monotonic())
                buffer = buffer[end + 2:]

    def _poll_state(self) -> None:
        connection = http.client.HTTPConnection(self.host, self.port, timeout=5)
        try:
            while not self.stop.is_set():
                connection.request("GET", "/api/state")
                connection.getresponse().read()
                self.states += 1
                time.sleep(0.1)
        except (OSError, http.client.HTTPException):
            pass


def percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(round(q * (len(ordered) - 1))))]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seconds", type=float, default=30.0)
    parser.add_argument("--warmup", type=float, default=5.0, help="seconds left out of the figures")
    parser.add_argument("--no-images", action="store_true",
                        help="leave the camera out of the flight log ([app] log_image_every = 0), to compare")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "footage"
        folder.mkdir()
        footage(folder)
        options = FlightOptions(backend="sim", source=str(folder), out_dir=Path(tmp) / "flight",
                                mode=Mode.FOLLOW_GESTURE, takeoff=True, fps=FPS, loops=0, hud_port=0,
                                drop_late=True, duration_s=args.seconds)  # a camera: latency as flown
        config = load_config()
        if args.no_images:
            config = dataclasses.replace(config, app=dataclasses.replace(config.app, log_image_every=0))
        flight = Flight(config, options, backend=WallClockSim(config))
        viewers: list[Viewer] = []

        def connect_viewer(url: str) -> None:
            viewers.append(Viewer(url))
            viewers[0].start()

        result = flight.run(announce=connect_viewer)
        for viewer in viewers:
            viewer.stop.set()
        frames = [f["t"] for f in read_log(result.log_path).frames]
    start = frames[0] + args.warmup
    perceived = [t for t in frames if t >= start]
    span = perceived[-1] - start if perceived else 0.0
    latencies = [ms for t, ms in result.latencies if t >= start]
    jpegs = [t for t in viewers[0].jpegs if t >= start] if viewers else []
    figures = {
        "fps": round(len(perceived) / span, 1) if span > 0 else 0.0,
        "latency_median_ms": round(statistics.median(latencies), 1),
        "latency_p95_ms": round(percentile(latencies, 0.95), 1),
        "hud_fps": round(len(jpegs) / span, 1) if span > 0 else 0.0,
        "hud_state_polls": viewers[0].states if viewers else 0,
        "frames": result.frames,
        "seconds": round(result.duration_s, 1),
        "camera_fps": FPS,
        # The camera in the log: images kept, and those the log's low-priority encoder left out.
        "log_images": 0 if args.no_images else result.frames - flight.log.images_dropped,
        "log_images_dropped": flight.log.images_dropped,
        "load_average_1min": round(os.getloadavg()[0], 2),
        "targets": {"fps": 25, "latency_p95_ms": 80},
    }
    if args.json:
        print(json.dumps(figures))
    else:
        print(f"fly (sim, HUD viewer connected), {WIDTH}x{HEIGHT} at {FPS:g} FPS, {args.seconds:g} s:")
        print(f"  perceived {figures['fps']} FPS (target >= 25); camera to setpoint median "
              f"{figures['latency_median_ms']} ms, p95 {figures['latency_p95_ms']} ms (target <= 80)")
        print(f"  HUD viewer got {figures['hud_fps']} JPEG/s; {figures['hud_state_polls']} state polls")
    return 0


if __name__ == "__main__":
    sys.exit(main())
