"""Atheris: any datagram on the Tello's reply or state port is a reply, a state, or dropped and
counted; garbage changes neither the state nor the setpoint (tests/fakes/garbage.py checks)."""

from __future__ import annotations

import logging
import sys
from pathlib import Path

import atheris

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
with atheris.instrument_imports(include=["bridges.tello_protocol", "bridges.tello_udp"]):
    from fakes.garbage import TelloGarbageRig

RIG = TelloGarbageRig()


def TestOneInput(data: bytes) -> None:
    RIG.feed(data)


if __name__ == "__main__":
    logging.disable(logging.WARNING)  # every dropped datagram is logged
    atheris.Setup(sys.argv, TestOneInput)
    atheris.Fuzz()
