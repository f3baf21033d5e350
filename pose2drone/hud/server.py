"""The HUD's HTTP server: the page, the MJPEG stream, the state, and the keys (guarded, guard.py).

  GET  /                 the page (and /hud.js, /hud.css)
  GET  /video.mjpg       multipart/x-mixed-replace JPEGs, newest frame each time
  GET  /api/state        the newest state as JSON (the page polls it)
  POST /api/key          {"key": "<Key value>"} -> press(key)

Nothing a client does can raise into the app or grow memory without bound: bodies are small and
capped, sockets time out, connections and streams are counted, and every error is a 4xx/5xx."""

from __future__ import annotations

import json
import logging
import re
import select
import socket
import socketserver
import threading
from collections.abc import Callable
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any
from urllib.parse import parse_qs, quote, urlsplit

from pose2drone.hud.feed import HudFeed
from pose2drone.hud.guard import Guard, Refusal, is_loopback
from pose2drone.control.modes import Key

log = logging.getLogger(__name__)

STATIC = Path(__file__).with_name("static")
PAGES = {"/": ("index.html", "text/html; charset=utf-8"), "/index.html": ("index.html", "text/html; charset=utf-8"),
         "/hud.js": ("hud.js", "text/javascript; charset=utf-8"), "/hud.css": ("hud.css", "text/css; charset=utf-8")}
CONTROL_PATHS = ("/api/key",)
KEYS = frozenset(k.value for k in Key)
DECIMAL = re.compile(r"-?[0-9]+")  # a negative length is refused as out of range, below
MAX_BODY = 1024  # {"key": "space"} is 16 bytes
MAX_CONNECTIONS = 32
MAX_STREAMS = 8
SOCKET_TIMEOUT_S = 5.0
STREAM_POLL_S = 0.25  # how often a waiting stream looks whether the server is closing
COMMON_HEADERS = {
    "Cache-Control": "no-store",
    "X-Content-Type-Options": "nosniff",
    "X-Frame-Options": "DENY",  # no clickjacking of the control buttons from another site's frame
    "Referrer-Policy": "no-referrer",  # the page's URL carries the token
}
PAGE_POLICY = ("default-src 'self'; img-src 'self'; connect-src 'self'; frame-ancestors 'none'; "
               "base-uri 'none'; form-action 'none'")


class _HttpServer(ThreadingHTTPServer):
    """Counts its connections (each holds a daemon thread), and when closing cuts them and joins
    their threads (socketserver joins only non-daemon ones)."""

    def __init__(self, address: tuple[str, int], hud: HudServer) -> None:
        self.hud = hud
        self._slots = threading.BoundedSemaphore(MAX_CONNECTIONS)
        self._lock = threading.Lock()
        self._open: dict[socket.socket, threading.Thread] = {}
        self.streams = 0
        self.address_family = socket.AF_INET6 if ":" in address[0] else socket.AF_INET  # "::1" too
        super().__init__(address, _Handler)

    def server_bind(self) -> None:
        # HTTPServer's own looks up the host's FQDN, which can stall on DNS; nothing here needs it.
        socketserver.TCPServer.server_bind(self)
        self.server_name, self.server_port = self.server_address[:2]

    def process_request(self, request: Any, client_address: Any) -> None:
        if not self._slots.acquire(blocking=False):
            self.shutdown_request(request)  # full: drop it rather than queue threads without bound
            return
        super().process_request(request, client_address)

    def process_request_thread(self, request: Any, client_address: Any) -> None:
        with self._lock:
            self._open[request] = threading.current_thread()
        try:
            super().process_request_thread(request, client_address)
        finally:
            with self._lock:
                del self._open[request]
            self._slots.release()

    def cut_connections(self) -> None:
        with self._lock:
            open_now = dict(self._open)
        for request, thread in open_now.items():
            try:
                request.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass  # already gone
            thread.join()

    def open_stream(self) -> bool:
        with self._lock:
            if self.streams >= MAX_STREAMS:
                return False
            self.streams += 1
            return True

    def close_stream(self) -> None:
        with self._lock:
            self.streams -= 1

    def handle_error(self, request: Any, client_address: Any) -> None:
        log.debug("HUD connection from %s failed", client_address, exc_info=True)


