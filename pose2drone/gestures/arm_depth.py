"""One arm's state from its joints in 3D, where the pose step estimates depth (BlazePose): an arm
turned toward the camera, or seen from above or below, keeps its angles to the body in 3D while
its 2D angles swing and shrink. The body's own axes (its up from the hips to the neck, its side
along the shoulders) stand in for the image's, so the camera's height and pitch drop out."""

from __future__ import annotations

import math

import numpy as np

from pose2drone.config import GestureProfile
from pose2drone.gestures.arm_state import AngleClass, ArmSide, ArmState, angle_class, in_interval, seen_end_on
from pose2drone.gestures.geometry import Point3, norm, sub
from pose2drone.types import Joint

# Limb lengths against the torso (hips' midpoint to neck; Winter's table, as geometry/body.py),
# and how far a person's own differ (relative sigma).
UPPER_ARM_PER_TORSO, FOREARM_PER_TORSO, LIMB_SPREAD = 0.65, 0.51, 0.1


def fused_limb(start: np.ndarray, end: np.ndarray, length: float, depth_sigma: float) -> np.ndarray:
    """The limb's 3D vector, its depth part the estimate's and the limb length's fused: a limb of
    known length that is short in the image reaches that far in depth (which way: the estimate
    says), while the image's own x and y are far surer than the estimated depth."""
    v = end - start
    reach_sq = length * length - v[0] * v[0] - v[1] * v[1]
    reach = math.sqrt(max(reach_sq, 0.0))
    # The reach's error from the length's: d(reach) = length * d(length) / reach, bounded near zero.
    spread = 2.0 * LIMB_SPREAD * length * length
    reach_sigma = spread / (reach + math.sqrt(spread))
    w_est, w_len = 1.0 / depth_sigma ** 2, 1.0 / reach_sigma ** 2
    dz = (w_est * v[2] + w_len * math.copysign(reach, v[2])) / (w_est + w_len)
    return np.array([v[0], v[1], dz])


def _joint(points: list[Point3], joint: int) -> np.ndarray:
    return np.array(points[joint])


def _unit(v: np.ndarray) -> np.ndarray | None:
    n = float(np.linalg.norm(v))
    return v / n if n > 0 and math.isfinite(n) else None


def _angle_deg(u: np.ndarray, v: np.ndarray) -> float:
    return math.degrees(math.acos(float(np.clip(u @ v, -1.0, 1.0))))


def torso_vector(points: list[Point3]) -> np.ndarray | None:
    """From the hips' midpoint (or the one hip seen) to the neck; None without them."""
    hips = [_joint(points, j) for j in (Joint.R_HIP, Joint.L_HIP)]
    hips = [h for h in hips if np.isfinite(h).all()]
    torso = _joint(points, Joint.NECK) - np.mean(hips, axis=0) if hips else None
    return torso if torso is not None and np.isfinite(torso).all() and np.linalg.norm(torso) > 0 else None


def limb(points: list[Point3], start: int, end: int, per_torso: float, torso: np.ndarray,
         profile: GestureProfile) -> np.ndarray | None:
    """The limb from joint `start` to `end` in 3D (fused_limb), None where either lacks depth."""
    a, b = _joint(points, start), _joint(points, end)
    if not (np.isfinite(a).all() and np.isfinite(b).all()):
        return None
    length = float(np.linalg.norm(torso))
    return fused_limb(a, b, per_torso * length, profile.depth_sigma * length)


def body_axes(points: list[Point3], side: ArmSide) -> tuple[np.ndarray, np.ndarray, np.ndarray, float] | None:
    """The torso (hips to neck), the body's up, this side's outward (the shoulder line square to
    up) and the shoulder width; None where the shoulder line or the hips lack depth."""
    torso = torso_vector(points)
    across = _joint(points, side.joints[0]) - _joint(points, Joint.NECK)
    if torso is None or not np.isfinite(across).all():
        return None
    up = torso / np.linalg.norm(torso)
    outward = _unit(across - (across @ up) * up)
    return None if outward is None else (torso, up, outward, 2.0 * float(np.linalg.norm(across)))


def _bearing(v: np.ndarray, up: np.ndarray) -> np.ndarray | None:
    """Where a vector points around the body: its part square to up, unit."""
    return _unit(v - (v @ up) * up)


def arm_in_3d(points: list[Point3], side: ArmSide, profile: GestureProfile
              ) -> tuple[np.ndarray, np.ndarray, float, np.ndarray, np.ndarray] | None:
    """The body's up, this side's outward, the shoulder width, and the upper arm and forearm
    (fused_limb); None where a joint they need is unseen or lacks depth."""
    axes = body_axes(points, side)
    if axes is None:
        return None
    torso, up, outward, shoulder_width = axes
    s_idx, e_idx, w_idx = side.joints
    upper = limb(points, s_idx, e_idx, UPPER_ARM_PER_TORSO, torso, profile)
    forearm = limb(points, e_idx, w_idx, FOREARM_PER_TORSO, torso, profile)
    return None if upper is None or forearm is None else (up, outward, shoulder_width, upper, forearm)


def held_ahead_3d(points: list[Point3], side: ArmSide, profile: GestureProfile) -> bool:
    """A side gesture's arm in 3D: straight, square to the torso (within
    profile.depth_side_torso_deg) and pointing ahead, more than profile.depth_ahead_deg from the
    shoulder line (an arm out to the side is square to the torso too). Held ahead and turned
    toward a camera above or below, it runs down or up the image, and a forearm bent toward the
    camera looks straight there. False where the joints lack depth."""
    arm = arm_in_3d(points, side, profile)
    if arm is None:
        return False
    up, outward, _, upper_v, forearm_v = arm
    upper, forearm = _unit(upper_v), _unit(forearm_v)
    bearing = None if upper is None else _bearing(upper, up)
    if upper is None or forearm is None or bearing is None:
        return False
    straight = angle_class(180.0 - _angle_deg(forearm, upper), profile)  # the elbow's angle, 180 straight
    square = in_interval(_angle_deg(upper, -up), square_window(float((upper_v + forearm_v)[1]), profile))
    return straight is AngleClass.STRAIGHT and square and _angle_deg(bearing, outward) > profile.depth_ahead_deg


