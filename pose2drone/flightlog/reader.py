"""Reads a flight log back: a closed one, or one cut short by a crash (no footer, half a record
at the end), of which it returns every whole message. Logs of every version: 3 (Unix epoch log
times through the anchor in the /config message), 2 (Foxglove's schemas, events as foxglove.Log on
/log, monotonic log times) and 1 (JSON only, events on /event). Every record read back holds its
monotonic time, as written; `anchor` turns it into wall-clock time where the log has one.

`open_log` streams: its records() reads the file once, one message at a time, in constant memory
(the log tools use it on flights of any length); `read_log` holds every record in lists (tests,
short flights)."""

from __future__ import annotations

import json
import struct
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, BinaryIO

from mcap.exceptions import McapError
from mcap.records import Channel, Message, Schema
from google.protobuf.message import DecodeError
from mcap.stream_reader import StreamReader

from pose2drone.flightlog.schemas import CONFIG_TOPIC, EVENT_TOPIC, FRAME_TOPIC, LOG_TOPIC, TICK_TOPIC
from pose2drone.flightlog.protobuf_messages import decoder
from pose2drone.flightlog.wall_clock import WallAnchor
from pose2drone.config import Config, ConfigError, overlay
from pose2drone.errors import UserError

MCAP_MAGIC = b"\x89MCAP0\r\n"


class LogError(UserError, ValueError):
    """A file that is not a flight log, or one whose content cannot be used."""


# What records() yields: the kind of record and its JSON form.
FRAME, TICK, EVENT = "frame", "tick", "event"
KINDS = {FRAME_TOPIC: FRAME, TICK_TOPIC: TICK, EVENT_TOPIC: EVENT, LOG_TOPIC: EVENT}


class _LoggedConfig:
    """The flight's config, as both readers give it."""

    path: Path
    config_data: dict[str, Any] | None

    def config(self) -> Config:
        """The flight's config, rebuilt."""
        if self.config_data is None:
            raise LogError(f"{self.path}: the log holds no /config message")
        try:
            return overlay(Config(), self.config_data)
        except ConfigError as exc:
            raise LogError(f"{self.path}: its config does not fit this version ({exc})") from None

    def config_or_default(self) -> Config:
        """The flight's config, or the defaults where the log's cannot be used: figures still come."""
        try:
            return self.config()
        except LogError:
            return Config()


@dataclass(frozen=True)
class LoggedFlight(_LoggedConfig):
    path: Path
    frames: list[dict[str, Any]] = field(default_factory=list)
    ticks: list[dict[str, Any]] = field(default_factory=list)
    events: list[dict[str, Any]] = field(default_factory=list)
    config_data: dict[str, Any] | None = None  # config_as_dict of the flight's config
    meta: dict[str, str] = field(default_factory=dict)
    complete: bool = False  # the writer closed the file (else a crash cut it short)
    anchor: WallAnchor | None = None  # the clocks' link (None: a log of version 2 or older)

    def records(self) -> Iterator[tuple[str, dict[str, Any]]]:
        yield from ((FRAME, r) for r in self.frames)
        yield from ((TICK, r) for r in self.ticks)
        yield from ((EVENT, r) for r in self.events)


