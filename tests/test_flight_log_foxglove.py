"""The flight log as Foxglove sees it: a flight of the simulator on the shared photos, read back
with the `mcap` reader and decoded with the schemas the file carries (the camera as H.264 that
PyAV decodes, wall-clock log times, the file's metadata); the same channels live over the SDK's
WebSocket server (`fly --foxglove`); and logs from before Foxglove's schemas and wall-clock times."""

from __future__ import annotations

import json
import math
import signal
import subprocess
import time
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path

import av
import pytest
from mcap.reader import make_reader
from mcap.writer import Writer

from app_support import photo_folder
from foxglove_client import FoxgloveClient
from pose2drone.flight.flight import Flight, FlightOptions
from pose2drone.flightlog.reader import open_log, read_log
from pose2drone.flightlog.replay import replay
from pose2drone.flightlog.plot import time_label
from pose2drone.flightlog.scan import scan
from pose2drone.flightlog.summary import format_summary, summarize
from pose2drone.flightlog.writer import FlightLog
from pose2drone.runtime.records import Event
from pose2drone.flightlog.protobuf_messages import decoder
from pose2drone.flightlog.wall_clock import WallAnchor
from pose2drone.config import Config, config_as_dict, load_config
from pose2drone.control.modes import Mode
from pose2drone.sim.wall_clock import WallClockSim

ROOT = Path(__file__).resolve().parents[1]
CLI = ROOT / ".venv" / "bin" / "pose2drone"
FOXGLOVE_SCHEMAS = {"/camera/video": "foxglove.CompressedVideo", "/camera/annotations": "foxglove.ImageAnnotations",
                    "/log": "foxglove.Log", "/tf": "foxglove.FrameTransform", "/scene": "foxglove.SceneUpdate"}


def sim_flight(out: Path, photos: Path, **options) -> Flight:
    config = load_config()
    sim = WallClockSim(config)
    settings = dict(backend="sim", source=str(photos), out_dir=out, mode=Mode.GESTURE, takeoff=True, fps=15,
                    repeat=3, hud=False)
    return Flight(config, FlightOptions(**(settings | options)), backend=sim, poses=lambda: (sim.pose(), None))


@dataclass(frozen=True)
class Flown:
    path: Path
    wall_before_ns: int  # the wall clock just before the flight and just after it
    wall_after_ns: int
    anchor_after: WallAnchor  # both clocks read again after it, independently of the log's anchor


@pytest.fixture(scope="module")
def flown_at(tmp_path_factory) -> Flown:
    """A short flight on six photos (each shown three frames), nobody registered: the largest person is the user."""
    tmp = tmp_path_factory.mktemp("foxglove")
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("POSE2DRONE_USERS", str(tmp / "users.json"))
        photos = photo_folder(tmp / "photos", "follow", "video")
        before = time.time_ns()
        result = sim_flight(tmp / "flight", photos).run()
        after = time.time_ns()
    assert result.code == 0, result.reason
    return Flown(result.log_path, before, after, WallAnchor.now())


@pytest.fixture(scope="module")
def flown(flown_at: Flown) -> Path:
    return flown_at.path


def _messages(path: Path) -> dict[str, list[tuple[int, object]]]:
    """topic -> [(log time, decoded message)] in file order: JSON as dicts, protobuf as messages."""
    out: dict[str, list[tuple[int, object]]] = {}
    decoders: dict[int, object] = {}
    with path.open("rb") as stream:
        for schema, channel, message in make_reader(stream).iter_messages(log_time_order=False):
            if channel.message_encoding == "json":
                value = json.loads(message.data)
            else:
                assert channel.message_encoding == "protobuf" and schema.encoding == "protobuf"
                if schema.id not in decoders:
                    decoders[schema.id] = decoder(schema.name, schema.data)
                value = decoders[schema.id](message.data)
            out.setdefault(channel.topic, []).append((message.log_time, value))
    return out


