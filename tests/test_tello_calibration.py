"""`pose2drone calibrate --backend tello` against the fake Tello flying a known true scale."""

from __future__ import annotations

import json
import tomllib

import pytest
from fakes.harnesses import TelloHarness
from fakes.loopback import free_udp_ports

from bridges.tello_calibration import CalibrationPlan, calibrate
from bridges.tello_protocol import FullScale
from bridges.tello_udp import TelloBackend
from pose2drone.cli import main
from pose2drone.commands.calibrate import set_table_keys
from pose2drone.config import ConfigError, load_config
from pose2drone.types import Setpoint

TRUE_SCALE = FullScale(horizontal_mps=2.5, vertical_mps=2.5, yaw_dps=60.0)
UNCALIBRATED = dict(calibrated_on="", full_scale_horizontal_mps=1.0, full_scale_vertical_mps=1.0,
                    full_scale_yaw_dps=100.0)  # fmt: skip
FAST_PLAN = CalibrationPlan(sticks=(40, -40), step_s=1.0, settle_s=0.2)


def loopback_config(tmp_path, tello: TelloHarness) -> str:
    """A user's config that points the bridge at the fake (no calibration in it yet)."""
    path = tmp_path / "config.toml"
    c = tello.config
    path.write_text(
        "# my settings\n[tello]\n"
        f'host = "{c.host}"\ncommand_port = {c.command_port}\nlocal_host = "{c.local_host}"\n'
        f"state_port = {c.state_port}\nlink_timeout_s = {c.link_timeout_s}\n\n[app]\nfault_hold_s = 1.5\n"
    )
    return str(path)


def test_uncalibrated_sticks_are_clamped_and_say_so() -> None:
    with TelloHarness(true_scale=TRUE_SCALE, **UNCALIBRATED) as tello:
        tello.backend.connect()
        tello.backend.takeoff()
        tello.backend.send(Setpoint(forward=5.0, yaw_rate_dps=-500.0))
        assert tello.wait_for(lambda: tello.fake.rc() == (0, 40, 0, -40))
        assert tello.backend.telemetry().extra["speed_scale"] == "uncalibrated"
        tello.backend.land()


def test_calibration_recovers_the_true_scale_and_then_flies_the_asked_speed(tmp_path, capsys) -> None:
    with TelloHarness(true_scale=TRUE_SCALE, **UNCALIBRATED) as tello:
        path = loopback_config(tmp_path, tello)
        code = main(["--config", path, "calibrate", "--backend", "tello", "--sticks", "40,-40", "--step", "1.0",
                     "--json"])  # fmt: skip
        assert code == 0
        figures = json.loads(capsys.readouterr().out)
        assert figures["forward_mps_at_rc_100"] == pytest.approx(2.5, rel=0.1)
        assert figures["right_mps_at_rc_100"] == pytest.approx(2.5, rel=0.1)
        assert figures["vertical_mps_at_rc_100"] == pytest.approx(2.5, rel=0.1)
        assert figures["yaw_dps_at_rc_100"] == pytest.approx(60.0, rel=0.1)
        assert figures["serial"] == tello.fake.serial
        assert not tello.fake.flying  # landed after measuring

        written = load_config(path)
        assert written.tello.calibrated and written.tello.calibrated_serial == tello.fake.serial
        assert written.app.fault_hold_s == 1.5  # the rest of the file kept
        assert tomllib.loads(open(path).read())["tello"]["host"] == tello.config.host

        calibrated = TelloBackend(written.tello)
        try:
            calibrated.connect()
            calibrated.takeoff()
            calibrated.send(Setpoint(forward=0.5))
            assert tello.wait_for(lambda: tello.fake.velocity()[0] > 0)
            assert tello.fake.velocity()[0] == pytest.approx(0.5, rel=0.1)
            assert calibrated.telemetry().extra["speed_scale"].startswith("calibrated ")
            calibrated.land()
        finally:
            calibrated.close()


def test_calibration_on_the_ground_refuses() -> None:
    with TelloHarness(true_scale=TRUE_SCALE, **UNCALIBRATED) as tello:
        tello.backend.connect()
        with pytest.raises(Exception, match="take off first"):
            calibrate(tello.backend, FAST_PLAN)
        assert tello.fake.rc() == (0, 0, 0, 0)


def test_table_keys_are_set_in_place_or_added() -> None:
    text = '[tello]\nhost = "x"  # mine\nrc_limit = 30\n\n[app]\nout_dir = "f"\n'
    updated = set_table_keys(text, "tello", {"rc_limit": 20, "calibrated_on": "2026-12-15"})
    assert tomllib.loads(updated) == {"tello": {"host": "x", "rc_limit": 20, "calibrated_on": "2026-12-15"},
                                      "app": {"out_dir": "f"}}  # fmt: skip
    assert tomllib.loads(set_table_keys("", "tello", {"calibrated_serial": "S1"})) == {"tello": {"calibrated_serial": "S1"}}


@pytest.mark.parametrize("bad", ["0", "101", "2.5"])
def test_rc_limit_must_be_a_stick_value(tmp_path, bad) -> None:
    path = tmp_path / "config.toml"
    path.write_text(f"[tello]\nrc_limit = {bad}\n")
    with pytest.raises(ConfigError, match=r"\[tello\] rc_limit"):
        load_config(path)


def test_no_tello_answering_is_one_line_and_exit_1(tmp_path, capsys) -> None:
    path = tmp_path / "config.toml"
    state_port, nobody = free_udp_ports(2)
    path.write_text(f'[tello]\nlocal_host = "127.0.0.1"\nstate_port = {state_port}\n'
                    "connect_timeout_s = 0.2\nretries = 0\n")  # fmt: skip
    code = main(["--config", str(path), "calibrate", "--backend", "tello", "--connect", f"127.0.0.1:{nobody}"])
    err = capsys.readouterr().err.strip()
    assert code == 1 and len(err.splitlines()) == 1 and "did not enter SDK mode" in err
    assert "calibrated_on" not in path.read_text()  # nothing written


@pytest.mark.parametrize("sticks", ["40,x", "0,10", "150"])
def test_bad_sticks_are_a_user_error(tmp_path, capsys, sticks) -> None:
    code = main(["--config", str(tmp_path / "none.toml"), "calibrate", "--backend", "tello", "--sticks", sticks])
    err = capsys.readouterr().err.strip()
    assert code == 2 and err.startswith("pose2drone: calibrate: --sticks")
