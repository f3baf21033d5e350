"""`pose2drone fly` end to end on real photos: the user tracked, Up recognised, the vehicle climbs
the maneuver's 40 cm — on the simulated drone and on the fake Tello over UDP."""

from __future__ import annotations

import threading
import time

import pytest

from app_support import photo_folder
from fakes.harnesses import TelloHarness
from pose2drone.flightlog.reader import read_log
from pose2drone.cli import main

# Each photo is held for a second at 15 FPS: people holding a pose in front of the camera.
PHOTO_FRAMES = 15  # frames each photo is shown for
PLAYBACK = ["--fps", "15", "--repeat", str(PHOTO_FRAMES)]


@pytest.fixture
def flying_user(registered_user, monkeypatch):
    name, path = registered_user
    monkeypatch.setenv("POSE2DRONE_USERS", str(path))
    return name


def fly(args: list[str]) -> int:
    return main(["fly", "--mode", "gesture", "--takeoff", "--no-hud", *PLAYBACK, *args])


def climb_after_up(ticks: list[dict]) -> tuple[float, float]:
    """(height when Up started, highest after it)."""
    start = next(k for k, tick in enumerate(ticks) if tick["started"] == "Up")
    heights = [tick["telemetry"]["height_m"] for tick in ticks[start:] if tick["telemetry"]["height_m"] is not None]
    return ticks[start]["telemetry"]["height_m"], max(heights)


def test_fly_the_simulator_on_photos_of_the_up_gesture(tmp_path, flying_user):
    folder = photo_folder(tmp_path / "photos", "follow", "video")  # three without a gesture, then Up
    out = tmp_path / "flight"
    assert fly(["--backend", "sim", "--source", str(folder), "--user", flying_user, "--out", str(out)]) == 0
    flight = read_log(out / "flight.mcap")
    assert flight.complete
    # Until the vehicle is in the air the camera shows an empty scene; the recording plays from then on.
    airborne_t = next(t["t"] for t in flight.ticks if t["telemetry"]["in_air"])
    users = [f["user"] for f in flight.frames if f["t"] >= airborne_t]
    assert len(users) >= 6 * PHOTO_FRAMES  # all six photos were perceived, each for its frames
    tracked = [u for u in users if u is not None and u["name"] == flying_user and u["state"] in ("matched", "tracked")]
    assert len(tracked) >= 0.9 * len(users)
    assert "Up" in [f["gesture"] for f in flight.frames]
    assert [t["started"] for t in flight.ticks if t["started"]] == ["Up"]  # once, though held for three photos
    before, highest = climb_after_up(flight.ticks)
    assert highest - before == pytest.approx(0.40, abs=0.05)
    assert [e["text"] for e in flight.events if e["kind"] == "stop"][-1] == "the recording ended"


def test_fly_the_fake_tello_on_the_same_photos(tmp_path, flying_user):
    folder = photo_folder(tmp_path / "photos", "follow", "video")
    with TelloHarness() as harness:
        # The Tello's own timeouts: the harness's short ones are for bridge tests, not a whole flight on a busy machine.
        settings = {**harness.test_config(harness.fake.port, harness.config.state_port),
                    "motion_timeout_s": 3.0, "link_timeout_s": 1.0}
        (tmp_path / "tello.toml").write_text("[tello]\n" + "".join(
            f"{k} = {v!r}\n".replace("'", '"') for k, v in settings.items()))
        heights: list[float] = []
        done = threading.Event()

        def watch() -> None:  # the fake's own integrated height, while the app flies it
            while not done.is_set():
                heights.append(harness.fake.pose.height_m)
                time.sleep(0.02)

        watcher = threading.Thread(target=watch)
        watcher.start()
        try:
            code = main(["--config", str(tmp_path / "tello.toml"), "fly", "--backend", "tello", "--source", str(folder),
                         "--user", flying_user, "--out", str(tmp_path / "flight"), "--mode", "gesture", "--takeoff",
                         "--no-hud", *PLAYBACK])
        finally:
            done.set()
            watcher.join()
        assert code == 0
        rc = [data for _, data in harness.fake.received if data.startswith(b"rc ")]
        flight = read_log(tmp_path / "flight" / "flight.mcap")
        flying_s = flight.ticks[-1]["t"] - flight.ticks[0]["t"]
        assert len(rc) >= 10 * flying_s  # the stream runs at 20 Hz
        assert any(int(data.split()[3]) > 0 for data in rc)  # the climb went out as a throttle stick
        assert max(heights) - harness.fake.TAKEOFF_HEIGHT_M == pytest.approx(0.40, abs=0.08)
        assert not harness.fake.flying  # landed at the end of the recording