def test_the_log_holds_the_camera_its_annotations_and_the_flight_under_foxglove_schemas(flown: Path) -> None:
    with flown.open("rb") as stream:
        summary = make_reader(stream).get_summary()
    schemas = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
    assert {t: schemas.get(t) for t in FOXGLOVE_SCHEMAS} == FOXGLOVE_SCHEMAS
    assert {"/setpoint/requested", "/setpoint/sent", "/telemetry", "/frame", "/tick"} <= set(schemas)

    messages = _messages(flown)
    frames = [record for _, record in messages["/frame"]]
    assert len(frames) >= 15
    anchor = read_log(flown).anchor
    at = [anchor.wall_ns_at(f["t"]) for f in frames]  # each frame's time on the wall clock
    # One annotation message per perceived frame, at its time (log time and stamp); its first
    # points are the user's joints.
    annotations = messages["/camera/annotations"]
    assert [t for t, _ in annotations] == at
    assert [_ns(drawn.points[0].timestamp) for _, drawn in annotations if drawn.points] == \
        [t for (t, drawn) in annotations if drawn.points]
    with_user = 0
    for (_, drawn), frame in zip(annotations, frames):
        if frame["user"] is None:
            continue
        with_user += 1
        skeleton = next(s for s in frame["skeletons"] if s["track_id"] == frame["user"]["track_id"])
        joints = [(x, y) for x, y in skeleton["xy"] if x is not None and y is not None]
        assert [(p.x, p.y) for p in drawn.points[0].points] == joints
        assert any(frame["view"] in text.text for text in drawn.texts)
    # Until the vehicle is airborne the camera shows an empty scene; the recording plays from then on.
    airborne_t = next(t["t"] for _, t in messages["/tick"] if t["telemetry"]["in_air"])
    assert with_user >= 0.8 * sum(1 for f in frames if f["t"] >= airborne_t)
    # The setpoints, the telemetry and the events beside them.
    ticks = [record for _, record in messages["/tick"]]
    assert [s for _, s in messages["/setpoint/sent"]] == [t["sent"] for t in ticks]
    assert [s for _, s in messages["/setpoint/requested"]] == [t["requested"] for t in ticks]
    assert max(tm["height_m"] for _, tm in messages["/telemetry"]) > 0.5
    kinds = {line.name for _, line in messages["/log"]}
    assert {"start", "command", "stop"} <= kinds and "takeoff" in {line.message for _, line in messages["/log"]}
    # The simulated vehicle in 3D climbs with the telemetry.
    assert max(tf.translation.z for _, tf in messages["/tf"]) > 0.5 and messages["/scene"]


def _ns(stamp) -> int:
    return stamp.seconds * 1_000_000_000 + stamp.nanos


def test_the_camera_is_h264_that_decodes_to_every_frame_the_flight_saw(flown: Path) -> None:
    messages = _messages(flown)
    frames = [record for _, record in messages["/frame"]]
    anchor = read_log(flown).anchor
    video = messages["/camera/video"]
    # Every perceived frame's picture (one may be left out on a loaded machine, and says so).
    dropped = sum(json.loads(line.file)["images_dropped"] for _, line in messages["/log"] if "images_dropped" in line.file)
    assert len(video) == len(frames) - dropped
    by_time = {anchor.wall_ns_at(f["t"]): f for f in frames}
    assert {t for t, _ in video} <= set(by_time)
    assert all(_ns(unit.timestamp) == t and unit.format == "h264" for t, unit in video)
    # The annotations of a frame have the picture's own time.
    annotated = {t for t, _ in messages["/camera/annotations"]}
    assert {t for t, _ in video} <= annotated
    # Annex B, the first a keyframe with its SPS and PPS; PyAV decodes every one, at the camera's size.
    assert video[0][1].data.startswith((b"\x00\x00\x00\x01\x67", b"\x00\x00\x01\x67"))
    codec = av.CodecContext.create("h264", "r")
    pictures = []
    for t, unit in video:
        for packet in codec.parse(unit.data):
            pictures += codec.decode(packet)
    for packet in codec.parse(b""):
        pictures += codec.decode(packet)
    pictures += codec.decode(None)
    assert len(pictures) == len(video)
    assert {(p.height, p.width) for p in pictures} == {(frames[0]["height"], frames[0]["width"])}
    assert {av.video.frame.PictureType(p.pict_type).name for p in pictures} <= {"I", "P"}  # no B-frames
    # A reader can seek: a keyframe at least every 2 s of the flight.
    keys = [t for (t, _), picture in zip(video, pictures) if picture.key_frame]
    assert keys[0] == video[0][0] and len(keys) >= 2
    assert max(b - a for a, b in zip(keys, [*keys[1:], video[-1][0]])) <= 2 * 10**9


