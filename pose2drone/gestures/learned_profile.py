"""The `learned` gesture profile: the table's built-in gestures read by a classifier trained on
the synthetic multi-view person (pose2drone/eval/gestures/profile_training.py), shipped beside
this module; it reads each joint's depth where the pose step estimates one. The arm states (the
HUD's) stay the default profile's rules."""

from __future__ import annotations

from importlib import resources

import numpy as np

from pose2drone.gestures.classifier import GestureClassifier, Reading
from pose2drone.gestures.keypoints import with_depth
from pose2drone.gestures.learned import LearnedModel
from pose2drone.gestures.table import GestureTable, SideGesture
from pose2drone.types import Skeleton, View

LEARNED_PROFILE = "learned_profile.npz"


def load_learned_profile() -> LearnedModel:
    with resources.files("pose2drone.gestures").joinpath(LEARNED_PROFILE).open("rb") as handle:
        with np.load(handle) as arrays:
            return LearnedModel.from_arrays(dict(arrays))


class LearnedClassifier:
    """GestureClassifier's interface: gestures from the model, arm states from the rules.
    Gestures the model does not know (a user's extra table) are read by the rules."""

    def __init__(self, model: LearnedModel, rules: GestureClassifier) -> None:
        self.model = model
        self.rules = rules
        self.table = rules.table
        self.min_confidence = rules.min_confidence

    def arm_states(self, skeleton: Skeleton):  # type: ignore[no-untyped-def]
        return self.rules.arm_states(skeleton)

    def classify(self, skeleton: Skeleton, view: View) -> str | None:
        return self.read(skeleton, view).gesture

    def read(self, skeleton: Skeleton, view: View) -> Reading:
        ruled = self.rules.read(skeleton, view)
        if ruled.gesture is not None and ruled.gesture not in self.model.labels:
            return ruled
        row = with_depth(skeleton, view, self.min_confidence)
        gesture = None if row is None else self.model.classify_rows(row[None])[0]
        if gesture not in self.table.names or not view_allows(gesture, self.table, view):
            return Reading(None, ruled.arms)
        return Reading(gesture, ruled.arms)


def view_allows(gesture: str, table: GestureTable, view: View) -> bool:
    """The table's rule, frontal gestures in any view but a side one, side gestures in a side view;
    and in an ambiguous one, where a profile seen from above or below often hides an ear (the
    model was trained on those and reads the view beside the joints)."""
    if isinstance(table.entry(gesture), SideGesture):
        return view in (View.SIDE, View.AMBIGUOUS)
    return view is not View.SIDE
