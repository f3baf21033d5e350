"""Tello SDK 2.0 texts: the rc command built from a setpoint, replies and the state string.

Pure functions, no sockets, so they are tested on their own and shared with the fake Tello.

rc a b c d: a = left(-)/right(+), b = back(-)/forward(+), c = down(-)/up(+), d = yaw
counter-clockwise(-)/clockwise(+), integers in -100..100. A value of 100 flies the axis at its
full-scale speed, which differs between Tellos and firmware (reported full-stick speeds range
from about 1 to 8 m/s); `FullScale` holds the values `pose2drone calibrate --backend tello`
measured, and until a drone is calibrated every stick is clamped to a conservative limit.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

from pose2drone.types import Setpoint, Telemetry

MAX_DATAGRAM = 1024  # Tello texts are short; anything longer is not from a Tello
RC_LIMIT = 100


@dataclass(frozen=True)
class FullScale:
    horizontal_mps: float = 1.0
    vertical_mps: float = 1.0
    yaw_dps: float = 100.0

    def __post_init__(self) -> None:
        for name in ("horizontal_mps", "vertical_mps", "yaw_dps"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"Tello full-scale {name} must be a positive number, got {value}")


def _stick(value: float, full_scale: float, limit: int) -> int:
    scaled = RC_LIMIT * value / full_scale
    rounded = math.copysign(math.floor(abs(scaled) + 0.5), scaled)  # half away from zero
    return int(max(-limit, min(limit, rounded)))


def rc_values(setpoint: Setpoint, scale: FullScale, limit: int = RC_LIMIT) -> tuple[int, int, int, int]:
    """The four sticks for a setpoint, each clamped to ±limit (≤ RC_LIMIT)."""
    limit = min(limit, RC_LIMIT)
    return (
        _stick(setpoint.right, scale.horizontal_mps, limit),
        _stick(setpoint.forward, scale.horizontal_mps, limit),
        _stick(setpoint.up, scale.vertical_mps, limit),
        _stick(setpoint.yaw_rate_dps, scale.yaw_dps, limit),
    )


def setpoint_for_sticks(values: tuple[int, int, int, int], scale: FullScale) -> Setpoint:
    """The setpoint that rc_values turns back into exactly these sticks (calibration flies by stick)."""
    a, b, c, d = values
    return Setpoint(
        forward=b / RC_LIMIT * scale.horizontal_mps,
        right=a / RC_LIMIT * scale.horizontal_mps,
        up=c / RC_LIMIT * scale.vertical_mps,
        yaw_rate_dps=d / RC_LIMIT * scale.yaw_dps,
    )


def rc_command(values: tuple[int, int, int, int]) -> bytes:
    return ("rc " + " ".join(str(int(v)) for v in values)).encode("ascii")


class Reply(enum.Enum):
    OK = "ok"
    ERROR = "error"  # "error", "error Motor stop", "error Not joystick", ...
    UNKNOWN_COMMAND = "unknown command"
    OTHER = "other"  # a value (read commands) or text we do not know; never taken as success


def decode_reply(data: bytes) -> str | None:
    """The reply text, or None for a datagram no Tello sends (oversized, binary, not UTF-8)."""
    if len(data) > MAX_DATAGRAM:
        return None
    try:
        text = data.decode("utf-8").strip()
    except UnicodeDecodeError:
        return None
    if not text or not text.isprintable():
        return None
    return text


def classify_reply(text: str) -> Reply:
    lowered = text.lower()
    if lowered == "ok":
        return Reply.OK
    if lowered.startswith("error"):
        return Reply.ERROR
    if lowered.startswith("unknown command"):
        return Reply.UNKNOWN_COMMAND
    return Reply.OTHER


def _number(text: str) -> int | float | str:
    try:
        return int(text)
    except ValueError:
        pass
    try:
        value = float(text)
    except ValueError:
        return text
    return value if math.isfinite(value) else text


# Without these the state cannot become Telemetry; every SDK 2.0 state string carries them.
REQUIRED_STATE_KEYS = ("bat", "h", "tof")


def parse_state(data: bytes) -> dict[str, int | float | str] | None:
    """`pitch:0;roll:0;...;bat:87;...;` as a dict of numbers (text where not a number).

    None for anything that is not a well-formed state string: oversized, binary, a field without
    `key:value`, an empty key, or a required key missing or not a number.
    """
    if len(data) > MAX_DATAGRAM:
        return None
    try:
        text = data.decode("ascii").strip()
    except UnicodeDecodeError:
        return None
    state: dict[str, int | float | str] = {}
    for field in text.split(";"):
        field = field.strip()
        if not field:
            continue
        key, sep, value = field.partition(":")
        if not sep or not key.isidentifier() or not value:
            return None
        state[key] = _number(value)
    for key in REQUIRED_STATE_KEYS:
        if not isinstance(state.get(key), (int, float)):
            return None
    return state


def state_telemetry(state: dict[str, int | float | str], link_alive: bool, t: float, in_air: bool,
                    armed: bool) -> Telemetry:
    """Tello state to Telemetry. `h` (cm, barometric height above the take-off point) is the height
    shown, `tof` (cm, the range sensor) beside it; whether it flies is judged elsewhere (tello_air)."""
    return Telemetry(
        battery_pct=float(state["bat"]),
        height_m=float(state["h"]) / 100.0,
        armed=armed,
        in_air=in_air,
        link_alive=link_alive,
        vehicle="tello",
        t=t,
        range_m=float(state["tof"]) / 100.0,
        extra=dict(state),
    )
