"""Names a user gives are checked before they are stored, with one line saying what is allowed;
a name that is not registered is the user's mistake, exit code 2, wherever it is given."""

from __future__ import annotations

import numpy as np
import pytest

from pose2drone.cli import main
from pose2drone.commands.names import BadName, check_name
from pose2drone.perception.identity.templates import ENV_PATH, Templates, load_templates, save_templates


@pytest.fixture()
def users(tmp_path, monkeypatch):
    path = tmp_path / "users.json"
    monkeypatch.setenv(ENV_PATH, str(path))
    return path


@pytest.mark.parametrize("name", ["ada", "Ada_Lovelace", "bo-2", "x" * 32])
def test_plain_names_are_allowed(name: str) -> None:
    assert check_name(name, "user") == name


@pytest.mark.parametrize("name", ["", " ada", "ada lovelace", "../ada", "2ada", "-ada", "x" * 33, "ädä", "a\nb"])
def test_other_names_are_refused_saying_what_is_allowed(name: str) -> None:
    with pytest.raises(BadName, match="use 1 to 32 letters, digits, '-' or '_', starting with a letter"):
        check_name(name, "user")


def test_register_checks_the_name_before_reading_a_frame(users, capsys) -> None:
    assert main(["register", "ada lovelace", "--images", "no/such/photos"]) == 2
    [line] = capsys.readouterr().err.strip().splitlines()
    assert "'ada lovelace' cannot be a user's name" in line and "no/such/photos" not in line
    assert not users.exists()


def test_an_unregistered_name_is_exit_code_2_everywhere(users, capsys) -> None:
    save_templates(Templates({"ada": np.zeros((1, 128))}), users)
    assert main(["unregister", "nobody"]) == 2
    [line] = capsys.readouterr().err.strip().splitlines()
    assert "'nobody' is not registered" in line and "pose2drone users" in line
    assert main(["gestures", "teach", "Wave", "--user", "nobody", "--source", "no/such", "--no-hud"]) == 2
    assert "'nobody' is not registered" in capsys.readouterr().err
    assert main(["fly", "--backend", "sim", "--source", "no/such", "--user", "nobody", "--no-hud"]) == 2
    assert "'nobody' is not registered" in capsys.readouterr().err
    assert list(load_templates(users).users) == ["ada"]


def test_counts_and_articles_read_right(users, capsys) -> None:
    from pose2drone.config import Config
    from pose2drone.eval.gestures.sessions import teaching_session
    from pose2drone.eval.gestures.teaching import TeachError, teach
    from pose2drone.gestures.table import GestureTable

    save_templates(Templates({"ada": np.zeros((1, 128))}), users)
    assert main(["users"]) == 0
    assert "  ada: 1 template\n" in capsys.readouterr().out
    session = teaching_session(np.random.default_rng(3), seconds_per_angle=1.0, everyday_s=1.0)
    with pytest.raises(TeachError, match=r"^only 1 frame showed the pose with the upper body seen in any view "):
        teach("Wave", "photo", "any", session.demo[:1], session.everyday, Config(), GestureTable.load())
    with pytest.raises(TeachError, match=r"^only 1 frame showed the pose with the upper body seen in a front view "):
        teach("Wave", "photo", "front", session.demo[:1], session.everyday, Config(), GestureTable.load())