def test_log_times_are_the_wall_clock_and_the_file_says_what_flew(flown_at: Flown) -> None:
    messages = _messages(flown_at.path)
    log = read_log(flown_at.path)
    times = [t for items in messages.values() for t, _ in items]
    assert times and all(flown_at.wall_before_ns - 10**9 <= t <= flown_at.wall_after_ns + 10**9 for t in times)
    # Each frame's log time is its monotonic capture time on the wall clock (read again now).
    for (t, _), frame in zip(messages["/camera/annotations"], log.frames):
        assert abs(t - flown_at.anchor_after.wall_ns_at(frame["t"])) < 10**9
    # The records keep the monotonic time.
    assert all(abs(f["t"] - flown_at.anchor_after.monotonic_at(t)) < 1.0 for (t, _), f in
               zip(messages["/camera/annotations"], log.frames))
    with flown_at.path.open("rb") as stream:
        metadata = {m.name: m.metadata for m in make_reader(stream).iter_metadata()}
    meta = metadata["pose2drone"]
    assert {"start_time", "vehicle", "backend", "user", "software_version"} <= set(meta)
    assert meta["backend"] == "sim" and meta["user"] == "anyone registered" and meta["software_version"] != ""
    started = datetime.fromisoformat(meta["start_time"])
    assert abs(started.timestamp() * 1e9 - flown_at.wall_before_ns) < 10 * 10**9 and started.tzinfo is not None


def test_replay_and_the_log_tools_read_the_foxglove_log(flown: Path) -> None:
    result = replay(open_log(flown))
    assert result.ticks > 0 and result.mismatches == 0
    figures = summarize(open_log(flown))
    assert figures["complete"] and figures["frames"] == len(read_log(flown).frames)
    assert figures["commands"]["takeoff"] == 1


def test_fly_foxglove_serves_the_camera_live(tmp_path, nobody_registered) -> None:
    """`pose2drone fly --foxglove 0` as a user runs it: the address it prints, a client of the SDK's
    protocol subscribed to the camera, frames while it flies; then Ctrl-C."""
    photos = photo_folder(tmp_path / "photos", "follow")
    out = tmp_path / "flight"
    fly = subprocess.Popen([str(CLI), "fly", "--backend", "sim", "--source", str(photos), "--no-hud", "--fps", "15",
                            "--loops", "0", "--foxglove", "0", "--out", str(out), "--duration", "120"],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)
    try:
        line = fly.stdout.readline()
        assert line.startswith("Foxglove: ws://127.0.0.1:"), (line, fly.stderr.read() if fly.poll() else "")
        client = FoxgloveClient(line.split()[1], timeout_s=60.0)
        try:
            client.subscribe("/camera/video")
            assert client.channels["/camera/video"]["schemaName"] == "foxglove.CompressedVideo"
            first, second = client.next_message(), client.next_message()
        finally:
            client.close()
    finally:
        fly.send_signal(signal.SIGINT)
        fly.wait(60)
    assert fly.returncode == 130
    assert first.topic == "/camera/video" and second.log_time_ns > first.log_time_ns
    log = read_log(out / "flight.mcap")
    assert first.log_time_ns in {log.anchor.wall_ns_at(f["t"]) for f in log.frames}  # a frame the log holds too


