"""`pose2drone gestures teach | forget` and the listing of taught gestures (the users' file in a
temporary folder; the teaching itself is tests/test_gestures_teach.py)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pose2drone.cli import main
from pose2drone.eval.gestures.sessions import SALUTE, teaching_session
from pose2drone.eval.gestures.teaching import TeachSizes, teach
from pose2drone.config import Config
from pose2drone.gestures.table import GestureTable
from pose2drone.perception.identity.templates import ENV_PATH, Templates, load_templates, save_templates


@pytest.fixture()
def users(tmp_path, monkeypatch):
    path = tmp_path / "users.json"
    monkeypatch.setenv(ENV_PATH, str(path))
    return path


def saved_salute(path) -> None:
    session = teaching_session(np.random.default_rng(3), seconds_per_angle=1.0, everyday_s=5.0)
    small = TeachSizes(per_table_gesture=40, per_everyday_pose=20, everyday_stream_s=20.0, check_per_table_gesture=80)
    taught = teach(SALUTE.name, "photo", "front", session.demo, session.everyday, Config(), GestureTable.load(), sizes=small)
    save_templates(Templates({"ada": np.zeros((1, 128))}).with_gesture("ada", taught.name, taught.to_data()), path)


def test_taught_gestures_are_listed_with_their_action_and_forgotten(users, capsys) -> None:
    saved_salute(users)
    assert main(["gestures", "--json"]) == 0
    rows = {r["name"]: r for r in json.loads(capsys.readouterr().out)["gestures"]}
    assert rows["Salute"]["action"] == "photo" and rows["Salute"]["table"] == "taught by ada"
    assert rows["Salute"]["view"] == "front" and "Up" in rows
    assert main(["gestures", "forget", "Salute"]) == 0
    assert "forgot 'Salute' (ada)" in capsys.readouterr().out
    assert load_templates(users).taught("ada") == {}
    assert main(["gestures", "forget", "Salute"]) == 2
    assert "no taught gesture 'Salute'" in capsys.readouterr().err


def test_teach_refuses_an_unknown_action_before_recording(users, capsys) -> None:
    assert main(["gestures", "teach", "Wave", "--source", "../shared/data/gestures/up", "--action", "dance"]) == 2
    err = capsys.readouterr().err
    assert "unknown action 'dance'" in err and "rotate_cw" in err and len(err.strip().splitlines()) == 1


def test_teach_needs_a_registered_user(users, capsys) -> None:
    assert main(["gestures", "teach", "Wave", "--source", "../shared/data/gestures/up"]) == 2
    assert "register one with `pose2drone register NAME`" in capsys.readouterr().err
    save_templates(Templates({"ada": np.zeros((1, 128)), "bo": np.zeros((1, 128))}), users)
    assert main(["gestures", "teach", "Wave", "--source", "../shared/data/gestures/up"]) == 2
    assert "--user NAME" in capsys.readouterr().err


@pytest.mark.parametrize(("name", "said"), [
    ("Up", "'Up' is already a gesture of the table: choose another name"),
    ("none", "a gesture needs a name other than 'none'"),
    ("Wave!", "'Wave!' cannot be a gesture's name: use 1 to 32 letters, digits, '-' or '_', starting with a letter"),
])
def test_teach_checks_the_name_before_recording(users, capsys, name: str, said: str) -> None:
    """The source does not exist: a check made after recording would fail on it instead."""
    save_templates(Templates({"ada": np.zeros((1, 128))}), users)
    assert main(["gestures", "teach", name, "--source", "no/such/recording", "--no-hud"]) == 2
    [line] = capsys.readouterr().err.strip().splitlines()
    assert said in line and "no/such/recording" not in line
