"""At connect the bridge reads the vehicle's own failsafe settings (PARAM_REQUEST_READ), reports
them (the `failsafe` property, the telemetry and so the HUD) and warns, one line each, about any
that makes a lost link unsafe. The fakes answer as PX4 (integers bytewise) and ArduPilot (C cast)."""

from __future__ import annotations

import logging
import math

import pytest
from fakes.harnesses import MavlinkHarness
from pymavlink.dialects.v20 import ardupilotmega as mav

from bridges.mavlink_failsafe import assess
from bridges.mavlink_protocol import Autopilot, decode_param
from pose2drone.hud.state import hud_state
from pose2drone.runtime.loop import ControlOutput
from pose2drone.control.modes import Mode
from pose2drone.control.safety import Action
from pose2drone.types import HOVER

INT32, REAL32, INT8 = mav.MAV_PARAM_TYPE_INT32, mav.MAV_PARAM_TYPE_REAL32, mav.MAV_PARAM_TYPE_INT8


def asked(rig: MavlinkHarness) -> set[str]:
    return {r.msg.param_id for r in rig.fake.messages("PARAM_REQUEST_READ")}  # type: ignore[attr-defined]


def unsafe_lines(caplog: pytest.LogCaptureFixture) -> list[str]:
    return [r.getMessage() for r in caplog.records if "unsafe if the link is lost" in r.getMessage()]


def test_px4_defaults_are_read_and_are_safe(caplog: pytest.LogCaptureFixture) -> None:
    with MavlinkHarness(Autopilot.PX4) as rig:
        rig.backend.connect()
        assert asked(rig) == {"COM_OF_LOSS_T", "COM_OBL_RC_ACT", "COM_RC_IN_MODE"}
        report = rig.backend.failsafe
        assert dict(report.values) == {"COM_OF_LOSS_T": 1.0, "COM_OBL_RC_ACT": 0.0, "COM_RC_IN_MODE": 3.0}
        assert report.warnings == () and unsafe_lines(caplog) == []
        assert rig.backend.telemetry().extra["failsafe"] == "COM_OF_LOSS_T=1 COM_OBL_RC_ACT=0 COM_RC_IN_MODE=3"


def test_px4_settings_that_make_a_lost_link_unsafe_are_each_one_warning(caplog: pytest.LogCaptureFixture) -> None:
    with MavlinkHarness(Autopilot.PX4) as rig:
        rig.fake.params.update({"COM_OF_LOSS_T": (10.0, REAL32), "COM_OBL_RC_ACT": (7, INT32),
                                "COM_RC_IN_MODE": (4, INT32)})  # fmt: skip
        rig.backend.connect()
        # 7 sent bytewise is a float of 1e-44; read as the integer it carries.
        assert rig.backend.failsafe.values["COM_OBL_RC_ACT"] == 7.0
        lines = unsafe_lines(caplog)
        assert len(lines) == 3 and all("\n" not in line for line in lines)
        assert any("COM_OF_LOSS_T=10" in line for line in lines)
        assert any("COM_OBL_RC_ACT=7 (Disarm)" in line for line in lines)
        assert any("COM_RC_IN_MODE=4" in line and "no RC pilot" in line for line in lines)
        assert not [r for r in caplog.records if r.exc_info]


def test_ardupilot_defaults_warn_that_no_gcs_failsafe_is_set(caplog: pytest.LogCaptureFixture) -> None:
    with MavlinkHarness(Autopilot.ARDUPILOT) as rig:
        rig.backend.connect()
        assert asked(rig) == {"GUID_TIMEOUT", "FS_GCS_ENABLE"}
        assert dict(rig.backend.failsafe.values) == {"GUID_TIMEOUT": 3.0, "FS_GCS_ENABLE": 0.0}
        (line,) = unsafe_lines(caplog)
        assert "FS_GCS_ENABLE=0" in line and "set 5 (Land)" in line


def test_ardupilot_with_a_land_failsafe_is_safe(caplog: pytest.LogCaptureFixture) -> None:
    with MavlinkHarness(Autopilot.ARDUPILOT) as rig:
        rig.fake.params["FS_GCS_ENABLE"] = (5, INT8)
        rig.backend.connect()
        assert rig.backend.failsafe.warnings == () and unsafe_lines(caplog) == []


def test_a_parameter_the_vehicle_does_not_have_is_unknown_and_connect_goes_on(caplog) -> None:  # type: ignore[no-untyped-def]
    with MavlinkHarness(Autopilot.PX4) as rig:
        del rig.fake.params["COM_RC_IN_MODE"]  # an older firmware: no answer, as PX4 gives none
        rig.backend.connect()
        assert rig.backend.failsafe.values["COM_RC_IN_MODE"] is None
        assert rig.backend.telemetry().extra["failsafe"].endswith("COM_RC_IN_MODE=?")
        (line,) = unsafe_lines(caplog)
        assert "COM_RC_IN_MODE unknown" in line
        tries = [r for r in rig.fake.messages("PARAM_REQUEST_READ") if r.msg.param_id == "COM_RC_IN_MODE"]  # type: ignore[attr-defined]
        assert len(tries) == 1 + rig.config.retries  # asked again, then given up


def test_the_hud_state_carries_the_settings_and_their_warnings() -> None:
    with MavlinkHarness(Autopilot.ARDUPILOT) as rig:
        rig.backend.connect()
        telemetry = rig.backend.telemetry()
    out = ControlOutput(HOVER, HOVER, Mode.GESTURE, Action.HOVER, "hovering")
    state = hud_state(out, telemetry, None, now=1.0, backend="ardupilot", fps=0.0, latency_ms=None,
                      last_gesture=None, warnings=[], photo=None, fault=None)  # fmt: skip
    assert state["telemetry"]["failsafe"] == "GUID_TIMEOUT=3 FS_GCS_ENABLE=0"
    assert len(state["telemetry"]["failsafe_warnings"]) == 1


@pytest.mark.parametrize(("autopilot", "raw", "param_type", "value"), [
    (Autopilot.PX4, 1.0, REAL32, 1.0),
    (Autopilot.PX4, 1e-44, INT32, 7.0),  # the float whose bytes are the int32 7
    (Autopilot.ARDUPILOT, 5.0, INT8, 5.0),
])  # fmt: skip
def test_param_values_are_decoded_as_each_autopilot_encodes_them(autopilot, raw, param_type, value) -> None:  # type: ignore[no-untyped-def]
    assert decode_param(autopilot, raw, param_type) == value


def test_assess_judges_only_what_is_known() -> None:
    report = assess(Autopilot.ARDUPILOT, {"GUID_TIMEOUT": 5.0, "FS_GCS_ENABLE": 1.0})
    assert len(report.warnings) == 1 and "GUID_TIMEOUT=5" in report.warnings[0]
    assert assess(Autopilot.PX4, {"COM_OF_LOSS_T": math.nan, "COM_OBL_RC_ACT": 4.0, "COM_RC_IN_MODE": 0.0}).warnings == ()
