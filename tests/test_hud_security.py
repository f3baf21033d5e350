"""The HUD is a control surface: nothing refused reaches press(), and no request breaks the server."""

from __future__ import annotations

import socket
import time

import pytest

from hud_stand_in import TOKEN, Hud, serving
from pose2drone.config import AppConfig
from pose2drone.hud import server as server_module
from pose2drone.hud.feed import HudFeed
from pose2drone.hud.server import HudServer

AUTH = {"X-Pose2drone-Token": TOKEN}


def raw(hud: Hud, data: bytes, timeout: float = 5.0) -> bytes:
    """Sends bytes as they are; returns what came back until the server closed."""
    with socket.create_connection(("127.0.0.1", hud.server.port), timeout=timeout) as sock:
        sock.sendall(data)
        chunks = []
        while chunk := sock.recv(65536):
            chunks.append(chunk)
        return b"".join(chunks)


def status_of(response: bytes) -> int:
    return int(response.split(b" ", 2)[1])


def still_serving(hud: Hud) -> bool:
    return hud.request("GET", "/api/state", headers=AUTH if hud.server.token else None)[0] == 200


@pytest.fixture
def remote():
    """Bound beyond loopback (every address), reached through 127.0.0.1."""
    with serving("0.0.0.0", TOKEN) as hud:
        yield hud


@pytest.fixture
def local():
    with serving() as hud:
        yield hud


def test_beyond_loopback_a_token_is_required_to_start():
    feed = HudFeed(AppConfig())
    try:
        with pytest.raises(ValueError, match="token"):
            HudServer("0.0.0.0", 0, feed, lambda key: True, None)
        with pytest.raises(ValueError, match="short"):
            HudServer("0.0.0.0", 0, feed, lambda key: True, "1234")
    finally:
        feed.close()


def test_beyond_loopback_control_needs_the_token(remote):
    assert remote.post_key("t")[0] == 403
    assert remote.post_key("t", {"X-Pose2drone-Token": "wrong-" + TOKEN})[0] == 403
    assert remote.post_key("t", {"X-Pose2drone-Token": TOKEN[:-1]})[0] == 403
    status, _ = remote.request("POST", f"/api/key?token={TOKEN}", b'{"key": "t"}', {"Content-Type": "application/json"})
    assert status == 403  # the query is for the <img> stream only
    assert remote.presses.keys == []
    assert remote.post_key("t", AUTH) == (200, b'{"ok": true}')
    assert remote.presses.keys == ["t"]


def test_beyond_loopback_video_and_state_need_the_token(remote):
    remote.feed.set_state({"t": 1.0})
    assert remote.request("GET", "/api/state")[0] == 403
    assert remote.request("GET", "/api/state", headers={"X-Pose2drone-Token": "nope"})[0] == 403
    assert remote.request("GET", "/api/state", headers=AUTH) == (200, b'{"t":1.0}')
    assert remote.request("GET", "/video.mjpg")[0] == 403
    assert remote.request("GET", "/video.mjpg?token=nope")[0] == 403
    with socket.create_connection(("127.0.0.1", remote.server.port), timeout=5) as sock:
        sock.sendall(f"GET /video.mjpg?token={TOKEN} HTTP/1.1\r\nHost: x\r\n\r\n".encode())
        assert sock.recv(12) == b"HTTP/1.1 200"


def test_cross_origin_control_is_refused(local):
    port = local.server.port
    own = {"Origin": f"http://127.0.0.1:{port}"}
    assert local.post_key("t", {"Origin": "http://evil.example"})[0] == 403
    assert local.post_key("t", {"Origin": f"http://localhost:{port + 1}"})[0] == 403
    assert local.post_key("t", {"Origin": "null"})[0] == 403
    assert local.post_key("t", {"Sec-Fetch-Site": "cross-site"})[0] == 403
    assert local.post_key("t", {"Sec-Fetch-Site": "same-site"})[0] == 403
    assert local.presses.keys == []
    assert local.post_key("t", {**own, "Sec-Fetch-Site": "same-origin"})[0] == 200
    assert local.presses.keys == ["t"]


@pytest.mark.parametrize("content_type", [None, "application/x-www-form-urlencoded", "text/plain",
                                          "multipart/form-data; boundary=x", "application/jsonx"])
def test_what_a_plain_form_can_send_is_refused(local, content_type):
    headers = {} if content_type is None else {"Content-Type": content_type}
    status, _ = local.request("POST", "/api/key", b'{"key": "space"}', headers)
    assert status == 415
    assert local.presses.keys == []