class _Handler(BaseHTTPRequestHandler):
    protocol_version = "HTTP/1.1"  # keep-alive: the page's polls and keys reuse one connection
    default_request_version = "HTTP/1.0"  # garbage gets a status line too, not a bare HTTP/0.9 body
    timeout = SOCKET_TIMEOUT_S  # a silent client cannot hold a thread forever
    server_version = "pose2drone-hud"
    sys_version = ""
    server: _HttpServer

    def do_GET(self) -> None:
        self._guarded(self._get)

    def do_POST(self) -> None:
        self._guarded(self._post)

    def __getattr__(self, name: str) -> Any:
        # Every other method (HEAD, OPTIONS, PUT, garbage): 405 rather than http.server's 501.
        if name.startswith("do_"):
            return lambda: self._send_error(405, "method not allowed")
        raise AttributeError(name)

    def log_message(self, format: str, *args: Any) -> None:
        log.debug("HUD %s: " + format, self.address_string(), *args)

    # --- routing --------------------------------------------------------------------------

    def _guarded(self, route: Callable[[str, dict[str, list[str]]], None]) -> None:
        try:
            refusal = self.server.hud.guard.check_host(self.headers)
            if refusal is not None:
                return self._refuse(refusal)
            url = urlsplit(self.path)
            route(url.path, parse_qs(url.query))
        except OSError:
            self.close_connection = True  # the client went away, went silent, or was cut at close
        except Exception:
            log.exception("HUD request %r failed", self.requestline)
            self._send_error(500, "internal error")

    def _get(self, path: str, query: dict[str, list[str]]) -> None:
        hud = self.server.hud
        if path in PAGES:
            body, content_type = hud.pages[path]
            return self._send(200, body, content_type, {"Content-Security-Policy": PAGE_POLICY})
        if path in CONTROL_PATHS:
            return self._send_error(405, "use POST", {"Allow": "POST"})
        if path == "/api/state":
            refusal = hud.guard.check_token(self.headers)
            return self._refuse(refusal) if refusal else self._send(200, hud.feed.state_json(), "application/json")
        if path == "/video.mjpg":
            refusal = hud.guard.check_token(self.headers, (query.get("token") or [None])[0])
            return self._refuse(refusal) if refusal else self._stream()
        self._send_error(404, "not found")

    def _post(self, path: str, _query: dict[str, list[str]]) -> None:
        if path not in CONTROL_PATHS:
            return self._send_error(405 if path in PAGES or path.startswith("/api/") else 404, "not here")
        guard = self.server.hud.guard
        refusal = guard.check_token(self.headers) or guard.check_control(self.headers)
        if refusal is not None:
            return self._refuse(refusal)
        body = self._read_body()
        if body is None:
            return
        try:
            key = json.loads(body).get("key")
        except (ValueError, AttributeError, RecursionError):  # not JSON, not an object, absurdly nested
            return self._send_error(400, "expected {\"key\": ...}")
        if not isinstance(key, str) or key not in KEYS:
            return self._send_error(400, f"unknown key, expected one of {sorted(KEYS)}")
        accepted = bool(self.server.hud.press(key))
        self._send(200 if accepted else 409, json.dumps({"ok": accepted}).encode(), "application/json")

    # --- pieces ---------------------------------------------------------------------------

    def _read_body(self) -> bytes | None:
        """The body, or None once a 4xx has been sent."""
        if self.headers.get("Transfer-Encoding"):
            self._send_error(411, "send a Content-Length, not chunks")
            return None
        field = (self.headers.get("Content-Length") or "").strip(" \t")
        if not DECIMAL.fullmatch(field):  # int() alone would take "+5", "1_0" and other digits than ASCII
            self._send_error(411, "Content-Length required")
            return None
        length = int(field)
        if not 0 <= length <= MAX_BODY:
            self._send_error(413, f"body over {MAX_BODY} bytes")
            return None
        body = self.rfile.read(length)
        if len(body) != length:
            self._send_error(400, "body shorter than its Content-Length")
            return None
        return body

    def _stream(self) -> None:
        server, feed = self.server, self.server.hud.feed
        if not server.open_stream():
            return self._send_error(503, "too many video viewers")
        try:
            self.close_connection = True
            self.send_response(200)
            self.send_header("Content-Type", "multipart/x-mixed-replace; boundary=frame")
            self.send_header("Connection", "close")
            for name, value in COMMON_HEADERS.items():
                self.send_header(name, value)
            self.end_headers()
            seq = 0
            with feed.watching():
                while not server.hud.closing.is_set() and not feed.closed:
                    got = feed.next_jpeg(seq, STREAM_POLL_S)
                    if got is not None:
                        seq, jpeg = got
                        head = b"--frame\r\nContent-Type: image/jpeg\r\nContent-Length: %d\r\n\r\n" % len(jpeg)
                        self.wfile.write(head + jpeg + b"\r\n")
                    elif self._client_left():
                        return
        finally:
            server.close_stream()

    def _client_left(self) -> bool:
        """Between frames: has the viewer hung up? (Else only the next write would tell.)"""
        readable, _, _ = select.select([self.connection], [], [], 0)
        return bool(readable) and not self.connection.recv(1, socket.MSG_PEEK)

    def _refuse(self, refusal: Refusal) -> None:
        log.info("HUD refused %r from %s: %s", self.requestline, self.client_address[0], refusal.reason)
        self._send_error(refusal.status, refusal.reason)

    def _send_error(self, status: int, reason: str, headers: dict[str, str] | None = None) -> None:
        self.close_connection = True  # an unread body must not be taken for the next request
        self._send(status, json.dumps({"ok": False, "error": reason}).encode(), "application/json", headers)

    def _send(self, status: int, body: bytes, content_type: str, headers: dict[str, str] | None = None) -> None:
        self.send_response(status)
        self.send_header("Content-Type", content_type)
        self.send_header("Content-Length", str(len(body)))
        for name, value in {**COMMON_HEADERS, **(headers or {})}.items():
            self.send_header(name, value)
        if self.close_connection:
            self.send_header("Connection", "close")
        self.end_headers()
        self.wfile.write(body)


