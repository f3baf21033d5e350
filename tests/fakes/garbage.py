"""Bridges and the HUD fed garbage, for the fuzz tests and the atheris harnesses (fuzz/) alike.

Each bridge rig holds a bridge that has seen a flying vehicle; feed() delivers one input the way
the bridge receives it and asserts what garbage must never do: raise, move the vehicle, change the
link's state, or go uncounted. The HUD rig does the same for requests over a loopback socket.
"""

from __future__ import annotations

import contextlib
import dataclasses
import http.client
import io
import json
import logging
import socket
import struct
import threading
import time
from collections import Counter
from collections.abc import Callable, Sequence
from typing import Any
from unittest import mock

from pymavlink.dialects.v20 import ardupilotmega as mav
from pymavlink.generator.mavcrc import x25crc

from bridges.mavlink_link import MavlinkLink
from bridges.mavlink_protocol import PX4_MAIN_OFFBOARD, px4_custom_mode
from bridges.tello_protocol import decode_reply, parse_state
from bridges.tello_udp import TelloBackend
from fakes.loopback import LOOPBACK, free_udp_port
from hud_stand_in import serving
from pose2drone.hud import server as hud_server
from pose2drone.hud.server import MAX_BODY
from pose2drone.config import TelloConfig
from pose2drone.control.modes import Key

# The most a MAVLink parser may hold back between datagrams: one unfinished packet (v2, signed).
MAVLINK_MAX_PACKET = 280
MAX_UDP_PAYLOAD = 65507


class TelloGarbageRig:
    """A Tello bridge that last heard a flying drone; feed() hands data to both receive handlers."""

    FLYING = b"pitch:0;roll:0;yaw:10;h:120;bat:80;tof:130;baro:1.5;mpry:0,0,0;"

    def __init__(self) -> None:
        config = TelloConfig(host=LOOPBACK)
        self.drone = (config.host, config.command_port)
        self.backend = TelloBackend(config)  # never connected: no socket, handlers called directly

    def feed(self, data: bytes) -> None:
        self.backend._on_state(self.FLYING, self.drone)
        before, drops = self.backend.telemetry(), Counter(self.backend.drops())
        self.backend._on_state(data, self.drone)
        self.backend._on_reply(data, self.drone)
        after, grown = self.backend.telemetry(), Counter(self.backend.drops()) - drops
        if parse_state(data) is None:
            assert (after.armed, after.in_air, after.height_m, after.battery_pct) == (
                before.armed, before.in_air, before.height_m, before.battery_pct)
            assert grown["malformed_state"] == 1
        # No command waits: a readable reply is unsolicited, anything else garbage; both dropped.
        readable = decode_reply(data) is not None
        assert (grown["unsolicited_reply"], grown["garbage_reply"]) == (readable, not readable)
        assert self.backend._in_flight is None
        assert not self.backend._stream.enabled and self.backend._stream._latest.is_zero


def mavlink_frame(msgid: int, payload: bytes, source: tuple[int, int], seq: int = 0) -> bytes:
    """A well-formed MAVLink 2 packet (right CRC) around any payload: garbage that gets parsed."""
    header = struct.pack("<BBBBBBBHB", 0xFD, len(payload), 0, 0, seq, *source, msgid & 0xFFFF, msgid >> 16)
    crc = x25crc(header[1:] + payload)
    crc.accumulate([mav.mavlink_map[msgid].crc_extra] if msgid in mav.mavlink_map else [])
    return header + payload + struct.pack("<H", crc.crc)