def test_control_is_post_only(local):
    for method in ("GET", "HEAD", "PUT", "OPTIONS", "DELETE"):
        assert local.request(method, "/api/key")[0] == 405
    assert local.presses.keys == []


@pytest.mark.parametrize("host", ["evil.example", "evil.example:{port}", "127.0.0.1:1", "127.0.0.1", "",
                                  "localhost.evil.example:{port}"])
def test_a_foreign_host_on_loopback_is_refused(local, host):
    host = host.format(port=local.server.port)
    for method, path in (("POST", "/api/key"), ("GET", "/api/state"), ("GET", "/video.mjpg"), ("GET", "/")):
        body = b'{"key": "t"}' if method == "POST" else b""
        request = (f"{method} {path} HTTP/1.1\r\nHost: {host}\r\nContent-Type: application/json\r\n"
                   f"Content-Length: {len(body)}\r\n\r\n").encode() + body
        assert status_of(raw(local, request)) == 403
    assert status_of(raw(local, b"GET / HTTP/1.0\r\n\r\n")) == 403  # no Host at all
    assert local.presses.keys == []


@pytest.mark.parametrize("host", ["127.0.0.1:{port}", "localhost:{port}", "LOCALHOST:{port}", "[::1]:{port}"])
def test_loopback_names_are_this_server(local, host):
    assert local.post_key("d", {"Host": host.format(port=local.server.port)})[0] == 200
    assert local.presses.keys == ["d"]


@pytest.mark.parametrize("body, expected", [
    (b'{"key": "x"}', 400), (b'{"key": "T"}', 400), (b'{"key": 1}', 400), (b'{"nokey": "t"}', 400),
    (b'["t"]', 400), (b'"t"', 400), (b"not json", 400), (b"\xff\xfe", 400), (b"[" * 1000, 400),
    (b'{"key": "t"' + b" " * 2000 + b"}", 413),
])
def test_bad_bodies_are_refused(local, body, expected):
    assert local.request("POST", "/api/key", body, {"Content-Type": "application/json"})[0] == expected
    assert local.presses.keys == []
    assert still_serving(local)


def test_bad_lengths_are_refused(local):
    head = f"POST /api/key HTTP/1.1\r\nHost: 127.0.0.1:{local.server.port}\r\nContent-Type: application/json\r\n"
    for extra, expected in (("", 411), ("Content-Length: ten\r\n", 411), ("Content-Length: -5\r\n", 413),
                            ("Content-Length: 99999999999\r\n", 413), ("Transfer-Encoding: chunked\r\n", 411)):
        response = raw(local, (head + extra + "\r\n").encode() + b'{"key": "t"}')
        assert status_of(response) == expected, extra
    assert local.presses.keys == []


@pytest.mark.parametrize("garbage", [
    b"\x00\xff\x10garbage\r\n\r\n", b"GET\r\n\r\n", b"GET / HTTP/x\r\n\r\n", b"FOO /api/key HTTP/1.1\r\n\r\n",
    b"GET /\r\n\r\n", b"POST /api/key\r\n\r\n",
    b"GET /" + b"a" * 70000 + b" HTTP/1.1\r\n\r\n",
    b"GET / HTTP/1.1\r\n" + b"X-A: b\r\n" * 200 + b"\r\n",
    b"GET / HTTP/1.1\r\nX-Long: " + b"a" * 70000 + b"\r\n\r\n",
])
def test_garbage_gets_a_4xx_and_the_server_keeps_serving(local, garbage):
    response = raw(local, garbage)
    assert 400 <= status_of(response) < 500
    assert still_serving(local)
    assert local.presses.keys == []


def test_silent_clients_are_cut_and_connections_are_bounded(monkeypatch):
    monkeypatch.setattr(server_module, "MAX_CONNECTIONS", 3)
    monkeypatch.setattr(server_module._Handler, "timeout", 0.5)
    with serving() as hud:
        silent = [socket.create_connection(("127.0.0.1", hud.server.port)) for _ in range(3)]
        time.sleep(0.2)
        with socket.create_connection(("127.0.0.1", hud.server.port), timeout=2) as extra:
            extra.sendall(b"GET /api/state HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n")
            try:
                assert extra.recv(100) == b""  # full: dropped at once, nothing queued
            except ConnectionResetError:
                pass  # dropped with a reset (the request was unread): as good
        for sock in silent:
            sock.settimeout(2)
            assert sock.recv(100) == b""  # timed out by the server
            sock.close()
        assert still_serving(hud)
