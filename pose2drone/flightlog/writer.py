"""The flight log: an MCAP file written with the Foxglove SDK, so the Foxglove app shows the flight
as it was: the camera (foxglove.CompressedVideo H.264, or CompressedImage JPEG by config) with
skeletons, head box, name and gesture drawn on it (foxglove.ImageAnnotations, same time), the events as log lines (foxglove.Log), the
setpoints and telemetry as plottable JSON and, from the simulator, the vehicle and user in 3D
(foxglove.FrameTransform, SceneUpdate). Our own JSON channels /frame, /tick and /config hold
what no Foxglove schema does: what `replay` and the log tools read back (log_reader).

Time: every log time and Foxglove timestamp is Unix epoch ns, the record's monotonic time through
one anchor taken as the log opens (wall_clock.py); the records keep their monotonic time, and the
anchor is in the /config message, so the tools can turn either into the other. The file's
metadata ("pose2drone") holds the start time, vehicle, backend, user and software version.

The same channels go to any sink of the log's SDK context: `fly --foxglove` adds the SDK's
WebSocket server to it (live_server.py).

The camera's images are encoded (H.264 or JPEG) on a thread of the log's own, at a lower CPU
priority than the flight's threads: the perception thread hands an image over and goes on, and an
image that finds IMAGE_QUEUE others still waiting is left out (counted, and said in the log at its
close) rather than slow the flight. A source that receives H.264 (the Tello) hands its access
units to video() as received: nothing is decoded or encoded for the log.

Crash safety: the file is flushed (the SDK closes its chunk) at least every `[app] log_flush_s`
(from any write or flush_if_due); a killed process loses at most that much. A write error stops
the log (`failed` says why) and never reaches the flight: the SDK writes through a sink that
catches it."""

from __future__ import annotations

import importlib.metadata
import logging
import os
import queue
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, BinaryIO

import foxglove
import numpy as np
from foxglove.channels import (
    CompressedImageChannel,
    CompressedVideoChannel,
    FrameTransformChannel,
    ImageAnnotationsChannel,
    LogChannel,
    SceneUpdateChannel,
)
from foxglove.mcap import MCAPWriteOptions

from pose2drone.flightlog import foxglove_messages as fm
from pose2drone.flightlog.h264 import H264Encoder
from pose2drone.flightlog.wall_clock import WallAnchor
from pose2drone.flightlog.schemas import (
    ANNOTATIONS_TOPIC,
    CONFIG_TOPIC,
    FRAME_TOPIC,
    IMAGE_TOPIC,
    LOG_TOPIC,
    PLOT_SCHEMAS,
    REQUESTED_TOPIC,
    SCENE_TOPIC,
    SCHEMAS,
    SENT_TOPIC,
    TELEMETRY_TOPIC,
    TF_TOPIC,
    TICK_TOPIC,
    VIDEO_TOPIC,
)
from pose2drone.runtime.records import Event, FrameRecord, TickRecord, strict_json
from pose2drone.config import Config, config_as_dict

# Images waiting for the encoder; one more is left out (a second of a loaded machine at 8 FPS).
IMAGE_QUEUE = 8
# The encoder thread's nice value above the process's: perception and control come first.
ENCODER_NICENESS = 5
# 1: JSON only, events on /event; 2: Foxglove's schemas, events on /log, monotonic log times;
# 3: Unix epoch log times through the anchor in /config's meta, the camera as H.264.
LOG_VERSION = 3
METADATA_NAME = "pose2drone"
logger = logging.getLogger(__name__)


def software_version() -> str:
    try:
        return importlib.metadata.version("pose2drone")
    except importlib.metadata.PackageNotFoundError:
        return "unknown"


def encode(payload: dict[str, Any]) -> bytes:
    return strict_json(payload).encode("utf-8")


class _GuardedSink:
    """The file the SDK writes into: a write error is caught here (the SDK would only log it), named
    through on_error, and from then on nothing more is written. It counts its own position, so the
    SDK's writer (told not to seek) sees the file it believes it wrote."""

    def __init__(self, file: BinaryIO, on_error: Callable[[OSError], None]) -> None:
        self._file = file
        self._on_error = on_error
        self._position = 0
        self.failed = False

    def write(self, data: bytes | bytearray) -> int:
        if not self.failed:
            self._guard(self._file.write, data)
        self._position += len(data)
        return len(data)

    def seek(self, offset: int, whence: int = 0) -> int:
        return self._position  # only ever asked where it is (disable_seeking)

    def flush(self) -> None:
        if not self.failed:
            self._guard(self._file.flush)

    def close(self) -> None:
        try:
            self._file.close()
        except OSError:
            pass  # the buffered rest cannot be written either

    def _guard(self, call: Callable[..., Any], *args: Any) -> None:
        try:
            call(*args)
        except OSError as exc:
            self.failed = True
            self._on_error(exc)


