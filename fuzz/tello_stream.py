"""Atheris: any datagrams into the Tello H.264 reassembly give pictures or counted drops, never an
error, and the bytes held without a picture never exceed the cap.

The input is cut into datagrams at the lengths it names itself; a fresh decoder per input keeps
every crash reproducible from its file alone.
"""

from __future__ import annotations

import sys

import atheris
import av  # noqa: F401  (imported uninstrumented: only the reassembly is ours)
import numpy as np

with atheris.instrument_imports(include=["pose2drone.video.tello_stream"]):
    from pose2drone.video.tello_stream import TelloStreamDecoder

DATAGRAM_BYTES = 256
MAX_PENDING_BYTES = 4096


def TestOneInput(data: bytes) -> None:
    fdp = atheris.FuzzedDataProvider(data)
    decoder = TelloStreamDecoder(DATAGRAM_BYTES, MAX_PENDING_BYTES)
    fed = 0
    while fdp.remaining_bytes():
        datagram = fdp.ConsumeBytes(fdp.ConsumeIntInRange(0, DATAGRAM_BYTES + 8))
        for image in decoder.feed(datagram):
            assert image.dtype == np.uint8 and image.ndim == 3 and image.shape[2] == 3
        fed += 1
        assert decoder._pending_bytes <= MAX_PENDING_BYTES
    assert decoder.datagrams_received == fed


if __name__ == "__main__":
    atheris.Setup(sys.argv, TestOneInput)
    atheris.Fuzz()
