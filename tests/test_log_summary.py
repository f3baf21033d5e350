"""`log summary` and `log plot` of real flights (the app against the simulated drone) that end the
ways a user ends them: Ctrl-C, and an emergency stop. The review must run to the vehicle on the
ground and name every command with its cause."""

from __future__ import annotations

import socket
import threading
from pathlib import Path

import pytest

from app_support import wait_until
from bridges.base import ConnectFailed
from conftest import DATA
from pose2drone.flight.flight import Flight, FlightOptions, FlightResult
from pose2drone.flightlog.plot import height_battery_figure, plot_log
from pose2drone.flightlog.reader import LogError, read_log, with_records
from pose2drone.flightlog.summary import format_summary, summarize
from pose2drone.config import load_config
from pose2drone.errors import UserError
from pose2drone.video.source import SourceError
from pose2drone.control.modes import Mode
from pose2drone.sim.wall_clock import WallClockSim

PHOTOS = DATA / "gestures" / "video"


def fly_until_airborne_then(tmp_path: Path, act) -> tuple[FlightResult, Path]:
    """A manual flight on the photos (looping), taken off at start; once in the air, act(flight)."""
    config = load_config()
    flight = Flight(config, FlightOptions(backend="sim", source=str(PHOTOS), out_dir=tmp_path, mode=Mode.MANUAL,
                                          takeoff=True, loops=0, hud=False, duration_s=60),
                    backend=WallClockSim(config))  # the simulated vehicle comes from the caller, as in `fly`
    done: dict[str, FlightResult] = {}
    runner = threading.Thread(target=lambda: done.update(result=flight.run()), daemon=True)
    runner.start()
    try:
        assert wait_until(lambda: flight.backend.telemetry().in_air, 20.0), "the sim drone never took off"
        act(flight)
    finally:
        runner.join(40.0)
        if runner.is_alive():
            flight.interrupt()
            runner.join(20.0)
    return done["result"], tmp_path / "flight.mcap"


def test_a_flight_ended_by_ctrl_c_lists_the_hold_and_the_land_with_their_cause(tmp_path: Path) -> None:
    result, path = fly_until_airborne_then(tmp_path, lambda flight: flight.interrupt())
    assert result.code == 130
    log = read_log(path)
    s = summarize(log)
    sent = [(c["command"], c["cause"]) for c in s["commands_sent"]]
    assert sent == [("takeoff", "--takeoff"), ("hold", "interrupted (Ctrl-C)"), ("land", "interrupted (Ctrl-C)")]
    assert s["commands"] == {"takeoff": 1, "hold": 1, "land": 1}
    assert s["ended_on_ground"] is True and log.ticks[-1]["telemetry"]["height_m"] == pytest.approx(0.0, abs=0.01)
    text = format_summary(s)
    assert "hold: interrupted (Ctrl-C)" in text and "land: interrupted (Ctrl-C)" in text
    # The plot runs to the last tick: the drone on the ground.
    figure = height_battery_figure(log)
    height = figure.axes[0].lines[0]
    start = log.anchor.local(min(r["t"] for r in (*log.frames, *log.ticks, *log.events)))
    assert figure.axes[-1].get_xlabel() == f"time (s) from {start.strftime('%H:%M:%S.%f')[:-4]} local time"
    start_t = min(r["t"] for r in (*log.frames, *log.ticks, *log.events))
    assert height.get_xdata()[-1] == pytest.approx(log.ticks[-1]["t"] - start_t)
    assert height.get_ydata()[-1] == pytest.approx(0.0, abs=0.01)
    assert [p.name for p in plot_log(log, tmp_path / "plots")] == [
        "flight_height_battery.png", "flight_setpoints.png", "flight_distance.png"]


def test_a_flight_ended_by_an_emergency_lists_it(tmp_path: Path) -> None:
    def stop_motors(flight: Flight) -> None:
        assert flight.press("space")
        fallen = lambda: (lambda tm: not tm.armed and tm.height_m <= 0.0)(flight.backend.telemetry())  # noqa: E731
        assert wait_until(fallen, 5.0)  # motors off, it fell: ticks have taken the Space by now
        flight.press("esc")  # Esc on the ground ends the app

    result, path = fly_until_airborne_then(tmp_path, stop_motors)
    assert result.code == 0, result.reason
    s = summarize(read_log(path))
    emergencies = [c for c in s["commands_sent"] if c["command"] == "emergency"]
    assert emergencies and emergencies[0]["cause"] == "key"
    assert s["keys"] == {"space": 1, "esc": 1}  # --takeoff is a command, not a key
    assert "emergency: key" in format_summary(s)


def test_a_log_with_no_record_is_one_clear_error(tmp_path: Path) -> None:
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(b"\x89MCAP0\r\n\x01\x02\x03\x04")
    with pytest.raises(LogError, match="cut short before its first record"):
        with_records(read_log(cut))
    empty = tmp_path / "empty.mcap"
    empty.write_bytes(b"")
    with pytest.raises(LogError, match="the file is empty"):
        read_log(empty)


class _Unanswered(WallClockSim):
    """A vehicle that never completes the handshake."""

    def connect(self) -> None:
        raise ConnectFailed("no heartbeat in 5 s")


def test_a_flight_that_never_connected_leaves_a_log_whose_summary_says_why(tmp_path: Path) -> None:
    config = load_config()
    flight = Flight(config, FlightOptions(backend="sim", source=str(PHOTOS), out_dir=tmp_path / "flight", hud=False),
                    backend=_Unanswered(config))
    result = flight.run()
    assert result.code == 1 and result.reason.startswith("never connected: cannot connect to the sim vehicle")
    s = summarize(read_log(result.log_path))
    assert s["ended"]["reason"] == result.reason and s["ended"]["code"] == 1
    assert f"never connected: cannot connect to the sim vehicle" in format_summary(s)
    assert [p.name for p in (tmp_path / "flight").iterdir()] == ["flight.mcap"]


def test_a_flight_that_cannot_start_leaves_no_folder(tmp_path: Path) -> None:
    config = load_config()
    with pytest.raises(SourceError):
        Flight(config, FlightOptions(backend="sim", source=str(tmp_path / "no such folder"),
                                     out_dir=tmp_path / "no-source", hud=False), backend=WallClockSim(config))
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        with pytest.raises(UserError):
            Flight(config, FlightOptions(backend="sim", source=str(PHOTOS), out_dir=tmp_path / "hud-busy",
                                         hud_host="127.0.0.1", hud_port=taken.getsockname()[1]),
                   backend=WallClockSim(config))
    assert list(tmp_path.iterdir()) == []


def test_the_summary_names_how_the_flight_ended(tmp_path: Path) -> None:
    result, path = fly_until_airborne_then(tmp_path, lambda flight: flight.interrupt())
    s = summarize(read_log(path))
    assert s["ended"]["reason"] == "interrupted (Ctrl-C)" and s["ended"]["code"] == 130
    [line] = [line for line in format_summary(s).splitlines() if line.startswith("ended")]
    assert line.endswith("interrupted (Ctrl-C) (exit code 130)")
