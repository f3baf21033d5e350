"""The HUD of `gestures teach`: what a page reads from /api/state while the registered user is
recorded (prompt, phase k of N, seconds left, frames kept, not seen), paced by a fake clock; the
outcome; the one-line error for a busy port. The page itself: tests/test_hud_browser.py."""

from __future__ import annotations

import argparse
import dataclasses
import http.client
import json
import shutil
import socket
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pytest

from app_support import wait_until
from conftest import DATA
from pose2drone.hud.feed import USER_COLOUR, HudFeed, draw_overlays
from pose2drone.runtime.records import FrameRecord
from pose2drone.hud.teach import TeachHud, TeachProgress
from pose2drone.cli import main
from pose2drone.commands.gestures_teach import teach_session
from pose2drone.commands.teach_recording import WEBCAM_PHASES, Phases, Recorder
from pose2drone.config import AppConfig, load_config
from pose2drone.eval.gestures.teaching import TeachError
from pose2drone.perception.identity.templates import ENV_PATH, Templates, load_templates, save_templates

USER_PHOTOS = sorted((DATA / "gestures" / "video").glob("*.jpg"))  # the person conftest registers
STRANGER = DATA / "faces" / "biden.jpg"


@pytest.fixture
def user(registered_user, monkeypatch) -> str:
    name, path = registered_user
    monkeypatch.setenv(ENV_PATH, str(path))
    return name


@pytest.fixture
def hud() -> Iterator[TeachHud]:
    hud = TeachHud(AppConfig(), "127.0.0.1", 0)
    hud.start()
    yield hud
    hud.close()


def state_of(hud: TeachHud) -> dict:
    connection = http.client.HTTPConnection("127.0.0.1", hud.server.port, timeout=5)
    try:
        connection.request("GET", "/api/state")
        response = connection.getresponse()
        assert response.status == 200
        return json.loads(response.read())
    finally:
        connection.close()


def folder(tmp_path: Path, photos: list[Path]) -> Path:
    """The photos in this order, as a recorded session."""
    out = tmp_path / "session"
    out.mkdir()
    for i, photo in enumerate(photos):
        shutil.copy(photo, out / f"{i:02d}{photo.suffix}")
    return out


class SteppingClock:
    """The session's clock: each reading is step_s after the one before. Before answering, it
    reads the HUD's state over HTTP: the recorder reads it once per frame, so each reading sees
    the state the frame before left."""

    def __init__(self, step_s: float, read: Callable[[], dict]) -> None:
        self.step_s, self.read = step_s, read
        self.t = -step_s
        self.states: list[dict] = []

    def __call__(self) -> float:
        self.states.append(self.read())
        self.t += self.step_s
        return self.t


def test_a_live_session_shows_each_prompt_its_seconds_and_the_frames_kept(user, hud, tmp_path, capsys) -> None:
    # Frame k is read 3k s into the session: prompts of 4, 4, 4 and 12 s; the 8th frame is past the end.
    photos = [USER_PHOTOS[0], USER_PHOTOS[1], USER_PHOTOS[2], STRANGER, USER_PHOTOS[0], USER_PHOTOS[1],
              USER_PHOTOS[2], USER_PHOTOS[0], USER_PHOTOS[1]]
    clock = SteppingClock(3.0, lambda: state_of(hud))
    recorder = Recorder(load_config(), load_templates(), user, "Wave", hud, clock=clock)
    kept = list(recorder.frames(str(folder(tmp_path, photos)), Phases()))
    after = [s["teaching"] for s in clock.states[2:]]  # [0]: the start, [1]: before the first frame
    assert len(after) == 7 and clock.states[1]["teaching"]["frames"] == 0
    assert [t["phase"] for t in after] == [0, 1, 2, 3, 3, 3, 3]
    assert [t["prompt"] for t in after] == [WEBCAM_PHASES[p][0] for p in (0, 1, 2, 3, 3, 3, 3)]
    assert [t["seconds_left"] for t in after] == [1.0, 2.0, 3.0, 12.0, 9.0, 6.0, 3.0]
    assert {t["phases"] for t in after} == {4} and after[0]["phase_s"] == 4.0 and after[3]["phase_s"] == 12.0
    assert [t["frames"] for t in after] == [1, 2, 3, 4, 5, 6, 7]
    assert [t["seen"] for t in after] == [True, True, True, False, True, True, True]  # the 4th: a stranger
    assert [t["kept"] for t in after] == [1, 2, 3, 3, 4, 5, 6]
    assert {t["user"] for t in after} == {user} and {t["gesture"] for t in after} == {"Wave"}
    assert [phase for phase, _ in kept] == [0, 1, 2, 3, 3, 3]
    printed = [line.strip() for line in capsys.readouterr().out.splitlines()]
    assert printed == [f"{prompt} ({seconds:g} s)" for prompt, seconds in WEBCAM_PHASES]  # the terminal's prompts