class MavlinkGarbageRig:
    """A MAVLink link that has seen a flying PX4 at system 1, component 1; feed() sends data to it
    over loopback and reads it as the read thread does."""

    VEHICLE = (1, 1)

    def __init__(self) -> None:
        port = free_udp_port()
        self.link = MavlinkLink(f"udpin:{LOOPBACK}:{port}", 245, 191)
        self.sent: list[object] = []
        self.link._send = self.sent.append  # type: ignore[method-assign]  # whatever arrives, nothing goes out
        self._target = (LOOPBACK, port)
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        # Parses the same stream in lockstep with the link, to tell what the link should have seen.
        self._reference = mav.MAVLink(None)
        self._reference.robust_parsing = True
        self._vehicle = mav.MAVLink(None, srcSystem=self.VEHICLE[0], srcComponent=self.VEHICLE[1])
        armed_offboard = mav.MAVLink_heartbeat_message(
            mav.MAV_TYPE_QUADROTOR, mav.MAV_AUTOPILOT_PX4, mav.MAV_MODE_FLAG_SAFETY_ARMED | 1,
            px4_custom_mode(PX4_MAIN_OFFBOARD), mav.MAV_STATE_ACTIVE, 3)  # fmt: skip
        for msg in (
            armed_offboard,
            mav.MAVLink_extended_sys_state_message(0, mav.MAV_LANDED_STATE_IN_AIR),
            mav.MAVLink_local_position_ned_message(0, 1.0, 2.0, -1.5, 0.0, 0.0, 0.0),
            mav.MAVLink_global_position_int_message(0, 0, 0, 101_500, 1_500, 0, 0, 0, 9_000),
            mav.MAVLink_sys_status_message(0, 0, 0, 0, 12_000, 0, 70, 0, 0, 0, 0, 0, 0),
        ):
            self.feed(bytes(msg.pack(self._vehicle)))
        assert self.state() is not None and "OFFBOARD" in self.state()

    def state(self) -> str | None:
        """Everything the link reports but the heartbeat's age, comparable across feeds."""
        status = self.link.status()
        return None if status is None else repr(dataclasses.replace(status, heartbeat_age_s=0.0))

    def feed(self, data: bytes) -> None:
        data = data[:MAX_UDP_PAYLOAD]
        before, drops = self.state(), Counter(self.link.drops())
        expected = self._reference.parse_buffer(data) or []
        self._sock.sendto(data, self._target)
        while (msg := self.link._conn.recv_match(blocking=False)) is not None:
            self.link._on_message(msg)
        grown = Counter(self.link.drops()) - drops
        vehicle = [m for m in expected if m.get_type() != "BAD_DATA"
                   and (m.get_srcSystem(), m.get_srcComponent()) == self.VEHICLE]  # fmt: skip
        if not vehicle:
            assert self.state() == before
        bad = sum(m.get_type() == "BAD_DATA" for m in expected)
        assert grown["bad_data"] == bad
        assert grown["foreign"] == len(expected) - bad - len(vehicle)
        assert not self.sent
        parser = self.link._conn.mav
        assert len(parser.buf) - parser.buf_index <= MAVLINK_MAX_PACKET

    def close(self) -> None:
        self._sock.close()
        self.link.close()


# --- the HUD's HTTP server ----------------------------------------------------------------------

# Each choice a request is built from, with whether it keeps the request a well-formed key press.
# "{host}" is the request's Host, "{port}" the server's, "{other}" another port, "{token}" the token.
HUD_METHODS = [("POST", True), ("GET", False), ("HEAD", False), ("PUT", False), ("OPTIONS", False),
               ("post", False), ("DELETE", False), ("BREW", False)]  # fmt: skip
HUD_PATHS = [("/api/key", True), ("/api/key?token={token}", True), ("/api/key?", True), ("/api/key/", False),
             ("/api/keys", False), ("/API/KEY", False), ("/api/%6Bey", False),
             ("//api/key", True),  # http.server folds leading slashes into one
             ("/api/state", False), ("/api/state?token={token}", False), ("/", False), ("/hud.js", False),
             ("/video.mjpg", False), ("/video.mjpg?token={token}", False), ("*", False), ("/nope", False)]
HUD_VERSIONS = [("HTTP/1.1", True), ("HTTP/1.0", True), ("HTTP/2.0", False), ("HTTP/1.x", False),
                ("", False)]  # fmt: skip
