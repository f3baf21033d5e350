"""The vehicle's own failsafe settings, which decide what it does when our setpoints or our link stop.

Read at connect (PARAM_REQUEST_READ) and judged here. The meanings, from each autopilot's
parameter reference (docs.px4.io/main/en/advanced_config/parameter_reference.html,
ardupilot.org/copter/docs/parameters.html):
- PX4 COM_OF_LOSS_T: seconds without setpoints before PX4 leaves OFFBOARD; until then it flies
  the last one. COM_OBL_RC_ACT: what it then does (0 Position, 1 Altitude, 2 Manual, 3 Return,
  4 Land, 5 Hold, 6 Terminate, 7 Disarm). COM_RC_IN_MODE: where pilot input may come from
  (0 RC only, 1 MAVLink joystick only, 2 RC and joystick with fallback, 3 RC or joystick, the
  first one kept, 4 no stick input at all).
- ArduPilot GUID_TIMEOUT: seconds without a GUIDED target before the copter stops; until then it
  flies the last one. FS_GCS_ENABLE: the ground-station failsafe (0 off, 1 RTL, 2 continue a
  mission in AUTO, 3 SmartRTL or RTL, 4 SmartRTL or Land, 5 Land, 6 auto DO_LAND_START or RTL).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

from bridges.mavlink_protocol import Autopilot

FAILSAFE_PARAMS = MappingProxyType({
    Autopilot.PX4: ("COM_OF_LOSS_T", "COM_OBL_RC_ACT", "COM_RC_IN_MODE"),
    Autopilot.ARDUPILOT: ("GUID_TIMEOUT", "FS_GCS_ENABLE"),
})  # fmt: skip
# The longest a vehicle may fly on our last setpoint once we stop: at our 1 m/s default speed limit
# ArduPilot's documented default (3 s) is 3 m, PX4's (1 s) 1 m.
MAX_BLIND_S = 3.0
_PX4_UNSAFE_ACTIONS = MappingProxyType({2: "Manual (no pilot may be holding the sticks)", 6: "Terminate", 7: "Disarm"})
_PX4_NO_STICKS = MappingProxyType({1: "MAVLink joystick only", 4: "stick input disabled"})


@dataclass(frozen=True)
class FailsafeReport:
    """What the vehicle will do when we stop; `values` None where it did not answer."""

    values: Mapping[str, float | None] = field(default_factory=dict)
    warnings: tuple[str, ...] = ()

    def summary(self) -> str:
        """One line for the console and the HUD, e.g. 'COM_OF_LOSS_T=1 COM_OBL_RC_ACT=0 ...'."""
        return " ".join(f"{name}={'?' if v is None else f'{v:g}'}" for name, v in self.values.items())


def assess(autopilot: Autopilot, values: Mapping[str, float | None]) -> FailsafeReport:
    """Each setting that makes a lost link unsafe, as one line saying what to set instead."""
    warnings = [f"{name} unknown: the vehicle did not answer; check it by hand before flying"
                for name, value in values.items() if value is None]  # fmt: skip
    if autopilot is Autopilot.PX4:
        loss_s, action, rc_mode = (values.get(n) for n in FAILSAFE_PARAMS[autopilot])
        if loss_s is not None and loss_s > MAX_BLIND_S:
            warnings.append(f"COM_OF_LOSS_T={loss_s:g}: PX4 flies on our last setpoint that long after we stop; "
                            f"set it to {MAX_BLIND_S:g} s or less")  # fmt: skip
        if action is not None and int(action) in _PX4_UNSAFE_ACTIONS:
            warnings.append(f"COM_OBL_RC_ACT={action:g} ({_PX4_UNSAFE_ACTIONS[int(action)]}) when we stop; "
                            "set 0 (Position), 4 (Land) or 5 (Hold)")  # fmt: skip
        if rc_mode is not None and int(rc_mode) in _PX4_NO_STICKS:
            warnings.append(f"COM_RC_IN_MODE={rc_mode:g} ({_PX4_NO_STICKS[int(rc_mode)]}): no RC pilot can "
                            "take over; set 0 or 3")  # fmt: skip
    else:
        timeout_s, gcs = (values.get(n) for n in FAILSAFE_PARAMS[autopilot])
        if timeout_s is not None and timeout_s > MAX_BLIND_S:
            warnings.append(f"GUID_TIMEOUT={timeout_s:g}: the copter flies on our last setpoint that long after we "
                            f"stop; set it to {MAX_BLIND_S:g} s or less")  # fmt: skip
        if gcs is not None and int(gcs) in (0, 2):
            warnings.append(f"FS_GCS_ENABLE={gcs:g}: a lost link leaves it hovering in GUIDED until its battery "
                            "failsafe; set 5 (Land) or 1 (RTL)")  # fmt: skip
    return FailsafeReport(dict(values), tuple(warnings))
