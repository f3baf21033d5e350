"""Config: defaults carry the paper's values; TOML overlays are type-checked key by key."""

from __future__ import annotations

from dataclasses import dataclass, field

import pytest

from pose2drone.config import ConfigError, load_config, overlay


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
    ("[pose]\nmax_peeple = 2\n", "^pose: unknown key max_peeple$"),
    ("[pose]\nmax_peeple = 2\nmin_peeple = 1\n", "^pose: unknown keys max_peeple, min_peeple$"),
    ("[pose]\nmax_people = 'two'\n", r'^\[pose\] max_people = "two": must be an integer$'),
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


@dataclass(frozen=True)
class Gains:
    kp: float = 1.0
    ki: float = 0.0


@dataclass(frozen=True)
class Loop:
    yaw: Gains = field(default_factory=lambda: Gains(kp=2.0, ki=0.5))


def test_a_nested_table_keeps_its_parents_defaults_for_unnamed_keys():
    loaded = overlay(Loop(), {"yaw": {"kp": 3}})
    assert loaded.yaw == Gains(kp=3.0, ki=0.5)
    with pytest.raises(ConfigError, match="yaw: unknown key"):
        overlay(Loop(), {"yaw": {"kd": 1.0}})
