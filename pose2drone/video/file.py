"""A recorded video file, decoded with PyAV, every frame in order."""

from __future__ import annotations

import logging
from collections.abc import Iterator
from pathlib import Path

import av

from pose2drone.types import Frame
from pose2drone.video.source import DEFAULT_READ_TIMEOUT_S, FrameSource, SourceError, SourceStats

log = logging.getLogger(__name__)


class VideoFileSource(FrameSource):
    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        try:
            self._container = av.open(str(self.path))
        except (av.error.FFmpegError, OSError) as exc:
            raise SourceError(f"cannot open video {self.path}: {exc}") from None
        if not self._container.streams.video:
            self._container.close()
            raise SourceError(f"{self.path} holds no video stream")
        self._stream = self._container.streams.video[0]
        self._ended = False
        self._decoded = 0
        self._decode_errors = 0
        self._corrupt = 0
        self._frames = self._decode_all()

    def _decode_all(self) -> Iterator[Frame]:
        # Demux and decode packet by packet, so a damaged packet costs one picture, not the file.
        rate = float(self._stream.average_rate or 30)
        try:
            for packet in self._container.demux(self._stream):
                try:
                    pictures = packet.decode()
                except av.error.FFmpegError:
                    self._decode_errors += 1
                    continue
                for picture in pictures:
                    if picture.is_corrupt:  # concealed damage: better no picture than a wrong one
                        self._corrupt += 1
                        continue
                    index = self._decoded
                    self._decoded += 1
                    # The stream's own clock: frame spacing as recorded, whatever the read speed.
                    t = picture.time if picture.time is not None else index / rate
                    yield Frame(picture.to_ndarray(format="bgr24"), t, index)
        except av.error.FFmpegError as exc:  # a truncated or garbled container: end here
            self._decode_errors += 1
            log.warning("%s: stopped reading after %d frames: %s", self.path, self._decoded, exc)

    def read(self, timeout: float = DEFAULT_READ_TIMEOUT_S) -> Frame | None:
        """The next frame, or None at the end; a file never waits, so `timeout` is unused."""
        if self._ended:
            return None
        frame = next(self._frames, None)
        if frame is None:
            self.close()
        return frame

    @property
    def ended(self) -> bool:
        return self._ended

    def stats(self) -> SourceStats:
        return SourceStats(
            frames_decoded=self._decoded,
            frames_delivered=self._decoded,
            frames_corrupt=self._corrupt,
            decode_errors=self._decode_errors,
            ended=self._ended,
        )

    def close(self) -> None:
        if not self._ended:
            self._ended = True
            self._frames.close()
            self._container.close()
