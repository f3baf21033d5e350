"""The vehicle behind `fly --backend`: the Tello bridge or the MAVLink bridge (PX4 or ArduPilot).
The simulated drone (`--backend sim`, pose2drone/sim/wall_clock.py) is not made here: the app
never imports the simulator, the fly command hands it in.

Each bridge is imported when it is made: the MAVLink one pulls in pymavlink (a tenth of a second
of every start, of a Tello's flight too)."""

from __future__ import annotations

import dataclasses

from typing import TYPE_CHECKING

from pose2drone.config import Config, ConfigError

if TYPE_CHECKING:
    from bridges.base import Backend

SIMULATOR = "sim"
BACKENDS = ("tello", "px4", "ardupilot", SIMULATOR)


def _tello_address(config: Config, connect: str) -> Config:
    host, _, port = connect.rpartition(":") if ":" in connect else (connect, "", "")
    tello = dataclasses.replace(config.tello, host=host or connect)
    if port:
        if not port.isdigit() or not 1 <= int(port) <= 65535:
            raise ConfigError(f"--connect {connect!r}: expected HOST or HOST:PORT (1-65535) for the Tello")
        tello = dataclasses.replace(tello, command_port=int(port))
    return dataclasses.replace(config, tello=tello)


def make_backend(kind: str, config: Config, connect: str | None = None) -> Backend:
    """A real vehicle's bridge; connect: the Tello's HOST[:PORT], or a pymavlink connection string
    for PX4/ArduPilot."""
    if kind == SIMULATOR:
        raise ConfigError("--backend sim: the simulated vehicle comes from the fly command (pose2drone.sim.wall_clock)")
    if kind == "tello":
        from bridges.tello_udp import TelloBackend

        return TelloBackend((_tello_address(config, connect) if connect else config).tello)
    if kind in ("px4", "ardupilot"):
        if connect:
            config = dataclasses.replace(config, mavlink=dataclasses.replace(config.mavlink, connect=connect))
        from bridges.mavlink_protocol import Autopilot
        from pose2drone.flight.checked_autopilot import CheckedAutopilot

        return CheckedAutopilot(config, Autopilot(kind))
    raise ConfigError(f"unknown backend {kind!r}: expected one of {', '.join(BACKENDS)}")