HUD_HOSTS = [("127.0.0.1:{port}", True), ("localhost:{port}", True), ("LocalHost:{port}", True),
             ("[::1]:{port}", True), (None, False), ("", False), ("127.0.0.1", False), ("127.0.0.1:{other}", False),
             ("evil.example:{port}", False), ("localhost.evil.example:{port}", False)]
HUD_ORIGINS = [(None, True), ("http://{host}", True), ("HTTP://{host}", True), ("http://evil.example", False),
               ("null", False), ("https://{host}", False), ("http://{host}.evil.example", False),
               ("http://127.0.0.1:{other}", False)]
HUD_FETCH_SITES = [(None, True), ("same-origin", True), ("none", True), ("same-site", False), ("cross-site", False),
                   ("Same-Origin", False)]  # fmt: skip
HUD_CONTENT_TYPES = [("application/json", True), ("application/json; charset=utf-8", True),
                     ("Application/JSON", True), (None, False), ("text/plain", False), ("application/jsonx", False),
                     ("application/x-www-form-urlencoded", False), ("multipart/form-data; boundary=x", False),
                     ("text/plain; application/json", False)]
HUD_TOKENS = [(None, False), ("{token}", True), ("wrong-{token}", False), ("{token}x", False), ("", False),
              ("t\u00f6ken", False)]  # fmt: skip
HUD_TRANSFER_ENCODINGS = [(None, True), ("chunked", False), ("identity", False)]
HUD_EXTRA_HEADERS = [((), True), (("Connection: close",), True), (("Connection: keep-alive",), True),
                     (("Expect: 100-continue",), True), (("Content-Length: 0",), False),  # before the real one
                     (("X-A: b",) * 150, False), (("X-Long: " + "a" * 70000,), False)]
# Content-Length: how the header reads for a body of n bytes, and how much of it the request holds
# (None: no well-formed length; the rest of a longer body is the next request).
HUD_LENGTHS = [("{n}", lambda n: n), ("0{n}", lambda n: n), ("{n_less}", lambda n: max(n - 1, 0)),
               ("{n_more}", None), (None, None), ("-1", None), ("99999999999999999999", None), ("+{n}", None),
               ("{n}.0", None), ("ten", None), ("{n}, {n}", None), ("0_{n}", None)]
HUD_BODY_KINDS = [("key", True), ("key_and_more", True), ("unknown_key", False), ("not_an_object", False),
                  ("raw", False), ("nested", False), ("padded", False)]  # fmt: skip
HUD_UNKNOWN_KEYS: list[object] = ["x", "T", "", " t", "space ", 1, None, ["t"], {"key": "t"}]
HUD_HEADERS = [("Origin", HUD_ORIGINS), ("Sec-Fetch-Site", HUD_FETCH_SITES), ("Content-Type", HUD_CONTENT_TYPES),
               ("Transfer-Encoding", HUD_TRANSFER_ENCODINGS)]  # fmt: skip
# What a request may break: one rule of these (the others kept, so each is seen to count on its own),
# none, or any number ("any").
HUD_RULES = ["method", "path", "version", "host", "token", "extra", "body", "length", *(n for n, _ in HUD_HEADERS)]


def hud_press_key(body: bytes) -> str | None:
    """The key a request body asks for, if it is a JSON object naming a known one."""
    try:
        decoded = json.loads(body)
    except (ValueError, RecursionError):
        return None
    key = decoded.get("key") if isinstance(decoded, dict) else None
    return key if isinstance(key, str) and key in {k.value for k in Key} else None


@dataclasses.dataclass(frozen=True)
class HudRequest:
    wire: bytes
    key: str | None  # what press() must get: set only for a well-formed key press
    refused: bool  # what must get a 4xx (a key press that breaks a rule, or a foreign Host)


def _hud_body(kind: str, pick: Callable[[Sequence[Any]], Any], blob: Callable[[int], bytes]) -> bytes:
    if kind in ("key", "key_and_more", "padded"):
        fields: dict[str, object] = {"key": pick([k.value for k in Key])}
        if kind == "key_and_more":
            fields["more"] = [1, "two", None]
        return json.dumps(fields).encode() + (b" " * MAX_BODY if kind == "padded" else b"")
    if kind == "unknown_key":
        return json.dumps({"key": pick(HUD_UNKNOWN_KEYS)}).encode()
    if kind == "not_an_object":
        return pick([b'["t"]', b'"t"', b"1", b"null", b"", b'{"key": "t"', b"{'key': 't'}"])
    if kind == "nested":
        return pick([b"[", b'{"key": ']) * 600
    return blob(2 * MAX_BODY)


