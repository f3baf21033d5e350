"""The Tello's raw H.264 elementary stream, datagram by datagram, into BGR images.

The drone splits its byte stream into datagrams of 1460 bytes; a shorter one ends a chunk run
(a frame or a NAL unit), so the next datagram starts with an Annex-B start code. No sequence
numbers exist, so loss shows only as damaged pictures: FFmpeg's parser finds the pictures in the
byte stream whatever the datagram boundaries, and its decoder conceals damage and starts clean
again at the next keyframe. The pictures it flags as corrupt are dropped and counted; it flags
only some, so a lossy link still yields smeared pictures. No method raises on bad input.

Pass-through (keep_units): the access units the parser finds are kept as received, for the
flight log to store without decoding and re-encoding them; joined, they are the stream itself.

A stream joined midway (the app started after `streamon`, or a decoder reset) begins with
P-slices whose parameter sets and references never came: nothing reaches the codec before the
first SPS, so waiting for it is neither an error nor a concealed picture.

Latency: the parser closes a picture when the next one starts, so a picture is decoded when the
first datagram of the following one arrives (one frame interval, 33 ms at 30 fps). Closing it at
the end of a chunk run would save that, but a run may end between two slices of one picture.
"""

from __future__ import annotations

import av
import numpy as np

from pose2drone.config import VideoConfig

_START_CODES = (b"\x00\x00\x01", b"\x00\x00\x00\x01")
_START_CODE = _START_CODES[0]  # the 4-byte one ends in it
_SPS = 7  # nal_unit_type of a sequence parameter set (ITU-T H.264, table 7-1)


class TelloStreamDecoder:
    """Pure: no socket, no thread. Feed every datagram in arrival order; read the counters."""

    def __init__(
        self,
        datagram_bytes: int = VideoConfig.tello_datagram_bytes,
        max_pending_bytes: int = VideoConfig.tello_max_pending_bytes,
    ) -> None:
        self._datagram_bytes = datagram_bytes
        self._max_pending_bytes = max_pending_bytes
        self._codec = _new_decoder()
        self._pending_bytes = 0
        self._run_starts = True
        self._synced = False  # an SPS has reached the codec since it was made
        self._carry = b""  # before that, the tail of the last datagram: a start code may straddle two
        self.datagrams_received = 0
        self.datagrams_bad = 0
        self.datagrams_oversized = 0
        self.frames_corrupt = 0
        self.decode_errors = 0
        self.decoder_resets = 0
        self.keep_units = False
        self._units: list[bytes] = []

    def take_units(self) -> list[bytes]:
        """The access units (Annex B, as received) completed since the last call, oldest first;
        kept only while keep_units is set."""
        units, self._units = self._units, []
        return units

    def flush_units(self) -> list[bytes]:
        """At the stream's end: the last access unit too (the parser holds it until the next starts)."""
        try:
            packets = self._codec.parse(b"")
        except av.error.FFmpegError:
            packets = []
        return self.take_units() + ([bytes(p) for p in packets] if self.keep_units else [])

    def feed(self, datagram: bytes) -> list[np.ndarray]:
        """The pictures (H×W×3 uint8 BGR) this datagram completed, oldest first; often none."""
        self.datagrams_received += 1
        if len(datagram) > self._datagram_bytes:
            self.datagrams_oversized += 1
            return []
        if not datagram:
            self.datagrams_bad += 1
            return []
        # Still fed to the parser: it skips to the next start code by itself, and a drone whose
        # chunking differs from the expected size must keep streaming, only counted.
        if self._run_starts and not datagram.startswith(_START_CODES):
            self.datagrams_bad += 1
        self._run_starts = len(datagram) < self._datagram_bytes
        data = datagram if self._synced else self._from_first_sps(datagram)
        return self._decode(self._parse(data)) if data else []

    def _from_first_sps(self, datagram: bytes) -> bytes:
        data = self._carry + datagram
        at = data.find(_START_CODE)
        while 0 <= at < len(data) - len(_START_CODE):
            if data[at + len(_START_CODE)] & 0x1F == _SPS:
                self._synced, self._carry = True, b""
                four_byte = at > 0 and data[at - 1] == 0  # its start code whole: the log keeps it as sent
                return data[at - four_byte :]
            at = data.find(_START_CODE, at + 1)
        self._carry = data[-(len(_START_CODE)) :]
        return b""

    def _parse(self, data: bytes) -> list[av.Packet]:
        try:
            packets = self._codec.parse(data)
        except av.error.FFmpegError:
            self.decode_errors += 1
            return []
        self._pending_bytes = 0 if packets else self._pending_bytes + len(data)
        if self.keep_units:
            self._units += [bytes(p) for p in packets]
        if self._pending_bytes > self._max_pending_bytes:
            self._reset()
        return packets

    def _decode(self, packets: list[av.Packet]) -> list[np.ndarray]:
        images = []
        for packet in packets:
            try:
                frames = self._codec.decode(packet)
            except av.error.FFmpegError:
                self.decode_errors += 1
                continue
            for frame in frames:
                if frame.is_corrupt:
                    self.frames_corrupt += 1
                else:
                    images.append(frame.to_ndarray(format="bgr24"))
        return images

    def _reset(self) -> None:
        """Drop everything buffered; decoding resumes at the next parameter sets and keyframe."""
        self._codec = _new_decoder()
        self._pending_bytes = 0
        self._synced, self._carry = False, b""
        self.decoder_resets += 1


def _new_decoder() -> av.codec.context.CodecContext:
    codec = av.CodecContext.create("h264", "r")
    # Frame threading would hold pictures back by a frame per thread; slices cost no latency.
    codec.thread_type = "SLICE"
    return codec
