"""One arm's state from a 2D skeleton: the paper's upper-arm and elbow angle classes."""

from __future__ import annotations

import enum
import math

from pose2drone.config import GestureProfile
from pose2drone.gestures.geometry import IMAGE_UP, Point, angle_deg, norm, sub, torso_down
from pose2drone.types import Joint


class ArmState(enum.Enum):
    OUT = "out"
    FOREARM_UP = "forearm_up"
    FOREARM_DOWN = "forearm_down"
    RAISED = "raised"
    HANGING = "hanging"
    NONE = "none"


class ArmSide(enum.Enum):
    """The person's own right or left arm."""

    RIGHT = "right"
    LEFT = "left"

    @property
    def joints(self) -> tuple[Joint, Joint, Joint]:
        """Shoulder, elbow, wrist."""
        if self is ArmSide.RIGHT:
            return Joint.R_SHOULDER, Joint.R_ELBOW, Joint.R_WRIST
        return Joint.L_SHOULDER, Joint.L_ELBOW, Joint.L_WRIST


class AngleClass(enum.Enum):
    STRAIGHT = "straight"
    PERPENDICULAR = "perpendicular"
    NONE = "none"


class Level(enum.Enum):
    """Where one point sits against another in the image: over, under, or level with it."""

    OVER = "over"
    UNDER = "under"
    MIDDLE = "middle"


def in_interval(angle_deg: float, interval: tuple[float, ...]) -> bool:
    """Open interval test for an unsigned angle, read both ways round (a and 360 - a)."""
    lo, hi = interval
    return lo < angle_deg < hi or lo < 360.0 - angle_deg < hi


def angle_class(angle_deg: float, profile: GestureProfile) -> AngleClass:
    if in_interval(angle_deg, profile.straight_deg):
        return AngleClass.STRAIGHT
    if in_interval(angle_deg, profile.perpendicular_deg):
        return AngleClass.PERPENDICULAR
    return AngleClass.NONE


def level(point: Point, reference: Point, margin_px: float) -> Level:
    """OVER when `point` is more than the margin above `reference` (image y grows downward)."""
    rise = float(reference[1] - point[1])
    if rise > margin_px:
        return Level.OVER
    if rise < -margin_px:
        return Level.UNDER
    return Level.MIDDLE


def outward(point: Point, shoulder: Point, neck: Point) -> float:
    """How far `point` lies beyond the shoulder, away from the neck, in image x (NaN if unknown)."""
    away = shoulder[0] - neck[0]
    return (point[0] - shoulder[0]) * math.copysign(1.0, away) if away != 0.0 else math.nan


def upper_arm_beta(points: list[Point], side: ArmSide) -> float:
    """β: the upper arm's angle to the shoulder line at the shoulder (NaN where unseen)."""
    shoulder, elbow = points[side.joints[0]], points[side.joints[1]]
    return angle_deg(sub(elbow, shoulder), sub(points[Joint.NECK], shoulder))


def classify_arm(points: list[Point], side: ArmSide, profile: GestureProfile) -> ArmState:
    """The arm state from the 18 points, NaN where a joint is unseen or too weak."""
    s_idx, e_idx, w_idx = side.joints
    shoulder, elbow, wrist, neck = points[s_idx], points[e_idx], points[w_idx], points[Joint.NECK]
    # The neck is the shoulders' midpoint, so this is the shoulder width even when one is unseen.
    shoulder_width = 2.0 * norm(sub(shoulder, neck))
    beta = upper_arm_beta(points, side)
    if math.isnan(beta):
        return unseen_elbow_state(points, side, shoulder_width, profile)
    state = arm_shape(shoulder, elbow, wrist, beta, shoulder_width, profile)
    hand_out = least_hand_out(state, shoulder, elbow, wrist, shoulder_width, profile)
    if hand_out is not None and outward(wrist, shoulder, neck) < hand_out * shoulder_width:
        return ArmState.NONE  # a hand on the hip, at the ear, behind the head
    return state


def unseen_elbow_state(points: list[Point], side: ArmSide, shoulder_width: float, profile: GestureProfile) -> ArmState:
    """An arm whose elbow is unseen (behind the torso, or dropped), by where its hand lies from the
    shoulder, in profile.unseen_elbow_sectors_deg from the image's up and in shoulder widths:
    straight up and over the head raised; up and out forearm up, within a bent arm's reach; about
    level out, beyond it (profile.unseen_elbow_reach: a square elbow reaches ~1.1, a straight arm
    ~1.6); down and out forearm down; the hand outside the shoulder as with the elbow seen
    (min_hand_up_out, min_hand_out). Only where the shoulders face the camera; NONE elsewhere, and
    always with the rule off (None)."""
    sectors, reaches = profile.unseen_elbow_sectors_deg, profile.unseen_elbow_reach
    if sectors is None or reaches is None or not shoulders_face_camera(points, shoulder_width, profile):
        return ArmState.NONE
    shoulder, wrist, neck = points[side.joints[0]], points[side.joints[2]], points[Joint.NECK]
    hand = sub(wrist, shoulder)
    direction, reach = angle_deg(hand, IMAGE_UP), norm(hand) / shoulder_width
    raised_max, up_max, out_max, down_max = sectors
    over_head, straight = reaches
    if direction < raised_max:
        return ArmState.RAISED if reach >= over_head else ArmState.NONE
    if direction < up_max:
        state, least = (ArmState.FOREARM_UP if reach < straight else ArmState.NONE), profile.min_hand_up_out
    elif direction < out_max:
        state, least = (ArmState.OUT if reach >= straight else ArmState.NONE), profile.min_hand_out
    elif direction < down_max:
        state, least = ArmState.FOREARM_DOWN, profile.min_hand_out
    else:
        return ArmState.NONE
    hand_out = outward(wrist, shoulder, neck) / shoulder_width
    return state if least is None or hand_out >= least else ArmState.NONE


