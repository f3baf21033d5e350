"""Keys from the HUD (any thread) to the control loop. Emergency does not wait for the next
tick: it goes to the vehicle at once, from the thread that received it."""

from __future__ import annotations

import threading
from collections.abc import Callable

from pose2drone.control.modes import Key

# More presses than this between two ticks are a stuck or hostile client: the oldest go.
MAX_PENDING = 64


class KeyInbox:
    def __init__(self, emergency: Callable[[], None]) -> None:
        self._emergency = emergency
        self._lock = threading.Lock()
        self._pending: list[Key] = []

    def press(self, name: str) -> bool:
        """False (and nothing happens) for a name that is not one of the keys."""
        try:
            key = Key(name)
        except ValueError:
            return False
        if key is Key.EMERGENCY:
            self._emergency()
        with self._lock:
            self._pending.append(key)
            del self._pending[:-MAX_PENDING]
        return True

    def drain(self) -> list[Key]:
        with self._lock:
            keys, self._pending = self._pending, []
        return keys