def hud_request(pick: Callable[[Sequence[Any]], Any], blob: Callable[[int], bytes], port: int,
                token: str | None) -> HudRequest:
    """One request built from choices: pick(options) takes one, blob(n) gives up to n bytes."""
    broken = pick([None, "any", *HUD_RULES])

    def choose(rule: str, options: Sequence[tuple[Any, Any]]) -> tuple[Any, bool]:
        if broken != "any":
            options = [option for option in options if bool(option[1]) == (rule != broken)]
        value, ok = pick(options)
        return value, ok

    fill = {"port": port, "other": port + 1, "token": token or "no-token-set"}
    method, method_ok = choose("method", HUD_METHODS)
    path, path_ok = choose("path", HUD_PATHS)
    version, version_ok = choose("version", HUD_VERSIONS)
    host, host_ok = choose("host", HUD_HOSTS)
    host = None if host is None else host.format(**fill)
    fill["host"] = host or ""
    headers: list[str] = [] if host is None else [f"Host: {host}"]
    rules_ok = path_ok and method_ok and version_ok and host_ok
    for name, options in HUD_HEADERS:
        value, ok = choose(name, options)
        rules_ok = rules_ok and ok
        if value is not None:
            headers.append(f"{name}: {value.format(**fill)}")
    given_token, _ = choose("token", HUD_TOKENS)
    given_token = None if given_token is None else given_token.format(**fill)
    rules_ok = rules_ok and (token is None or given_token == token)
    if given_token is not None:
        headers.append(f"X-Pose2drone-Token: {given_token}")
    extra, extra_ok = choose("extra", HUD_EXTRA_HEADERS)
    headers.extend(extra)
    rules_ok = rules_ok and extra_ok
    kind, _ = choose("body", HUD_BODY_KINDS)
    body = _hud_body(kind, pick, blob)
    length, held = choose("length", HUD_LENGTHS)
    n = len(body)
    if length is not None:
        headers.append("Content-Length: " + length.format(n=n, n_less=max(n - 1, 0), n_more=n + 1))
    request_line = " ".join(part for part in (method, path.format(**fill), version) if part)
    wire = (request_line + "\r\n" + "".join(h + "\r\n" for h in headers) + "\r\n").encode("latin-1") + body
    held_body = None if held is None else body[: held(n)]
    key = None
    if rules_ok and held_body is not None and len(held_body) <= MAX_BODY:
        key = hud_press_key(held_body)
    return HudRequest(wire, key, refused=key is None and (not host_ok or path_ok))


class _ErrorRecords(logging.Handler):
    """Keeps what the HUD logs with a traceback or as an error: an exception that got loose."""

    def __init__(self) -> None:
        super().__init__(logging.DEBUG)
        self.records: list[logging.LogRecord] = []

    def emit(self, record: logging.LogRecord) -> None:
        if record.exc_info or record.levelno >= logging.ERROR:
            self.records.append(record)


def http_statuses(data: bytes) -> list[int]:
    """The final status of each response in a stream of them, as far as the stream reads whole."""

    class Replayed(io.BytesIO):
        def close(self) -> None:  # http.client closes its file after each body; the next one follows
            pass

        def makefile(self, *_: object) -> Replayed:
            return self

    stream = Replayed(data)
    statuses = []
    while stream.tell() < len(data):
        response = http.client.HTTPResponse(stream)  # type: ignore[arg-type]
        try:
            response.begin()  # skips a 100 Continue
        except (http.client.HTTPException, OSError):
            break  # cut short by a reset
        statuses.append(response.status)
        try:
            response.read()
        except (http.client.HTTPException, OSError):
            break  # a body cut short, or one the server left out (a HEAD's)
    return statuses


