"""The flight's video (the `record` action: the Video gesture or the V key): an MP4 of the camera
at full resolution, written with PyAV on a thread of its own so neither perception nor the
control loop waits for it.

Where the flight already has the camera as H.264 (the Tello's own stream, or the flight log's
encoder), the recorder is handed those access units (offer_unit) and muxes them as they are,
from the first that a decoder can start at: the camera is encoded once, not twice. Otherwise
(a JPEG log) it encodes the images it is offered (offer) with libx264.

The MP4 is fragmented (the moov with the first fragment, then a fragment per keyframe): a file
cut short by a crash plays up to its last whole fragment. stop() (on land, fault, Ctrl-C, or a
crash the app survives) finishes the file cleanly, on the encoder's thread: the control loop never waits for it."""

from __future__ import annotations

import logging
import queue
import threading
import time
from fractions import Fraction
from pathlib import Path

import av
import numpy as np

from pose2drone.video.h264_units import NAL_IDR, nal_types, starts_stream

log = logging.getLogger(__name__)

# Frames waiting for the encoder; more (a slow machine) are dropped and counted, never waited for.
QUEUE_FRAMES = 8
TIME_BASE = Fraction(1, 1000)  # milliseconds: frames keep their capture times
_END = None


class Recording:
    """One video: its file, its encoder thread and what it has written so far."""

    def __init__(self, path: Path, started_t: float) -> None:
        self.path = path
        self.started_t = started_t  # the monotonic time it started
        self.frames = 0  # encoded into the file
        self.dropped = 0  # offered while the encoder was QUEUE_FRAMES behind
        self.failure: str | None = None
        # An image to encode, or an access unit to mux as it is; with its capture time.
        self.queue: queue.Queue[tuple[np.ndarray | bytes, float] | None] = queue.Queue(QUEUE_FRAMES)
        self.thread: threading.Thread | None = None

    def wait(self, timeout: float | None = None) -> Recording:
        """Until the file is finished (after stop); itself, with the final counts."""
        if self.thread is not None:
            self.thread.join(timeout)
        return self


