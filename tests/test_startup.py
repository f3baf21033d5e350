"""Start-up: `pose2drone --help` lists the commands without importing any of their modules (they
pull in NumPy, OpenCV and the bridges: most of a second), and importing the flight imports
neither SciPy (filterpy's package imports scipy.stats), pymavlink (only a MAVLink vehicle needs
it) nor LiteRT (loaded with the pose models). Judged by what is imported, not by a clock;
bench/startup.py measures the seconds."""

from __future__ import annotations

import subprocess
import sys

from pose2drone import cli


def _imported_after(code: str) -> set[str]:
    probe = f"import sys\n{code}\nprint(' '.join(sorted(sys.modules)))"
    result = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    return set(result.stdout.split())


def test_help_imports_no_command_module_and_lists_every_command() -> None:
    modules = _imported_after("from pose2drone.cli import main\ntry:\n    main(['--help'])\nexcept SystemExit:\n    pass")
    assert not {m for m in modules if m.startswith("pose2drone.commands")}
    assert not {"numpy", "cv2", "pymavlink", "tqdm"} & modules
    listing = subprocess.run([sys.executable, "-m", "pose2drone.cli", "--help"], capture_output=True, text=True).stdout
    for name, line in cli.HELP.items():
        assert name in listing and line.split()[0] in listing


def test_a_named_command_imports_its_module_alone() -> None:
    modules = _imported_after("from pose2drone.cli import build_parser\nbuild_parser(['log', 'summary', 'x.mcap'])")
    assert {m for m in modules if m.startswith("pose2drone.commands.")} == {"pose2drone.commands.log"}


def test_importing_the_flight_imports_no_scipy_pymavlink_or_litert() -> None:
    modules = {m.split(".")[0] for m in _imported_after("import pose2drone.flight.flight")}
    assert not {"scipy", "pymavlink", "ai_edge_litert"} & modules
