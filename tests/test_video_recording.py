"""The flight's video: V starts an MP4 of the camera at full resolution, V stops it; Ctrl-C (or a
fault) ends it cleanly; a process killed mid-recording still leaves a playable file. Where the
flight has the camera as H.264 already (the log's encoder, the Tello's stream), the MP4 holds
those very access units, from the first keyframe: the camera is encoded once."""

from __future__ import annotations

import subprocess
import sys
import threading
import time
from pathlib import Path

import av
from mcap.reader import make_reader

from app_support import photo_folder
from conftest import DATA
from pose2drone.flight.flight import Flight, FlightOptions
from pose2drone.flight.video_recorder import QUEUE_FRAMES, VideoRecorder
from pose2drone.flightlog.protobuf_messages import decoder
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


def nal_payloads(annex_b: bytes) -> list[bytes]:
    """The NAL units of an Annex B access unit, without their start codes."""
    parts = annex_b.split(b"\x00\x00\x01")
    return [part.removesuffix(b"\x00") for part in parts[1:]]  # a 4-byte start code leaves a zero behind


def mp4_units(path: Path) -> list[bytes]:
    """The MP4's packets as Annex B (its NAL units are length-prefixed, 4 bytes each)."""
    units = []
    with av.open(str(path)) as container:
        for packet in container.demux(video=0):
            data, nals = bytes(packet), []
            while data:
                size = int.from_bytes(data[:4], "big")
                nals.append(data[4:4 + size])
                data = data[4 + size:]
            if nals:
                units.append(b"".join(b"\x00\x00\x00\x01" + nal for nal in nals))
    return units


def logged_units(path: Path) -> list[bytes]:
    """The log's /camera/video access units, in order."""
    with path.open("rb") as stream:
        messages = list(make_reader(stream).iter_messages(topics=["/camera/video"], log_time_order=False))
    decode = decoder(messages[0][0].name, messages[0][0].data)
    return [decode(message.data).data for _, _, message in messages]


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
        # Not encoded again: the MP4's pictures are a run of the log's own access units.
        recorded, logged = [nal_payloads(u) for u in mp4_units(path)], [nal_payloads(u) for u in logged_units(log.path)]
        first = logged.index(recorded[0])
        assert logged[first:first + len(recorded)] == recorded
    assert log.ticks[-1]["record"] is False and any(t["record"] for t in log.ticks)


def test_a_recording_fed_the_tellos_stream_holds_its_units_from_the_first_keyframe(tmp_path) -> None:
    """The Tello's recorded stream (shared/data/tello): SPS, PPS and IDR every 30 pictures."""
    stream = (DATA / "tello" / "video_960x720.h264").read_bytes()
    parser = av.CodecContext.create("h264", "r")
    units = [bytes(p) for p in parser.parse(stream)] + [bytes(p) for p in parser.parse(b"")]
    keyframes = [i for i, unit in enumerate(units) if b"\x00\x00\x01\x65" in unit]
    start = keyframes[1] - (QUEUE_FRAMES - 2)  # a few units a player could not start at, then a keyframe
    recorder = VideoRecorder(tmp_path)
    recorder.start(0.0)
    for i, unit in enumerate(units[start:keyframes[1] + 1]):
        recorder.offer_unit(i / 30, unit)
    for i, unit in enumerate(units[keyframes[1] + 1:], start=keyframes[1] + 1 - start):
        wait_until(lambda: recorder.frames == i - (keyframes[1] - start), "the writer to take each unit")
        recorder.offer_unit(i / 30, unit)
    recording = recorder.stop().wait(WAIT_S)
    assert recording.failure is None and recording.dropped == 0
    assert recording.frames == len(units) - keyframes[1]
    assert [nal_payloads(u) for u in mp4_units(recording.path)] == [nal_payloads(u) for u in units[keyframes[1]:]]
    assert decoded_frames(recording.path) == (960, 720, len(units) - keyframes[1])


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
