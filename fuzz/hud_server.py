"""Atheris: requests to the HUD's HTTP server over loopback, built or raw, and the server's rules.

An input whose first byte is odd is built into a request from the choices in tests/fakes/garbage.py
(method, path, Host, Origin, Sec-Fetch-Site, Content-Type, token, Content-Length lies, bodies), so
the rules behind the Host check are reached; an even one goes to the socket as it is. Bit 1 picks a
server with a token or one without. HudGarbageRig checks that nothing escapes a handler, refusals
are 4xx, only a well-formed same-origin key press reaches press(), and the server keeps serving
with no thread left behind.
"""

from __future__ import annotations

import sys
from pathlib import Path

import atheris

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
with atheris.instrument_imports(include=["pose2drone.hud", "http.server"]):
    from fakes.garbage import HudGarbageRig
    from hud_stand_in import TOKEN

RIGS = (HudGarbageRig(None), HudGarbageRig(TOKEN))


def TestOneInput(data: bytes) -> None:
    if not data:
        return
    rig = RIGS[data[0] >> 1 & 1]
    if data[0] & 1:
        fdp = atheris.FuzzedDataProvider(data[1:])
        request = rig.request(fdp.PickValueInList, lambda size: fdp.ConsumeBytes(fdp.ConsumeIntInRange(0, size)))
        rig.feed(request.wire, request)
    else:
        rig.feed(data[1:])


if __name__ == "__main__":
    atheris.Setup(sys.argv, TestOneInput)
    atheris.Fuzz()
