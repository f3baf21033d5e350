"""Test helper: real photos encoded to H.264 and sent over loopback the way a Tello sends them.

    photos = load_photos(6)
    units = encode_h264(photos)                      # one Annex-B access unit per photo
    with TelloVideoSource("127.0.0.1", 0) as source:
        frames = stream_through(source, units)       # frames[i] decoded from units[i]
"""

from __future__ import annotations

import random
import socket
from collections.abc import Callable, Sequence
from fractions import Fraction
from pathlib import Path

import av
import cv2
import numpy as np

from conftest import DATA
from pose2drone.types import Frame
from pose2drone.video.tello import TelloVideoSource

TELLO_SIZE = (960, 720)
TELLO_DATAGRAM_BYTES = 1460
# An access unit delimiter: ends the last picture for the parser, as the next picture would.
ACCESS_UNIT_DELIMITER = b"\x00\x00\x00\x01\x09\xf0"


def gesture_photo_paths() -> list[Path]:
    return sorted((DATA / "gestures").glob("*/*.jpg"))


def load_photos(count: int, size: tuple[int, int] = TELLO_SIZE) -> list[np.ndarray]:
    """The first `count` gesture photos, resized to `size` (width, height) as BGR."""
    return [cv2.resize(cv2.imread(str(p)), size) for p in gesture_photo_paths()[:count]]


def encode_h264(images: Sequence[np.ndarray], keyframe_interval: int = 5) -> list[bytes]:
    """One Annex-B access unit per image (parameter sets repeated on each keyframe), libx264
    tuned for zero latency as a drone's encoder would be: no B-frames, nothing held back."""
    height, width = images[0].shape[:2]
    encoder = av.CodecContext.create("libx264", "w")
    encoder.width, encoder.height = width, height
    encoder.pix_fmt = "yuv420p"
    encoder.time_base = Fraction(1, 30)
    encoder.framerate = Fraction(30)
    encoder.gop_size = keyframe_interval
    # No scene-cut keyframes: distinct photos would otherwise all become keyframes.
    encoder.options = {"tune": "zerolatency", "preset": "veryfast", "x264-params": "scenecut=0"}
    units = []
    for pts, image in enumerate(images):
        picture = av.VideoFrame.from_ndarray(image, format="bgr24").reformat(format="yuv420p")
        picture.pts = pts
        units += [bytes(p) for p in encoder.encode(picture)]
    units += [bytes(p) for p in encoder.encode(None)]
    return units


def to_datagrams(unit: bytes, size: int = TELLO_DATAGRAM_BYTES) -> list[bytes]:
    """Split like the drone: full-size datagrams, then the shorter rest."""
    return [unit[i : i + size] for i in range(0, len(unit), size)]


class LossySender:
    """Sends datagrams to an address, dropping a seeded random fraction of them."""

    def __init__(self, address: tuple[str, int], drop_fraction: float = 0.0, seed: int = 0) -> None:
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._address = address
        self._drop_fraction = drop_fraction
        self._rng = random.Random(seed)
        self.sent = 0
        self.dropped = 0

    def send(self, datagram: bytes) -> None:
        if self._rng.random() < self._drop_fraction:
            self.dropped += 1
            return
        self._sock.sendto(datagram, self._address)
        self.sent += 1

    def send_unit(self, unit: bytes) -> None:
        for datagram in to_datagrams(unit):
            self.send(datagram)

    def close(self) -> None:
        self._sock.close()


def stream_through(
    source: TelloVideoSource, units: Sequence[bytes], timeout_s: float = 2.0,
    split: Callable[[bytes], list[bytes]] = to_datagrams,
) -> list[Frame]:  # fmt: skip
    """Sends each access unit (cut into datagrams by `split`) and reads the picture it yields;
    frames[i] comes from units[i]. The stream must start with a keyframe. Fails if a picture is
    missing or late: the source must close a picture as soon as the next one starts."""
    first = source.stats().frames_decoded
    sender = LossySender(source.address)
    frames = []
    try:
        for i, unit in enumerate(units):
            for datagram in split(unit):
                sender.send(datagram)
            if i > 0:
                frames.append(_expect(source, first + i - 1, timeout_s))
        sender.send(ACCESS_UNIT_DELIMITER)
        frames.append(_expect(source, first + len(units) - 1, timeout_s))
    finally:
        sender.close()
    return frames


def _expect(source: TelloVideoSource, index: int, timeout_s: float) -> Frame:
    frame = source.read(timeout_s)
    assert frame is not None, f"no picture {index} within {timeout_s} s: {source.stats()}"
    assert frame.index == index, f"expected picture {index}, got {frame.index}"
    return frame


def psnr_db(a: np.ndarray, b: np.ndarray) -> float:
    return float(cv2.PSNR(a, b))


def write_video(path: Path, images: Sequence[np.ndarray], fps: int = 30) -> Path:
    """A video file in the container named by the path's suffix (.mp4, .mkv, .ts ...)."""
    height, width = images[0].shape[:2]
    with av.open(str(path), "w") as container:
        stream = container.add_stream("libx264", rate=fps)
        stream.width, stream.height, stream.pix_fmt = width, height, "yuv420p"
        for image in images:
            container.mux(stream.encode(av.VideoFrame.from_ndarray(image, format="bgr24")))
        container.mux(stream.encode(None))
    return path
