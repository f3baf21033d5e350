"""One frame's gesture (N = 1): arm states through the table, or a side gesture."""

from __future__ import annotations

import math
from dataclasses import dataclass

from pose2drone.config import GestureProfile
from pose2drone.gestures.arm_depth import classify_arm_3d, held_ahead_3d, upper_arm_bearing_deg
from pose2drone.gestures.arm_state import (AngleClass, ArmSide, ArmState, angle_class, classify_arm, in_interval,
                                           upper_arm_beta)
from pose2drone.gestures.geometry import (IMAGE_DOWN, Point, Point3, angle_deg, norm, sub, torso_down, trusted_points,
                                         trusted_points_3d)
from pose2drone.gestures.table import GestureTable
from pose2drone.types import Joint, Skeleton, View

# What the 2D rules read of an arm turned toward the camera: no state (the upper arm end-on) or
# hanging (an upper arm level toward a camera above runs down the image). Any other state (but a
# raised one leaning out, an out one upright or bent, a forearm up or down on a straight elbow:
# GestureClassifier._foreshortened) stands as the image shows it: its x and y are far surer than
# an estimated depth (BlazePose's z on the development photos reads straight arms held out as
# bent or hanging).
FORESHORTENED_READINGS = (ArmState.NONE, ArmState.HANGING)


def with_shoulder_line(points: list[Point] | list[Point3]) -> list[Point] | list[Point3]:
    """The points (2D or 3D) with a missing neck or shoulder put back from the other two (the
    neck is the shoulders' midpoint, in OpenPose's skeleton and ours); unchanged unless exactly
    one is missing."""
    right, left, neck = points[Joint.R_SHOULDER], points[Joint.L_SHOULDER], points[Joint.NECK]
    missing = [math.isnan(p[0]) for p in (right, left, neck)]
    if sum(missing) != 1:
        return points
    completed = list(points)
    if missing[2]:
        completed[Joint.NECK] = tuple((r + l) / 2.0 for r, l in zip(right, left))
    else:
        seen = left if missing[0] else right
        completed[Joint.R_SHOULDER if missing[0] else Joint.L_SHOULDER] = tuple(2.0 * n - v for n, v in zip(neck, seen))
    return completed  # type: ignore[return-value]


def with_nose(points: list[Point]) -> list[Point]:
    """The points with an unseen nose put at the eyes' midpoint (or the one eye seen): just above
    it, and ahead of the ears as it is; unchanged where the nose is seen or no eye is."""
    eyes = [points[j] for j in (Joint.R_EYE, Joint.L_EYE) if not math.isnan(points[j][0])]
    if not math.isnan(points[Joint.NOSE][0]) or not eyes:
        return points
    completed = list(points)
    completed[Joint.NOSE] = (sum(e[0] for e in eyes) / len(eyes), sum(e[1] for e in eyes) / len(eyes))
    return completed


def nose_neck(points: list[Point]) -> float:
    """The nose-to-neck length, the side rules' scale (NaN where either is unseen or they meet)."""
    length = norm(sub(points[Joint.NOSE], points[Joint.NECK]))
    return length if length > 0 else math.nan


def shoulders_across(points: list[Point]) -> float:
    """How far apart the shoulders lie across the image, in nose-to-neck lengths (NaN: unseen)."""
    return abs(points[Joint.R_SHOULDER][0] - points[Joint.L_SHOULDER][0]) / nose_neck(points)


def image_elbow_deg(points: list[Point], side: ArmSide) -> float:
    """The elbow's angle in the image, 180 straight (NaN where a joint is unseen)."""
    shoulder, elbow, wrist = (points[j] for j in side.joints)
    return angle_deg(sub(wrist, elbow), sub(shoulder, elbow))


def forearm_off_vertical(points: list[Point], side: ArmSide) -> float:
    """How far the forearm runs from the image's vertical, up or down: 0..90 (NaN where unseen)."""
    _, elbow, wrist = (points[j] for j in side.joints)
    tilt = angle_deg(sub(wrist, elbow), IMAGE_DOWN)
    return min(tilt, 180.0 - tilt)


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


