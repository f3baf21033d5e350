"""docs/foxglove-layout.json names only what the flight log writes: its panels' topics are the
log's, and every plotted path is a numeric field of that topic's schema (the Foxglove app itself
cannot be installed here, so this is what stands in for opening the layout on a flight)."""

from __future__ import annotations

import json
from pathlib import Path

from pose2drone.flightlog import schemas as topics
from pose2drone.flightlog.schemas import PLOT_SCHEMAS, SCHEMAS

LAYOUT = Path(__file__).resolve().parents[1] / "docs" / "foxglove-layout.json"
WRITTEN = {value for name, value in vars(topics).items() if name.endswith("_TOPIC")} - {topics.EVENT_TOPIC}


def _panels(node) -> set[str]:
    return {node} if isinstance(node, str) else _panels(node["first"]) | _panels(node["second"])


def _field(schema: dict, path: list[str]) -> dict:
    for name in path:
        schema = schema["properties"][name]
    return schema


def test_the_layout_shows_the_logged_channels() -> None:
    layout = json.loads(LAYOUT.read_text(encoding="utf-8"))
    config = layout["configById"]
    assert _panels(layout["layout"]) == set(config)  # every panel placed, none missing its config
    kinds = {panel.split("!")[0] for panel in config}
    assert kinds == {"Image", "3D", "Plot", "RosOut"}
    image = config["Image!camera"]["imageMode"]
    assert image["imageTopic"] == topics.IMAGE_TOPIC and set(image["annotations"]) == {topics.ANNOTATIONS_TOPIC}
    assert set(config["3D!world"]["topics"]) == {topics.SCENE_TOPIC, topics.TF_TOPIC}
    assert config["RosOut!events"]["topicToRender"] == topics.LOG_TOPIC
    plotted = [p["value"] for panel, c in config.items() if panel.startswith("Plot") for p in c["paths"]]
    assert {"/frame.distance.distance_cm", "/setpoint/sent.forward", "/telemetry.height_m",
            "/telemetry.battery_pct"} <= set(plotted)
    schemas = {**SCHEMAS, **PLOT_SCHEMAS}
    for path in plotted:
        topic = next(t for t in sorted(WRITTEN, key=len, reverse=True) if path.startswith(t + "."))
        field = _field(schemas[topic], path[len(topic) + 1:].split("."))
        assert "number" in field["type"], path
