"""The flight log's topics, and the JSON Schema of each of our own channels (those with no
Foxglove schema), so Foxglove knows the fields' types. Logs from before Foxglove's schemas
(LOG_VERSION 1) held the events on /event; they still read."""

from __future__ import annotations

from typing import Any

FRAME_TOPIC = "/frame"  # the perception record (replay and the log tools read it)
TICK_TOPIC = "/tick"  # the tick record: what replay needs to run the controller again
EVENT_TOPIC = "/event"  # version 1 only: the events as JSON
CONFIG_TOPIC = "/config"
# Foxglove's well-known schemas (foxglove.<Name>, protobuf-encoded by the SDK).
IMAGE_TOPIC = "/camera/image"  # foxglove.CompressedImage: JPEG ([app] log_video = "jpeg")
VIDEO_TOPIC = "/camera/video"  # foxglove.CompressedVideo: H.264, Annex B, no B-frames
ANNOTATIONS_TOPIC = "/camera/annotations"  # foxglove.ImageAnnotations, at the image's time
LOG_TOPIC = "/log"  # foxglove.Log: the events
TF_TOPIC = "/tf"  # foxglove.FrameTransform: the simulated vehicle in the world
SCENE_TOPIC = "/scene"  # foxglove.SceneUpdate: the simulated vehicle and user
# Plain JSON for Foxglove's plots (no Foxglove schema for a body-velocity setpoint or our telemetry).
REQUESTED_TOPIC = "/setpoint/requested"  # before the supervisor
SENT_TOPIC = "/setpoint/sent"  # after it: what the vehicle got
TELEMETRY_TOPIC = "/telemetry"

NUMBER = {"type": ["number", "null"]}  # null: a NaN or infinity in the record
TEXT = {"type": ["string", "null"]}


def _object(properties: dict[str, Any], nullable: bool = False, title: str | None = None) -> dict[str, Any]:
    schema: dict[str, Any] = {"type": ["object", "null"] if nullable else "object", "properties": properties}
    if title:
        schema = {"$schema": "https://json-schema.org/draft/2020-12/schema", "title": title, **schema}
    return schema


SETPOINT = _object({"forward": NUMBER, "right": NUMBER, "up": NUMBER, "yaw_rate_dps": NUMBER, "t": NUMBER})
OBSERVATION = _object({"t": NUMBER, "offset_x": NUMBER, "offset_y": NUMBER, "distance_cm": NUMBER,
                       "gesture": _object({"name": TEXT, "t": NUMBER}, nullable=True), "reading": TEXT}, nullable=True)
TELEMETRY = _object({"battery_pct": NUMBER, "height_m": NUMBER, "armed": {"type": "boolean"},
                     "in_air": {"type": "boolean"}, "link_alive": {"type": "boolean"}, "vehicle": TEXT, "t": NUMBER,
                     "taken_over": TEXT})

PLOT_SCHEMAS: dict[str, dict[str, Any]] = {
    REQUESTED_TOPIC: {**SETPOINT, "title": "pose2drone.Setpoint"},
    SENT_TOPIC: {**SETPOINT, "title": "pose2drone.Setpoint"},
    TELEMETRY_TOPIC: {**TELEMETRY, "title": "pose2drone.Telemetry",
                      "properties": {**TELEMETRY["properties"], "mode": TEXT}},
}

SCHEMAS: dict[str, dict[str, Any]] = {
    FRAME_TOPIC: _object({
        "index": {"type": "integer"}, "t": NUMBER, "done_t": NUMBER,
        "width": {"type": "integer"}, "height": {"type": "integer"},
        "skeletons": {"type": "array", "items": _object({
            "track_id": {"type": "integer"},
            "xy": {"type": "array", "items": {"type": "array", "items": NUMBER}},
            "confidence": {"type": "array", "items": NUMBER}})},
        "user": _object({"name": TEXT, "state": TEXT, "confidence": NUMBER, "track_id": {"type": "integer"},
                         "head_box": {"type": "array", "items": NUMBER}}, nullable=True),
        "view": TEXT,
        "arms": {"type": ["array", "null"], "items": TEXT},
        "forming": _object({"name": TEXT, "count": {"type": "integer"}, "needed": {"type": "integer"}}, nullable=True),
        "gesture": TEXT,
        "distance": _object({"distance_cm": NUMBER, "spread_cm": NUMBER, "method": TEXT}, nullable=True),
        "observation": OBSERVATION,
    }, title="pose2drone.FrameRecord"),
    TICK_TOPIC: _object({
        "t": NUMBER, "observation": OBSERVATION, "keys": {"type": "array", "items": {"type": "string"}},
        "telemetry": TELEMETRY, "requested": SETPOINT, "sent": SETPOINT,
        "mode": TEXT, "action": TEXT, "reason": TEXT, "command": TEXT, "started": TEXT,
        "photo": {"type": "boolean"}, "record": {"type": "boolean"}, "maneuver": TEXT, "refused": TEXT, "stopping": {"type": "boolean"},
    }, title="pose2drone.TickRecord"),
    CONFIG_TOPIC: _object({"version": {"type": "integer"}, "config": {"type": "object"},
                           "meta": {"type": "object", "additionalProperties": {"type": "string"}},
                           "anchor": {"type": "object", "additionalProperties": {"type": "string"}}},
                          title="pose2drone.FlightConfig"),
}