def pointing_toward(shoulder: Point, wrist: Point, facing: float) -> bool:
    """The hand lies from the shoulder on the side of the image the face points to."""
    return math.copysign(1.0, wrist[0] - shoulder[0]) == facing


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
        return self._arm_states(self._points(skeleton), self._points_3d(skeleton))

    def _points(self, skeleton: Skeleton) -> list[Point]:
        points = trusted_points(skeleton, self.min_confidence)
        if self.profile.nose_from_eyes:
            points = with_nose(points)
        return with_shoulder_line(points) if self.profile.complete_shoulders else points  # type: ignore[return-value]

    def _points_3d(self, skeleton: Skeleton) -> list[Point3] | None:
        """With depth, where the profile reads arms in 3D; else None."""
        points = trusted_points_3d(skeleton, self.min_confidence) if self.profile.depth_arms else None
        completed = points and self.profile.complete_shoulders
        return with_shoulder_line(points) if completed else points  # type: ignore[arg-type, return-value]

    def _arm_states(self, points: list[Point], points_3d: list[Point3] | None) -> tuple[ArmState, ArmState]:
        return self._arm(points, points_3d, ArmSide.RIGHT), self._arm(points, points_3d, ArmSide.LEFT)

    def _arm(self, points: list[Point], points_3d: list[Point3] | None, side: ArmSide) -> ArmState:
        """By the 2D rules, where depth (if any) rereads the states foreshortening makes of others;
        a state the depth finds none of stays: it adds states, never takes one away."""
        flat = classify_arm(points, side, self.profile)
        if points_3d is None or not self._foreshortened(points, side, flat):
            return flat
        state = classify_arm_3d(points_3d, side, self.profile)
        return flat if state in (None, ArmState.NONE) else state

    def _foreshortened(self, points: list[Point], side: ArmSide, flat: ArmState) -> bool:
        """A state foreshortening may have made of another: FORESHORTENED_READINGS, and raised with
        the upper arm leaning out past profile.depth_raised_min_beta_deg from the shoulder line (one
        held out level toward a camera below rises in the image); out, forearm up or down where the
        image cannot tell them apart (_out_foreshortened, _upright_foreshortened)."""
        if flat in FORESHORTENED_READINGS:
            return True
        if flat is ArmState.OUT:
            return self._out_foreshortened(points, side)
        if flat in (ArmState.FOREARM_DOWN, ArmState.FOREARM_UP):
            return self._upright_foreshortened(points, side)
        least = self.profile.depth_raised_min_beta_deg
        return flat is ArmState.RAISED and least is not None and upper_arm_beta(points, side) > least

    def _out_foreshortened(self, points: list[Point], side: ArmSide) -> bool:
        """Out with the forearm within profile.depth_out_upright_deg of the image's vertical, or
        the elbow bent under profile.depth_straight_elbow_deg: a forearm bent up or down toward a
        camera above or below lines up with its upper arm in the image, while an arm held out
        level runs across the image, its elbow near straight (165-180° on the photos)."""
        upright, straight = self.profile.depth_out_upright_deg, self.profile.depth_straight_elbow_deg
        return ((upright is not None and forearm_off_vertical(points, side) < upright)
                or (straight is not None and image_elbow_deg(points, side) < straight))

    def _upright_foreshortened(self, points: list[Point], side: ArmSide) -> bool:
        """Forearm down or up with the elbow straight, past profile.depth_straight_elbow_deg: the 2D
        rules read it so from a forearm upright on a short upper arm, which a straight arm held out
        toward a camera above or below shows too (running down or up the image)."""
        straight = self.profile.depth_straight_elbow_deg
        return straight is not None and image_elbow_deg(points, side) > straight

    def classify(self, skeleton: Skeleton, view: View) -> str | None:
        return self.read(skeleton, view).gesture

    def read(self, skeleton: Skeleton, view: View) -> Reading:
        points, points_3d = self._points(skeleton), self._points_3d(skeleton)
        arms = self._arm_states(points, points_3d)
        return Reading(self._gesture(points, points_3d, view, arms), arms)

    def _gesture(self, points: list[Point], points_3d: list[Point3] | None, view: View,
                 arms: tuple[ArmState, ArmState]) -> str | None:
        down = torso_down(points)
        if down is not None and angle_deg(down, IMAGE_DOWN) > self.profile.upright_max_tilt_deg:
            return None  # lying, bending, push-ups: arms then mean nothing
        torso = IMAGE_DOWN if down is None else down  # no hips: upright
        if view is View.SIDE or (view is View.AMBIGUOUS and self._side_from_above(points)):
            side = self._side_gesture(points, points_3d, torso)
            return side if side is not None else self._raised_in_profile(points)
        if down is not None and norm(down) < self.profile.min_torso_ratio * shoulder_width(points):
            return None  # a torso seen end-on: lying towards the camera, bowing
        frontal = self.table.frontal.get(arms)
        if frontal is None and view is View.AMBIGUOUS:
            return self._side_turned_off_profile(points, points_3d, torso)
        return frontal

    def _side_turned_off_profile(self, points: list[Point], points_3d: list[Point3] | None,
                                 torso: Point) -> str | None:
        """A side gesture seen with the shoulders up to profile.side_turned_max_shoulder_dx apart
        across the image (a profile turned toward the camera by the drone's offset), where its upper
        arm points ahead in 3D, within profile.side_turned_ahead_deg of the shoulder line: the
        shoulder line shows there, so its bearing reads, and tells the arm held ahead from a
        T-pose's turned toward the camera (out to the side) and from one reaching across the body."""
        most = self.profile.side_turned_max_shoulder_dx
        if most is None or points_3d is None or not shoulders_across(points) <= most:
            return None
        gesture = self._side_gesture(points, points_3d, torso)
        side = next((s for s, g in self.table.side.items() if g == gesture), None)
        bearing = math.nan if side is None else upper_arm_bearing_deg(points_3d, side, self.profile)
        return gesture if in_interval(bearing, self.profile.side_turned_ahead_deg) else None

    def _raised_in_profile(self, points: list[Point]) -> str | None:
        """The frontal gesture of both arms raised, where the view reads side and no side gesture
        does: both wrists at least profile.side_view_hands_over nose-to-neck lengths above their
        shoulders, over the head. The arm states lean on the shoulder line, which a side view
        shortens to noise (one arm raised then reads out, a T-pose's arms end-on raised); the
        hands' height does not, and a side gesture's other arm hangs."""
        least = self.profile.side_view_hands_over
        if least is None:
            return None
        rise = least * nose_neck(points)
        over = all(points[s][1] - points[w][1] >= rise for s, _, w in (side.joints for side in ArmSide))
        return self.table.frontal.get((ArmState.RAISED, ArmState.RAISED)) if over else None

    def _side_from_above(self, points: list[Point]) -> bool:
        """A profile seen from above or below: the shoulders close across the image."""
        ratio = self.profile.side_max_shoulder_dx
        return ratio is not None and shoulders_across(points) <= ratio

    def _side_gesture(self, points: list[Point], points_3d: list[Point3] | None, torso: Point) -> str | None:
        """The near arm held straight, perpendicular to the torso, pointing where the face points.
        An upright person shows the camera their right side only while facing the image's right
        (and their left while facing left), so the face says which arm may gesture."""
        facing = facing_sign(points)
        side = {1.0: ArmSide.RIGHT, -1.0: ArmSide.LEFT}.get(facing)
        if side is None or side not in self.table.side or not self._points_ahead(points, points_3d, side, torso, facing):
            return None
        return self.table.side[side] if self._other_arm_rests(points, side, torso) else None

    def _other_arm_rests(self, points: list[Point], side: ArmSide, torso: Point) -> bool:
        """The other arm's wrist within profile.side_other_arm_deg of the torso's line from its
        shoulder, or unseen (hidden behind the body, as in profile it mostly is). A hanging arm
        runs along the torso in 3D, so in the image too from any camera; a T-pose's other arm is
        held out, a squatting, sitting or reaching person's other arm forward like the first."""
        limit = self.profile.side_other_arm_deg
        other = ArmSide.LEFT if side is ArmSide.RIGHT else ArmSide.RIGHT
        shoulder, _, wrist = (points[j] for j in other.joints)
        angle = angle_deg(sub(wrist, shoulder), torso)
        return limit is None or math.isnan(angle) or angle <= limit

    def _points_ahead(self, points: list[Point], points_3d: list[Point3] | None, side: ArmSide, torso: Point,
                      facing: float) -> bool:
        s, e, w = (points[j] for j in side.joints)
        length, scale = norm(sub(w, s)), nose_neck(points)
        if math.isnan(e[0]):
            return self._reaches_ahead(s, w, length / scale, torso, facing)
        least = self.profile.depth_min_side_arm_ratio if points_3d is not None else None
        if length < (self.profile.min_side_arm_ratio if least is None else least) * scale:
            return False  # seen end-on: pointing at the camera, not ahead
        if angle_class(angle_deg(sub(w, e), sub(s, e)), self.profile) is not AngleClass.STRAIGHT:
            return False
        # Only the image's reading where it shows the arm whole; depth adds the 3D one where that
        # fails or the arm is turned toward the camera (shortened, or run up or down the image by
        # a camera above or below).
        whole = length >= self.profile.min_side_arm_ratio * scale
        square = whole and in_interval(angle_deg(sub(e, s), torso), self.profile.side_torso_deg)
        if not (square or (points_3d is not None and held_ahead_3d(points_3d, side, self.profile))):
            return False
        return pointing_toward(s, w, facing)

    def _reaches_ahead(self, shoulder: Point, wrist: Point, reach: float, torso: Point, facing: float) -> bool:
        """A side arm with its elbow unseen: the wrist at least profile.side_unseen_elbow_reach
        nose-to-neck lengths out (a straight arm in profile reaches ~3-4.5, one bent square ~0.7 of
        that), the shoulder-to-wrist line square to the torso, pointing where the face points."""
        least = self.profile.side_unseen_elbow_reach
        square = in_interval(angle_deg(sub(wrist, shoulder), torso), self.profile.side_torso_deg)
        return least is not None and reach >= least and square and pointing_toward(shoulder, wrist, facing)
