"""The real app behind its HUD: refused requests never reach the vehicle, the P key saves a photo."""

from __future__ import annotations

import http.client
import json
import threading
import time
from urllib.parse import parse_qs, urlsplit

import cv2
import pytest

from app_support import SpyBackend, photo_folder
from pose2drone.flight.flight import Flight, FlightOptions
from pose2drone.config import load_config
from pose2drone.sim.wall_clock import WallClockSim

HANG_GUARD_S = 60.0


@pytest.fixture
def flight_on_all_addresses(tmp_path):
    """The app with its HUD bound off loopback (so with a token), flying the sim drone."""
    config = load_config()
    spy = SpyBackend(WallClockSim(config))
    options = FlightOptions(backend="sim", source=str(photo_folder(tmp_path / "photos", "follow")),
                            out_dir=tmp_path / "flight", loops=0, repeat=15, fps=15, hud_host="0.0.0.0", hud_port=0,
                            duration_s=60)
    flight = Flight(config, options, backend=spy)  # type: ignore[arg-type]
    runner = threading.Thread(target=flight.run, daemon=True)
    runner.start()
    wait_until(lambda: flight.hud_url is not None, "the HUD never served")
    yield flight, spy
    flight.interrupt()
    runner.join(15)


def wait_until(condition, what: str) -> None:  # type: ignore[no-untyped-def]
    """Polls until condition() holds; HANG_GUARD_S only stops a hang, it paces nothing."""
    deadline = time.monotonic() + HANG_GUARD_S
    while not condition():
        assert time.monotonic() < deadline, what
        time.sleep(0.05)


def post_key(url: str, key: str, headers: dict[str, str]) -> int:
    parts = urlsplit(url)
    connection = http.client.HTTPConnection(parts.hostname, parts.port, timeout=5)
    connection.request("POST", "/api/key", json.dumps({"key": key}).encode(),
                       {"Content-Type": "application/json", **headers})
    return connection.getresponse().status


def test_refused_control_requests_never_reach_the_vehicle(flight_on_all_addresses):
    flight, spy = flight_on_all_addresses
    url = flight.hud_url
    token = parse_qs(urlsplit(url).query)["token"][0]
    origin = f"http://{urlsplit(url).netloc}"
    assert post_key(url, "t", {"Origin": origin}) == 403  # no token
    assert post_key(url, "space", {"Origin": origin, "X-Pose2drone-Token": "x" * len(token)}) == 403
    assert post_key(url, "t", {"Origin": "http://evil.example", "X-Pose2drone-Token": token}) == 403
    assert post_key(url, "space", {"Sec-Fetch-Site": "cross-site", "X-Pose2drone-Token": token}) == 403
    time.sleep(0.3)  # several control ticks
    assert not spy.named("takeoff") and not spy.named("emergency")
    assert not flight.backend.telemetry().in_air
    # A T before the first frame is perceived is refused (the supervisor's rule; the first frame of
    # a cold start on a loaded machine takes seconds), so the allowed one waits for it.
    wait_until(lambda: flight.worker.frames > 0, "no frame perceived")
    assert post_key(url, "t", {"Origin": origin, "X-Pose2drone-Token": token}) == 200  # the same, allowed
    wait_until(lambda: spy.named("takeoff"), "the allowed T never reached the vehicle")


def test_the_p_key_saves_the_full_resolution_frame(flight_on_all_addresses):
    flight, _ = flight_on_all_addresses
    token = parse_qs(urlsplit(flight.hud_url).query)["token"][0]
    assert post_key(flight.hud_url, "p", {"X-Pose2drone-Token": token}) == 200
    wait_until(lambda: list(flight.out_dir.glob("photo-*.jpg")), "no photo saved")  # it waits for a frame
    (photo,) = flight.out_dir.glob("photo-*.jpg")
    assert cv2.imread(str(photo)).shape == (480, 640, 3)  # the camera's frame, not the HUD's copy
    assert json.loads(flight.feed.state_json())["photo"]["path"] == str(photo)  # the page flashes on it
