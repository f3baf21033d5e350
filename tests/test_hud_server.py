"""The HUD's feed and server: frames become JPEGs only for viewers, newest wins, state comes back."""

from __future__ import annotations

import http.client
import json
import time
import warnings

import cv2
import numpy as np
import pytest

from app_support import wait_until
from hud_stand_in import Hud, numbered_frame, serving
from pose2drone.config import AppConfig
from pose2drone.hud import feed as feed_module
from pose2drone.hud.feed import HudFeed
from pose2drone.hud.feed import USER_COLOUR, draw_overlays
from pose2drone.runtime.records import FrameRecord
from pose2drone.types import Box, IdentityState, Joint, Observation, Skeleton, User

H, W = 240, 320


def standing_skeleton(track_id: int, dx: float = 0.0, scale: float = 1.0) -> Skeleton:
    xy = np.full((18, 2), np.nan)
    conf = np.zeros(18)
    joints = {Joint.NOSE: (160, 40), Joint.NECK: (160, 70), Joint.R_SHOULDER: (130, 70), Joint.L_SHOULDER: (190, 70),
              Joint.R_ELBOW: (110, 110), Joint.L_ELBOW: (210, 110), Joint.R_WRIST: (100, 150),
              Joint.L_WRIST: (220, 150), Joint.R_HIP: (140, 160), Joint.L_HIP: (180, 160)}
    for joint, (x, y) in joints.items():
        xy[joint] = (x * scale + dx, y * scale)
        conf[joint] = 0.9
    return Skeleton(xy, conf, track_id)


def record_with_user(skeleton: Skeleton, others: tuple[Skeleton, ...] = (), head_box: Box | None = None) -> FrameRecord:
    user = User(skeleton, head_box or Box(145, 25, 175, 55), "alice", IdentityState.MATCHED, 0.9)
    return FrameRecord(index=1, t=0.0, done_t=0.01, width=W, height=H, skeletons=(skeleton, *others), user=user,
                       view="Front", arms=("up", "down"), forming=None, gesture=None, distance=None,
                       observation=Observation(0.0))


def read_part(response: http.client.HTTPResponse) -> bytes:
    """One JPEG of a multipart/x-mixed-replace stream."""
    assert response.readline() == b"--frame\r\n"
    headers = {}
    while (line := response.readline()) != b"\r\n":
        name, value = line.decode().split(":", 1)
        headers[name.strip().lower()] = value.strip()
    assert headers["content-type"] == "image/jpeg"
    jpeg = response.read(int(headers["content-length"]))
    assert response.readline() == b"\r\n"
    return jpeg


def brightness(jpeg: bytes) -> float:
    image = cv2.imdecode(np.frombuffer(jpeg, np.uint8), cv2.IMREAD_COLOR)
    assert image is not None and image.shape == (H, W, 3)
    return float(image[:, 200:].mean())  # right of the number


def open_stream(hud: Hud, path: str = "/video.mjpg") -> tuple[http.client.HTTPConnection, http.client.HTTPResponse]:
    connection = http.client.HTTPConnection("127.0.0.1", hud.server.port, timeout=5)
    connection.request("GET", path)
    response = connection.getresponse()
    assert response.status == 200
    assert response.getheader("Content-Type").startswith("multipart/x-mixed-replace")
    return connection, response


def test_the_stream_shows_each_new_frame():
    with serving() as hud:
        connection, response = open_stream(hud)
        assert wait_until(lambda: hud.feed.viewers == 1, 10.0)
        seen = []
        for n in (1, 2, 3):
            hud.feed.offer(numbered_frame(n), None)
            seen.append(brightness(read_part(response)))
        response.close()
        connection.close()
        assert seen == pytest.approx([numbered_frame(n)[:, 200:].mean() for n in (1, 2, 3)], abs=3)
        assert wait_until(lambda: hud.feed.viewers == 0, 10.0)


def test_a_slow_viewer_gets_the_newest_frame_never_a_backlog():
    feed = HudFeed(AppConfig())
    try:
        with feed.watching():
            for n in range(100):
                feed.offer(numbered_frame(n), None)
            time.sleep(0.2)
            got = feed.next_jpeg(0, timeout=1.0)
            assert got is not None
            seq, jpeg = got
            assert seq < 100  # most frames were skipped, not queued
            assert brightness(jpeg) == pytest.approx(numbered_frame(99)[:, 200:].mean(), abs=3)
            assert feed.next_jpeg(seq, timeout=0.2) is None  # nothing left over
    finally:
        feed.close()


