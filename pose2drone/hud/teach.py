"""The HUD of a teaching session (`gestures teach`): the camera with the skeletons drawn as in
flight, and in place of the flight panels the session's progress (state["teaching"], which the
page reads). No key does anything here: there is nothing to fly."""

from __future__ import annotations

import contextlib
import dataclasses
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

from pose2drone.hud.serve import open_hud
from pose2drone.runtime.records import FrameRecord
from pose2drone.config import AppConfig
from pose2drone.types import Frame, Observation, Skeleton, User, View

BEAT_S = 0.25  # while training (no frames), the state is renewed this often so the page sees the app alive


@dataclass(frozen=True)
class TeachProgress:
    """Where a teaching session stands. stage: recording, training, taught or refused."""

    gesture: str
    user: str
    source: str
    phase: int | None = None  # index of the live session's current prompt; None for a file or folder
    phases: int = 0
    prompt: str | None = None
    phase_s: float | None = None  # the current prompt's length
    seconds_left: float | None = None
    frames: int = 0  # frames read from the source
    kept: int = 0  # frames where the registered user was seen, kept for teaching
    seen: bool = False  # the user on the newest frame
    stage: str = "recording"
    outcome: str | None = None  # the session's last line: taught ... / refused: ...
    training_s: float | None = None


def teach_state(progress: TeachProgress, now: float) -> dict[str, Any]:
    """now: the app's clock (it changes with every state, so the page can tell a live app from a stalled one)."""
    teaching = dataclasses.asdict(progress)
    for key in ("phase_s", "seconds_left", "training_s"):
        if teaching[key] is not None:
            teaching[key] = round(teaching[key], 1)
    return {"t": now, "teaching": teaching}


def _refuse(_key: str) -> bool:
    return False


class TeachHud:
    """Binds at once (HudUnavailable where the port is taken); show() each frame, update() each
    change of progress."""

    def __init__(self, config: AppConfig, host: str | None, port: int | None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.feed, self.server = open_hud(config, host, port, _refuse)
        self._clock = clock

    @property
    def url(self) -> str:
        return self.server.url

    def start(self) -> None:
        self.server.start()

    def show(self, frame: Frame, skeletons: Sequence[Skeleton], user: User | None, view: View) -> None:
        """The frame with everyone's skeleton drawn and the user highlighted, as fly's HUD draws them."""
        record = FrameRecord(frame.index, frame.t, self._clock(), frame.width, frame.height, tuple(skeletons), user,
                             view.value, None, None, None, None, Observation(frame.t))
        self.feed.offer(frame.image, record)

    def update(self, progress: TeachProgress) -> None:
        self.feed.set_state(teach_state(progress, self._clock()))

    @contextlib.contextmanager
    def training(self, progress: TeachProgress) -> Iterator[None]:
        """Training shows no frames for seconds: the state is renewed with the seconds it has taken."""
        done = threading.Event()
        started = self._clock()

        def beat() -> None:
            while True:
                self.update(dataclasses.replace(progress, stage="training", training_s=self._clock() - started))
                if done.wait(BEAT_S):
                    return

        beater = threading.Thread(target=beat, name="teach-hud-beat", daemon=True)
        beater.start()
        try:
            yield
        finally:
            done.set()
            beater.join()

    def close(self, linger_s: float = 1.0) -> None:
        """A page that watches gets the last state (the outcome) before the server goes."""
        if self.feed.viewers:
            self.feed.wait_state_served(linger_s)
        self.server.close()
        self.feed.close()