class FlightLog:
    """Thread-safe: the perception thread writes frames while the control thread writes ticks
    and events. Creating the file raises OSError where it cannot be created; nothing after does.
    `context`: the SDK context its channels log to (a live server may join it). meta: what the
    flight is (backend, vehicle, user, source, mode), into /config and the file's metadata.
    anchor: the clocks' link (a test's fixed one; by default read now). video_tap(t, unit): handed
    every H.264 access unit the log stores, on the thread that stores it (the V-key recording)."""

    def __init__(self, path: Path, config: Config, meta: dict[str, str], anchor: WallAnchor | None = None,
                 video_tap: Callable[[float, bytes], None] | None = None) -> None:
        self.path = Path(path)
        self._video_tap = video_tap
        app = config.app
        self.anchor = anchor or WallAnchor.now()
        self._flush_s = app.log_flush_s
        self._image_every, self._quality = app.log_image_every, app.log_image_quality
        self._h264 = H264Encoder(app.log_keyframe_s, app.log_video_profile) if app.log_video == "h264" else None
        # Re-entrant: the warning a write error logs comes straight back as an event through the
        # app's warning tap, on the same thread, while the failed write still holds the lock.
        self._lock = threading.RLock()
        self._failed: str | None = None
        self._closed = False
        self._sink = _GuardedSink(open(self.path, "wb"), self._stopped)
        self._flushed_at = time.monotonic()
        self.context = foxglove.Context()
        # Chunked (indexed for Foxglove's seeking), uncompressed (video does not shrink; no CPU for it):
        # a flush closes the chunk, so what was flushed is whole on disk.
        options = MCAPWriteOptions(compression=None, chunk_size=4 << 20, disable_seeking=True)
        self._writer = foxglove.open_mcap(self._sink, context=self.context, writer_options=options)
        c = self.context
        self._json = {topic: foxglove.Channel(topic, schema=schema, context=c)
                      for topic, schema in {**SCHEMAS, **PLOT_SCHEMAS}.items()}
        self._image = CompressedImageChannel(IMAGE_TOPIC, context=c) if self._h264 is None else None
        self._video = CompressedVideoChannel(VIDEO_TOPIC, context=c)
        self._annotations = ImageAnnotationsChannel(ANNOTATIONS_TOPIC, context=c)
        self._log = LogChannel(LOG_TOPIC, context=c)
        self._tf = FrameTransformChannel(TF_TOPIC, context=c)
        self._scene = SceneUpdateChannel(SCENE_TOPIC, context=c)
        self._frames = 0
        self.images_dropped = 0
        self._images: queue.Queue[tuple[float, np.ndarray] | None] = queue.Queue(IMAGE_QUEUE)
        self._encoder = threading.Thread(target=self._encode_images, name="flight-log-images", daemon=True)
        self._encoder.start()
        opened_t = self.anchor.monotonic_ns / 1e9
        with self._lock:
            self._guarded(self._writer.write_metadata, METADATA_NAME, {
                "start_time": self.anchor.local(opened_t).isoformat(timespec="milliseconds"),
                "software_version": software_version(), **meta})
            config_message = {"version": LOG_VERSION, "config": config_as_dict(config), "meta": dict(meta),
                              "anchor": self.anchor.as_meta()}
            self._guarded(self._add, self._json[CONFIG_TOPIC], opened_t, encode(config_message))
            self._guarded(self._flush, True)

    @property
    def failed(self) -> str | None:
        return self._failed

    def frame(self, record: FrameRecord, image: np.ndarray | None = None) -> None:
        """The perception record; with the camera image (every `log_image_every`th frame) as H.264
        or JPEG, and what perception made of it as annotations at the same time. The image must
        not change afterwards (the encoder thread reads it later). No image: the video comes
        through video(), or there is none."""
        data = encode(record.to_json())
        annotations = fm.image_annotations(record, self.anchor.wall_ns_at(record.t))
        if image is not None and self._image_every and self._frames % self._image_every == 0 and not self._closed:
            try:
                self._images.put_nowait((record.t, image))
            except queue.Full:
                self.images_dropped += 1
        self._frames += 1
        with self._lock:
            self._guarded(self._add, self._json[FRAME_TOPIC], record.t, data)
            self._guarded(self._add, self._annotations, record.t, annotations)
            self._guarded(self._flush, False)

    def _encode_images(self) -> None:
        try:
            os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), os.getpriority(os.PRIO_PROCESS, 0)
                           + ENCODER_NICENESS)  # Linux: this thread alone
        except (AttributeError, OSError):
            pass  # another system: the same priority as the flight's threads
        while (item := self._images.get()) is not None:
            t, image = item
            if self._h264 is not None:
                encoded = self._h264.encode(image, t)
                if encoded is not None:
                    self.video(t, encoded[0])
                continue
            picture = fm.jpeg(image, self._quality)
            if picture is not None:
                with self._lock:
                    self._guarded(self._add, self._image, t, fm.compressed_image(self.anchor.wall_ns_at(t), picture))

    def video(self, t: float, access_unit: bytes) -> None:
        """One H.264 access unit (Annex B) of the camera at monotonic time t, stored as given."""
        with self._lock:
            self._guarded(self._add, self._video, t, fm.compressed_video(self.anchor.wall_ns_at(t), access_unit))
        if self._video_tap is not None:
            self._video_tap(t, access_unit)

    @property
    def encodes_every_frame(self) -> bool:
        """True when every image frame() is given goes into the video as H.264 (the log's encoder)."""
        return self._h264 is not None and self._image_every == 1

    def request_keyframe(self) -> None:
        """The log's encoder makes its next picture a keyframe (none where it does not encode)."""
        if self._h264 is not None:
            self._h264.request_keyframe()

    def tick(self, record: TickRecord) -> None:
        payload = record.to_json()
        data = encode(payload)
        telemetry = {**payload["telemetry"], "mode": payload["mode"]}
        with self._lock:
            self._guarded(self._add, self._json[TICK_TOPIC], record.t, data)
            self._guarded(self._add, self._json[REQUESTED_TOPIC], record.t, encode(payload["requested"]))
            self._guarded(self._add, self._json[SENT_TOPIC], record.t, encode(payload["sent"]))
            self._guarded(self._add, self._json[TELEMETRY_TOPIC], record.t, encode(telemetry))
            self._guarded(self._flush, False)

    def event(self, event: Event) -> None:
        data = fm.log_line(event, self.anchor.wall_ns_at(event.t))
        with self._lock:
            self._guarded(self._add, self._log, event.t, data)
            self._guarded(self._flush, False)

    def pose(self, t: float, vehicle: tuple[float, float, float, float],
             user: tuple[float, float, float] | None) -> None:
        """The vehicle (x, y, z m, yaw deg) and the user (x, y m, height m) in the world, where the
        backend knows them (the simulator)."""
        ns = self.anchor.wall_ns_at(t)
        transform, update = fm.vehicle_transform(ns, *vehicle), fm.scene(ns, vehicle, user)
        with self._lock:
            self._guarded(self._add, self._tf, t, transform)
            self._guarded(self._add, self._scene, t, update)

    def flush_if_due(self) -> None:
        with self._lock:
            self._guarded(self._flush, False)

    def close(self) -> None:
        """Writes the images still queued, the summary and footer; safe to call twice."""
        if self._encoder.is_alive():
            self._images.put(None)
            self._encoder.join()
            if self.images_dropped:
                self.event(Event(time.monotonic(), "warning", f"{self.images_dropped} camera images left out of the "
                                 "log: the image encoder fell behind (a loaded machine; [app] log_image_every thins "
                                 "them)", {"images_dropped": self.images_dropped}))
        with self._lock:
            if self._closed:
                return
            self._closed = True
            try:
                self._writer.close()  # with a failed sink, the footer goes nowhere
            except Exception as exc:  # noqa: BLE001 - the SDK's own error: the flight is not its business
                self._stopped(OSError(str(exc)))
            self._sink.close()

    def _add(self, channel: Any, t: float, message: Any) -> None:
        """message: bytes for our JSON channels, the message object for Foxglove's typed ones."""
        channel.log(message, log_time=self.anchor.wall_ns_at(t))

    def _flush(self, now: bool) -> None:
        if now or time.monotonic() - self._flushed_at >= self._flush_s:
            self._writer.flush()
            self._sink.flush()
            self._flushed_at = time.monotonic()

    def _stopped(self, exc: OSError) -> None:
        if self._failed is None:
            self._failed = f"{type(exc).__name__}: {exc}"
            logger.warning("flight log %s stopped: %s", self.path, self._failed)

    def _guarded(self, write: Callable[..., None], *args: Any) -> None:
        """Runs one write under the lock unless the log has stopped."""
        if self._failed is None and not self._closed:
            write(*args)
