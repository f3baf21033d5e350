from __future__ import annotations

import dataclasses
import errno
import io
import json
import logging
import math
import subprocess
import sys
import threading
from collections import Counter
from pathlib import Path

import pytest
from flight_records import T0, Flight, simulated_flight, write_flight

from pose2drone.flightlog import writer as flight_log
from pose2drone.flightlog.writer import FlightLog
from pose2drone.flightlog.reader import LogError, read_log
from pose2drone.flightlog.summary import format_summary, summarize
from pose2drone.runtime.records import Event
from pose2drone.cli import main
from pose2drone.config import Config, overlay

TESTS = Path(__file__).resolve().parent


@pytest.fixture(scope="module")
def flight() -> Flight:
    return simulated_flight(overlay(Config(), {"follow": {"target_distance_cm": 230.0}}))


@pytest.fixture(scope="module")
def log_path(flight: Flight, tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_flight(tmp_path_factory.mktemp("log") / "flight.mcap", flight)


def _json(record) -> dict:
    """What a record reads back as: its JSON form, NaN as null."""
    return json.loads(flight_log.encode(record.to_json()))


def _event(event) -> dict:
    """What an event reads back as: a foxglove.Log line's time is whole nanoseconds."""
    return {**_json(event), "t": pytest.approx(event.t, abs=1e-9)}


def test_a_closed_log_reads_back_every_record_and_the_config(flight: Flight, log_path: Path) -> None:
    log = read_log(log_path)
    assert log.complete
    assert log.frames == [_json(f) for f in flight.frames]
    assert log.ticks == [_json(t) for t in flight.ticks]
    assert log.events == [_event(e) for e in flight.events]
    assert log.events[[e.kind for e in flight.events].index("warning")]["data"] == {"spread_cm": None}
    assert log.config() == flight.config  # tuples come back from JSON lists
    assert log.meta == {"mode": "gesture", "source": "synthetic"}


def test_the_log_is_mcap_with_foxglove_schemas_and_ours_only_where_foxglove_has_none(log_path: Path) -> None:
    from mcap.reader import make_reader

    with log_path.open("rb") as stream:
        summary = make_reader(stream).get_summary()
    channels = {c.topic: c for c in summary.channels.values()}
    schemas = {topic: summary.schemas[c.schema_id] for topic, c in channels.items()}
    # No images here (the synthetic flight has records only); the camera's channel is tested with the app.
    assert {t: s.name for t, s in schemas.items() if s.encoding == "protobuf"} == {
        "/camera/annotations": "foxglove.ImageAnnotations", "/log": "foxglove.Log"}
    ours = {t for t, s in schemas.items() if s.encoding == "jsonschema"}
    assert ours == {"/frame", "/tick", "/config", "/setpoint/requested", "/setpoint/sent", "/telemetry"}
    for topic in ours:
        assert channels[topic].message_encoding == "json" and json.loads(schemas[topic].data)["type"] == "object"
    counts = {topic: summary.statistics.channel_message_counts[c.id] for topic, c in channels.items()}
    assert counts == {"/config": 1, "/frame": 120, "/camera/annotations": 120, "/tick": 240,
                      "/setpoint/requested": 240, "/setpoint/sent": 240, "/telemetry": 240,
                      "/log": len(read_log(log_path).events)}


def test_summary_figures(log_path: Path) -> None:
    s = summarize(read_log(log_path))
    assert (s["frames"], s["ticks"]) == (120, 240)
    assert s["duration_s"] == pytest.approx(239 / 30 + 0.05)
    assert s["frames_per_s"] == pytest.approx(15.0) and s["ticks_per_s"] == pytest.approx(30.0)
    assert s["user_tracked_share"] == pytest.approx(108 / 120)
    assert s["user_share_by_name"] == {"alice": pytest.approx(108 / 120)}
    assert set(s["user_share_by_state"]) == {"matched", "tracked"}
    # As /log holds them: each recognition (held over several frames: each frame's) and each execution.
    log = read_log(log_path)
    lines = Counter((e["kind"], e["data"].get("name") or e["data"].get("gesture")) for e in log.events)
    assert s["gestures_recognised"] == {"Right": lines["gesture", "Right"], "Cheese": lines["gesture", "Cheese"]}
    assert s["gestures_recognised"] == {"Right": 5, "Cheese": 3}
    assert s["gestures_executed"] == {"Right": 1, "Cheese": 1} == {
        "Right": lines["maneuver", "Right"], "Cheese": lines["maneuver", "Cheese"]}
    [maneuver] = s["maneuvers"]
    assert maneuver["name"] == "Right" and 2.0 < maneuver["start_s"] < maneuver["end_s"] < 5.0
    assert [(c["from"], c["to"]) for c in s["mode_changes"]] == [("gesture", "follow+gesture"),
                                                                 ("follow+gesture", "manual")]
    assert s["commands"] == {"takeoff": 1, "land": 1}
    assert (s["photos"], s["photos_saved"]) == (2, 2)
    assert [(w["text"], w["count"]) for w in s["warnings"]] == [("distance estimate lost", 1)]
    assert [f["text"] for f in s["faults"]] == ["video stalled"]
    assert s["min_battery_pct"] == pytest.approx(90.0 - 0.02 * 239)
    assert s["max_height_m"] == pytest.approx(1.2)
    assert s["height_gained_m"] == pytest.approx(1.2)
    assert s["initial_mode"] == "gesture" and s["complete"]


def test_log_summary_command(log_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["log", "summary", str(log_path), "--json"]) == 0
    figures = json.loads(capsys.readouterr().out)
    assert figures["gestures_executed"] == {"Right": 1, "Cheese": 1} and figures["max_height_m"] == pytest.approx(1.2)
    assert main(["log", "summary", str(log_path)]) == 0
    text = capsys.readouterr().out
    assert "follow+gesture -> manual" in text and "video stalled" in text
    assert "recognitions: Right 5, Cheese 3; executions: Right 1, Cheese 1" in text
    # One line per warning, at the local time of day it came.
    anchor, start_t = read_log(log_path).anchor, T0 - 0.05
    warned = anchor.local(T0 + 100 / 30).strftime("%H:%M:%S.%f")[:-4]
    assert [line for line in text.splitlines() if "distance estimate lost" in line] == [
        f"  {warned}  distance estimate lost"]
    assert f"started at {anchor.local(start_t).isoformat(timespec='seconds')}" in text



def test_a_repeated_warning_is_one_summary_line_with_its_count(tmp_path: Path) -> None:
    log = FlightLog(tmp_path / "flight.mcap", Config(), {"backend": "sim"})
    for i, text in enumerate(["user lost", "battery low", "user lost", "user lost"]):
        log.event(Event(T0 + i, "warning", text))
    log.close()
    s = summarize(read_log(tmp_path / "flight.mcap"))
    assert [(w["text"], w["count"]) for w in s["warnings"]] == [("user lost", 3), ("battery low", 1)]
    lines = [line for line in format_summary(s).splitlines() if "user lost" in line]
    assert len(lines) == 1 and lines[0].endswith("user lost  (3 times)")

def test_a_log_cut_anywhere_reads_back_its_intact_prefix(flight: Flight, tmp_path: Path) -> None:
    # Flushed at every write, as a crash leaves a log flushed every log_flush_s: whole up to its last flush.
    every_write = dataclasses.replace(flight.config, app=dataclasses.replace(flight.config.app, log_flush_s=0.0))
    log_path = write_flight(tmp_path / "flushed.mcap", dataclasses.replace(flight, config=every_write))
    data = log_path.read_bytes()
    full = read_log(log_path)
    cut = tmp_path / "cut.mcap"
    counts = []
    for offset in [8, 9, 40, *range(300, len(data), len(data) // 37), len(data) - 5]:
        cut.write_bytes(data[:offset])
        log = read_log(cut)
        assert not log.complete
        assert log.frames == full.frames[:len(log.frames)]
        assert log.ticks == full.ticks[:len(log.ticks)]
        assert log.events == full.events[:len(log.events)]
        counts.append(len(log.frames) + len(log.ticks) + len(log.events))
    assert counts == sorted(counts) and counts[5] > 0
    assert counts[-1] == len(full.frames) + len(full.ticks) + len(full.events)  # only the summary was cut


def test_a_file_that_is_not_mcap_is_a_clear_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "notes.mcap"
    bad.write_text("just some text, not a flight log\n")
    with pytest.raises(LogError, match="not an MCAP file"):
        read_log(bad)
    with pytest.raises(LogError, match="cannot read"):
        read_log(tmp_path / "missing.mcap")
    assert main(["log", "summary", str(bad)]) == 2
    assert "not an MCAP file" in capsys.readouterr().err


CHILD = """
import json, os, sys, threading, time
from pose2drone.flightlog import writer as flight_log
from pose2drone.flightlog.writer import FlightLog
from pose2drone.runtime.records import Event, TickRecord
from pose2drone.config import AppConfig, Config
from pose2drone.runtime.loop import ControlOutput
from pose2drone.control.modes import Mode
from pose2drone.control.safety import Action
from pose2drone.types import Setpoint, Telemetry

# A buffer larger than all it writes: only the log's own flushes put records on disk.
flight_log.open = lambda path, mode: open(path, mode, buffering=1 << 24)
config = Config(app=AppConfig(log_flush_s=float(sys.argv[2])))  # the flush period comes from [app] log_flush_s
log = FlightLog(sys.argv[1], config, {"mode": "manual"})
written = {"ticks": [], "events": []}
def perception():  # a second thread, as the app's perception thread writes beside the control loop
    while True:
        t = time.monotonic()
        log.event(Event(t, "warning", "x" * 50))
        written["events"].append(t)
        time.sleep(0.07)
threading.Thread(target=perception, daemon=True).start()
end = time.monotonic() + 2.0
while time.monotonic() < end:
    t = time.monotonic()
    sp = Setpoint(0.1, 0.0, 0.0, 0.0, t)
    log.tick(TickRecord(t, None, (), Telemetry(t=t), ControlOutput(sp, sp, Mode.MANUAL, Action.FLY)))
    written["ticks"].append(t)
    log.flush_if_due()
    time.sleep(0.05)
killed_at = time.monotonic()
print(json.dumps({"killed_at": killed_at, **written}), flush=True)
os._exit(1)
"""


def test_a_killed_writer_leaves_every_record_older_than_flush_s_on_disk(tmp_path: Path) -> None:
    path, flush_s = tmp_path / "killed.mcap", 0.2
    child = subprocess.run([sys.executable, "-c", CHILD, str(path), str(flush_s)], capture_output=True, text=True,
                           timeout=60, cwd=TESTS.parent)
    assert child.returncode == 1, child.stderr
    written = json.loads(child.stdout)
    log = read_log(path)
    assert not log.complete
    # A flush comes at the first write or flush_if_due after flush_s: one loop period (0.05 s) late at worst.
    old = written["killed_at"] - flush_s - 0.06
    for topic, records in (("ticks", log.ticks), ("events", log.events)):
        on_disk = [r["t"] for r in records]
        expected = [t for t in written[topic] if t < old]
        assert on_disk[:len(expected)] == expected, topic
        assert len(expected) > 10


class FullDisk(io.FileIO):
    """A file on a disk that fills after `room` bytes: the start of the log and about 20 ticks."""

    room = 8413 + 20 * 720

    def write(self, data) -> int:
        if self.tell() + len(data) > self.room:
            raise OSError(errno.ENOSPC, "No space left on device")
        return super().write(data)


def test_a_full_disk_stops_the_log_without_raising(flight: Flight, tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                   caplog: pytest.LogCaptureFixture) -> None:
    monkeypatch.setattr(flight_log, "open", lambda path, mode: io.BufferedWriter(FullDisk(path, mode), 1024),
                        raising=False)
    path = tmp_path / "full.mcap"
    with caplog.at_level(logging.WARNING, logger="pose2drone.flightlog.writer"):
        every_write = dataclasses.replace(flight.config, app=dataclasses.replace(flight.config.app, log_flush_s=0.0))
        log = FlightLog(path, every_write, flight.meta)
        assert log.failed is None
        for record in flight.ticks[:50]:
            log.tick(record)
        log.event(Event(T0, "fault", "after the disk filled"))
        log.flush_if_due()
        log.close()
        log.close()
    assert log.failed is not None and "No space left" in log.failed
    assert len([r for r in caplog.records if "stopped" in r.getMessage()]) == 1
    ticks = read_log(path).ticks
    assert 0 < len(ticks) < 50 and ticks == [_json(t) for t in flight.ticks[:len(ticks)]]


def test_writers_on_two_threads_lose_nothing(flight: Flight, tmp_path: Path) -> None:
    log = FlightLog(tmp_path / "threads.mcap", flight.config, flight.meta)
    workers = [threading.Thread(target=lambda: [log.frame(f) for f in flight.frames * 3]),
               threading.Thread(target=lambda: [(log.tick(t), log.flush_if_due()) for t in flight.ticks])]
    for w in workers:
        w.start()
    for w in workers:
        w.join()
    log.close()
    back = read_log(log.path)
    assert log.failed is None and back.complete
    assert (len(back.frames), back.ticks) == (360, [_json(t) for t in flight.ticks])


def test_nan_record_times_do_not_break_the_log(flight: Flight, tmp_path: Path) -> None:
    log = FlightLog(tmp_path / "nan.mcap", flight.config, flight.meta)
    log.event(Event(math.nan, "warning", "no clock"))
    log.event(Event(T0, "warning", "with a clock"))
    log.close()
    assert [e["text"] for e in read_log(log.path).events] == ["with a clock"]


def test_log_plot_writes_pngs(log_path: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["log", "plot", str(log_path), "--out", str(tmp_path / "plots")]) == 0
    paths = [Path(line) for line in capsys.readouterr().out.split()]
    assert {p.name for p in paths} == {"flight_height_battery.png", "flight_setpoints.png", "flight_distance.png"}
    for p in paths:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 10_000