class HudGarbageRig:
    """A HUD on loopback (with a token or without); feed() sends bytes on a connection of their own,
    reads every answer, and asserts what no client must ever achieve: an exception loose in a
    handler, a 5xx, a key pressed by a request that breaks a rule, a server that stops serving,
    or threads and viewers left behind."""

    ALLOWED = {200, 505} | set(range(400, 500))  # 505: a request line of an HTTP version it does not speak

    def __init__(self, token: str | None) -> None:
        self._stack = contextlib.ExitStack()
        # A video viewer who has hung up is noticed between frames: at once rather than in 0.25 s.
        self._stack.enter_context(mock.patch.object(hud_server, "STREAM_POLL_S", 0.005))
        self.hud = self._stack.enter_context(serving(token=token))
        self.port, self.token = self.hud.server.port, token
        self.auth = {} if token is None else {"X-Pose2drone-Token": token}
        self.errors = _ErrorRecords()
        logger = logging.getLogger("pose2drone.hud")
        self._stack.callback(logger.setLevel, logger.level)
        self._stack.callback(setattr, logger, "propagate", logger.propagate)
        self._stack.callback(logger.removeHandler, self.errors)
        logger.setLevel(logging.DEBUG)  # the server logs a loose exception at DEBUG (handle_error)
        logger.propagate = False  # and every request besides, which no other handler needs to see
        logger.addHandler(self.errors)

    def request(self, pick: Callable[[Sequence[Any]], Any], blob: Callable[[int], bytes]) -> HudRequest:
        return hud_request(pick, blob, self.port, self.token)

    def feed(self, data: bytes, expected: HudRequest | None = None) -> None:
        """expected: what the request was built to be; None for raw bytes (which, never naming
        this server's port in a Host, must press nothing)."""
        pressed_before, threads = len(self.hud.presses.keys), threading.active_count()
        answer, cut = self._exchange(data)
        statuses = http_statuses(answer)
        pressed = self.hud.presses.keys[pressed_before:]
        assert not self.errors.records, [logging.Formatter().format(r) for r in self.errors.records]
        assert set(statuses) <= self.ALLOWED, statuses
        if expected is None:
            assert not pressed or f":{self.port}".encode() in data, pressed
        else:
            assert pressed == ([] if expected.key is None else [expected.key]), (pressed, expected)
            if not cut:
                assert statuses, answer[:200]
            if statuses and expected.key is not None:
                assert statuses[0] == 200, statuses
            if statuses and expected.refused:
                assert statuses[0] in self.ALLOWED - {200}, statuses
        status, _ = self.hud.request("GET", "/api/state", headers=self.auth)
        assert status == 200
        self._assert_nothing_left(threads)

    def _exchange(self, data: bytes) -> tuple[bytes, bool]:
        """Sends data, says no more is coming, reads to the end; whether a reset cut it short."""
        chunks: list[bytes] = []
        with socket.create_connection((LOOPBACK, self.port), timeout=10) as sock:
            try:
                sock.sendall(data)
                sock.shutdown(socket.SHUT_WR)  # a body shorter than its Content-Length ends here, not at a timeout
                while chunk := sock.recv(65536):
                    chunks.append(chunk)
            except TimeoutError:
                raise  # the server hung on a request that had ended
            except OSError:  # reset, or not connected by the time we hung up: closed with bytes of ours unread
                return b"".join(chunks), True
        return b"".join(chunks), False

    def _assert_nothing_left(self, threads: int) -> None:
        """Each connection's thread ends soon after its socket closes; no stream outlives its viewer."""
        httpd = self.hud.server._httpd
        assert httpd is not None
        deadline = time.monotonic() + 5.0
        while (httpd._open or threading.active_count() > threads) and time.monotonic() < deadline:
            time.sleep(0.001)
        assert not httpd._open and threading.active_count() <= threads
        assert httpd.streams == 0 and self.hud.feed.viewers == 0

    def close(self) -> None:
        self._stack.close()
