"""Every mistake a new user can make on the command line, run as they would run it (a subprocess):
a non-zero exit (2 usage and config, 1 a failed flight), one line on stderr that names the
problem, no traceback, nothing sent that moves a vehicle, and all of it within 30 s.

An absent drone is a loopback port nobody answers: for the Tello a UDP socket here that records
what it is sent and never replies; for MAVLink a port nobody sends to. Nothing goes anywhere else.
"""

from __future__ import annotations

import socket
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

from conftest import DATA

PHOTOS = DATA / "gestures" / "video"
LIMIT_S = 30.0
# Tello SDK commands that make it move (SDK 2.0 guide: control and set commands); "command" only
# enters SDK mode and "battery?"-style reads ask.
MOTION = (b"takeoff", b"land", b"emergency", b"rc ", b"up ", b"down ", b"left ", b"right ", b"forward ",
          b"back ", b"cw ", b"ccw ", b"flip ", b"go ", b"curve ", b"speed ", b"motoron", b"throwfly")


class SilentTello:
    """A loopback UDP port that records every datagram and answers none: a Tello out of reach."""

    def __init__(self) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.05)
        self.received: list[bytes] = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._listen, daemon=True)
        self._thread.start()

    @property
    def port(self) -> int:
        return self.sock.getsockname()[1]

    def _listen(self) -> None:
        while not self._stop.is_set():
            try:
                self.received.append(self.sock.recv(2048))
            except (TimeoutError, OSError):
                continue

    def close(self) -> None:
        self._stop.set()
        self._thread.join()
        self.sock.close()


def free_port(kind: int = socket.SOCK_STREAM) -> int:
    with socket.socket(socket.AF_INET, kind) as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


@dataclass
class Stage:
    tmp: Path
    tello: SilentTello
    config: Path  # every vehicle on loopback, short connect timeouts
    busy_port: int  # a TCP port something else listens on
    empty: Path
    bad_table_config: Path
    cut_log: Path
    empty_log: Path
    users: Path

    def words(self, argv: list[str]) -> list[str]:
        return [w.format(tello=f"127.0.0.1:{self.tello.port}", mavlink=f"udpin:127.0.0.1:{free_port(socket.SOCK_DGRAM)}",
                         config=self.config, busy=self.busy_port, empty=self.empty, photos=PHOTOS, out=self.tmp / "out",
                         bad_table=self.bad_table_config, cut_log=self.cut_log, empty_log=self.empty_log,
                         missing=self.tmp / "missing.toml", tmp=self.tmp)
                for w in argv]


@pytest.fixture(scope="module")
def stage(tmp_path_factory) -> Iterator[Stage]:
    tmp = tmp_path_factory.mktemp("cli")
    tello = SilentTello()
    config = tmp / "loopback.toml"
    config.write_text(f'[tello]\nlocal_host = "127.0.0.1"\nstate_port = {free_port(socket.SOCK_DGRAM)}\n'
                      f'[mavlink]\nconnect_timeout_s = 2.0\n[app]\nhud_port = 0\n')
    empty = tmp / "empty"
    empty.mkdir()
    table = tmp / "mine.toml"
    table.write_text('[[frontal]]\nname = "Stop"\nright = "out"\nleft = "out"\naction = "hover"\n')
    bad_table_config = tmp / "bad_table.toml"
    bad_table_config.write_text(f'[gestures]\nextra_tables = ["{table}"]\n')
    cut_log = tmp / "cut.mcap"
    cut_log.write_bytes(b"\x89MCAP0\r\n\x01\x02\x03\x04")  # the 12 bytes a flight killed at once leaves
    empty_log = tmp / "empty.mcap"
    empty_log.write_bytes(b"")
    listener = socket.socket()
    listener.bind(("127.0.0.1", 0))
    listener.listen()
    try:
        yield Stage(tmp, tello, config, listener.getsockname()[1], empty, bad_table_config, cut_log, empty_log,
                    tmp / "users.json")
    finally:
        listener.close()
        tello.close()


FLY_TELLO = ["fly", "--backend", "tello", "--connect", "{tello}", "--source", "{photos}", "--out", "{out}",
             "--config", "{config}"]