class FlightStream(_LoggedConfig):
    """A flight log read as a stream. The config and meta come from its head at once; records()
    reads the whole file, one message at a time, each time it is called; `complete` is known
    once a pass has run to the end."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.complete = False
        head = next((m for kind, m in _messages(path, self._ended, head_only=True) if kind == CONFIG_TOPIC), {})
        self.config_data = head.get("config")
        self.meta = {str(k): str(v) for k, v in (head.get("meta") or {}).items()}
        self.anchor = WallAnchor.from_meta(head.get("anchor") or {})  # None: a log of version 2 or older

    def records(self) -> Iterator[tuple[str, dict[str, Any]]]:
        for topic, message in _messages(self.path, self._ended):
            if topic != CONFIG_TOPIC:
                yield KINDS[topic], message

    def _ended(self, complete: bool) -> None:
        self.complete = complete


def open_log(path: str | Path) -> FlightStream:
    path = Path(path)
    _check(path)
    return FlightStream(path)


def read_log(path: str | Path) -> LoggedFlight:
    stream = open_log(path)
    by_kind: dict[str, list[dict[str, Any]]] = {FRAME: [], TICK: [], EVENT: []}
    for kind, message in stream.records():
        by_kind[kind].append(message)
    return LoggedFlight(stream.path, by_kind[FRAME], by_kind[TICK], by_kind[EVENT], stream.config_data, stream.meta,
                        stream.complete, stream.anchor)


def with_records(log: LoggedFlight | FlightStream) -> LoggedFlight | FlightStream:
    """The log, if it holds anything to review; a LogError saying so if not."""
    if next(iter(log.records()), None) is None:
        raise LogError(f"{log.path}: cut short before its first record: there is no flight in it to review")
    return log


def _check(path: Path) -> None:
    try:
        with path.open("rb") as stream:
            magic = stream.read(len(MCAP_MAGIC))
    except OSError as exc:
        raise LogError(f"{path}: cannot read ({exc.strerror or exc})") from None
    if not magic:
        raise LogError(f"{path}: the file is empty (the flight wrote nothing); name a flight.mcap "
                       "from a flight's folder")
    if magic != MCAP_MAGIC:
        raise LogError(f"{path}: not an MCAP file")


def _timed(message: dict[str, Any]) -> bool:
    """A record with a time (one written with a NaN time cannot be placed and is left out)."""
    t = message.get("t")
    return isinstance(t, int | float) and not isinstance(t, bool)


def _event(log_line: Any, anchor: WallAnchor | None) -> dict[str, Any]:
    """A foxglove.Log line back as the event it was written from (foxglove_messages.log_line);
    its stamp back on the monotonic clock through the anchor (none: it was monotonic already)."""
    stamp = log_line.timestamp
    try:
        data = json.loads(log_line.file) if log_line.file else {}
    except ValueError:
        data = {}
    # Time 0: the event had no time (NaN), so it cannot be placed.
    ns = stamp.seconds * 1_000_000_000 + stamp.nanos
    t = None if not ns else anchor.monotonic_at(ns) if anchor is not None else ns * 1e-9
    return {"t": t, "kind": log_line.name, "text": log_line.message, "data": data if isinstance(data, dict) else {}}


def _messages(path: Path, ended: Callable[[bool], None],
              head_only: bool = False) -> Iterator[tuple[str, dict[str, Any]]]:
    """(topic, JSON form) of every whole message of ours, in file order; ended(complete) after the
    last. head_only: stop at the first message (the config, written first)."""
    try:
        with path.open("rb") as stream:
            yield from _read(stream, head_only)
            ended(not head_only)
    except _CutShort:
        ended(False)
    except OSError as exc:
        raise LogError(f"{path}: cannot read ({exc.strerror or exc})") from None


class _CutShort(Exception):
    pass


def _read(stream: BinaryIO, head_only: bool) -> Iterator[tuple[str, dict[str, Any]]]:
    topics: dict[int, str] = {}
    schemas: dict[int, Schema] = {}
    log_decoder: Callable[[bytes], Any] | None = None
    anchor: WallAnchor | None = None
    try:
        for record in StreamReader(stream, skip_magic=False).records:
            if isinstance(record, Schema):
                schemas[record.id] = record
            elif isinstance(record, Channel):
                topics[record.id] = record.topic
                if record.topic == LOG_TOPIC and record.schema_id in schemas:
                    schema = schemas[record.schema_id]
                    log_decoder = decoder(schema.name, schema.data)
            elif isinstance(record, Message):
                topic = topics.get(record.channel_id)
                if topic == LOG_TOPIC and log_decoder is not None:
                    message = _event(log_decoder(record.data), anchor)
                elif topic in KINDS or topic == CONFIG_TOPIC:
                    message = json.loads(record.data)
                else:
                    continue  # images, annotations, plots: for Foxglove, not for us
                if topic == CONFIG_TOPIC and isinstance(message, dict):
                    anchor = WallAnchor.from_meta(message.get("anchor") or {})
                if isinstance(message, dict) and (topic == CONFIG_TOPIC or _timed(message)):
                    yield topic, message
                if head_only:
                    return
    except (McapError, struct.error, ValueError, DecodeError) as exc:
        # Cut short: the stream reader yields only whole records, so all above are intact.
        raise _CutShort() from exc