class VideoRecorder:
    """One MP4 at a time: start() opens it, offer() hands it frames, stop() ends it (the encoder
    finishes the file on its own thread: wait() on what stop() returns to know it is whole)."""

    def __init__(self, out_dir: Path, fps: float = 30.0, crf: int = 23) -> None:
        self._out_dir = out_dir
        self._fps = fps
        self._crf = crf
        self._current: Recording | None = None
        self._numbered = 0

    @property
    def recording(self) -> bool:
        return self._current is not None

    @property
    def frames(self) -> int:
        """Frames the running video holds so far (0 when none runs)."""
        return self._current.frames if self._current is not None else 0

    @property
    def started_t(self) -> float | None:
        return self._current.started_t if self._current is not None else None

    def start(self, now: float) -> Path:
        """Opens the next video in the folder (video-001.mp4, ...); the encoder starts with the first frame."""
        if self._current is not None:
            return self._current.path
        self._numbered += 1
        while (self._out_dir / f"video-{self._numbered:03d}.mp4").exists():
            self._numbered += 1
        recording = Recording(self._out_dir / f"video-{self._numbered:03d}.mp4", now)
        recording.thread = threading.Thread(target=self._encode, args=(recording,), name="video", daemon=True)
        recording.thread.start()
        self._current = recording
        return recording.path

    def offer(self, image: np.ndarray, t: float) -> None:
        """A camera frame (BGR) captured at monotonic time t; dropped if the encoder is behind."""
        self._put(image, t)

    def offer_unit(self, t: float, unit: bytes) -> None:
        """An H.264 access unit (Annex B) of the camera at monotonic time t, muxed as it is;
        dropped if the writer is behind. A recording is fed units or images, never both. (t
        first: the form of the log's and the Tello source's video sinks.)"""
        self._put(unit, t)

    def _put(self, item: np.ndarray | bytes, t: float) -> None:
        recording = self._current
        if recording is None:
            return
        try:
            recording.queue.put_nowait((item, t))
        except queue.Full:
            recording.dropped += 1

    def stop(self) -> Recording | None:
        """Ends the running video, if any, without waiting: its encoder writes what is queued, then
        the trailer; the Recording's wait() returns once the file is whole."""
        recording, self._current = self._current, None
        if recording is None:
            return None
        threading.Thread(target=recording.queue.put, args=(_END,), daemon=True).start()  # never block the caller
        return recording

    def _encode(self, recording: Recording) -> None:
        container = None
        frames = recording.queue
        try:
            # delay_moov: the header waits for the first fragment, where muxed units bring their SPS and PPS.
            container = av.open(str(recording.path), "w",
                                options={"movflags": "frag_keyframe+empty_moov+delay_moov+default_base_moof",
                                         "flush_packets": "1"})  # each fragment on disk whole
            stream = None
            first_t: float | None = None
            last_pts = -1
            while (item := frames.get()) is not _END:
                payload, t = item
                if stream is None:
                    if isinstance(payload, bytes) and not starts_stream(payload):
                        continue  # nothing a player could show before the first keyframe
                    stream = self._stream(container, payload)
                    first_t = t
                pts = max(last_pts + 1, round((t - first_t) / TIME_BASE))  # type: ignore[operator]
                last_pts = pts
                if isinstance(payload, bytes):
                    container.mux(_packet(stream, payload, pts))
                else:
                    frame = av.VideoFrame.from_ndarray(payload[:stream.height, :stream.width], format="bgr24")
                    frame.pts, frame.time_base = pts, TIME_BASE
                    container.mux(stream.encode(frame))
                recording.frames += 1
            if stream is not None and stream.codec_context is not None:
                container.mux(stream.encode(None))
        except (av.FFmpegError, OSError, ValueError) as exc:
            recording.failure = f"{type(exc).__name__}: {exc}"
            log.warning("video %s stopped: %s", recording.path, recording.failure)
            while frames.get() is not _END:  # drain until stop() says it is over
                pass
        finally:
            if container is not None:
                try:
                    container.close()
                except (av.FFmpegError, OSError):
                    pass

    def _stream(self, container: av.container.OutputContainer, first: np.ndarray | bytes) -> av.VideoStream:
        if isinstance(first, bytes):  # units as they are: no encoder, the size read from the keyframe
            width, height = _picture_size(first)
            stream = container.add_mux_stream("h264", width=width, height=height)
            stream.time_base = TIME_BASE
            return stream
        height, width = first.shape[:2]
        stream = container.add_stream("libx264", rate=round(self._fps),
                                      options={"preset": "ultrafast", "crf": str(self._crf), "tune": "zerolatency",
                                               "g": str(max(1, round(self._fps)))})
        stream.width, stream.height = width - width % 2, height - height % 2  # 4:2:0 wants even sizes
        stream.pix_fmt = "yuv420p"
        stream.time_base = TIME_BASE
        return stream


def _packet(stream: av.VideoStream, unit: bytes, pts: int) -> av.Packet:
    packet = av.Packet(unit)
    packet.stream = stream
    packet.pts = packet.dts = pts  # no B-frames (zerolatency; the Tello's baseline): decode order is display order
    packet.time_base = TIME_BASE
    packet.is_keyframe = NAL_IDR in nal_types(unit)
    return packet


def _picture_size(keyframe: bytes) -> tuple[int, int]:
    """(width, height) of a keyframe's picture, decoded once (the MP4's header needs them)."""
    codec = av.CodecContext.create("h264", "r")
    pictures = codec.decode(av.Packet(keyframe)) + codec.decode(None)
    if not pictures:
        raise ValueError("the first keyframe does not decode")
    return pictures[0].width, pictures[0].height


def elapsed_s(recorder: VideoRecorder, now: float | None = None) -> float | None:
    """How long the recording has run, or None when none runs (for the HUD's REC)."""
    started = recorder.started_t
    if started is None:
        return None
    return (time.monotonic() if now is None else now) - started
