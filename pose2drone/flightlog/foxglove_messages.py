"""Our records as Foxglove's well-known messages (foxglove-sdk): the camera image, what perception
made of it as annotations on that image, events as log lines, and the simulated scene in 3D."""

from __future__ import annotations

import math

import cv2
import numpy as np
from foxglove.messages import (
    Color,
    CompressedImage,
    CompressedVideo,
    CubePrimitive,
    FrameTransform,
    ImageAnnotations,
    Log,
    LogLevel,
    Point2,
    PointsAnnotation,
    PointsAnnotationType,
    Pose,
    Quaternion,
    SceneEntity,
    SceneUpdate,
    TextAnnotation,
    Timestamp,
    Vector3,
)

from pose2drone.runtime.records import Event, FrameRecord, strict_json
from pose2drone.perception.drawing import LIMBS
from pose2drone.types import Skeleton

CAMERA_FRAME = "camera"
WORLD_FRAME = "world"
VEHICLE_FRAME = "vehicle"
USER_COLOUR = Color(r=0.1, g=0.9, b=0.2, a=1.0)
OTHER_COLOUR = Color(r=0.6, g=0.6, b=0.6, a=1.0)
HEAD_COLOUR = Color(r=1.0, g=0.8, b=0.0, a=1.0)
TEXT_BACKGROUND = Color(r=0.0, g=0.0, b=0.0, a=0.6)
WHITE = Color(r=1.0, g=1.0, b=1.0, a=1.0)
LEVELS = {"fault": LogLevel.Error, "refusal": LogLevel.Warning, "warning": LogLevel.Warning}


