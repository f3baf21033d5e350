"""The README's no-drone quick start, run exactly as written (from the repository root) beside a
busy loop on every core: the log summary shows the promised 40 cm Up climb after the take-off,
and the replay reproduces every setpoint."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CLI = ROOT / ".venv" / "bin" / "pose2drone"

pytestmark = pytest.mark.skipif(not CLI.exists(), reason="the README's commands run .venv/bin/pose2drone")


def quick_start_commands() -> list[str]:
    """The shell lines of the README block that follows "**Without a drone.**", comments dropped
    and continued lines joined."""
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    block = re.search(r"\*\*Without a drone\.\*\*.*?```sh\n(.*?)```", readme, re.S)
    assert block, "the README lost its no-drone quick start"
    joined = block.group(1).replace("\\\n", " ")
    return [re.sub(r"\s+#.*$", "", line).strip() for line in joined.splitlines() if line.strip()]


@pytest.fixture
def busy_cores() -> Iterator[int]:
    loops = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(os.cpu_count() or 1)]
    try:
        yield len(loops)
    finally:
        for loop in loops:
            loop.kill()
            loop.wait()


def test_the_no_drone_quick_start_climbs_40_cm_on_a_loaded_machine(busy_cores: int, tmp_path: Path) -> None:
    commands = quick_start_commands()
    assert [c.split()[1] for c in commands] == ["register", "fly", "log", "log", "replay"]
    env = {**os.environ, "POSE2DRONE_USERS": str(tmp_path / "users.json")}
    outputs = []
    for command in commands:
        done = subprocess.run(command, shell=True, cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
        assert done.returncode == 0, f"{command}\n{done.stdout}\n{done.stderr}"
        outputs.append(done.stdout)
    summary = outputs[2]
    assert re.search(r"recognitions: Up \d+; executions: Up 1\b", summary), summary
    gained = re.search(r"height gained ([0-9.]+) m after it", summary)
    assert gained and float(gained.group(1)) == pytest.approx(0.40, abs=0.03), summary
    assert "reproduced exactly" in outputs[4]