# (id, argv, exit code, words the one stderr line must hold, what the vehicle may have been sent)
CASES = [
    ("tello-absent", FLY_TELLO + ["--no-hud"], 1, ["{tello}", "Tello"], "handshake"),
    ("px4-absent", ["fly", "--backend", "px4", "--connect", "{mavlink}", "--source", "{photos}", "--out", "{out}",
                    "--no-hud", "--config", "{config}"], 1, ["udpin:127.0.0.1:", "MAVLink"], "nothing"),
    ("hud-port-busy", FLY_TELLO + ["--hud-port", "{busy}"], 2, ["HUD", ":{busy}", "--hud-port"], "nothing"),
    ("hud-port-range", FLY_TELLO + ["--hud-port", "99999"], 2, ["--hud-port", "99999"], "nothing"),
    # 192.0.2.1 (TEST-NET-1, RFC 5737) is no address of this machine: the bind fails, nothing is sent.
    ("hud-host-not-here", FLY_TELLO + ["--hud-host", "192.0.2.1", "--hud-port", "0"], 2,
     ["HUD", "192.0.2.1", "--hud-host"], "nothing"),
    ("tello-port-range", FLY_TELLO[:4] + ["127.0.0.1:99999", "--source", "{photos}", "--config", "{config}"], 2,
     ["--connect", "99999"], "nothing"),
    ("px4-port-range", ["fly", "--backend", "px4", "--connect", "udpin:127.0.0.1:99999", "--source", "{photos}",
                        "--no-hud", "--config", "{config}", "--out", "{out}"], 2, ["udpin:127.0.0.1:99999", "--connect"],
     "nothing"),
    ("fps-negative", FLY_TELLO + ["--fps", "-5"], 2, ["--fps", "-5"], "nothing"),
    ("fps-zero", FLY_TELLO + ["--fps", "0"], 2, ["--fps", "0"], "nothing"),
    ("fps-word", FLY_TELLO + ["--fps", "fast"], 2, ["--fps", "fast"], "nothing"),
    ("repeat-zero", FLY_TELLO + ["--repeat", "0"], 2, ["--repeat"], "nothing"),
    ("loops-negative", FLY_TELLO + ["--loops", "-1"], 2, ["--loops"], "nothing"),
    ("duration-negative", FLY_TELLO + ["--duration", "-5"], 2, ["--duration"], "nothing"),
    ("demo-fps-negative", ["demo", "--fps", "-1", "--out", "{out}"], 2, ["--fps"], "nothing"),
    ("user-unregistered", FLY_TELLO + ["--user", "nosuchuser", "--mode", "follow", "--takeoff"], 2,
     ["nosuchuser", "register"], "nothing"),
    ("source-empty-folder", ["fly", "--backend", "tello", "--connect", "{tello}", "--source", "{empty}",
                             "--config", "{config}", "--out", "{out}"], 2, ["{empty}", "no images"], "nothing"),
    ("source-missing", FLY_TELLO[:5] + ["--source", "{tmp}/nothing-here", "--config", "{config}"], 2,
     ["nothing-here"], "nothing"),
    ("gesture-action-unknown", FLY_TELLO + ["--config", "{bad_table}"], 2, ["'hover'", "action"], "nothing"),
    ("gestures-action-unknown", ["gestures", "--config", "{bad_table}"], 2, ["'hover'"], "nothing"),
    ("config-missing-after", ["config", "show", "--config", "{missing}"], 2, ["missing.toml"], "nothing"),
    ("config-missing-before", ["--config", "{missing}", "gestures"], 2, ["missing.toml"], "nothing"),
    ("perceive-empty-folder", ["perceive", "{empty}"], 2, ["{empty}", "no images"], "nothing"),
    ("perceive-max-frames", ["perceive", "{photos}", "--max-frames", "-2"], 2, ["--max-frames"], "nothing"),
    ("register-no-photos", ["register", "me", "--images", "{empty}"], 2, ["{empty}", "no images"], "nothing"),
    ("register-height", ["register", "me", "--images", "{photos}", "--height-cm", "900"], 2, ["--height-cm"],
     "nothing"),
    ("log-cut-at-once", ["log", "summary", "{cut_log}"], 2, ["cut.mcap", "no flight"], "nothing"),
    ("log-empty", ["log", "summary", "{empty_log}"], 2, ["empty.mcap", "empty"], "nothing"),
    ("log-plot-empty", ["log", "plot", "{empty_log}"], 2, ["empty.mcap"], "nothing"),
    ("log-missing", ["log", "summary", "{tmp}/nowhere.mcap"], 2, ["nowhere.mcap"], "nothing"),
    ("no-subcommand", [], 2, ["command"], "nothing"),
    ("fly-without-backend", ["fly", "--source", "{photos}"], 2, ["--backend"], "nothing"),
    ("eval-per-gesture-zero", ["eval", "gestures", "--synthetic", "--per-gesture", "0"], 2, ["--per-gesture"],
     "nothing"),
    ("distance-cm-negative", ["distance", "collect", "--cm", "-100", "--source", "{photos}", "--out", "{tmp}/d.csv"],
     2, ["--cm"], "nothing"),
]


