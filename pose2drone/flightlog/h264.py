"""Camera frames as H.264 for the log (foxglove.CompressedVideo): libx264 through PyAV, tuned for
a reader that seeks and a flight that must not wait.

- zerolatency: no B-frames and no lookahead, so each frame comes out as one access unit at once;
- baseline profile (or main): what every H.264 decoder, Foxglove's in the browser too, plays;
- Annex B with the SPS and PPS repeated before every keyframe: a reader can start at any of them;
- a keyframe forced whenever keyframe_s has passed since the last, by the frames' own times (the
  log gets frames at perception's uneven rate, so a count of frames would not bound the gap);
- the bit rate capped (VBV) at max_kbps, so a busy scene cannot blow up the file;
- motion searched on luma alone (chroma-me off): a log's colours need no motion of their own;
- one encoder thread: the flight's threads need the other cores more than x264 does.
A frame whose size differs from the first is scaled to it (the stream has one size)."""

from __future__ import annotations

from fractions import Fraction

import av
import cv2
import numpy as np

TIME_BASE = Fraction(1, 1000)  # milliseconds
PROFILES = {"baseline": "Baseline", "main": "Main"}


class H264Encoder:
    """Pure (no thread): encode() one BGR image, get its access unit back (None if x264 failed)."""

    def __init__(self, keyframe_s: float = 1.5, profile: str = "baseline", crf: int = 28,
                 max_kbps: int = 1400) -> None:
        self._keyframe_s = keyframe_s
        self._profile = PROFILES[profile]
        self._crf = crf
        self._max_kbps = max_kbps
        self._codec: av.codec.context.CodecContext | None = None
        self._size: tuple[int, int] = (0, 0)
        self._first_t = 0.0
        self._last_key_t: float | None = None
        self._last_pts = -1
        self._key_wanted = False

    def request_keyframe(self) -> None:
        """The next frame is a keyframe (a recording that starts now need not wait keyframe_s)."""
        self._key_wanted = True

    def encode(self, image: np.ndarray, t: float) -> tuple[bytes, bool] | None:
        """The access unit (Annex B) and whether it is a keyframe, for the image captured at t."""
        if self._codec is None:
            self._open(image, t)
        width, height = self._size
        if image.shape[1] != width or image.shape[0] != height:
            image = cv2.resize(image, (width, height))
        # Wrapped, not copied: x264 copies the picture in before encode() returns.
        frame = av.VideoFrame.from_numpy_buffer(cv2.cvtColor(image, cv2.COLOR_BGR2YUV_I420), format="yuv420p")
        # Monotonic pts, even for two frames within one millisecond.
        frame.pts = self._last_pts = max(self._last_pts + 1, round((t - self._first_t) / TIME_BASE))
        frame.time_base = TIME_BASE
        key = self._key_wanted or self._last_key_t is None or t - self._last_key_t >= self._keyframe_s
        if key:
            self._key_wanted = False
            frame.pict_type = av.video.frame.PictureType.I
            self._last_key_t = t
        try:
            packets = self._codec.encode(frame)  # type: ignore[union-attr]
        except av.FFmpegError:
            return None
        data = b"".join(bytes(p) for p in packets)
        return (data, key) if data else None

    def _open(self, image: np.ndarray, t: float) -> None:
        height, width = image.shape[:2]
        self._size = (width - width % 2, height - height % 2)  # 4:2:0 wants even sizes
        codec = av.CodecContext.create("libx264", "w")
        codec.width, codec.height = self._size
        codec.pix_fmt = "yuv420p"
        codec.time_base = TIME_BASE
        codec.profile = self._profile
        codec.thread_count = 1
        rate = f"vbv-maxrate={self._max_kbps}:vbv-bufsize={self._max_kbps}"
        codec.options = {"preset": "ultrafast", "tune": "zerolatency", "crf": str(self._crf),
                         "x264-params": f"repeat-headers=1:keyint=infinite:scenecut=0:chroma-me=0:{rate}"}
        self._codec = codec
        self._first_t = t
