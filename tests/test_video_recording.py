"""The flight's video: V starts an MP4 of the camera at full resolution, V stops it; Ctrl-C (or a
fault) ends it cleanly; a process killed mid-recording still leaves a playable file."""

from __future__ import annotations

import subprocess
import sys
import threading
import time
from pathlib import Path

import av

from app_support import photo_folder
from pose2drone.flight.flight import Flight, FlightOptions
from pose2drone.flightlog.reader import read_log
from pose2drone.config import load_config
from pose2drone.control.modes import Mode
from pose2drone.sim.wall_clock import WallClockSim

TESTS = Path(__file__).resolve().parent
WAIT_S = 120.0  # a bound for a loaded machine, never a synchronisation


def wait_until(condition, what: str) -> None:
    deadline = time.monotonic() + WAIT_S
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.01)


def decoded_frames(path: Path) -> tuple[int, int, int]:
    """(width, height, frames decoded) of a video file."""
    with av.open(str(path)) as container:
        stream = container.streams.video[0]
        return stream.width, stream.height, sum(1 for _ in container.decode(stream))


def test_v_starts_and_stops_a_video_and_ctrl_c_finishes_the_one_running(tmp_path, nobody_registered) -> None:
    config = load_config()
    photos = photo_folder(tmp_path / "photos", "follow")
    options = FlightOptions(backend="sim", source=str(photos), out_dir=tmp_path / "flight", mode=Mode.MANUAL,
                            fps=15, loops=0, hud=False)
    flight = Flight(config, options, backend=WallClockSim(config))
    result = {}
    runner = threading.Thread(target=lambda: result.update(r=flight.run()))
    runner.start()
    try:
        wait_until(lambda: flight.worker.frames >= 2, "the first frames")
        assert flight.press("v")
        wait_until(lambda: flight.recorder.frames >= 12, "twelve frames in the first video")
        assert flight.press("v")
        wait_until(lambda: not flight.recorder.recording, "the first video to stop")
        assert flight.press("v")
        wait_until(lambda: flight.recorder.recording and flight.recorder.frames >= 5, "a second video")
    finally:
        flight.interrupt()
        runner.join(WAIT_S)
    assert result["r"].code == 130

    log = read_log(flight.log.path)
    events = sorted((e for e in log.events if e["kind"] == "recording"), key=lambda e: e["t"])
    assert [e["text"].split()[0] for e in events] == ["started", "stopped", "started", "stopped"]
    assert events[1]["data"]["reason"] == "V or Video" and events[3]["data"]["reason"] == "the flight ended"
    width, height = log.frames[0]["width"], log.frames[0]["height"]
    for start, stop in (events[0:2], events[2:4]):
        path = Path(stop["data"]["path"])
        assert path.parent == flight.out_dir and path.suffix == ".mp4"
        w, h, n = decoded_frames(path)
        assert (w, h) == (width - width % 2, height - height % 2)
        assert n == stop["data"]["frames"] and stop["data"]["dropped"] == 0
        # About every frame perceived while it ran (the first after V, up to the last before the second V).
        perceived = sum(1 for f in log.frames if start["t"] <= f["done_t"] <= stop["t"])
        assert abs(n - perceived) <= 3, (n, perceived)
    assert log.ticks[-1]["record"] is False and any(t["record"] for t in log.ticks)


CHILD = """
import os, sys, time
import numpy as np
from pathlib import Path
from pose2drone.flight.video_recorder import VideoRecorder

recorder = VideoRecorder(Path(sys.argv[1]), fps=30)
recorder.start(0.0)
for i in range(150):  # five seconds of camera at 30 FPS, 960x720
    image = np.full((720, 960, 3), (i * 3) % 256, np.uint8)
    image[300:400, 5 * i:5 * i + 80] = 255
    recorder.offer(image, i / 30)
    while recorder.frames < i - 4:  # keep up with the encoder: no frame dropped
        time.sleep(0.001)
while recorder.frames < 140:
    time.sleep(0.001)
os._exit(1)  # killed mid-recording: no trailer, no close
"""


def test_a_process_killed_mid_recording_leaves_a_playable_video(tmp_path) -> None:
    child = subprocess.run([sys.executable, "-c", CHILD, str(tmp_path)], capture_output=True, text=True,
                           timeout=WAIT_S, cwd=TESTS.parent)
    assert child.returncode == 1, child.stderr
    width, height, frames = decoded_frames(tmp_path / "video-001.mp4")
    assert (width, height) == (960, 720)
    # Whole up to its last fragment (one a second): at least the first four seconds of the five.
    assert frames >= 120
