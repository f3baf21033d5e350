"""The HUD's feed: the newest frame with its overlays as one JPEG, and the newest state as JSON.

The app offers every frame and never waits; one thread of the feed's own draws and encodes, and
only while somebody watches. Newest wins everywhere: at most one frame waits to be encoded and
one JPEG is kept, so memory stays bounded whatever the viewers do."""

from __future__ import annotations

import contextlib
import json
import logging
import math
import threading
import time
from collections.abc import Iterator
from typing import Any

import cv2
import numpy as np

from pose2drone.runtime.records import FrameRecord
from pose2drone.config import AppConfig
from pose2drone.perception.drawing import LIMBS, draw_skeleton
from pose2drone.types import Box, Skeleton, User

log = logging.getLogger(__name__)

USER_COLOUR = (0, 215, 255)  # BGR amber: the user stands out from the red/blue limbs of everyone


def _scale(image: np.ndarray) -> int:
    return max(1, round(max(image.shape[:2]) / 640))  # as draw_skeleton scales its lines


def _draw_halo(image: np.ndarray, skeleton: Skeleton, thickness: int) -> None:
    """A thick band under the user's limbs; the usual skeleton is drawn on top of it."""
    for a, b in LIMBS:
        if skeleton.seen(a) and skeleton.seen(b):
            p, q = skeleton.xy[a].round().astype(int), skeleton.xy[b].round().astype(int)
            cv2.line(image, tuple(p), tuple(q), USER_COLOUR, thickness, cv2.LINE_AA)


def _draw_head_box(image: np.ndarray, box: Box, thickness: int) -> None:
    corners = (box.x0, box.y0, box.x1, box.y1)
    limit = 4 * max(image.shape[:2])
    if all(math.isfinite(c) and abs(c) <= limit for c in corners):
        x0, y0, x1, y1 = (round(c) for c in corners)
        cv2.rectangle(image, (x0, y0), (x1, y1), USER_COLOUR, thickness, cv2.LINE_AA)


def _drawable(skeleton: Skeleton, image: np.ndarray) -> Skeleton:
    """The skeleton without joints far beyond the image (a wild estimate cannot be cast to pixels)."""
    limit = 4 * max(image.shape[:2])
    wild = np.abs(np.nan_to_num(skeleton.xy, nan=0.0)).max(axis=1) > limit
    if not wild.any():
        return skeleton
    return Skeleton(skeleton.xy, np.where(wild, 0.0, skeleton.confidence), skeleton.track_id)


def _is_user(skeleton: Skeleton, user: User | None) -> bool:
    if user is None:
        return False
    return skeleton is user.skeleton or (skeleton.track_id >= 0 and skeleton.track_id == user.skeleton.track_id)


def draw_overlays(image: np.ndarray, record: FrameRecord) -> None:
    """Draws in place: every skeleton, the user highlighted with name, identity state and head box."""
    scale = _scale(image)
    user = record.user
    for skeleton in record.skeletons:
        if not _is_user(skeleton, user):
            draw_skeleton(image, _drawable(skeleton, image), f"#{skeleton.track_id}")
    if user is not None:
        skeleton = _drawable(user.skeleton, image)
        _draw_halo(image, skeleton, 6 * scale)
        _draw_head_box(image, user.head_box, 2 * scale)
        draw_skeleton(image, skeleton, f"{user.name or 'user'} ({user.state.value}) {record.view}")


