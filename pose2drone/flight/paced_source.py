"""A recording played as a camera would deliver it: frame k is 'captured' at start + k/fps, the
reader gets the newest captured frame, and the recording can loop, and each of its images can be
held for several frames (a folder of photos played as a video of people holding still). This is
how `fly` runs the live pipeline on footage or photos.

A reader slower than fps either gets every frame anyway, the recording slowing to the reader's
pace (the default: on a loaded machine a recorded gesture still lasts its frames, so what the
recording shows still happens), or, with drop_late, only the newest, the older ones dropped as a
real camera would.

With still_until_played, the recording waits for play(): until then the camera shows an empty
scene (black frames of the recording's size, captured now), so that what watches it (the
supervisor's fresh-frame rule for a takeoff) sees a live camera, and nothing in the recording
happens before the vehicle can act on it."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

import numpy as np

from pose2drone.types import Frame
from pose2drone.video.source import DEFAULT_READ_TIMEOUT_S, FrameSource, SourceStats

# A recording of at most this many pixels in all is kept decoded, so loops cost no decoding.
CACHE_LIMIT_BYTES = 512 * 1024 * 1024


class PacedSource(FrameSource):
    live = True
    recording = True

    def __init__(self, open_recording: Callable[[], FrameSource], fps: float, loops: int = 1, repeat: int = 1,
                 clock: Callable[[], float] = time.monotonic, drop_late: bool = False,
                 still_until_played: bool = False) -> None:
        """loops: how many times the recording plays (0: for ever); repeat: frames per image."""
        if fps <= 0 or repeat < 1 or loops < 0:
            raise ValueError(f"expected fps > 0, repeat >= 1, loops >= 0; got {fps}, {repeat}, {loops}")
        self._repeat = repeat
        self._drop_late = drop_late
        self._held: np.ndarray | None = None
        self._held_left = 0
        self._open = open_recording
        self._fps = fps
        self._loops = loops
        self._clock = clock
        self._inner: FrameSource | None = open_recording()
        self._cache: list[np.ndarray] | None = []
        self._cached_bytes = 0
        self._played = 0  # images handed out of the recording, over all loops
        self._loop = 0
        self._position = 0  # within this loop
        self._start: float | None = None
        self._delivered = 0
        self._dropped = 0
        self._ended = False
        self._closed = threading.Event()
        self._still = still_until_played
        self._blank: np.ndarray | None = None
        self._still_start: float | None = None
        self._still_frames = 0  # delivered while still; the recording's indexes follow them

    def _next_image(self) -> np.ndarray | None:
        """The next frame's image: the held one again, or the recording's next."""
        if self._held_left == 0:
            self._held = self._recording_next()
            self._held_left = self._repeat
        self._held_left -= 1
        return self._held

    def _recording_next(self) -> np.ndarray | None:
        """The recording's next image, looping as configured; None once it is over."""
        while True:
            if self._inner is not None:
                frame = self._inner.read(DEFAULT_READ_TIMEOUT_S)
                if frame is not None:
                    self._remember(frame.image)
                    return frame.image
                if not self._inner.ended:
                    continue
                self._inner.close()
                self._inner = None
            elif self._cache is not None and self._position < len(self._cache):
                self._position += 1
                return self._cache[self._position - 1]
            if not self._next_loop():
                return None

    def _remember(self, image: np.ndarray) -> None:
        if self._cache is None:
            return
        self._cached_bytes += image.nbytes
        if self._cached_bytes > CACHE_LIMIT_BYTES:
            self._cache = None  # too long to keep: every loop decodes again
        else:
            self._cache.append(image)

    def _next_loop(self) -> bool:
        self._loop += 1
        if self._loops and self._loop >= self._loops:
            return False
        if self._played == 0 and (self._cache is None or not self._cache):
            return False  # an empty or unreadable recording would loop for ever
        self._position = 0
        if self._cache is None:
            self._inner = self._open()
        return True

    @property
    def still(self) -> bool:
        return self._still

    def play(self) -> None:
        """Start the recording now (any thread)."""
        self._still = False

    def _still_frame(self, now: float, timeout: float) -> Frame | None:
        if self._still_start is None:
            first = self._next_image()
            if first is None:
                return self._finish()
            self._held_left += 1  # the recording's first frame once it plays
            self._blank = np.zeros_like(first)
            self._still_start = now
        wait = self._still_start + self._still_frames / self._fps - now
        if wait > timeout or self._closed.wait(max(0.0, wait)):
            return None
        self._still_frames += 1
        self._delivered += 1
        return Frame(self._blank, self._clock(), self._still_frames - 1)  # type: ignore[arg-type]

    def read(self, timeout: float = DEFAULT_READ_TIMEOUT_S) -> Frame | None:
        if self._ended:
            return None
        now = self._clock()
        if self._still:
            return self._still_frame(now, timeout)
        if self._start is None:
            self._start = now
        due = int((now - self._start) * self._fps)  # frames captured by now: 0..due
        if self._played > due:  # the next frame is not captured yet
            wait = self._start + self._played / self._fps - now
            if wait > timeout or self._closed.wait(max(0.0, wait)):
                return None
        elif not self._drop_late:
            self._start = now - self._played / self._fps  # late: the recording waits for its reader
        else:
            skip = due - self._played
            for _ in range(skip):  # the camera moved on while we were busy: only the newest counts
                if self._next_image() is None:
                    return self._finish()
                self._played += 1
                self._dropped += 1
        image = self._next_image()
        if image is None:
            return self._finish()
        index = self._played
        self._played += 1
        self._delivered += 1
        return Frame(image, self._start + index / self._fps, self._still_frames + index)

    def _finish(self) -> None:
        self._ended = True
        return None

    @property
    def ended(self) -> bool:
        return self._ended

    def stats(self) -> SourceStats:
        return SourceStats(frames_decoded=self._played, frames_delivered=self._delivered,
                           frames_dropped_stale=self._dropped, ended=self._ended)

    def close(self) -> None:
        self._closed.set()
        self._ended = True
        if self._inner is not None:
            self._inner.close()
            self._inner = None
