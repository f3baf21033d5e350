"""Camera frames as H.264 for the log (foxglove.CompressedVideo): libx264 through PyAV, tuned for
a reader that seeks and a flight that must not wait.

- zerolatency: no B-frames and no lookahead, so each frame comes out as one access unit at once;
- baseline profile (or main): what every H.264 decoder, Foxglove's in the browser too, plays;
- Annex B with the SPS and PPS repeated before every keyframe: a reader can start at any of them;
- a keyframe forced whenever keyframe_s has passed since the last, by the frames' own times (the
  log gets frames at perception's uneven rate, so a count of frames would not bound the gap);
- a constant QP within each keyframe interval, chosen from the last interval's bit rate
  (interval_rate.py): x264's own rate control (CRF, VBV) needs its half-resolution lookahead,
  about a fifth of the encoder's CPU at 960×720;
- motion searched on luma alone (chroma-me off): a log's colours need no motion of their own;
- one encoder thread: the flight's threads need the other cores more than x264 does.
A frame whose size differs from the first is scaled to it (the stream has one size)."""

from __future__ import annotations

from fractions import Fraction

import av
import cv2
import numpy as np

from pose2drone.flightlog.interval_rate import IntervalRate

TIME_BASE = Fraction(1, 1000)  # milliseconds
PROFILES = {"baseline": "Baseline", "main": "Main"}


class H264Encoder:
    """Pure (no thread): encode() one BGR image, get its access unit back (None if x264 failed)."""

    def __init__(self, keyframe_s: float = 1.5, profile: str = "baseline",
                 rate: IntervalRate | None = None) -> None:
        self._keyframe_s = keyframe_s
        self._profile = PROFILES[profile]
        self._rate = rate or IntervalRate()
        self._codec: av.codec.context.CodecContext | None = None
        self._codec_qp = -1
        self._size: tuple[int, int] = (0, 0)
        self._first_t = 0.0
        self._last_key_t: float | None = None
        self._rate_t = 0.0  # where the span the rate is measured over began
        self._last_pts = -1
        self._key_wanted = False

    @property
    def qp(self) -> int:
        """The QP of the interval being encoded."""
        return self._rate.qp

    def request_keyframe(self) -> None:
        """The next frame is a keyframe (a recording that starts now need not wait keyframe_s)."""
        self._key_wanted = True

    def encode(self, image: np.ndarray, t: float) -> tuple[bytes, bool] | None:
        """The access unit (Annex B) and whether it is a keyframe, for the image captured at t."""
        if self._codec is None:
            height, width = image.shape[:2]
            self._size = (width - width % 2, height - height % 2)  # 4:2:0 wants even sizes
            self._first_t = self._rate_t = t
        width, height = self._size
        if image.shape[1] != width or image.shape[0] != height:
            image = cv2.resize(image, (width, height))
        key = self._key_wanted or self._last_key_t is None or t - self._last_key_t >= self._keyframe_s
        if key:
            self._key_wanted = False
            self._last_key_t = t
            # Only a whole interval's rate is worth a choice: a keyframe asked for early (a
            # recording starting) would make a few frames' rate all keyframe.
            if t - self._rate_t >= self._keyframe_s:
                self._rate.interval_ended(t - self._rate_t)
                self._rate_t = t
            if self._rate.qp != self._codec_qp:  # a new interval at a new QP: an encoder for it
                self._codec = self._open(self._rate.qp)
        # Wrapped, not copied: x264 copies the picture in before encode() returns.
        frame = av.VideoFrame.from_numpy_buffer(cv2.cvtColor(image, cv2.COLOR_BGR2YUV_I420), format="yuv420p")
        # Monotonic pts, even for two frames within one millisecond.
        frame.pts = self._last_pts = max(self._last_pts + 1, round((t - self._first_t) / TIME_BASE))
        frame.time_base = TIME_BASE
        if key:
            frame.pict_type = av.video.frame.PictureType.I
        try:
            packets = self._codec.encode(frame)  # type: ignore[union-attr]
        except av.FFmpegError:
            return None
        data = b"".join(bytes(p) for p in packets)
        self._rate.add(len(data))
        return (data, key) if data else None

    def _open(self, qp: int) -> av.codec.context.CodecContext:
        codec = av.CodecContext.create("libx264", "w")
        codec.width, codec.height = self._size
        codec.pix_fmt = "yuv420p"
        codec.time_base = TIME_BASE
        codec.profile = self._profile
        codec.thread_count = 1
        codec.options = {"preset": "ultrafast", "tune": "zerolatency", "qp": str(qp),
                         "x264-params": "repeat-headers=1:keyint=infinite:scenecut=0:chroma-me=0"}
        self._codec_qp = qp
        return codec
