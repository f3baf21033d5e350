"""The log video's rate control (interval_rate.py, h264.py): one QP per keyframe interval, chosen
from the last interval's rate, so a busy scene is brought back to the target and an easy one is
kept at its best quality; the stream stays one decodable stream across the encoders it reopens."""

from __future__ import annotations

import av
import numpy as np
import pytest

from pose2drone.flightlog.h264 import H264Encoder
from pose2drone.flightlog.interval_rate import MAX_QP, IntervalRate

FPS = 30


def _interval(rate: IntervalRate, kbps: float, seconds: float = 1.5) -> int:
    rate.add(round(kbps * 1000 / 8 * seconds))
    rate.interval_ended(seconds)
    return rate.qp


def test_four_times_the_target_raises_the_qp_by_twelve() -> None:
    assert _interval(IntervalRate(target_kbps=500, qp=30), 2000) == 42


def test_a_rate_within_the_dead_band_keeps_the_qp() -> None:
    rate = IntervalRate(target_kbps=500, qp=30, dead_band=1.4)
    assert [_interval(rate, kbps) for kbps in (690, 360, 500)] == [30, 30, 30]


@pytest.mark.parametrize(("kbps", "qp"), [(10, 26), (10**7, MAX_QP)])
def test_the_qp_stays_within_its_bounds(kbps: float, qp: int) -> None:
    assert _interval(IntervalRate(target_kbps=500, min_qp=26, qp=36), kbps) == qp


def test_each_choice_counts_only_its_own_interval() -> None:
    rate = IntervalRate(target_kbps=500, qp=30)
    _interval(rate, 4000)
    assert _interval(rate, 500) == rate.qp == 30 + 18


def _grainy(count: int, seed: int = 0) -> list[np.ndarray]:
    """A busy scene: a gradient under heavy sensor-like noise, which no QP of 26 keeps small."""
    rng = np.random.default_rng(seed)
    base = np.linspace(0, 255, 320, dtype=np.float32)[None, :, None].repeat(240, 0).repeat(3, 2)
    return [np.clip(base + rng.normal(0, 25, base.shape), 0, 255).astype(np.uint8) for _ in range(count)]


def test_a_busy_scene_is_brought_to_the_target_and_decodes_to_every_frame() -> None:
    target = 300.0
    encoder = H264Encoder(keyframe_s=1.0, rate=IntervalRate(target_kbps=target, min_qp=26, qp=26, dead_band=1.4))
    units, qps = [], []
    for i, image in enumerate(_grainy(4 * FPS)):
        out = encoder.encode(image, 10.0 + i / FPS)
        assert out is not None
        units.append(out)
        qps.append(encoder.qp)
    first, last = (sum(len(data) for data, _ in units[s * FPS:(s + 1) * FPS]) * 8 / 1000 for s in (0, 3))
    assert first > 2 * target  # the first second at QP 26 overshoots ...
    assert last <= 1.4 * target  # ... and by the fourth the rate is back within the band
    # The QP changes only where a keyframe starts an interval (a new encoder, parameter sets first).
    assert all(units[i][1] for i in range(1, len(qps)) if qps[i] != qps[i - 1])
    codec = av.CodecContext.create("h264", "r")
    pictures = [p for data, _ in units for packet in codec.parse(data) for p in codec.decode(packet)]
    pictures += [p for packet in codec.parse(b"") for p in codec.decode(packet)] + list(codec.decode(None))
    assert len(pictures) == len(units) and {(p.width, p.height) for p in pictures} == {(320, 240)}


def test_a_keyframe_asked_for_early_does_not_choose_a_qp() -> None:
    encoder = H264Encoder(keyframe_s=1.0, rate=IntervalRate(target_kbps=50, qp=30))
    images = _grainy(10)
    for i, image in enumerate(images[:5]):
        encoder.encode(image, i / FPS)
    encoder.request_keyframe()  # a recording starting: a keyframe now, all keyframe in its rate
    out = encoder.encode(images[5], 5 / FPS)
    assert out is not None and out[1] and encoder.qp == 30
