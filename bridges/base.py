"""The contract every vehicle bridge honours (Tello, MAVLink, simulator).

Conventions, pinned by the contract tests: a `Setpoint` is body-frame velocity, forward, right and
up in m/s, yaw rate in deg/s positive clockwise seen from above. `send()` never blocks: the bridge
keeps only the newest setpoint and streams it at its own fixed rate while the vehicle flies.
Every wait has a timeout; every failure is one of the exceptions below, with a message that says
what was asked and what came back.
"""

from __future__ import annotations

import abc
import logging
import math
from types import TracebackType
from typing import Protocol, runtime_checkable

from pose2drone.types import HOVER, Setpoint, Telemetry

log = logging.getLogger(__name__)


class BackendError(Exception):
    """Base of every failure a bridge reports."""


class NotConnected(BackendError):
    """An operation that needs a link was called before connect() or after close()."""


class ConnectFailed(BackendError):
    """The vehicle did not complete the handshake in time."""


class LinkLost(BackendError):
    """The vehicle stopped talking (no state / heartbeat within the link timeout)."""


class CommandTimeout(BackendError):
    """A command got no answer after all its retries."""


class CommandInterrupted(BackendError):
    """emergency() or cancel() cut a command short while it waited for its answer."""


class CommandDenied(BackendError):
    """The vehicle answered a command with a refusal; `result` is its code or text."""

    def __init__(self, command: str, result: object, detail: str = "") -> None:
        self.command = command
        self.result = result
        super().__init__(f"{command} denied by the vehicle: {result}{f' ({detail})' if detail else ''}")


@runtime_checkable
class Backend(Protocol):
    """What the rest of pose2drone may call on a vehicle; safe to call from any thread."""

    def connect(self) -> None: ...

    def takeoff(self) -> None: ...

    def land(self) -> None: ...

    def emergency(self) -> None:
        """Motors off now, whatever the vehicle is doing. Latches for the run and returns without
        waiting for any answer (acks are logged when they come); a command in progress raises
        CommandInterrupted, and no command asked before or after it (takeoff, arm, mode, land)
        leaves the machine afterwards: the latch is checked as each datagram or message is sent."""

    def cancel(self) -> None:
        """Abandon the command in progress, if any: its call raises CommandInterrupted at once.
        Sends nothing and latches nothing, so a land asked next reaches the vehicle at once."""

    def hold(self) -> None:
        """Hover in place: the streamed setpoint becomes zero."""

    def send(self, setpoint: Setpoint) -> None: ...

    def telemetry(self) -> Telemetry: ...

    def drops(self) -> dict[str, int]:
        """What the bridge received and threw away, by reason (garbage, foreign, ...)."""

    def close(self) -> None: ...

    def __enter__(self) -> Backend: ...

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None: ...


class BackendBase(abc.ABC):
    """A base for bridges (the simulator's too): context manager (connect on enter, close on
    exit) and hold() as a zero setpoint; the rest each bridge implements."""

    def __enter__(self) -> BackendBase:
        self.connect()
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()

    def hold(self) -> None:
        self.send(HOVER)

    @abc.abstractmethod
    def connect(self) -> None: ...

    @abc.abstractmethod
    def takeoff(self) -> None: ...

    @abc.abstractmethod
    def land(self) -> None: ...

    @abc.abstractmethod
    def emergency(self) -> None: ...

    @abc.abstractmethod
    def cancel(self) -> None: ...

    @abc.abstractmethod
    def send(self, setpoint: Setpoint) -> None: ...

    @abc.abstractmethod
    def telemetry(self) -> Telemetry: ...

    @abc.abstractmethod
    def drops(self) -> dict[str, int]: ...

    @abc.abstractmethod
    def close(self) -> None: ...


def safe_setpoint(setpoint: object) -> Setpoint | None:
    """The setpoint if it can be flown, else None: not a Setpoint, or any axis NaN/inf."""
    if not isinstance(setpoint, Setpoint):
        return None
    axes = (setpoint.forward, setpoint.right, setpoint.up, setpoint.yaw_rate_dps)
    try:
        if all(math.isfinite(float(v)) for v in axes):
            return setpoint
    except (TypeError, ValueError):
        pass
    return None
