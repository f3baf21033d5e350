"""MAVLink facts the bridge and the fake vehicle share: modes, frames, the velocity type mask.

Pure data and functions, no connection. Sources: the MAVLink common message set, PX4's
`px4_custom_mode.h` and mavlink_receiver (offboard), ArduPilot Copter's mode numbers and
"Copter Commands in Guided Mode".

Body-frame velocity, as each autopilot reads SET_POSITION_TARGET_LOCAL_NED:
- PX4: MAV_FRAME_BODY_NED (8): vx forward, vy right along the current heading, vz down (the
  frame MAVSDK's set_velocity_body uses).
- ArduPilot Copter: MAV_FRAME_BODY_OFFSET_NED (9): velocity relative to the current heading,
  forward, right, down (its docs name this frame for body velocities).
Both: yaw_rate in rad/s, positive clockwise seen from above (NED z points down).
"""

from __future__ import annotations

import enum
import math
import struct
from types import MappingProxyType

from pymavlink.dialects.v20 import ardupilotmega as mav

from pose2drone.types import Setpoint

# Ignore position, acceleration and yaw; use velocity and yaw rate (bits 0-2, 6-8, 10 set).
VELOCITY_YAW_RATE_MASK = (
    mav.POSITION_TARGET_TYPEMASK_X_IGNORE
    | mav.POSITION_TARGET_TYPEMASK_Y_IGNORE
    | mav.POSITION_TARGET_TYPEMASK_Z_IGNORE
    | mav.POSITION_TARGET_TYPEMASK_AX_IGNORE
    | mav.POSITION_TARGET_TYPEMASK_AY_IGNORE
    | mav.POSITION_TARGET_TYPEMASK_AZ_IGNORE
    | mav.POSITION_TARGET_TYPEMASK_YAW_IGNORE
)

FORCE_DISARM = 21196  # MAV_CMD_COMPONENT_ARM_DISARM param2: disarm even in flight


class Autopilot(enum.Enum):
    PX4 = "px4"
    ARDUPILOT = "ardupilot"

    @classmethod
    def from_heartbeat(cls, autopilot: int) -> Autopilot | None:
        return {mav.MAV_AUTOPILOT_PX4: cls.PX4, mav.MAV_AUTOPILOT_ARDUPILOTMEGA: cls.ARDUPILOT}.get(autopilot)

    @property
    def mav_autopilot(self) -> int:
        return mav.MAV_AUTOPILOT_PX4 if self is Autopilot.PX4 else mav.MAV_AUTOPILOT_ARDUPILOTMEGA

    @property
    def body_frame(self) -> int:
        return mav.MAV_FRAME_BODY_NED if self is Autopilot.PX4 else mav.MAV_FRAME_BODY_OFFSET_NED


# PX4 custom_mode: main mode in bits 16-23, sub mode in bits 24-31 (px4_custom_mode.h).
PX4_MAIN_AUTO = 4
PX4_MAIN_OFFBOARD = 6
PX4_SUB_TAKEOFF = 2
PX4_SUB_LOITER = 3
PX4_SUB_LAND = 6
PX4_MODES = MappingProxyType({
    (1, 0): "MANUAL",
    (2, 0): "ALTCTL",
    (3, 0): "POSCTL",
    (PX4_MAIN_AUTO, 1): "AUTO_READY",
    (PX4_MAIN_AUTO, PX4_SUB_TAKEOFF): "AUTO_TAKEOFF",
    (PX4_MAIN_AUTO, PX4_SUB_LOITER): "AUTO_LOITER",
    (PX4_MAIN_AUTO, 4): "AUTO_MISSION",
    (PX4_MAIN_AUTO, 5): "AUTO_RTL",
    (PX4_MAIN_AUTO, PX4_SUB_LAND): "AUTO_LAND",
    (5, 0): "ACRO",
    (PX4_MAIN_OFFBOARD, 0): "OFFBOARD",
    (7, 0): "STABILIZED",
})

# ArduPilot Copter flight modes (custom_mode is the mode number).
COPTER_MODES = MappingProxyType({
    0: "STABILIZE", 1: "ACRO", 2: "ALT_HOLD", 3: "AUTO", 4: "GUIDED", 5: "LOITER",
    6: "RTL", 7: "CIRCLE", 9: "LAND", 16: "POSHOLD", 17: "BRAKE",
})  # fmt: skip
COPTER_GUIDED = 4
COPTER_LAND = 9


def px4_custom_mode(main: int, sub: int = 0) -> int:
    return (main << 16) | (sub << 24)


def px4_mode_parts(custom_mode: int) -> tuple[int, int]:
    return (custom_mode >> 16) & 0xFF, (custom_mode >> 24) & 0xFF


def mode_name(autopilot: Autopilot, custom_mode: int) -> str:
    if autopilot is Autopilot.PX4:
        parts = px4_mode_parts(custom_mode)
        return PX4_MODES.get(parts, f"PX4_{parts[0]}_{parts[1]}")
    return COPTER_MODES.get(custom_mode, f"COPTER_{custom_mode}")


def set_mode_params(autopilot: Autopilot, mode: str) -> tuple[float, float, float]:
    """MAV_CMD_DO_SET_MODE param1..3 for a named mode of this autopilot."""
    flag = float(mav.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED)
    if autopilot is Autopilot.PX4:
        for (main, sub), name in PX4_MODES.items():
            if name == mode:
                return flag, float(main), float(sub)
    else:
        for number, name in COPTER_MODES.items():
            if name == mode:
                return flag, float(number), 0.0
    raise ValueError(f"{autopilot.value} has no mode {mode!r}")


def body_velocity(setpoint: Setpoint) -> tuple[float, float, float, float]:
    """(vx, vy, vz, yaw_rate) for SET_POSITION_TARGET_LOCAL_NED in a body frame: z down, rad/s."""
    return setpoint.forward, setpoint.right, 0.0 - setpoint.up, math.radians(setpoint.yaw_rate_dps)


_INTEGER_PARAMS = frozenset({
    mav.MAV_PARAM_TYPE_UINT8, mav.MAV_PARAM_TYPE_INT8, mav.MAV_PARAM_TYPE_UINT16, mav.MAV_PARAM_TYPE_INT16,
    mav.MAV_PARAM_TYPE_UINT32, mav.MAV_PARAM_TYPE_INT32,
})  # fmt: skip


def decode_param(autopilot: Autopilot, raw: float, param_type: int) -> float:
    """A PARAM_VALUE's value: PX4 carries an integer's bytes in the float field
    (MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_BYTEWISE), ArduPilot the integer cast to a float (C_CAST)."""
    if autopilot is Autopilot.PX4 and param_type in _INTEGER_PARAMS:
        signed = param_type in (mav.MAV_PARAM_TYPE_INT8, mav.MAV_PARAM_TYPE_INT16, mav.MAV_PARAM_TYPE_INT32)
        return float(int.from_bytes(struct.pack("<f", raw), "little", signed=signed))
    return float(raw)


def result_name(result: int) -> str:
    entry = mav.enums["MAV_RESULT"].get(result)
    return entry.name if entry is not None else f"MAV_RESULT {result}"