class HudServer:
    """Binds at once (port 0 picks a free one, `url` says which) and serves from start() on, in
    daemon threads. press(key) gets only keys that passed every check; it should return quickly
    (the app queues the key) and say whether it took the key."""

    def __init__(self, host: str, port: int, feed: HudFeed, press: Callable[[str], bool], token: str | None) -> None:
        if token is None and not is_loopback(host):
            raise ValueError(f"the HUD on {host!r} (beyond loopback) needs a token")
        if token is not None and len(token) < 16:
            raise ValueError("the HUD token is too short to be a secret (16 characters at least)")
        self.host, self.feed, self.press, self.token = host, feed, press, token
        self.pages = {path: ((STATIC / name).read_bytes(), content_type)
                      for path, (name, content_type) in PAGES.items()}
        self.closing = threading.Event()
        self._httpd: _HttpServer | None = _HttpServer((host, port), self)
        self.port = int(self._httpd.server_address[1])
        self.guard = Guard(self.port, is_loopback(host), token)
        self._thread = threading.Thread(target=self._httpd.serve_forever, kwargs={"poll_interval": 0.2},
                                        name="hud-server", daemon=True)

    def start(self) -> None:
        self._thread.start()

    @property
    def url(self) -> str:
        """Where a browser on this machine finds the page (a wildcard bind is reached via loopback)."""
        host = "127.0.0.1" if self.host in ("", "0.0.0.0", "::") else self.host
        host = f"[{host}]" if ":" in host else host
        return f"http://{host}:{self.port}/" + ("" if self.token is None else f"?token={quote(self.token)}")

    def close(self) -> None:
        if self._httpd is None:
            return
        self.closing.set()
        if self._thread.is_alive():
            self._httpd.shutdown()
            self._thread.join()
        self._httpd.cut_connections()
        self._httpd.server_close()
        self._httpd = None