def _json_safe(value: Any) -> Any:
    """NaN and infinities become null: browsers reject them in JSON."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    return value


class HudFeed:
    """Frames in (offer), JPEGs out (next_jpeg); state in (set_state), JSON out (state_json).
    A server counts its video viewers with `watching()`: without any, nothing is drawn or encoded."""

    def __init__(self, config: AppConfig) -> None:
        self._params = [cv2.IMWRITE_JPEG_QUALITY, config.hud_jpeg_quality]
        self._min_interval = 1.0 / config.hud_max_fps  # caps the encoder's share of the CPU beside the pose model
        self._cond = threading.Condition()
        self._pending: tuple[np.ndarray, FrameRecord | None] | None = None
        self._jpeg: bytes | None = None
        self._seq = 0
        self._viewers = 0
        self._closed = False
        self._state = b"null"
        self._state_served = True  # whether a viewer has fetched the newest state
        self.frame_warnings = 0  # frames that could not be drawn or encoded (each logged)
        self._thread = threading.Thread(target=self._run, name="hud-feed", daemon=True)
        self._thread.start()

    # --- the app's side -------------------------------------------------------------------

    def offer(self, image: np.ndarray, record: FrameRecord | None) -> None:
        """Never blocks and never copies: the feed keeps a reference to the newest frame only
        (frames are messages, nobody writes into them after they are sent)."""
        with self._cond:
            self._pending = (image, record)
            if self._viewers:
                self._cond.notify_all()

    def set_state(self, state: dict[str, Any]) -> None:
        try:
            encoded = json.dumps(_json_safe(state), allow_nan=False, separators=(",", ":")).encode()
        except (TypeError, ValueError) as exc:
            log.warning("HUD state is not JSON-able, kept the previous one: %s", exc)
            return
        with self._cond:
            self._state = encoded
            self._state_served = False

    def wait_state_served(self, timeout: float) -> bool:
        """Until a viewer has fetched the newest state (a last word before closing); False on timeout."""
        with self._cond:
            return self._cond.wait_for(lambda: self._state_served, timeout)

    @property
    def viewers(self) -> int:
        with self._cond:
            return self._viewers

    def close(self) -> None:
        with self._cond:
            self._closed = True
            self._cond.notify_all()
        self._thread.join()

    # --- the server's side ----------------------------------------------------------------

    @contextlib.contextmanager
    def watching(self) -> Iterator[None]:
        """One video viewer for as long as the block runs."""
        with self._cond:
            self._viewers += 1
            self._cond.notify_all()
        try:
            yield
        finally:
            with self._cond:
                self._viewers -= 1
                if not self._viewers:
                    self._jpeg = None  # a later viewer must not see a stale frame first

    def next_jpeg(self, after_seq: int, timeout: float) -> tuple[int, bytes] | None:
        """The newest JPEG once it is newer than after_seq; None on timeout or when closed.
        Frames a slow caller missed are skipped, never queued."""
        with self._cond:
            ready = self._cond.wait_for(
                lambda: self._closed or (self._jpeg is not None and self._seq > after_seq), timeout)
            if not ready or self._closed or self._jpeg is None:
                return None
            return self._seq, self._jpeg

    def state_json(self) -> bytes:
        with self._cond:
            self._state_served = True
            self._cond.notify_all()
            return self._state

    @property
    def closed(self) -> bool:
        with self._cond:
            return self._closed

    # --- the feed's thread ----------------------------------------------------------------

    def _run(self) -> None:
        while True:
            with self._cond:
                self._cond.wait_for(lambda: self._closed or (self._pending is not None and self._viewers > 0))
                if self._closed:
                    return
                image, record = self._pending
                self._pending = None
            started = time.monotonic()
            jpeg = self._render(image, record)
            with self._cond:
                if jpeg is not None and self._viewers:
                    self._seq += 1
                    self._jpeg = jpeg
                    self._cond.notify_all()
                self._cond.wait_for(lambda: self._closed, self._min_interval - (time.monotonic() - started))

    def _render(self, image: np.ndarray, record: FrameRecord | None) -> bytes | None:
        if not isinstance(image, np.ndarray) or image.dtype != np.uint8 or image.ndim != 3 or image.shape[2] != 3 \
                or image.size == 0:
            self._warn("not an H×W×3 uint8 image")
            return None
        canvas = image.copy()
        if record is not None:
            try:
                draw_overlays(canvas, record)
            except (cv2.error, ValueError, OverflowError, AttributeError, TypeError) as exc:
                self._warn(f"overlay failed, frame shown without it: {exc}")
                canvas = image.copy()
        ok, buffer = cv2.imencode(".jpg", canvas, self._params)
        if not ok:
            self._warn("JPEG encoding failed")
            return None
        return buffer.tobytes()

    def _warn(self, why: str) -> None:
        self.frame_warnings += 1
        log.warning("HUD frame: %s", why)