def test_a_recorded_session_shows_what_it_records_and_counts_on(user, hud, tmp_path) -> None:
    clock = SteppingClock(0.5, lambda: state_of(hud))
    recorder = Recorder(load_config(), load_templates(), user, "Wave", hud, clock=clock)
    demo = folder(tmp_path, [STRANGER, *USER_PHOTOS])
    offered: list[tuple[np.ndarray, FrameRecord | None]] = []
    offer = hud.feed.offer
    hud.feed.offer = lambda image, record: (offered.append((image, record)), offer(image, record))[-1]
    assert len(list(recorder.frames(str(demo), None))) == 3
    image, record = offered[-1]  # the user's frame: drawn as fly's HUD draws it, the user highlighted
    assert record is not None and record.user is not None and record.user.name == user and record.skeletons
    canvas = image.copy()
    draw_overlays(canvas, record)
    highlighted = np.all(canvas == USER_COLOUR, axis=2).sum() - np.all(image == USER_COLOUR, axis=2).sum()
    assert highlighted > 100
    teaching = state_of(hud)["teaching"]
    assert teaching["source"] == str(demo) and teaching["phase"] is None and teaching["prompt"] is None
    assert (teaching["frames"], teaching["kept"], teaching["seen"], teaching["stage"]) == (4, 3, True, "recording")
    everyday = USER_PHOTOS[0]
    assert len(list(recorder.frames(str(everyday), None))) == 1  # a second source (--everyday): kept goes on
    teaching = state_of(hud)["teaching"]
    assert (teaching["source"], teaching["frames"], teaching["kept"]) == (str(everyday), 1, 4)


def test_a_refused_gesture_is_the_huds_last_word(user, hud) -> None:
    args = argparse.Namespace(name="Wave", action="photo", view="any", source=str(DATA / "gestures" / "video"),
                              everyday=None)
    with pytest.raises(TeachError, match="only 3 frames"):
        teach_session(args, load_config(), load_templates(), user, hud)
    teaching = state_of(hud)["teaching"]
    assert teaching["stage"] == "refused" and teaching["kept"] == 3
    assert teaching["outcome"].startswith("refused: only 3 frames showed the pose")


def test_the_command_prints_the_hud_once_or_serves_none(user, capsys) -> None:
    assert main(["gestures", "teach", "Wave", "--source", str(DATA / "gestures" / "video"), "--hud-port", "0"]) == 2
    out, err = capsys.readouterr()
    huds = [line for line in out.splitlines() if line.startswith("HUD: ")]
    assert len(huds) == 1 and huds[0].startswith("HUD: http://127.0.0.1:") and ":0/" not in huds[0]
    assert f"{user} seen in 3 frames of the pose" in out
    assert len(err.strip().splitlines()) == 1 and "only 3 frames" in err
    assert main(["gestures", "teach", "Wave", "--source", str(DATA / "gestures" / "video"), "--no-hud"]) == 2
    out, err = capsys.readouterr()
    assert "HUD" not in out and f"{user} seen in 3 frames" in out and "only 3 frames" in err


@pytest.mark.parametrize("host", [None, "127.0.0.2"])  # the default address, and one --hud-host names
def test_a_busy_hud_port_is_one_line_before_any_frame(host, tmp_path, monkeypatch, capsys) -> None:
    users = tmp_path / "users.json"
    monkeypatch.setenv(ENV_PATH, str(users))
    save_templates(Templates({"ada": np.zeros((1, 128))}), users)
    with socket.socket() as listener:
        listener.bind((host or "127.0.0.1", 0))
        listener.listen()
        busy = listener.getsockname()[1]
        code = main(["gestures", "teach", "Wave", "--source", str(DATA / "gestures" / "video"),
                     "--hud-port", str(busy), *(["--hud-host", host] if host else [])])
    out, err = capsys.readouterr()
    assert code == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and f"{host or '127.0.0.1'}:{busy}" in lines[0]
    assert "--hud-port" in lines[0] and "--no-hud" in lines[0]
    assert "Traceback" not in err


def test_training_keeps_the_page_seeing_a_live_app_and_the_outcome_comes_after(hud) -> None:
    progress = TeachProgress("Wave", "ada", "webcam:0", frames=80, kept=60)
    with hud.training(progress):
        first = state_of(hud)
        assert first["teaching"]["stage"] == "training" and first["teaching"]["kept"] == 60
        assert wait_until(lambda: state_of(hud)["t"] != first["t"], 5.0)  # renewed though no frame comes
    hud.update(dataclasses.replace(progress, stage="taught", outcome="taught 'Wave'"))
    assert state_of(hud)["teaching"]["outcome"] == "taught 'Wave'"  # the renewals have stopped: none overwrites it


def test_a_closing_hud_knows_whether_its_last_state_was_fetched() -> None:
    feed = HudFeed(AppConfig())
    try:
        feed.set_state({"t": 1.0})
        assert not feed.wait_state_served(0.0)
        assert feed.state_json() == b'{"t":1.0}'
        assert feed.wait_state_served(0.0)
        feed.set_state({"t": 2.0})
        assert not feed.wait_state_served(0.0)
    finally:
        feed.close()
