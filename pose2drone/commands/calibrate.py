"""`pose2drone calibrate --backend tello`: measure the Tello's speed per stick unit in flight.

Takes off, steps each stick (forward/back, right/left, up/down, yaw) by a few small values and
back, reads what the drone reports it flew (its state stream's vgx/vgy/vgz and yaw), lands, and
writes the full-scale speeds with the date and the drone's serial number into `[tello]` of the
config file (--config, else the user's config.toml). Until then the bridge clamps every stick to
`tello.rc_limit` and says "uncalibrated". Needs about 4 m clear all round and a minute of battery.
"""

from __future__ import annotations

import argparse
import datetime
import json
import logging
import re
import sys
import tomllib
from pathlib import Path

import platformdirs

from bridges.base import BackendError
from bridges.tello_calibration import Calibration, CalibrationPlan, calibrate
from bridges.tello_udp import TelloBackend
from pose2drone.flight.backends import make_backend
from pose2drone.config import Config, ConfigError, load_config, overlay
from pose2drone.errors import UserError

log = logging.getLogger(__name__)

_HEADER = re.compile(r"^\s*\[\s*([^\[\]]+?)\s*\]\s*(#.*)?$")


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("calibrate", description=__doc__)  # fmt: skip
    parser.add_argument("--backend", choices=("tello",), required=True, help="the vehicle (only the Tello needs it)")
    parser.add_argument("--connect", help="the Tello's HOST[:PORT] (default: tello.host)")
    parser.add_argument("--sticks", help="comma-separated rc steps, e.g. 15,-15,25,-25 (default)")
    parser.add_argument("--step", type=float, help="seconds each step is held (default 1.5)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(run=run)


def default_config_path() -> Path:
    return Path(platformdirs.user_config_dir("pose2drone")) / "config.toml"


def run(args: argparse.Namespace) -> int:
    path = Path(args.config) if args.config else default_config_path()
    config = load_config(path if path.exists() else None)
    plan = _plan(args)
    backend = make_backend("tello", config, args.connect)
    assert isinstance(backend, TelloBackend)
    try:
        calibration, serial = fly_calibration(backend, plan)
    except BackendError as exc:
        print(f"pose2drone calibrate: {exc}", file=sys.stderr)
        return 1
    today = datetime.date.today().isoformat()
    write_calibration(path, calibration, serial, today)
    figures = {
        "forward_mps_at_rc_100": round(calibration.forward_mps, 3),
        "right_mps_at_rc_100": round(calibration.right_mps, 3),
        "vertical_mps_at_rc_100": round(calibration.vertical_mps, 3),
        "yaw_dps_at_rc_100": round(calibration.yaw_dps, 2),
        "serial": serial, "date": today, "samples": calibration.samples, "config": str(path),
    }  # fmt: skip
    if args.json:
        print(json.dumps(figures))
    else:
        print(f"Tello {serial}: at rc 100 forward {figures['forward_mps_at_rc_100']} m/s, right "
              f"{figures['right_mps_at_rc_100']} m/s, up {figures['vertical_mps_at_rc_100']} m/s, yaw "
              f"{figures['yaw_dps_at_rc_100']} deg/s; written to {path}"
              + ("" if args.config else " (pass it as --config)"))  # fmt: skip
    return 0


def _plan(args: argparse.Namespace) -> CalibrationPlan:
    defaults = CalibrationPlan()
    try:
        sticks = tuple(int(v) for v in args.sticks.split(",")) if args.sticks else defaults.sticks
        step_s = defaults.step_s if args.step is None else args.step
        return CalibrationPlan(sticks, step_s, min(defaults.settle_s, step_s / 3))
    except ValueError as exc:
        raise UserError(f"calibrate: --sticks/--step: {exc}") from None


def fly_calibration(backend: TelloBackend, plan: CalibrationPlan) -> tuple[Calibration, str]:
    """Connect, read the serial, take off, calibrate, land (also after a failure), close."""
    with backend:
        serial = backend.query("sn?")
        backend.takeoff()
        try:
            calibration = calibrate(backend, plan)
        finally:
            try:
                backend.land()
            except BackendError as exc:
                log.error("calibrate: land failed after the calibration: %s", exc)
    return calibration, serial


def write_calibration(path: Path, calibration: Calibration, serial: str, date: str) -> None:
    """Set the full scales, date and serial in [tello] of the TOML file, keeping the rest as written."""
    scale = calibration.full_scale
    values = {
        "full_scale_horizontal_mps": round(scale.horizontal_mps, 4),
        "full_scale_vertical_mps": round(scale.vertical_mps, 4),
        "full_scale_yaw_dps": round(scale.yaw_dps, 3),
        "calibrated_on": date,
        "calibrated_serial": serial,
    }
    text = path.read_text(encoding="utf-8") if path.exists() else ""
    updated = set_table_keys(text, "tello", values)
    try:  # never write a file the next run cannot load
        overlay(Config(), tomllib.loads(updated))
    except (ConfigError, ValueError) as exc:
        raise UserError(f"{path}: the calibrated config would not load ({exc}); fix the file and calibrate again") from None
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(updated, encoding="utf-8")


def set_table_keys(text: str, table: str, values: dict[str, object]) -> str:
    """`text` with `key = value` set for each key inside [table] (added where missing)."""
    lines = text.splitlines()
    start = next((i for i, line in enumerate(lines) if (m := _HEADER.match(line)) and m.group(1) == table), None)
    if start is None:
        lines += ([""] if lines else []) + [f"[{table}]"]
        start = len(lines) - 1
    end = next((i for i in range(start + 1, len(lines)) if _HEADER.match(lines[i])), len(lines))
    missing = dict(values)
    for i in range(start + 1, end):
        key = lines[i].split("=", 1)[0].strip()
        if "=" in lines[i] and key in missing:
            lines[i] = f"{key} = {_toml(missing.pop(key))}"
    while end > start + 1 and not lines[end - 1].strip():
        end -= 1  # new keys go after the table's last line, not after its trailing blank lines
    lines[end:end] = [f"{key} = {_toml(value)}" for key, value in missing.items()]
    return "\n".join(lines) + "\n"


def _toml(value: object) -> str:
    return json.dumps(value) if isinstance(value, str) else repr(value)