def run_cli(argv: list[str], users: Path, env_extra: dict[str, str] | None = None) -> tuple[subprocess.CompletedProcess, float]:
    import os

    env = {**os.environ, "POSE2DRONE_USERS": str(users), **(env_extra or {})}
    started = time.monotonic()
    done = subprocess.run([sys.executable, "-m", "pose2drone.cli", *argv], capture_output=True, text=True,
                          timeout=LIMIT_S + 10, env=env, cwd=Path(__file__).resolve().parents[1])
    return done, time.monotonic() - started


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_a_mistake_is_one_line_and_a_code(stage: Stage, case) -> None:
    _, argv, code, words, contact = case
    stage.tello.received.clear()
    done, took_s = run_cli(stage.words(argv), stage.users)
    lines = done.stderr.strip().splitlines()
    assert done.returncode == code, done.stderr
    assert "Traceback" not in done.stderr + done.stdout
    assert len(lines) == 1, lines
    for word in stage.words(words):
        assert word in lines[0], lines[0]
    assert took_s < LIMIT_S
    sent = list(stage.tello.received)
    if contact == "nothing":
        assert sent == []
    else:  # it tried to enter SDK mode, and nothing else
        assert sent and set(sent) == {b"command"}
    assert not any(d.startswith(MOTION) for d in sent)


def test_the_tello_hint_is_its_wifi_when_it_is_the_real_address(stage: Stage) -> None:
    """No packet to the real Tello: the message is built from the address, not by trying it."""
    from pose2drone.flight.errors import connect_error
    from pose2drone.config import Config

    message = str(connect_error("tello", Config(), None, TimeoutError("no 'ok'")))
    assert "192.168.10.1:8889" in message and "Wi-Fi" in message and "failsafe" not in message


def test_debug_shows_the_trace(stage: Stage) -> None:
    done, _ = run_cli(stage.words(["log", "summary", "{empty_log}", "--debug"]), stage.users)
    assert done.returncode != 0 and "Traceback" in done.stderr and "LogError" in done.stderr


def test_config_is_read_after_the_subcommand_too(stage: Stage, tmp_path: Path) -> None:
    config = tmp_path / "port.toml"
    config.write_text("[app]\nhud_port = 8790\n")
    for argv in (["config", "show", "--config", str(config)], ["--config", str(config), "config", "show"]):
        done, _ = run_cli(argv, stage.users)
        assert done.returncode == 0 and f"hud_port = 8790  # {config}:2" in done.stdout


def test_models_status_names_the_fetch_command(stage: Stage, tmp_path: Path) -> None:
    done, _ = run_cli(["models", "status"], stage.users, {"POSE2DRONE_MODELS": str(tmp_path)})
    assert done.returncode == 1 and "missing" in done.stdout
    [line] = done.stderr.strip().splitlines()
    assert "pose2drone models fetch" in line


def test_gestures_lists_the_vocabulary_with_its_tables(stage: Stage, tmp_path: Path) -> None:
    table = tmp_path / "wave.toml"
    table.write_text('[[frontal]]\nname = "Wave"\nright = "raised"\nleft = "out"\naction = "photo"\n')
    config = tmp_path / "wave_config.toml"
    config.write_text(f'[gestures]\nextra_tables = ["{table}"]\n')
    done, _ = run_cli(["gestures", "--json", "--config", str(config)], stage.users)
    import json

    rows = {row["name"]: row for row in json.loads(done.stdout)["gestures"]}
    assert rows["Up"] == {"name": "Up", "right_arm": "forearm_up", "left_arm": "forearm_up", "view": "not side",
                          "action": "climb", "table": "table.toml"}
    assert rows["Wave"]["table"] == str(table) and rows["Side-Right"]["view"] == "side"
    assert len(rows) == 13  # the paper's 11, Video, and Wave
