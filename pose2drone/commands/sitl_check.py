"""`pose2drone sitl-check`: a smoke flight against PX4 or ArduPilot SITL through our MAVLink bridge.

Connect, arm and take off to 1.5 m, fly a 1 m square by body-velocity setpoints (forward,
right, back, left), land; print PASS or FAIL for each step and exit 0 only if all passed. A failed
step stops the flight: the vehicle is landed (or, if that fails too, disarmed) and the steps
left are reported as SKIP. How to start each SITL: sitl_configs/README.md.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from dataclasses import dataclass
from typing import Callable

from bridges.base import BackendError
from bridges.mavlink import MavlinkBackend
from bridges.mavlink_protocol import Autopilot
from pose2drone.config import load_config
from pose2drone.errors import UserError
from pose2drone.types import Setpoint

DEFAULT_CONNECT = {"px4": "udpin:0.0.0.0:14540", "ardupilot": "udpin:0.0.0.0:14550"}
# Body directions of the square's legs, (forward, right) unit vectors.
LEGS = (("forward", 1.0, 0.0), ("right", 0.0, 1.0), ("back", -1.0, 0.0), ("left", 0.0, -1.0))


@dataclass(frozen=True)
class StepResult:
    name: str
    status: str  # PASS, FAIL, SKIP
    detail: str


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("sitl-check", description=__doc__)
    parser.add_argument("--backend", choices=sorted(DEFAULT_CONNECT), required=True)
    parser.add_argument("--connect", help="MAVLink connection string (default: 14540 for PX4, 14550 for ArduPilot)")
    parser.add_argument("--height", type=float, default=1.5, help="take-off height, m")
    parser.add_argument("--side", type=float, default=1.0, help="square side, m")
    parser.add_argument("--speed", type=float, default=0.5, help="leg speed, m/s")
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of lines")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    for name in ("height", "side", "speed"):
        value = getattr(args, name)
        if not (math.isfinite(value) and 0 < value <= 10):
            print(f"pose2drone sitl-check: --{name} must be in (0, 10], got {value}", file=sys.stderr)
            return 2
    config = dataclasses.replace(
        load_config(args.config).mavlink,
        connect=args.connect or DEFAULT_CONNECT[args.backend],
        takeoff_height_m=args.height,
    )
    results = fly(MavlinkBackend(config), Autopilot(args.backend), args.side, args.speed, args.height)
    if args.json:
        print(json.dumps({"passed": all(r.status == "PASS" for r in results),
                          "steps": [dataclasses.asdict(r) for r in results]}))  # fmt: skip
    else:
        for r in results:
            print(f"{r.status:4}  {r.name}: {r.detail}")
    return 0 if all(r.status == "PASS" for r in results) else 1


def fly(backend: MavlinkBackend, expected: Autopilot, side_m: float, speed_mps: float, height_m: float) -> list[StepResult]:
    steps: list[tuple[str, Callable[[], str]]] = [
        ("connect", lambda: _connect(backend, expected)),
        (f"arm and take off to {height_m:.1f} m", lambda: _takeoff(backend, height_m)),
    ]
    steps += [(f"leg {i + 1}: {side_m:.1f} m {name}", _leg(backend, f, r, side_m, speed_mps))
              for i, (name, f, r) in enumerate(LEGS)]  # fmt: skip
    steps.append(("land", lambda: _land(backend)))
    results: list[StepResult] = []
    try:
        for name, step in steps:
            if results and results[-1].status != "PASS":
                results.append(StepResult(name, "SKIP", "an earlier step failed"))
                continue
            try:
                results.append(StepResult(name, "PASS", step()))
            except (BackendError, StepFailed) as exc:
                results.append(StepResult(name, "FAIL", str(exc)))
                _bring_down(backend)
    finally:
        backend.close()
    return results


class StepFailed(UserError):
    """A step ran but the vehicle did not do what it should: a failed run."""

    exit_code = 1


def _connect(backend: MavlinkBackend, expected: Autopilot) -> str:
    backend.connect()
    if backend.autopilot is not expected:
        raise StepFailed(f"the vehicle is {backend.autopilot.value if backend.autopilot else '?'}, not {expected.value}")
    telemetry = backend.telemetry()
    return f"{expected.value}, battery {telemetry.battery_pct:.0f}%, mode {telemetry.extra.get('mode')}"


def _takeoff(backend: MavlinkBackend, height_m: float) -> str:
    backend.takeoff()
    height = backend.telemetry().height_m
    if not abs(height - height_m) <= 0.3:
        raise StepFailed(f"height {height:.2f} m after take-off, wanted {height_m:.2f} m")
    return f"height {height:.2f} m, mode {backend.telemetry().extra.get('mode')}"


def _position(backend: MavlinkBackend) -> tuple[float, float, float]:
    extra = backend.telemetry().extra
    return extra.get("north_m", math.nan), extra.get("east_m", math.nan), extra.get("heading_deg", math.nan)


def _leg(backend: MavlinkBackend, forward: float, right: float, side_m: float, speed_mps: float) -> Callable[[], str]:
    def fly_leg() -> str:
        north0, east0, heading = _position(backend)
        backend.send(Setpoint(forward=forward * speed_mps, right=right * speed_mps))
        time.sleep(side_m / speed_mps)
        backend.hold()
        time.sleep(min(1.0, 0.5 / speed_mps))  # let it stop before measuring
        north1, east1, _ = _position(backend)
        if not backend.telemetry().link_alive:
            raise StepFailed("link lost during the leg")
        if math.isnan(north0 + north1 + heading):
            return "flown (no LOCAL_POSITION_NED / heading to check it)"
        # The world displacement, turned into the body frame of the leg's start.
        dn, de = north1 - north0, east1 - east0
        h = math.radians(heading)
        moved_forward = dn * math.cos(h) + de * math.sin(h)
        moved_right = -dn * math.sin(h) + de * math.cos(h)
        along = moved_forward * forward + moved_right * right
        across = abs(moved_forward * right - moved_right * forward)
        if not (0.5 * side_m <= along <= 1.6 * side_m and across <= 0.5 * side_m):
            raise StepFailed(f"moved {along:.2f} m along and {across:.2f} m across, wanted {side_m:.2f} m along")
        return f"moved {along:.2f} m along, {across:.2f} m across"

    return fly_leg


def _land(backend: MavlinkBackend) -> str:
    backend.land()
    return f"on the ground, height {backend.telemetry().height_m:.2f} m"


def _bring_down(backend: MavlinkBackend) -> None:
    """After a failure: land if flying; if even that fails, cut the motors."""
    telemetry = backend.telemetry()
    if not (telemetry.link_alive and telemetry.in_air):
        return
    try:
        backend.land()
    except BackendError:
        try:
            backend.emergency()
        except BackendError:
            pass  # nothing more a program can do; the autopilot's own failsafes remain
