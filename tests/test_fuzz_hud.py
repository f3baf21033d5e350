"""Fuzz: no request, built or raw, breaks the HUD's server or presses a key it should not.

The properties live in fakes/garbage.py (HudGarbageRig), shared with fuzz/hud_server.py.
"""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from fakes.garbage import HudGarbageRig, HudRequest
from hypothesis import given, settings
from hypothesis import strategies as st

from hud_stand_in import TOKEN

FUZZ = settings(derandomize=True, max_examples=250, deadline=None)

# Raw bytes near HTTP, so http.server's parsing is reached, not only its first refusal.
http_like = st.lists(
    st.sampled_from([b"GET", b"POST", b" ", b"/api/key", b"/api/state", b"/video.mjpg", b"HTTP/1.1", b"HTTP/0.9",
                     b"\r\n", b"\n", b"Host: 127.0.0.1", b"Content-Length: 5", b"Content-Type: application/json",
                     b"Expect: 100-continue", b":", b"\x00", b"\xff", b'{"key": "t"}']),
    max_size=24,
).map(b"".join)  # fmt: skip
raw_bytes = st.one_of(st.binary(max_size=4096), http_like)


@pytest.fixture(scope="module", params=[None, TOKEN], ids=["open", "token"])
def rig(request: pytest.FixtureRequest) -> Iterator[HudGarbageRig]:
    rig = HudGarbageRig(request.param)
    yield rig
    rig.close()


@FUZZ
@given(data=st.data())
def test_built_requests_press_only_when_every_rule_holds(rig, data):
    request = rig.request(lambda options: data.draw(st.sampled_from(options)),
                          lambda size: data.draw(st.binary(max_size=size)))
    rig.feed(request.wire, request)


@FUZZ
@given(raw=raw_bytes)
def test_raw_bytes_get_a_4xx_or_nothing_and_the_server_keeps_serving(rig, raw):
    rig.feed(raw)


def test_a_well_formed_press_gets_through(rig):
    """The built requests can pass every rule, so the properties above are not vacuous."""
    choose_first = rig.request(lambda options: options[0], lambda size: b"")
    assert choose_first.key is not None
    rig.feed(choose_first.wire, choose_first)
    assert rig.hud.presses.keys[-1] == choose_first.key


@pytest.mark.parametrize("length", ["+12", "1_2", "\u0661\u0662", "12.0", "0x0c"])
def test_a_content_length_only_int_would_read_presses_nothing(rig, length):
    """The server once took int()'s word for it: "+12" and "1_2" read as 12 and pressed the key."""
    wire = (f"POST /api/key HTTP/1.1\r\nHost: 127.0.0.1:{rig.port}\r\nContent-Type: application/json\r\n"
            + "".join(f"{name}: {value}\r\n" for name, value in rig.auth.items())
            + f"Content-Length: {length}\r\n\r\n").encode() + b'{"key": "t"}'
    rig.feed(wire, HudRequest(wire, key=None, refused=True))
