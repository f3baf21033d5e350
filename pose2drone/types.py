"""The messages that cross a box's wall (DESIGN.md): small, immutable, nothing else."""

from __future__ import annotations

import enum
from dataclasses import dataclass, field, replace

import numpy as np

NUM_JOINTS = 18


class Joint(enum.IntEnum):
    """OpenPose / COCO-18 joint order, the paper's."""

    NOSE = 0
    NECK = 1
    R_SHOULDER = 2
    R_ELBOW = 3
    R_WRIST = 4
    L_SHOULDER = 5
    L_ELBOW = 6
    L_WRIST = 7
    R_HIP = 8
    R_KNEE = 9
    R_ANKLE = 10
    L_HIP = 11
    L_KNEE = 12
    L_ANKLE = 13
    R_EYE = 14
    L_EYE = 15
    R_EAR = 16
    L_EAR = 17


@dataclass(frozen=True, eq=False)
class Frame:
    """One camera image: H×W×3 uint8 BGR, capture time on the monotonic clock, running index."""

    image: np.ndarray
    t: float
    index: int

    @property
    def width(self) -> int:
        return int(self.image.shape[1])

    @property
    def height(self) -> int:
        return int(self.image.shape[0])


@dataclass(frozen=True, eq=False)
class Skeleton:
    """18 joints in pixels (NaN where unseen) with a confidence each (0 where unseen), and where
    the pose step estimates it (BlazePose) each joint's depth: pixels on x's scale, from the hips'
    midpoint, smaller nearer the camera (NaN where unseen; None where not estimated: OpenPose)."""

    xy: np.ndarray  # (18, 2) float64
    confidence: np.ndarray  # (18,) float64
    track_id: int = -1
    depth: np.ndarray | None = None  # (18,) float64

    def __post_init__(self) -> None:
        xy = np.asarray(self.xy, dtype=np.float64).reshape(NUM_JOINTS, 2)
        conf = np.asarray(self.confidence, dtype=np.float64).reshape(NUM_JOINTS)
        unseen = ~np.isfinite(xy).all(axis=1) | ~np.isfinite(conf) | (conf <= 0)
        xy = xy.copy()
        conf = conf.copy()
        xy[unseen] = np.nan
        conf[unseen] = 0.0
        xy.setflags(write=False)
        conf.setflags(write=False)
        object.__setattr__(self, "xy", xy)
        object.__setattr__(self, "confidence", conf)
        if self.depth is not None:
            depth = np.asarray(self.depth, dtype=np.float64).reshape(NUM_JOINTS).copy()
            depth[unseen] = np.nan
            depth.setflags(write=False)
            object.__setattr__(self, "depth", depth)

    def seen(self, joint: int, min_confidence: float = 0.0) -> bool:
        return bool(self.confidence[joint] > min_confidence)

    def point(self, joint: int) -> np.ndarray:
        return self.xy[joint]


class View(enum.Enum):
    FRONT = "Front"
    SIDE = "Side"
    BACK = "Back"
    AMBIGUOUS = "Ambiguous"


@dataclass(frozen=True)
class Box:
    """Axis-aligned box in pixels, x0 <= x1, y0 <= y1."""

    x0: float
    y0: float
    x1: float
    y1: float

    @property
    def width(self) -> float:
        return self.x1 - self.x0

    @property
    def height(self) -> float:
        return self.y1 - self.y0

    @property
    def area(self) -> float:
        return max(0.0, self.width) * max(0.0, self.height)

    @property
    def center(self) -> tuple[float, float]:
        return ((self.x0 + self.x1) / 2.0, (self.y0 + self.y1) / 2.0)

    def iou(self, other: Box) -> float:
        ix = max(0.0, min(self.x1, other.x1) - max(self.x0, other.x0))
        iy = max(0.0, min(self.y1, other.y1) - max(self.y0, other.y0))
        inter = ix * iy
        union = self.area + other.area - inter
        return inter / union if union > 0 else 0.0


class IdentityState(enum.Enum):
    MATCHED = "matched"  # the face matched a registered template in this frame or recently
    TRACKED = "tracked"  # followed by track / head box since the last match ("tracked, not seen")
    FALLBACK = "fallback"  # nobody registered: the largest person stands in, for demos


@dataclass(frozen=True, eq=False)
class User:
    skeleton: Skeleton
    head_box: Box
    name: str
    state: IdentityState
    confidence: float  # 0..1, how sure the identity is


@dataclass(frozen=True)
class GestureEvent:
    name: str
    t: float
    frames: tuple[int, ...] = ()
    action: str | None = None  # a taught gesture's action (table gestures: the table's)


@dataclass(frozen=True)
class Setpoint:
    """Body-frame velocity: forward, right, up in m/s; yaw rate deg/s, positive clockwise from above."""

    forward: float = 0.0
    right: float = 0.0
    up: float = 0.0
    yaw_rate_dps: float = 0.0
    t: float = 0.0

    @property
    def is_zero(self) -> bool:
        return self.forward == 0.0 and self.right == 0.0 and self.up == 0.0 and self.yaw_rate_dps == 0.0


HOVER = Setpoint()


@dataclass(frozen=True)
class Observation:
    """One perception result as the controller reads it. t is the capture time of the frame it
    came from (not when perception finished), so every age rule acts on the picture's real age.
    Offsets: the head-box centre from the image centre as fractions of the frame's width and
    height (x right, y down); None without a user in view."""

    t: float
    offset_x: float | None = None
    offset_y: float | None = None
    distance_cm: float | None = None
    gesture: GestureEvent | None = None
    # The gesture this frame's arms form, before the stability and hold checks: it tells a gesture
    # still held (whatever the pace of its events) from one shown again.
    reading: str | None = None

    @property
    def sees_user(self) -> bool:
        return self.offset_x is not None and self.offset_y is not None

    def carrying_gesture_of(self, unread: Observation | None) -> Observation:
        """This result, taking over the gesture of an older one the control loop never read: a
        gesture is an event, and a newer frame (one that sees none) must not overwrite it."""
        if unread is None or unread.gesture is None or self.gesture is not None:
            return self
        return replace(self, gesture=unread.gesture)

    @classmethod
    def of_user(cls, t: float, head: Box, width: int, height: int, distance_cm: float | None,
                gesture: GestureEvent | None, reading: str | None = None) -> Observation:
        cx, cy = head.center
        return cls(t, cx / width - 0.5, cy / height - 0.5, distance_cm, gesture, reading)


@dataclass(frozen=True)
class Telemetry:
    battery_pct: float = float("nan")
    height_m: float = float("nan")
    armed: bool = False
    in_air: bool = False
    link_alive: bool = False
    vehicle: str = "unknown"
    t: float = 0.0
    # Why the vehicle is no longer ours to command (a pilot switched its mode), or None.
    taken_over: str | None = None
    # Measured height above whatever is below (a Tello's range sensor), NaN where none.
    range_m: float = float("nan")
    extra: dict = field(default_factory=dict, compare=False)
