"""A crash mid-flight: the vehicle holds, then lands, the log keeps every frame up to the crash
(at most app.log_flush_s lost when the process itself dies), and the exit code says so."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from app_support import SpyBackend, photo_folder
from pose2drone.flight.flight import Flight, FlightOptions, default_pipeline
from pose2drone.flightlog.reader import LogError, read_log
from pose2drone.config import load_config
from pose2drone.control.modes import Mode
from pose2drone.sim.drone import FlightPhase
from pose2drone.sim.wall_clock import WallClockSim

CRASH_AFTER_FRAMES = 45


@pytest.fixture
def photos(tmp_path, registered_user, monkeypatch):
    monkeypatch.setenv("POSE2DRONE_USERS", str(registered_user[1]))
    return photo_folder(tmp_path / "photos", "follow")


def crashing(process, after: int):
    """The real pipeline, which raises on frame `after` as a bug in it would."""
    seen = []

    def run(frame, telemetry):
        seen.append(frame.t)
        if len(seen) > after:
            raise RuntimeError("injected fault in the perception worker")
        return process(frame, telemetry)

    return run, seen


def test_a_crashed_perception_worker_holds_then_lands_and_exits_non_zero(tmp_path, photos, record_property):
    config = load_config()
    spy = SpyBackend(WallClockSim(config))
    process, seen = crashing(default_pipeline(config, config.camera.tello), CRASH_AFTER_FRAMES)
    options = FlightOptions(backend="sim", source=str(photos), out_dir=tmp_path / "flight", mode=Mode.FOLLOW,
                            takeoff=True, fps=15, loops=0, repeat=15, hud=False)
    result = Flight(config, options, backend=spy, process=process).run()  # type: ignore[arg-type]

    assert result.code == 1 and "perception worker crashed" in result.reason
    crash_t = seen[-1]  # the frame on which it raised
    holds, lands = spy.named("hold"), spy.named("land")
    assert holds and lands and holds[0][0] < lands[0][0]
    assert holds[0][0] - crash_t < 0.2  # the hold follows the crash within a few control ticks
    assert lands[0][0] - holds[0][0] == pytest.approx(config.app.fault_hold_s, abs=0.15)
    record_property("hold_after_s", round(holds[0][0] - crash_t, 3))
    record_property("land_after_s", round(lands[0][0] - crash_t, 3))
    assert all(s.is_zero for t, _, s in spy.named("send") if t > crash_t + 0.1)
    assert spy.inner.sim.drone.phase is FlightPhase.GROUNDED

    logged = read_log(result.log_path)
    assert [f["index"] for f in logged.frames] == sorted(f["index"] for f in logged.frames)
    assert len(logged.frames) == CRASH_AFTER_FRAMES  # every frame perceived before the crash
    assert any(e["kind"] == "fault" and "perception worker crashed" in e["text"] for e in logged.events)


def fly_and_signal(out: Path, photos: Path, sig: int) -> tuple[subprocess.Popen, float, str]:
    """`pose2drone fly` in a child process, signalled 2 s into its flight: (child, when, stderr)."""
    command = [sys.executable, "-m", "pose2drone.cli", "fly", "--backend", "sim", "--source", str(photos),
               "--mode", "follow", "--takeoff", "--no-hud", "--fps", "15", "--repeat", "15", "--loops", "0",
               "--out", str(out)]
    child = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=os.environ.copy())
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and not _frames_logged(out / "flight.mcap"):
            time.sleep(0.5)
        time.sleep(2.0)
        signalled_at = time.monotonic()  # CLOCK_MONOTONIC: the same clock as the child's timestamps
        child.send_signal(sig)
        _, stderr = child.communicate(timeout=30)
    finally:
        if child.poll() is None:
            child.kill()
    return child, signalled_at, stderr.decode(errors="replace")


def test_ctrl_c_holds_then_lands_and_exits_non_zero_with_the_reason(tmp_path, photos):
    child, _, stderr = fly_and_signal(tmp_path / "flight", photos, signal.SIGINT)
    assert child.returncode == 130 and "interrupted (Ctrl-C)" in stderr
    logged = read_log(tmp_path / "flight" / "flight.mcap")
    assert logged.complete
    commands = [e["text"] for e in logged.events if e["kind"] == "command"]
    assert commands[-2:] == ["hold", "land"]


def test_a_killed_process_leaves_a_log_with_all_but_the_last_second(tmp_path, photos):
    out = tmp_path / "flight"
    child, killed_at, _ = fly_and_signal(out, photos, signal.SIGKILL)
    assert child.returncode == -signal.SIGKILL
    logged = read_log(out / "flight.mcap")
    assert not logged.complete
    assert killed_at - logged.frames[-1]["done_t"] <= 1.0
    assert killed_at - logged.ticks[-1]["t"] <= 1.0


def _frames_logged(path: Path) -> bool:
    try:
        return bool(read_log(path).frames)
    except LogError:  # not there yet, or not a whole header yet
        return False