def shoulders_face_camera(points: list[Point], shoulder_width: float, profile: GestureProfile) -> bool:
    """The torso seen and at most profile.unseen_elbow_max_torso shoulder widths long: a hand's
    place reads against the shoulder width only so (face on ~1.35; toward a profile the shoulder
    line shrinks to nothing and every hand lies far out)."""
    down = torso_down(points)
    return down is not None and shoulder_width > 0 and norm(down) <= profile.unseen_elbow_max_torso * shoulder_width


def least_hand_out(state: ArmState, shoulder: Point, elbow: Point, wrist: Point, shoulder_width: float,
                   profile: GestureProfile) -> float | None:
    """How far outside its shoulder the wrist of this state must be, in shoulder widths (None: any).
    A hand on the hip slants the forearm in to the waist: a forearm down bent square at the elbow
    and hanging plumb is an elbow held out whose reach the camera foreshortens."""
    if state is ArmState.FOREARM_UP:
        return profile.min_hand_up_out
    if state is not ArmState.FOREARM_DOWN:
        return None
    forearm = sub(wrist, elbow)
    bent = angle_class(angle_deg(forearm, sub(shoulder, elbow)), profile) is AngleClass.PERPENDICULAR
    plumb = plumb_forearm(forearm, shoulder_width, profile) is ArmState.FOREARM_DOWN
    return profile.min_hand_up_out if bent and plumb else profile.min_hand_out


def arm_shape(shoulder: Point, elbow: Point, wrist: Point, beta: float, shoulder_width: float,
              profile: GestureProfile) -> ArmState:
    """The state by the arm's angles (β at the shoulder), before the hand's place is checked."""
    forearm = sub(wrist, elbow)
    if seen_end_on(shoulder, elbow, shoulder_width, profile):
        # Pointing at (or away from) the camera, unless a long upright forearm shows the bend.
        least = profile.end_on_min_forearm
        long_forearm = least is not None and norm(forearm) >= least * shoulder_width
        return upright_forearm(forearm, shoulder_width, profile) if long_forearm else ArmState.NONE
    margin = profile.level_margin * shoulder_width
    upper = angle_class(beta, profile)
    if upper is AngleClass.PERPENDICULAR:
        state = {Level.OVER: ArmState.RAISED, Level.UNDER: ArmState.HANGING}.get(
            level(elbow, shoulder, margin), ArmState.NONE
        )
        # An upper arm held level toward a camera above reads hanging; its forearm still rises.
        up = state is ArmState.HANGING and upright_forearm(forearm, shoulder_width, profile) is ArmState.FOREARM_UP
        return ArmState.FOREARM_UP if up else state
    if upper is not AngleClass.STRAIGHT:
        return ArmState.NONE
    elbow_class = angle_class(angle_deg(forearm, sub(shoulder, elbow)), profile)
    if elbow_class is AngleClass.STRAIGHT:
        if upright_forearm(forearm, shoulder_width, profile) is ArmState.FOREARM_DOWN:
            return ArmState.FOREARM_DOWN
        # An upper arm held level toward a camera below rises in the image; its forearm stays plumb.
        short = profile.turned_max_upper_arm
        turned = short is not None and norm(sub(elbow, shoulder)) < short * shoulder_width
        plumb_up = plumb_forearm(forearm, shoulder_width, profile) is ArmState.FOREARM_UP
        return ArmState.FOREARM_UP if turned and plumb_up else ArmState.OUT
    if elbow_class is not AngleClass.PERPENDICULAR:
        # An upper arm turned toward the camera swings in the image and takes the elbow angle with it.
        return upright_forearm(forearm, shoulder_width, profile)
    return {Level.OVER: ArmState.FOREARM_UP, Level.UNDER: ArmState.FOREARM_DOWN}.get(
        level(wrist, elbow, margin), ArmState.NONE
    )


def seen_end_on(shoulder: Point, elbow: Point, shoulder_width: float, profile: GestureProfile) -> bool:
    """The upper arm shorter in the image than profile.min_upper_arm_ratio shoulder widths:
    pointing at (or away from) the camera."""
    return norm(sub(elbow, shoulder)) < profile.min_upper_arm_ratio * shoulder_width


def upright_forearm(forearm: Point, shoulder_width: float, profile: GestureProfile) -> ArmState:
    """forearm_vertical within profile.upright_forearm_deg."""
    return forearm_vertical(forearm, shoulder_width, profile, profile.upright_forearm_deg)


def plumb_forearm(forearm: Point, shoulder_width: float, profile: GestureProfile) -> ArmState:
    """forearm_vertical within profile.plumb_forearm_deg."""
    return forearm_vertical(forearm, shoulder_width, profile, profile.plumb_forearm_deg)


def forearm_vertical(forearm: Point, shoulder_width: float, profile: GestureProfile, limit: float | None) -> ArmState:
    """FOREARM_UP (DOWN) for a forearm within `limit` of straight up (down) in the image and not
    itself seen end-on; NONE otherwise, and always with the rule off (None)."""
    if limit is None or norm(forearm) < profile.min_upper_arm_ratio * shoulder_width:
        return ArmState.NONE
    tilt = angle_deg(forearm, IMAGE_UP)
    if tilt < limit:
        return ArmState.FOREARM_UP
    if tilt > 180.0 - limit:
        return ArmState.FOREARM_DOWN
    return ArmState.NONE
