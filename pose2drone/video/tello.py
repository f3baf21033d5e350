"""The Tello's video: H.264 over UDP (port 11111 after `streamon`), decoded on the reader thread."""

from __future__ import annotations

import socket
import threading
import time
from collections.abc import Callable

from pose2drone.config import VideoConfig
from pose2drone.video.live import LiveSource
from pose2drone.video.source import SourceError, SourceStats
from pose2drone.video.tello_stream import TelloStreamDecoder

# Larger than any datagram, so an oversized one is seen whole and counted, not cut to size.
_RECV_BYTES = 65536
# How often the reader looks at its stop flag while no datagram comes.
_POLL_S = 0.1


class TelloVideoSource(LiveSource):
    def __init__(
        self,
        host: str = VideoConfig.tello_video_host,
        port: int = VideoConfig.tello_video_port,
        *,
        datagram_bytes: int = VideoConfig.tello_datagram_bytes,
        max_pending_bytes: int = VideoConfig.tello_max_pending_bytes,
        socket_buffer_bytes: int = VideoConfig.tello_socket_buffer_bytes,
        stall_timeout_s: float = VideoConfig.stall_timeout_s,
    ) -> None:
        """Listens on host:port (port 0: an ephemeral one, see `address`)."""
        super().__init__(f"tello-video:{port}", stall_timeout_s)
        self._decoder = TelloStreamDecoder(datagram_bytes, max_pending_bytes)
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            self._sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, socket_buffer_bytes)
            self._sock.bind((host, port))
        except OSError as exc:
            self._sock.close()
            raise SourceError(f"cannot listen for Tello video on {host}:{port}: {exc}") from None
        self._sock.settimeout(_POLL_S)
        self.address: tuple[str, int] = self._sock.getsockname()
        self._video_sink: Callable[[float, bytes], None] | None = None
        self._start()

    def pass_video(self, sink: Callable[[float, bytes], None]) -> bool:
        """Hands every H.264 access unit, as received, to sink(arrival time, unit) on the reader
        thread (the flight log keeps the drone's own stream: no re-encoding)."""
        self._video_sink = sink
        self._decoder.keep_units = True
        return True

    def _read_loop(self, stop: threading.Event) -> None:
        while not stop.is_set():
            try:
                datagram = self._sock.recv(_RECV_BYTES)
            except TimeoutError:
                continue
            # Arrival of the datagram that let the parser close the picture: the closest to
            # capture time there is (one frame late, see tello_stream).
            t = time.monotonic()
            images = self._decoder.feed(datagram)
            if self._video_sink is not None:
                for unit in self._decoder.take_units():
                    self._video_sink(t, unit)
            for image in images:
                self._slot.put(image, t)

    def _release(self) -> None:
        self._sock.close()

    def _own_stats(self) -> SourceStats:
        d = self._decoder
        return SourceStats(
            datagrams_received=d.datagrams_received,
            datagrams_bad=d.datagrams_bad,
            datagrams_oversized=d.datagrams_oversized,
            frames_corrupt=d.frames_corrupt,
            decode_errors=d.decode_errors,
            decoder_resets=d.decoder_resets,
        )
