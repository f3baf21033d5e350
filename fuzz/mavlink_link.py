"""Atheris: datagrams into the MAVLink link over loopback, through pymavlink's parser and ours.

Random bytes rarely pass a CRC, so an input whose first byte is odd is framed as a valid packet
(message id, source and payload from the input) to reach the message handling behind the CRC.
tests/fakes/garbage.py checks that nothing raises, nothing is sent, garbage changes no state.
"""

from __future__ import annotations

import logging
import sys
from pathlib import Path

import atheris

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
with atheris.instrument_imports(include=["bridges", "pymavlink"]):
    from pymavlink.dialects.v20 import ardupilotmega as mav

    from fakes.garbage import MavlinkGarbageRig, mavlink_frame

RIG = MavlinkGarbageRig()
MESSAGE_IDS = sorted(mav.mavlink_map)


def TestOneInput(data: bytes) -> None:
    if data[:1] and data[0] & 1:
        fdp = atheris.FuzzedDataProvider(data[1:])
        msgid = fdp.PickValueInList(MESSAGE_IDS)
        source = (fdp.PickValueInList([1, 2, 255]), fdp.PickValueInList([1, 0, 191]))
        data = mavlink_frame(msgid, fdp.ConsumeBytes(255), source, fdp.ConsumeIntInRange(0, 255))
    RIG.feed(data)


if __name__ == "__main__":
    logging.disable(logging.WARNING)  # every dropped message is logged
    atheris.Setup(sys.argv, TestOneInput)
    atheris.Fuzz()
