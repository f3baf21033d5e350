"""The frames of a teaching session: the registered user's skeleton and view on each frame where
they are seen. A live session is paced through its prompts on a clock; the HUD, when one serves,
shows every frame and where the session stands."""

from __future__ import annotations

import contextlib
import dataclasses
import itertools
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from typing import TYPE_CHECKING, ContextManager

from pose2drone.hud.teach import TeachHud, TeachProgress
from pose2drone.commands.progress import progress, say
from pose2drone.commands.sources import expected_frames, no_frames, open_source
from pose2drone.config import Config
from pose2drone.perception.identity.templates import Templates
from pose2drone.types import IdentityState, Skeleton, View

if TYPE_CHECKING:
    from pose2drone.perception.identity.tracker import UserTracker

# A live session: (prompt, seconds); the last one's frames are the user's everyday motion.
WEBCAM_PHASES = (("hold the pose facing the camera", 4.0), ("keep holding it, turned a little to your left", 4.0),
                 ("keep holding it, turned a little to your right", 4.0),
                 ("now drop it and move as you usually do (stand, turn, gesture at nothing)", 12.0))
Seen = tuple[Skeleton, View]


class Phases:
    """A live session's prompts on a clock: which one is on, and the seconds it has left."""

    def __init__(self, phases: Sequence[tuple[str, float]] = WEBCAM_PHASES) -> None:
        self.prompts = [prompt for prompt, _ in phases]
        self.seconds = [seconds for _, seconds in phases]
        self._ends = list(itertools.accumulate(self.seconds))

    def __len__(self) -> int:
        return len(self.prompts)

    def at(self, elapsed_s: float) -> tuple[int, float] | None:
        """(phase, seconds left in it), or None once the session is over."""
        return next(((i, end - elapsed_s) for i, end in enumerate(self._ends) if elapsed_s < end), None)


class Recorder:
    """Reads sources frame by frame and keeps the frames of one registered user; `progress` is
    where the session stands, shown on the HUD (None: no HUD) at every change."""

    def __init__(self, config: Config, templates: Templates, user: str, gesture: str, hud: TeachHud | None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        from pose2drone.perception.identity.face import FaceEmbedder
        from pose2drone.perception.pose import PoseEstimator
        from pose2drone.perception.view import ViewEstimator

        self._config, self._user, self._hud, self._clock = config, user, hud, clock
        self._templates = Templates({user: templates.users[user]})
        self._estimator, self._views = PoseEstimator(config.pose), ViewEstimator(config.view)
        self._faces = FaceEmbedder()  # its dlib models load once, however many sources are read
        self.progress = TeachProgress(gesture, user, "")

    def tell(self, **changes: object) -> None:
        self.progress = dataclasses.replace(self.progress, **changes)
        if self._hud is not None:
            self._hud.update(self.progress)

    def training(self) -> ContextManager[None]:
        """Around the training, which shows no frames for seconds (the HUD keeps saying so)."""
        self.progress = dataclasses.replace(self.progress, stage="training", seen=False)
        return contextlib.nullcontext() if self._hud is None else self._hud.training(self.progress)

    def _tracker(self) -> UserTracker:
        from pose2drone.perception.identity.tracker import UserTracker

        return UserTracker(self._config.identity, self._templates, self._faces)

    def frames(self, spec: str, phases: Phases | None) -> Iterator[tuple[int, Seen]]:
        """(phase, (skeleton, view)) for each frame where the registered user is seen; phase 0
        throughout without phases."""
        tracker, source = self._tracker(), open_source(spec, self._config)
        self._estimator.reset()  # nothing of the source before carries over
        self.tell(source=spec, phase=None, phases=len(phases) if phases else 0, prompt=None, phase_s=None,
                  seconds_left=None, frames=0, seen=False)
        start, phase, frames = self._clock(), -1, 0
        with source, progress(total=expected_frames(source), desc="teach", unit="frame") as bar:
            for frame in source:
                frames += 1
                bar.update()
                if phases is not None:
                    now = phases.at(self._clock() - start)
                    if now is None:
                        break
                    if now[0] != phase:
                        phase = now[0]
                        say(f"  {phases.prompts[phase]} ({phases.seconds[phase]:g} s)", bar, sys.stdout)
                    self.progress = dataclasses.replace(self.progress, phase=phase, prompt=phases.prompts[phase],
                                                        phase_s=phases.seconds[phase], seconds_left=now[1])
                if source.independent_frames:
                    self._estimator.reset()
                skeletons = self._estimator.estimate(frame)
                found = tracker.update(frame, skeletons)
                view = self._views.estimate(found.skeleton) if found is not None else View.AMBIGUOUS
                if self._hud is not None:
                    self._hud.show(frame, skeletons, found, view)
                kept = found is not None and found.state is not IdentityState.FALLBACK
                self.tell(frames=frames, kept=self.progress.kept + kept, seen=kept)
                if kept:
                    yield max(phase, 0), (found.skeleton, view)
        if not frames:
            raise no_frames(spec)
