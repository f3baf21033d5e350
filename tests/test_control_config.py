"""The control and simulator config sections: paper defaults, TOML overrides, bad values refused."""

from __future__ import annotations

from pathlib import Path

import pytest

from pose2drone.config import Config, ConfigError, load_config


def test_defaults_carry_the_papers_amounts_and_the_issues_timings() -> None:
    c = Config()
    assert c.follow.target_distance_cm == 200.0
    assert (c.maneuvers.move_cm, c.maneuvers.rotate_deg) == (40.0, 90.0)
    assert (c.safety.perception_timeout_s, c.safety.user_lost_hover_s, c.safety.user_lost_land_s) == (0.3, 3.0, 20.0)
    assert c.sim.perception_fps == 15.0


def test_toml_overrides_nested_gains_and_sections(tmp_path: Path) -> None:
    path = tmp_path / "c.toml"
    path.write_text("[follow.yaw]\nkp = 100\n[safety]\nperception_timeout_s = 0.2\n[sim]\nperception_fps = 30\n")
    c = load_config(path)
    assert c.follow.yaw.kp == 100.0 and c.follow.yaw.ki == Config().follow.yaw.ki
    assert c.safety.perception_timeout_s == 0.2 and c.sim.perception_fps == 30.0


@pytest.mark.parametrize("text", [
    "[follow.forward]\noutput_limit = 0\n",
    "[safety]\nuser_lost_hover_s = 30.0\n",
    "[maneuvers]\nmove_cm = -40\n",
    "[smoother]\nno_such_key = 1\n",
    "[follow.feed_forward]\ngain = 1.5\n",
])
def test_bad_values_are_refused(tmp_path: Path, text: str) -> None:
    path = tmp_path / "c.toml"
    path.write_text(text)
    with pytest.raises(ConfigError):
        load_config(path)
