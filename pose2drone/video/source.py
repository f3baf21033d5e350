"""The one interface every frame source honours, its error and its counters."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from types import TracebackType

from pose2drone.errors import UserError
from pose2drone.types import Frame

DEFAULT_READ_TIMEOUT_S = 1.0


class SourceError(UserError):
    """A source that cannot be opened at all (no such camera, file, folder or port)."""


@dataclass(frozen=True)
class SourceStats:
    """What a source produced and what it dropped; fields that do not apply to a source stay 0."""

    # Pictures decoded intact (corrupt ones are counted apart).
    frames_decoded: int = 0
    frames_delivered: int = 0
    # Decoded, then replaced by a newer frame before the consumer took it (live sources only).
    frames_dropped_stale: int = 0
    # Flagged by the decoder as concealed (missing or damaged data), never delivered.
    frames_corrupt: int = 0
    datagrams_received: int = 0
    # Empty, or starting a chunk run without an H.264 start code.
    datagrams_bad: int = 0
    datagrams_oversized: int = 0
    decode_errors: int = 0
    decoder_resets: int = 0
    files_unreadable: int = 0
    # A live source that has had no new frame for longer than its stall timeout.
    stalled: bool = False
    ended: bool = False
    # Why a live source's reader stopped on its own, when it did.
    failure: str = ""


class FrameSource(ABC):
    """Yields Frames. read() never blocks longer than its timeout and returns None when it has
    nothing; `ended` says whether more can come. Use as a context manager, or call close()."""

    # Live sources (camera, drone) hand out only the newest frame and drop the stale ones;
    # recorded sources (file, folder) hand out every frame in order, as fast as they are read.
    live: bool = False
    # Frames are unrelated photos, so a consumer must not track people from one to the next.
    independent_frames: bool = False
    # A recording played back as a live camera: its end is the end of a flight, not a fault.
    recording: bool = False

    @abstractmethod
    def read(self, timeout: float = DEFAULT_READ_TIMEOUT_S) -> Frame | None:
        """The next frame (live: the newest not yet delivered), or None after `timeout` seconds."""

    @property
    @abstractmethod
    def ended(self) -> bool:
        """True once no further frame can come (end of file, closed, camera gone)."""

    @abstractmethod
    def stats(self) -> SourceStats: ...

    def pass_video(self, sink: Callable[[float, bytes], None]) -> bool:
        """A source that receives H.264 (the Tello) hands each access unit to sink(t, unit) as
        received and returns True; any other has no stream to hand and returns False."""
        return False

    @abstractmethod
    def close(self) -> None:
        """Release the device or file and stop any reader thread; safe to call twice."""

    def __iter__(self) -> Iterator[Frame]:
        while not self.ended:
            frame = self.read()
            if frame is not None:
                yield frame

    def __enter__(self) -> FrameSource:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