def timestamp(ns: int) -> Timestamp:
    """A log time (Unix epoch ns, wall_clock.WallAnchor) as a Foxglove timestamp: the same as the
    MCAP log time, so Foxglove pairs an image with its annotations."""
    return Timestamp(ns // 1_000_000_000, ns % 1_000_000_000)


def jpeg(image: np.ndarray, quality: int) -> bytes | None:
    ok, data = cv2.imencode(".jpg", image, (cv2.IMWRITE_JPEG_QUALITY, int(quality)))
    return data.tobytes() if ok else None


def compressed_image(ns: int, data: bytes) -> CompressedImage:
    return CompressedImage(timestamp=timestamp(ns), frame_id=CAMERA_FRAME, data=data, format="jpeg")


def compressed_video(ns: int, access_unit: bytes) -> CompressedVideo:
    """One H.264 access unit (Annex B; a keyframe's carries its SPS and PPS), as Foxglove plays it."""
    return CompressedVideo(timestamp=timestamp(ns), frame_id=CAMERA_FRAME, data=access_unit, format="h264")


def _seen(skeleton: Skeleton) -> list[int]:
    """The joints that were seen (a joint not seen is NaN: it gets no point)."""
    return [i for i, (x, y) in enumerate(skeleton.xy.tolist()) if math.isfinite(x) and math.isfinite(y)]


def _skeleton(stamp: Timestamp, skeleton: Skeleton, colour: Color) -> list[PointsAnnotation]:
    xy = skeleton.xy.tolist()
    seen = _seen(skeleton)
    joints = PointsAnnotation(timestamp=stamp, type=PointsAnnotationType.Points, thickness=6.0,
                              points=[Point2(x=xy[i][0], y=xy[i][1]) for i in seen], outline_color=colour)
    visible = set(seen)
    bones = [Point2(x=xy[i][0], y=xy[i][1]) for a, b in LIMBS if a in visible and b in visible for i in (a, b)]
    return [joints, PointsAnnotation(timestamp=stamp, type=PointsAnnotationType.LineList, thickness=2.0,
                                     points=bones, outline_color=colour)]


def user_joints(record: FrameRecord) -> list[tuple[float, float]]:
    """The user's seen joints, in the order the annotations hold them (their first points)."""
    if record.user is None:
        return []
    xy = record.user.skeleton.xy.tolist()
    return [(xy[i][0], xy[i][1]) for i in _seen(record.user.skeleton)]


def image_annotations(record: FrameRecord, ns: int) -> ImageAnnotations:
    """The user's skeleton first (joints, then bones), then everyone else's; the user's head box;
    a caption with name, identity state, view and the gesture being formed."""
    stamp = timestamp(ns)
    user = record.user
    points: list[PointsAnnotation] = []
    texts: list[TextAnnotation] = []
    if user is not None:
        points += _skeleton(stamp, user.skeleton, USER_COLOUR)
        b = user.head_box
        if all(math.isfinite(v) for v in (b.x0, b.y0, b.x1, b.y1)):
            points.append(PointsAnnotation(timestamp=stamp, type=PointsAnnotationType.LineLoop, thickness=2.0,
                                           outline_color=HEAD_COLOUR,
                                           points=[Point2(x=b.x0, y=b.y0), Point2(x=b.x1, y=b.y0),
                                                   Point2(x=b.x1, y=b.y1), Point2(x=b.x0, y=b.y1)]))
            texts.append(TextAnnotation(timestamp=stamp, position=Point2(x=b.x0, y=max(0.0, b.y0 - 4.0)),
                                        text=f"{user.name or '?'} ({user.state.value} {user.confidence:.2f})",
                                        font_size=14.0, text_color=WHITE, background_color=TEXT_BACKGROUND))
    for skeleton in record.skeletons:
        if user is None or skeleton.track_id != user.skeleton.track_id:
            points += _skeleton(stamp, skeleton, OTHER_COLOUR)
    caption = f"view {record.view}"
    if record.forming is not None:
        caption += f"  forming {record.forming.name} {record.forming.count}/{record.forming.needed}"
    if record.gesture is not None:
        caption += f"  gesture {record.gesture}"
    texts.append(TextAnnotation(timestamp=stamp, position=Point2(x=8.0, y=20.0), text=caption, font_size=16.0,
                                text_color=WHITE, background_color=TEXT_BACKGROUND))
    return ImageAnnotations(points=points, texts=texts)


def log_line(event: Event, ns: int) -> Log:
    """An event as a Foxglove log line: its kind as the name, its text as the message, its data
    (as JSON) where a log line has room for more: the `file` field."""
    data = strict_json(event.data) if event.data else ""
    return Log(timestamp=timestamp(ns), level=LEVELS.get(event.kind, LogLevel.Info), message=event.text,
               name=event.kind, file=data)


def _yaw(yaw_deg: float) -> Quaternion:
    """A rotation about the world's z axis (up) by the simulator's yaw (counter-clockwise from +x)."""
    half = math.radians(yaw_deg) / 2.0
    return Quaternion(x=0.0, y=0.0, z=math.sin(half), w=math.cos(half))


def vehicle_transform(ns: int, x: float, y: float, z: float, yaw_deg: float) -> FrameTransform:
    """The vehicle in the simulator's world frame (z up)."""
    return FrameTransform(timestamp=timestamp(ns), parent_frame_id=WORLD_FRAME, child_frame_id=VEHICLE_FRAME,
                          translation=Vector3(x=x, y=y, z=z), rotation=_yaw(yaw_deg))


def scene(ns: int, vehicle: tuple[float, float, float, float], user: tuple[float, float, float] | None) -> SceneUpdate:
    """The vehicle as a flat box and the user as a person-sized one, in the world frame."""
    x, y, z, yaw = vehicle
    entities = [SceneEntity(timestamp=timestamp(ns), frame_id=WORLD_FRAME, id="vehicle", cubes=[CubePrimitive(
        pose=Pose(position=Vector3(x=x, y=y, z=z), orientation=_yaw(yaw)), size=Vector3(x=0.3, y=0.3, z=0.08),
        color=Color(r=0.2, g=0.5, b=1.0, a=1.0))])]
    if user is not None:
        ux, uy, height = user
        entities.append(SceneEntity(timestamp=timestamp(ns), frame_id=WORLD_FRAME, id="user", cubes=[CubePrimitive(
            pose=Pose(position=Vector3(x=ux, y=uy, z=height / 2.0), orientation=Quaternion(w=1.0)),
            size=Vector3(x=0.3, y=0.5, z=height), color=Color(r=0.1, g=0.9, b=0.2, a=0.8))]))
    return SceneUpdate(entities=entities)
