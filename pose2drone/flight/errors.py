"""The ways a flight cannot start that the user can put right, each one line with what to do."""

from __future__ import annotations

from pose2drone.config import Config
from pose2drone.errors import UserError

DEFAULT_TELLO_HOST = "192.168.10.1"


class VehicleUnreachable(UserError):
    """The vehicle never answered the connect: nothing flew, nothing is left in the air."""

    exit_code = 1


class BadConnect(VehicleUnreachable):
    """Not even our own end of the link opened (a port out of range, no such device): a usage mistake."""

    exit_code = 2


class FoxgloveUnavailable(UserError):
    def __init__(self, host: str, port: int, cause: BaseException) -> None:
        super().__init__(f"cannot serve Foxglove on {host}:{port} ({cause}): another `pose2drone fly --foxglove` may "
                         f"hold the port; pick another with --foxglove N (0: any free port)")


def vehicle_address(kind: str, config: Config, connect: str | None) -> str:
    if connect:
        return connect if kind != "tello" or ":" in connect else f"{connect}:{config.tello.command_port}"
    if kind == "tello":
        return f"{config.tello.host}:{config.tello.command_port}"
    return config.mavlink.connect


def _opened_nothing(cause: BaseException) -> bool:
    return "cannot open" in str(cause)  # the bridges' words for a link whose own end did not open


def _likely_cause(kind: str, address: str, cause: BaseException) -> str:
    if _opened_nothing(cause):
        example = "HOST:PORT" if kind == "tello" else "udpin:0.0.0.0:14540"
        return f"check --connect (for example {example})"
    if kind == "tello":
        if address.startswith(DEFAULT_TELLO_HOST + ":"):
            return "is this computer on the Tello's Wi-Fi (TELLO-xxxxxx) and the Tello switched on?"
        return "is a Tello answering there? (--connect HOST[:PORT])"
    return (f"is the {kind} vehicle or SITL running and sending MAVLink to {address}? "
            "(sitl_configs/README.md; --connect URL)")


def connect_error(kind: str, config: Config, connect: str | None, cause: BaseException) -> VehicleUnreachable:
    """One line: the address tried, what the bridge said, and the likely cause."""
    address = vehicle_address(kind, config, connect)
    message = f"cannot connect to the {kind} vehicle at {address} ({cause}); {_likely_cause(kind, address, cause)}"
    return BadConnect(message) if _opened_nothing(cause) else VehicleUnreachable(message)
