"""The vehicle calls that block (takeoff, land), on a thread of their own so that the control loop
never waits on them; the emergency cuts through everything, from any thread, at once.

Each call's end is a Confirmation the loop drains at its next tick for the commander. `changed`
is notified whenever the runner goes busy or idle, so that a caller on simulated time (the closed
loop) can wait, by that event, until the runner has done all it can before time moves on."""

from __future__ import annotations

import logging
import threading
from collections import deque
from collections.abc import Callable

from bridges.base import Backend, CommandInterrupted
from pose2drone.control.commander import Confirmation
from pose2drone.control.modes import Command

log = logging.getLogger(__name__)


class CommandRunner(threading.Thread):
    def __init__(self, backend: Backend, changed: threading.Condition | None = None) -> None:
        super().__init__(name="pose2drone-commands", daemon=True)
        self._backend = backend
        self.changed = changed or threading.Condition()
        self._jobs: deque[Command] = deque()
        self._running: Command | None = None
        self._done: list[Confirmation] = []
        self._stopping = False
        self._emergency = threading.Event()

    @property
    def idle(self) -> bool:
        """Nothing queued and nothing in progress."""
        with self.changed:
            return not self._jobs and self._running is None

    @property
    def emergency_sent(self) -> bool:
        return self._emergency.is_set()

    def carry(self, command: Command) -> None:
        """Takeoff or land, after what is queued; nothing at all once the emergency was sent."""
        with self.changed:
            if not self._emergency.is_set():
                self._jobs.append(command)
                self.changed.notify_all()

    def supersede(self, command: Command) -> None:
        """The command in progress (and any queued) abandoned for this one, which goes next: the
        bridge's cancel() makes the call in progress raise at once and latches nothing."""
        with self.changed:
            self._jobs.clear()
            busy = self._running is not None
        if busy:
            self._backend.cancel()
        self.carry(command)

    def emergency(self) -> None:
        """Motors off now, from any thread: the queue cleared, the call in progress cancelled, then
        the bridge's emergency (it returns without waiting for an ack). Latches: nothing is
        carried after it."""
        with self.changed:  # latch and clear together: a job popped after this cannot exist
            self._emergency.set()
            self._jobs.clear()
            self.changed.notify_all()
        self._backend.cancel()
        self._backend.emergency()

    def wait_idle(self, timeout: float) -> bool:
        with self.changed:
            return self.changed.wait_for(lambda: not self._jobs and self._running is None, timeout)

    def drain(self) -> list[Confirmation]:
        """The calls that ended since the last drain."""
        with self.changed:
            done, self._done = self._done, []
        return done

    def run(self) -> None:
        while True:
            with self.changed:
                self.changed.wait_for(lambda: self._jobs or self._stopping)
                if self._stopping:
                    return
                self._running = command = self._jobs.popleft()
            confirmation = self._call(command)
            with self.changed:
                self._done.append(confirmation)
                self._running = None
                self.changed.notify_all()

    def _call(self, command: Command) -> Confirmation:
        call = self._backend.takeoff if command is Command.TAKEOFF else self._backend.land
        try:
            call()
        except CommandInterrupted as exc:
            log.info("%s interrupted: %s", command.value, exc)
            return Confirmation(command, False, interrupted=True, detail=str(exc))
        except Exception as exc:  # noqa: BLE001 - a refused or failed command is reported, the loop goes on
            log.warning("%s failed: %s: %s", command.value, type(exc).__name__, exc)
            return Confirmation(command, False, detail=f"{type(exc).__name__}: {exc}")
        return Confirmation(command, True)

    def stop(self, timeout: float = 2.0) -> None:
        """Ends the thread; a call in progress is cancelled first (the flight is over)."""
        with self.changed:
            self._stopping = True
            self._jobs.clear()
            busy = self._running is not None
            self.changed.notify_all()
        if busy:
            self._backend.cancel()
        if self.ident is not None:
            self.join(timeout)