def test_nothing_is_drawn_or_encoded_without_a_viewer(monkeypatch):
    drawn = []
    monkeypatch.setattr(feed_module, "draw_overlays", lambda image, record: drawn.append(record))
    feed = HudFeed(AppConfig())
    try:
        record = record_with_user(standing_skeleton(1))
        for n in range(10):
            feed.offer(numbered_frame(n), record)
        assert feed.next_jpeg(0, timeout=0.2) is None
        assert drawn == [] and feed.viewers == 0
        with feed.watching():
            assert feed.next_jpeg(0, timeout=1.0) is not None  # the newest frame, once somebody looks
        assert drawn == [record]
    finally:
        feed.close()


def test_overlays_highlight_the_user_and_leave_the_offered_image_alone():
    user, other = standing_skeleton(1), standing_skeleton(2, dx=400)
    image = np.zeros((H, W, 3), np.uint8)
    canvas = image.copy()
    draw_overlays(canvas, record_with_user(user, (other,)))
    amber = np.all(canvas == USER_COLOUR, axis=2)
    assert amber[40:160, 90:230].sum() > 100  # the halo round the user's limbs and the head box
    assert image.max() == 0
    feed = HudFeed(AppConfig())
    try:
        with feed.watching():
            feed.offer(image, record_with_user(user))
            assert feed.next_jpeg(0, timeout=1.0) is not None
        assert image.max() == 0  # drawn on a copy
    finally:
        feed.close()


def test_wild_coordinates_are_left_out_of_the_drawing():
    canvas = np.zeros((H, W, 3), np.uint8)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no overflowing casts
        draw_overlays(canvas, record_with_user(standing_skeleton(1, scale=1e300), head_box=Box(-1e300, 0, 1e300, 1)))
    assert canvas.max() == 0


def test_a_record_that_cannot_be_drawn_still_shows_the_frame(monkeypatch):
    def broken(image, record):
        raise ValueError("cannot draw this")

    monkeypatch.setattr(feed_module, "draw_overlays", broken)
    feed = HudFeed(AppConfig())
    try:
        with feed.watching():
            feed.offer(numbered_frame(5), record_with_user(standing_skeleton(1)))
            got = feed.next_jpeg(0, timeout=1.0)
            assert got is not None and brightness(got[1]) == pytest.approx(numbered_frame(5)[:, 200:].mean(), abs=3)
            feed.offer(np.zeros((4, 4), np.float32), None)  # not an image: skipped
            assert wait_until(lambda: feed.frame_warnings == 2, 10.0)  # the overlay and the non-image, each counted
            feed.offer(numbered_frame(6), None)
            assert feed.next_jpeg(got[0], timeout=1.0) is not None
    finally:
        feed.close()


def test_the_state_endpoint_returns_the_newest_state():
    with serving() as hud:
        assert hud.request("GET", "/api/state") == (200, b"null")
        hud.feed.set_state({"t": 1.0, "mode": "manual", "fault": None})
        hud.feed.set_state({"t": 2.0, "mode": "follow", "sent": {"forward": float("nan")}, "fault": None})
        status, body = hud.request("GET", "/api/state")
        assert status == 200
        assert json.loads(body) == {"t": 2.0, "mode": "follow", "sent": {"forward": None}, "fault": None}
        hud.feed.set_state({"t": 3.0, "bad": object()})  # not JSON-able: the previous state stays
        assert json.loads(hud.request("GET", "/api/state")[1])["t"] == 2.0


def test_the_page_and_its_files_are_served():
    with serving() as hud:
        status, page = hud.request("GET", "/")
        assert status == 200 and b'src="/hud.js"' in page and b'id="video"' in page
        assert hud.request("GET", "/hud.js")[0] == 200
        assert hud.request("GET", "/hud.css")[0] == 200
        assert hud.request("GET", "/../pyproject.toml")[0] == 404


def test_close_ends_open_streams_quickly():
    with serving() as hud:
        connection, response = open_stream(hud)
        assert wait_until(lambda: hud.feed.viewers == 1, 10.0)
        started = time.monotonic()
        hud.server.close()
        assert time.monotonic() - started < 2.0
        assert hud.feed.viewers == 0
        connection.close()