def upper_arm_bearing_deg(points: list[Point3], side: ArmSide, profile: GestureProfile) -> float:
    """How far the upper arm points around the body from this side's shoulder line: 0 out to the
    side, 90 ahead or behind, 180 across the body; NaN where the joints lack depth or the upper
    arm runs along the body's up."""
    arm = arm_in_3d(points, side, profile)
    upper = None if arm is None else _unit(arm[3])
    bearing = None if upper is None else _bearing(upper, arm[0])
    return math.nan if bearing is None else _angle_deg(bearing, arm[1])


def square_window(hand_drop_px: float, profile: GestureProfile) -> tuple[float, float]:
    """profile.depth_side_torso_deg, its far end widened by profile.depth_side_turned_deg on the
    side of level the image denies. An arm turned toward a camera above runs down the image, and
    a depth stretched k times tilts the body's up toward that camera with it: the level arm reads
    raised, by up to ~(k^2 - 1) sin e cos e (and lowered from below, where it runs up the image).
    A raised arm rises in the image from any such camera, a lowered one drops."""
    low, high = profile.depth_side_torso_deg
    extra = profile.depth_side_turned_deg or 0.0
    return (low, high + extra) if hand_drop_px > 0.0 else (low - extra, high)


def classify_arm_3d(points: list[Point3], side: ArmSide, profile: GestureProfile) -> ArmState | None:
    """The arm state, or None where a joint it needs is unseen or has no depth, or no hip is
    seen (the 2D rules then decide)."""
    arm = arm_in_3d(points, side, profile)
    if arm is None:
        return None
    up, outward, shoulder_width, upper_v, forearm_v = arm
    upper, forearm = _unit(upper_v), _unit(forearm_v)
    if upper is None or forearm is None:
        return ArmState.NONE
    elevation = _angle_deg(upper, up)  # 0 straight up, 90 level, 180 hanging
    if elevation < 90.0 - profile.depth_level_deg:
        return ArmState.RAISED
    if elevation > 90.0 + profile.depth_level_deg and not tilted_level(elevation, forearm, up, profile):
        return ArmState.HANGING
    # A level upper arm's bearing around the body: out to the side, or pointing ahead (at the camera).
    bearing = _bearing(upper, up)
    turn = math.nan if bearing is None else _angle_deg(bearing, outward)
    if not turn <= widest_turn_deg(profile):  # NaN: no bearing, the upper arm along the body's up
        return ArmState.NONE
    # The hand's place along the arm's own bearing, in shoulder widths: a hand on the hip or at the
    # ear rests inside the shoulder, a forearm held up or down on an arm out does not, however turned.
    hand_out = float((upper_v + forearm_v) @ bearing) / shoulder_width
    state = level_arm(upper, forearm, up, hand_out, profile)
    # A straight arm pointing at the camera shows no state, and the image shows it end-on; a bent
    # one's forearm still runs up or down, and one seen long turns less than the depth says.
    pointing = turn > profile.depth_max_turn_deg and end_on(points, side, profile)
    return ArmState.NONE if state is ArmState.OUT and pointing else state


def end_on(points: list[Point3], side: ArmSide, profile: GestureProfile) -> bool:
    """The upper arm seen end-on in the image (x and y alone), as the 2D rules count it."""
    shoulder, elbow, neck = (points[j][:2] for j in (side.joints[0], side.joints[1], Joint.NECK))
    return seen_end_on(shoulder, elbow, 2.0 * norm(sub(shoulder, neck)), profile)


def widest_turn_deg(profile: GestureProfile) -> float:
    """How far from the shoulder line a level upper arm may point and still hold a state."""
    bent = profile.depth_bent_max_turn_deg
    return profile.depth_max_turn_deg if bent is None else max(bent, profile.depth_max_turn_deg)


def tilted_level(elevation: float, forearm: np.ndarray, up: np.ndarray, profile: GestureProfile) -> bool:
    """An upper arm read hanging, up to profile.depth_up_tilt_deg past the bound, whose forearm
    points up (within profile.depth_forearm_deg of the body's up): one held level, the body's up
    tilted by a depth stretched along the camera's axis (a camera above or below sees the torso
    along it). A hanging upper arm lifts its forearm so only folded to the shoulder."""
    tilt = profile.depth_up_tilt_deg
    within = tilt is not None and elevation <= 90.0 + profile.depth_level_deg + tilt
    return within and _angle_deg(forearm, up) <= profile.depth_forearm_deg


def level_arm(upper: np.ndarray, forearm: np.ndarray, up: np.ndarray, hand_out: float,
              profile: GestureProfile) -> ArmState:
    """An upper arm held about level: the forearm goes whichever of up, on along the upper arm
    (out) or down it is nearest, within profile.depth_forearm_deg."""
    angle, state = min(((_angle_deg(forearm, up), ArmState.FOREARM_UP), (_angle_deg(forearm, upper), ArmState.OUT),
                        (_angle_deg(forearm, -up), ArmState.FOREARM_DOWN)), key=lambda c: c[0])
    if angle > profile.depth_forearm_deg:
        return ArmState.NONE
    least = {ArmState.FOREARM_UP: profile.min_hand_up_out, ArmState.FOREARM_DOWN: profile.min_hand_out}.get(state)
    return ArmState.NONE if least is not None and hand_out < least else state
