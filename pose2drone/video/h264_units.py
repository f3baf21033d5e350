"""H.264 access units (Annex B) as they arrive, looked into without decoding: which NAL units a
unit holds, so a recording can start where a decoder can (an IDR picture, ITU-T H.264 7.4.1.2.4:
the SPS and PPS before it)."""

from __future__ import annotations

import re

NAL_IDR = 5
NAL_SPS = 7
_START_CODE = re.compile(b"\x00\x00\x01")  # the 4-byte start code ends with it; emulation prevention keeps it out of payloads


def nal_types(unit: bytes) -> list[int]:
    """The nal_unit_type of each NAL unit in the access unit, in order."""
    return [unit[m.end()] & 0x1F for m in _START_CODE.finditer(unit) if m.end() < len(unit)]


def starts_stream(unit: bytes) -> bool:
    """True for a unit a decoder can start at: its SPS (and PPS) and an IDR picture."""
    types = nal_types(unit)
    return NAL_SPS in types and NAL_IDR in types
