"""Config: defaults carry the paper's values; TOML overlays are type-checked key by key."""

from __future__ import annotations

import pytest

from pose2drone.config import ConfigError, load_config


def test_defaults_are_the_papers():
    config = load_config()
    assert config.view.gamma == 0.5
    assert config.pose.max_people == 4


def test_toml_overlays_only_what_it_names(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text("[pose]\nmax_people = 2\n[view]\ngamma = 1\n")
    config = load_config(path)
    assert config.pose.max_people == 2 and config.view.gamma == 1.0
    assert config.pose.detect_every == load_config().pose.detect_every


@pytest.mark.parametrize("text, message", [
    ("[pose]\nmax_peeple = 2\n", "pose: unknown key"),
    ("[pose]\nmax_people = 'two'\n", "pose.max_people: expected int"),
    ("[nosuch]\nx = 1\n", "unknown key"),
    ("pose = 3\n", "pose: expected a table"),
    ("[pose\n", "not valid TOML"),
])
def test_bad_files_name_the_problem(tmp_path, text, message):
    path = tmp_path / "c.toml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=message):
        load_config(path)


def test_missing_file_is_a_clear_error(tmp_path):
    with pytest.raises(ConfigError, match="not found"):
        load_config(tmp_path / "absent.toml")
