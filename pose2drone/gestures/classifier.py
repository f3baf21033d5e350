"""One frame's gesture (N = 1): arm states through the table, or a side gesture."""

from __future__ import annotations

import math
from dataclasses import dataclass

from pose2drone.config import GestureProfile
from pose2drone.gestures.arm_state import AngleClass, ArmSide, ArmState, angle_class, classify_arm, in_interval
from pose2drone.gestures.geometry import IMAGE_DOWN, Point, angle_deg, norm, sub, trusted_points
from pose2drone.gestures.table import GestureTable
from pose2drone.types import Joint, Skeleton, View


def torso_down(points: list[Point]) -> Point | None:
    """Neck to the mid-hip (or to the one hip seen); None without a neck or a hip."""
    hips = [p for p in (points[Joint.R_HIP], points[Joint.L_HIP]) if not math.isnan(p[0])]
    neck = points[Joint.NECK]
    if not hips or math.isnan(neck[0]):
        return None
    return sum(p[0] for p in hips) / len(hips) - neck[0], sum(p[1] for p in hips) / len(hips) - neck[1]


def with_shoulder_line(points: list[Point]) -> list[Point]:
    """The points with a missing neck or shoulder put back from the other two (the neck is the
    shoulders' midpoint, in OpenPose's skeleton and ours); unchanged unless exactly one is missing."""
    right, left, neck = points[Joint.R_SHOULDER], points[Joint.L_SHOULDER], points[Joint.NECK]
    missing = [math.isnan(p[0]) for p in (right, left, neck)]
    if sum(missing) != 1:
        return points
    completed = list(points)
    if missing[2]:
        completed[Joint.NECK] = ((right[0] + left[0]) / 2.0, (right[1] + left[1]) / 2.0)
    else:
        seen = left if missing[0] else right
        completed[Joint.R_SHOULDER if missing[0] else Joint.L_SHOULDER] = (2.0 * neck[0] - seen[0], 2.0 * neck[1] - seen[1])
    return completed


def shoulder_width(points: list[Point]) -> float:
    """NaN unless both shoulders are seen (then a missing torso ratio never vetoes)."""
    return norm(sub(points[Joint.R_SHOULDER], points[Joint.L_SHOULDER]))


def facing_sign(points: list[Point]) -> float:
    """In a side view, +1 if the face points to the image's right, -1 left, 0 unknown."""
    nose_x = points[Joint.NOSE][0]
    for behind in (Joint.R_EAR, Joint.L_EAR, Joint.NECK):
        dx = nose_x - points[behind][0]
        if math.isfinite(dx) and dx != 0.0:
            return math.copysign(1.0, dx)
    return 0.0


@dataclass(frozen=True)
class Reading:
    """One frame's gesture (None: none) and the arm states it was read from."""

    gesture: str | None
    arms: tuple[ArmState, ArmState]  # the person's right arm, left arm


class GestureClassifier:
    def __init__(self, profile: GestureProfile, table: GestureTable, min_confidence: float) -> None:
        self.profile = profile
        self.table = table
        self.min_confidence = min_confidence

    def arm_states(self, skeleton: Skeleton) -> tuple[ArmState, ArmState]:
        """(the person's right arm, left arm)."""
        return self._arm_states(self._points(skeleton))

    def _points(self, skeleton: Skeleton) -> list[Point]:
        points = trusted_points(skeleton, self.min_confidence)
        return with_shoulder_line(points) if self.profile.complete_shoulders else points

    def _arm_states(self, points: list[Point]) -> tuple[ArmState, ArmState]:
        return classify_arm(points, ArmSide.RIGHT, self.profile), classify_arm(points, ArmSide.LEFT, self.profile)

    def classify(self, skeleton: Skeleton, view: View) -> str | None:
        return self.read(skeleton, view).gesture

    def read(self, skeleton: Skeleton, view: View) -> Reading:
        points = self._points(skeleton)
        arms = self._arm_states(points)
        return Reading(self._gesture(points, view, arms), arms)

    def _gesture(self, points: list[Point], view: View, arms: tuple[ArmState, ArmState]) -> str | None:
        down = torso_down(points)
        if down is not None and angle_deg(down, IMAGE_DOWN) > self.profile.upright_max_tilt_deg:
            return None  # lying, bending, push-ups: arms then mean nothing
        if view is View.SIDE or (view is View.AMBIGUOUS and self._side_from_above(points)):
            return self._side_gesture(points, IMAGE_DOWN if down is None else down)  # no hips: upright
        if down is not None and norm(down) < self.profile.min_torso_ratio * shoulder_width(points):
            return None  # a torso seen end-on: lying towards the camera, bowing
        return self.table.frontal.get(arms)

    def _side_from_above(self, points: list[Point]) -> bool:
        """A profile seen from above or below: the shoulders close across the image."""
        ratio = self.profile.side_max_shoulder_dx
        across = abs(points[Joint.R_SHOULDER][0] - points[Joint.L_SHOULDER][0])
        return ratio is not None and across <= ratio * norm(sub(points[Joint.NOSE], points[Joint.NECK]))

    def _side_gesture(self, points: list[Point], torso: Point) -> str | None:
        """The near arm held straight, perpendicular to the torso, pointing where the face points.
        An upright person shows the camera their right side only while facing the image's right
        (and their left while facing left), so the face says which arm may gesture."""
        facing = facing_sign(points)
        side = {1.0: ArmSide.RIGHT, -1.0: ArmSide.LEFT}.get(facing)
        if side is None or side not in self.table.side or not self._points_ahead(points, side, torso, facing):
            return None
        return self.table.side[side]

    def _points_ahead(self, points: list[Point], side: ArmSide, torso: Point, facing: float) -> bool:
        s, e, w = (points[j] for j in side.joints)
        if norm(sub(w, s)) < self.profile.min_side_arm_ratio * norm(sub(points[Joint.NOSE], points[Joint.NECK])):
            return False  # seen end-on: pointing at the camera, not ahead
        if angle_class(angle_deg(sub(w, e), sub(s, e)), self.profile) is not AngleClass.STRAIGHT:
            return False
        if not in_interval(angle_deg(sub(e, s), torso), self.profile.side_torso_deg):
            return False
        return math.copysign(1.0, w[0] - s[0]) == facing
