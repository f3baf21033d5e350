"""The face-template file: round trip, several templates, and clear refusals of bad files."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pose2drone.cli import main
from pose2drone.perception.identity.templates import (ENV_PATH, Templates, TemplateError, load_templates,
                                                      save_templates, templates_path)


def _rows(seed: int, n: int = 2) -> np.ndarray:
    return np.random.default_rng(seed).normal(0, 0.1, (n, 128))


def test_round_trip_keeps_every_template(tmp_path):
    path = tmp_path / "users.json"
    templates = Templates().with_user("ada", _rows(0)).with_user("ada", _rows(1, 1)).with_user("bob", _rows(2), height_cm=170)
    save_templates(templates, path)
    loaded = load_templates(path)
    assert loaded.names == ("ada", "bob")
    assert loaded.users["ada"].shape == (3, 128)
    np.testing.assert_allclose(loaded.users["bob"], templates.users["bob"])
    assert loaded.heights_cm == {"bob": 170.0}


def test_best_match_is_the_nearest_template():
    ada, bob = _rows(0), _rows(1)
    templates = Templates().with_user("ada", ada).with_user("bob", bob)
    name, d = templates.best_match(bob[1] + 0.001)
    assert name == "bob" and d == pytest.approx(np.linalg.norm(np.full(128, 0.001)))
    assert Templates().best_match(bob[0]) == (None, float("inf"))


def test_missing_file_means_nobody_registered(tmp_path):
    assert load_templates(tmp_path / "none.json").names == ()


@pytest.mark.parametrize("content, message", [
    ("{not json", "corrupt"),
    (json.dumps({"format": "pose2drone-face-templates", "version": 0, "users": {}}), "version 0"),
    (json.dumps({"format": "something else"}), "not a pose2drone face-template file"),
    (json.dumps({"format": "pose2drone-face-templates", "version": 1, "model": "dlib_face_recognition_resnet_model_v1.dat",
                 "users": {"ada": {"templates": [[0.1] * 127]}}}), "no valid 128-d templates"),
    (json.dumps({"format": "pose2drone-face-templates", "version": 1, "model": "dlib_face_recognition_resnet_model_v1.dat",
                 "users": {"ada": {"templates": [[float("nan")] * 128]}}}), "no valid 128-d templates"),
])
def test_bad_files_are_refused_with_the_path_and_a_fix(tmp_path, content, message):
    path = tmp_path / "users.json"
    path.write_text(content)
    with pytest.raises(TemplateError, match=message) as error:
        load_templates(path)
    assert str(path) in str(error.value) and "register the users again" in str(error.value)


def test_env_var_moves_the_file(tmp_path, monkeypatch):
    monkeypatch.setenv(ENV_PATH, str(tmp_path / "here.json"))
    assert templates_path() == tmp_path / "here.json"


def test_users_and_unregister_commands(tmp_path, monkeypatch, capsys):
    path = tmp_path / "users.json"
    monkeypatch.setenv(ENV_PATH, str(path))
    save_templates(Templates().with_user("ada", _rows(0)).with_user("bob", _rows(1)), path)
    assert main(["users"]) == 0
    assert "ada: 2 templates" in capsys.readouterr().out
    assert main(["unregister", "ada"]) == 0
    assert load_templates(path).names == ("bob",)
    assert main(["unregister", "ada"]) == 2  # no longer registered: the user's error
    path.write_text("garbage")
    assert main(["users"]) == 2  # a bad file: one line, exit 2
    assert "corrupt" in capsys.readouterr().err
