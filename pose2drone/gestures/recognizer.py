"""The gesture box: the user's skeleton and view in, a stable GestureEvent out."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

from pose2drone.config import GestureConfig
from pose2drone.gestures.arm_state import ArmState
from pose2drone.gestures.hold import HoldCheck
from pose2drone.gestures.profiles import frame_classifier
from pose2drone.gestures.table import GestureTable
from pose2drone.gestures.taught import TaughtGesture
from pose2drone.gestures.temporal import Progress, TemporalFilter
from pose2drone.types import GestureEvent, Skeleton, User, View


class GestureRecognizer:
    def __init__(self, config: GestureConfig | None = None, table: GestureTable | None = None,
                 taught: Sequence[TaughtGesture] = ()) -> None:
        """taught: the user's own gestures, read where no table gesture is; a name the table
        has is the table's."""
        config = config or GestureConfig()
        self.table = table or GestureTable.load(config.extra_tables)
        profile = config.active_profile
        self.classifier = frame_classifier(config, self.table)
        self.taught = tuple(g for g in taught if g.name not in self.table.names)
        self._min_confidence = config.joint_min_confidence
        self.hold = HoldCheck(profile.hold_window_s, profile.hold_smoothing_s, profile.max_hold_speed)
        self.temporal = TemporalFilter(config)
        self._frames_seen = 0
        self.current: str | None = None  # this frame's reading (N = 1), for the HUD
        self.read_as: str | None = None  # this frame's reading before the hold check
        self.arms: tuple[ArmState, ArmState] | None = None  # the user's right and left arm this frame

    @property
    def progress(self) -> Progress:
        return self.temporal.progress

    def reset(self) -> None:
        self.temporal.reset()
        self.hold.reset()
        self.current = None
        self.read_as = None
        self.arms = None

    def update(self, user: User | None, view: View, t: float, frame_index: int | None = None) -> GestureEvent | None:
        """No user (or no gesture) breaks any run in progress."""
        return self.update_skeleton(None if user is None else user.skeleton, view, t, frame_index)

    def _taught(self, skeleton: Skeleton, view: View) -> TaughtGesture | None:
        return next((g for g in self.taught if g.reads(skeleton, view, self._min_confidence)), None)

    def update_skeleton(self, skeleton: Skeleton | None, view: View, t: float,
                        frame_index: int | None = None) -> GestureEvent | None:
        index = self._frames_seen if frame_index is None else frame_index
        self._frames_seen += 1
        held = self.hold.update(skeleton, t)
        reading = None if skeleton is None else self.classifier.read(skeleton, view)
        self.arms = None if reading is None else reading.arms
        gesture = None if reading is None else reading.gesture
        taught = self._taught(skeleton, view) if skeleton is not None and gesture is None and self.taught else None
        self.read_as = taught.name if taught is not None else gesture
        self.current = self.read_as if held else None
        event = self.temporal.update(self.current, t, index)
        if event is not None and taught is not None:
            return dataclasses.replace(event, action=taught.action)
        return event
