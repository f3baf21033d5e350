"""`pose2drone sitl-check` flown against the fake PX4 / ArduPilot vehicle on loopback."""

from __future__ import annotations

import argparse
import json
import re
import time
from pathlib import Path

import pytest
from fakes.loopback import LOOPBACK, free_udp_port
from fakes.fake_vehicle import FakeVehicle

from bridges.mavlink_protocol import Autopilot
from pose2drone import cli
from pose2drone.commands import sitl_check as command


def main(argv: list[str]) -> int:
    """`pose2drone` with this command alone, so other commands' imports cannot break its tests."""
    parser = argparse.ArgumentParser(prog="pose2drone")
    parser.add_argument("--config")
    command.register(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    return int(args.run(args))


def test_the_command_is_registered() -> None:
    assert "pose2drone.commands.sitl_check" in cli.COMMAND_MODULES

HANG_GUARD_S = 30.0  # stops a hang; paces nothing
FAST = ["--speed", "4.0", "--json"]  # 0.25 s legs: the fake flies what it is told at once


def config_file(tmp_path: Path) -> str:
    path = tmp_path / "fast.toml"
    path.write_text("[mavlink]\nconnect_timeout_s = 2.0\nack_timeout_s = 0.3\ntakeoff_timeout_s = 3.0\n"
                    "land_timeout_s = 3.0\noffboard_prime_s = 1.1\n")  # fmt: skip
    return str(path)


def sitl_check(tmp_path: Path, autopilot: Autopilot, capsys: pytest.CaptureFixture[str], fake_setup=None,  # type: ignore[no-untyped-def]
               settled=None):
    """settled(fake): what the vehicle must come to after the check, waited for before it stops."""
    with FakeVehicle(autopilot.value) as fake:
        port = free_udp_port()
        fake.add_peer((LOOPBACK, port))
        if fake_setup:
            fake_setup(fake)
        code = main(["--config", config_file(tmp_path), "sitl-check", "--backend", autopilot.value,
                     "--connect", f"udpin:{LOOPBACK}:{port}", *FAST])  # fmt: skip
        deadline = time.monotonic() + HANG_GUARD_S
        while settled is not None and not settled(fake) and time.monotonic() < deadline:
            time.sleep(0.01)
        report = json.loads(capsys.readouterr().out)
        return code, report, fake


@pytest.mark.parametrize("autopilot", list(Autopilot))
def test_a_full_smoke_flight_passes_every_step(tmp_path: Path, autopilot: Autopilot, capsys) -> None:  # type: ignore[no-untyped-def]
    # The check's land is done at the autopilot's on-the-ground report (under 5 cm on the fake);
    # the disarm follows it, as PX4's and ArduPilot's auto-disarm after landing do.
    code, report, fake = sitl_check(tmp_path, autopilot, capsys, settled=lambda f: not f.armed)
    assert code == 0 and report["passed"]
    assert [s["status"] for s in report["steps"]] == ["PASS"] * 7
    # The bridge's take-off returns once the vehicle is in the air at 90% of the 1.5 m asked for;
    # how much further it has climbed by the next telemetry read depends on the load.
    reported = re.search(r"height ([0-9.]+) m", report["steps"][1]["detail"])
    assert reported and 0.9 * 1.5 <= float(reported.group(1)) <= 1.5 + 0.1
    north, east, height, _ = fake.position()
    assert abs(north) < 0.2 and abs(east) < 0.2, "a square ends where it began"
    assert height < 0.05 and not fake.armed


def test_a_refused_step_fails_lands_and_skips_the_rest(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    code, report, fake = sitl_check(tmp_path, Autopilot.PX4, capsys, lambda f: f.deny_modes.add("OFFBOARD"))
    assert code == 1 and not report["passed"]
    statuses = [s["status"] for s in report["steps"]]
    assert statuses == ["PASS", "FAIL"] + ["SKIP"] * 5
    assert "OFFBOARD" in report["steps"][1]["detail"]
    assert fake.mode == "AUTO_LAND" and fake.height_m < 0.05


def test_the_wrong_autopilot_fails_at_connect(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    with FakeVehicle(Autopilot.ARDUPILOT.value) as fake:
        port = free_udp_port()
        fake.add_peer((LOOPBACK, port))
        code = main(["--config", config_file(tmp_path), "sitl-check", "--backend", "px4",
                     "--connect", f"udpin:{LOOPBACK}:{port}", *FAST])  # fmt: skip
    report = json.loads(capsys.readouterr().out)
    assert code == 1 and report["steps"][0]["status"] == "FAIL" and "ardupilot" in report["steps"][0]["detail"]


def test_nonsense_speed_is_refused_before_connecting(capsys) -> None:  # type: ignore[no-untyped-def]
    assert main(["sitl-check", "--backend", "px4", "--speed", "nan"]) == 2
    assert "--speed" in capsys.readouterr().err