def _version_1_log(path: Path, config: Config) -> None:
    """A log as written before Foxglove's schemas: JSON only, the events on /event."""
    with path.open("wb") as stream:
        writer = Writer(stream)
        writer.start()
        schema = writer.register_schema("x", "jsonschema", b'{"type":"object"}')
        ids = {topic: writer.register_channel(topic, "json", schema) for topic in ("/config", "/tick", "/event")}
        records = [("/config", {"version": 1, "config": config_as_dict(config), "meta": {"mode": "manual"}}),
                   ("/event", {"t": 5.0, "kind": "command", "text": "takeoff", "data": {"reason": "key"}}),
                   ("/event", {"t": 6.0, "kind": "warning", "text": "old warning", "data": {}})]
        for topic, record in records:
            writer.add_message(ids[topic], log_time=0, data=json.dumps(record).encode(), publish_time=0)
        writer.finish()


def test_a_log_from_before_foxglove_schemas_still_reads(tmp_path) -> None:
    path = tmp_path / "old.mcap"
    _version_1_log(path, Config())
    log = read_log(path)
    assert log.complete and log.meta == {"mode": "manual"} and log.config() == Config()
    assert [(e["kind"], e["text"], e["data"]) for e in log.events] == [("command", "takeoff", {"reason": "key"}),
                                                                         ("warning", "old warning", {})]
    figures = summarize(open_log(path))
    assert figures["commands_sent"] == [{"t_s": 0.0, "command": "takeoff", "cause": "key"}]
    assert [w["text"] for w in figures["warnings"]] == ["old warning"] and math.isclose(figures["duration_s"], 1.0)
    # No anchor in it: times from the log's start in seconds, no time of day made up.
    assert log.anchor is None and figures["started_at"] is None
    text = format_summary(figures)
    assert "     0.00 s  takeoff: key" in text and "     1.00 s  old warning" in text and "started in manual" in text
    assert time_label(scan(open_log(path))) == "time (s)"


def test_a_log_with_monotonic_log_times_still_reads(tmp_path) -> None:
    """Version 2: Foxglove's schemas, log times and stamps on the monotonic clock, no anchor."""
    path = tmp_path / "v2.mcap"
    log = FlightLog(path, Config(), {"mode": "manual"}, anchor=WallAnchor(0, 0))  # wall = monotonic: as v2 wrote
    log.event(Event(1068.25, "command", "takeoff", {"reason": "key"}))
    log.event(Event(1069.5, "stop", "ended", {"code": 0}))
    log.close()
    _strip_anchor(path)
    read = read_log(path)
    assert read.anchor is None and [e["t"] for e in read.events] == [1068.25, 1069.5]
    figures = summarize(open_log(path))
    assert figures["ended"] == {"t_s": 1.25, "reason": "ended", "code": 0} and figures["started_at"] is None


def _strip_anchor(path: Path) -> None:
    """Rewrites the /config message without its anchor, as a version 2 log holds it."""
    from mcap.reader import make_reader
    from mcap.writer import Writer as McapWriter

    with path.open("rb") as stream:
        reader = make_reader(stream)
        messages = list(reader.iter_messages(log_time_order=False))
    out = path.with_suffix(".tmp")
    with out.open("wb") as stream:
        writer = McapWriter(stream)
        writer.start()
        schemas, channels = {}, {}
        for schema, channel, message in messages:
            if schema.id not in schemas:
                schemas[schema.id] = writer.register_schema(schema.name, schema.encoding, schema.data)
            if channel.id not in channels:
                channels[channel.id] = writer.register_channel(channel.topic, channel.message_encoding,
                                                               schemas[schema.id])
            data = message.data
            if channel.topic == "/config":
                config = json.loads(data)
                del config["anchor"]
                config["version"] = 2
                data = json.dumps(config).encode()
            writer.add_message(channels[channel.id], log_time=message.log_time, data=data,
                               publish_time=message.publish_time)
        writer.finish()
    out.replace(path)


def test_a_foxglove_port_in_use_is_one_line_before_any_vehicle_is_touched(tmp_path, nobody_registered) -> None:
    import socket

    from pose2drone.flight.errors import FoxgloveUnavailable

    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        with pytest.raises(FoxgloveUnavailable, match=f"cannot serve Foxglove on 127.0.0.1:{port}.*--foxglove N"):
            sim_flight(tmp_path / "flight", photo_folder(tmp_path / "photos", "follow"), foxglove_port=port)
