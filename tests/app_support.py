"""For the tests that fly the whole app: photo folders played as video, and a backend spy."""

from __future__ import annotations

import threading
import time
from pathlib import Path

from bridges.base import Backend
from conftest import DATA
from pose2drone.types import Setpoint, Telemetry


def photo_folder(dest: Path, *classes: str) -> Path:
    """The gesture photos of these dataset classes, in this order, as one folder (symlinks)."""
    dest.mkdir(parents=True, exist_ok=True)
    count = 0
    for name in classes:
        for photo in sorted((DATA / "gestures" / name).glob("*.jpg")):
            count += 1
            (dest / f"{count:03d}.jpg").symlink_to(photo)
    return dest


def wait_until(condition, timeout: float) -> bool:
    """Polls a condition (never a sleep standing in for it) for at most timeout seconds."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.01)
    return False


class SpyBackend:
    """Passes every call to the real backend and records it with its time: (t, name, argument)."""

    def __init__(self, inner: Backend) -> None:
        self.inner = inner
        self.calls: list[tuple[float, str, object]] = []
        self._lock = threading.Lock()

    def _note(self, name: str, arg: object = None) -> None:
        with self._lock:
            self.calls.append((time.monotonic(), name, arg))

    def named(self, name: str) -> list[tuple[float, str, object]]:
        with self._lock:
            return [c for c in self.calls if c[1] == name]

    def connect(self) -> None:
        self._note("connect")
        self.inner.connect()

    def takeoff(self) -> None:
        self._note("takeoff")
        self.inner.takeoff()

    def land(self) -> None:
        self._note("land")
        self.inner.land()

    def emergency(self) -> None:
        self._note("emergency")
        self.inner.emergency()

    def cancel(self) -> None:
        self._note("cancel")
        self.inner.cancel()

    def hold(self) -> None:
        self._note("hold")
        self.inner.hold()

    def send(self, setpoint: Setpoint) -> None:
        self._note("send", setpoint)
        self.inner.send(setpoint)

    def telemetry(self) -> Telemetry:
        telemetry = self.inner.telemetry()
        self._note("telemetry", telemetry)  # when the app learnt it: a tick's first call
        return telemetry

    def drops(self) -> dict[str, int]:
        return self.inner.drops()

    def close(self) -> None:
        self._note("close")
        self.inner.close()
