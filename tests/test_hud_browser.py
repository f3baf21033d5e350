"""The HUD page in a real browser (Debian's headless Chromium, driven by Playwright): the video
plays, the paper's keys reach press() from their own handler (the page's timers stopped), and against the real app T takes the
simulated drone off and Space stops its motors; a teaching session shows its own panel."""

from __future__ import annotations

import os
import re
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from playwright.sync_api import Error as PlaywrightError, expect

from app_support import wait_until
from hud_stand_in import numbered_frame, serving

CHROMIUM = Path("/usr/bin/chromium")
PHOTOS = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "gestures" / "video"

pytestmark = pytest.mark.skipif(not CHROMIUM.exists(), reason=f"no browser: {CHROMIUM} is not installed")


@pytest.fixture(scope="module")
def browser() -> Iterator:
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=str(CHROMIUM), headless=True,
                                             args=["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"])
        yield browser
        browser.close()


@pytest.fixture
def page(browser) -> Iterator:
    page = browser.new_page(viewport={"width": 1280, "height": 800})
    yield page
    page.close()


def screenshot_path(tmp_path: Path) -> Path:
    return Path(os.environ.get("POSE2DRONE_SCREENSHOT") or tmp_path / "hud.png")


def stop_page_timers(page) -> None:
    """From here on no timer of the page fires (no poll, no retry): a key that still reaches the
    app was sent by its keydown handler, at once, not batched for later. Needs clock.install()
    before the page loads."""
    while True:  # Python's pause_at takes seconds; a mark the page's running clock already passed is refused
        try:
            page.clock.pause_at(page.evaluate("Date.now()") / 1000 + 0.05)
            return
        except PlaywrightError as exc:  # a busy machine took longer than the margin: read the time again
            if "to the past" not in str(exc):
                raise


def two_seconds_pass_on_the_page(page) -> None:
    """The page's clock jumps 2 s with its timers stopped: the next poll judges liveness at that
    time, however long the busy machine takes to run it. Needs clock.install() before the page loads."""
    stop_page_timers(page)
    page.clock.fast_forward(2000)


def video_changes(page) -> bool:
    """The <img> shows frames, and they change. (Polled from here: the page's CSP forbids the
    eval that page.wait_for_function would need.)"""
    assert wait_until(lambda: page.evaluate("document.getElementById('video').naturalWidth") > 0, 10.0)
    first = page.locator("#video").screenshot()
    page.wait_for_timeout(400)
    return page.locator("#video").screenshot() != first


def test_the_page_plays_the_video_and_sends_keys_at_once(page, tmp_path):
    with serving() as hud:
        stop = threading.Event()

        def camera() -> None:  # the app's side: a new frame every 1/30 s
            n = 0
            while not stop.is_set():
                hud.feed.offer(numbered_frame(n, 640, 480), None)
                n += 1
                time.sleep(1 / 30)

        feeder = threading.Thread(target=camera, daemon=True)
        feeder.start()
        try:
            hud.feed.set_state({"t": 1.0, "mode": "manual", "action": "hover", "fault": None,
                                "telemetry": {"battery_pct": 87, "height_m": 0.0, "in_air": False, "armed": False,
                                              "link_alive": True, "vehicle": "sim"}})
            page.clock.install()
            page.goto(hud.server.url, wait_until="domcontentloaded")
            assert video_changes(page)
            expect(page.locator("#battery")).to_have_text("87 %")
            stop_page_timers(page)
            for browser_key, key in (("t", "t"), ("Space", "space"), ("ArrowUp", "up"), ("Escape", "esc")):
                hud.presses.pressed.clear()
                page.keyboard.press(browser_key)
                assert hud.presses.pressed.wait(10.0), browser_key  # a hang guard, not a latency bound
                assert hud.presses.keys[-1] == key
            page.click("#emergency")
            assert wait_until(lambda: hud.presses.keys[-1:] == ["space"] and len(hud.presses.keys) == 5, 10.0)
            page.screenshot(path=str(tmp_path / "hud_stand_in.png"))
        finally:
            stop.set()
            feeder.join()


def test_the_page_shows_a_fault_and_flashes_for_a_photo(page):
    with serving() as hud:
        hud.feed.set_state({"t": 1.0, "photo": {"path": "a.jpg", "t": 0.5}, "fault": None})
        page.goto(hud.server.url, wait_until="domcontentloaded")
        expect(page.locator("#backend")).to_have_text("—")
        expect(page.locator("#fault")).to_be_hidden()
        expect(page.locator("#flash")).not_to_have_class(re.compile(r"\bon\b"))  # an old photo: no flash
        hud.feed.set_state({"t": 2.0, "photo": {"path": "b.jpg", "t": 2.0}, "fault": "camera lost"})
        expect(page.locator("#flash")).to_have_class(re.compile(r"\bon\b"))
        expect(page.locator("#fault")).to_have_text("FAULT: camera lost")


def test_the_real_app_takes_off_on_t_and_stops_on_space(page, tmp_path):
    from pose2drone.flight.flight import Flight, FlightOptions
    from pose2drone.config import load_config
    from pose2drone.sim.wall_clock import WallClockSim

    config = load_config()
    flight = Flight(config, FlightOptions(backend="sim", source=str(PHOTOS), out_dir=tmp_path / "flight",
                                          loops=0, hud_port=0, duration_s=60), backend=WallClockSim(config))
    emergency_called = threading.Event()
    stop_motors = flight.backend.emergency

    def seen_emergency() -> None:
        emergency_called.set()
        stop_motors()

    flight.backend.emergency = seen_emergency  # type: ignore[method-assign]
    result = {}
    runner = threading.Thread(target=lambda: result.update(done=flight.run()), daemon=True)
    runner.start()
    try:
        assert wait_until(lambda: flight.hud_url is not None, 30.0), "the app's HUD never served"
        page.clock.install()
        page.goto(flight.hud_url, wait_until="domcontentloaded")
        assert video_changes(page)
        page.keyboard.press("t")
        assert wait_until(lambda: flight.backend.telemetry().in_air, 5.0), "T did not take the drone off"
        expect(page.locator("#flight")).to_have_text("in air")
        page.screenshot(path=str(screenshot_path(tmp_path)))  # the README's picture: flying, the user tracked
        stop_page_timers(page)
        page.keyboard.press("Space")
        assert emergency_called.wait(10.0), "Space did not stop the motors"  # a hang guard
        page.clock.resume()  # the page polls its state again
        assert wait_until(lambda: not flight.backend.telemetry().in_air, 10.0)
        expect(page.locator("#action")).to_have_text("emergency")
        page.keyboard.press("Escape")
        runner.join(15.0)
        assert not runner.is_alive(), "Esc did not end the app"
        assert result["done"].code == 0, result["done"].reason
    finally:
        if runner.is_alive():
            flight.interrupt()
            runner.join(15.0)


LIVE = {"t": 1.0, "mode": "gesture", "action": "fly", "reason": "", "fault": None,
        "telemetry": {"battery_pct": 80, "height_m": 1.2, "in_air": True, "armed": True, "link_alive": True,
                      "vehicle": "sim"},
        "last_gesture": {"name": "Up", "t": 0.5, "age_s": 0.5}}


def test_a_stalled_app_greys_the_page_and_no_pill_claims_link_or_flight(page):
    with serving() as hud:
        hud.feed.set_state(LIVE)
        page.clock.install()
        page.goto(hud.server.url, wait_until="domcontentloaded")
        expect(page.locator("#link")).to_have_text("link ok")
        expect(page.locator("#flight")).to_have_text("in air")
        expect(page.locator("#last-gesture")).to_have_text("Up (0.5 s ago)")
        two_seconds_pass_on_the_page(page)  # from here on the state never changes: the app hangs
        expect(page.locator("#stale")).to_be_visible()
        expect(page.locator("#stale")).to_contain_text("Disconnected since")
        expect(page.locator("body")).to_have_class(re.compile(r"\bdisconnected\b"))
        expect(page.locator("#link")).to_have_text("link ?")
        expect(page.locator("#flight")).to_have_text("in air ?")
        hud.feed.set_state({**LIVE, "t": 2.0})  # it answers again: live again
        page.clock.resume()
        expect(page.locator("#stale")).to_be_hidden()
        expect(page.locator("#link")).to_have_text("link ok")


def test_warnings_show_once_with_count_and_times_and_a_refused_key_says_why(page):
    with serving() as hud:
        hud.server.press = lambda key: False  # the app refuses every key
        warning = {"text": "supervisor: takeoff refused (emergency stop: land, then T)", "count": 3,
                   "first": 1_700_000_000.0, "last": 1_700_000_042.0}
        hud.feed.set_state({**LIVE, "reason": "emergency stop: land, then T", "warnings": [warning]})
        page.goto(hud.server.url, wait_until="domcontentloaded")
        expect(page.locator("#warnings li")).to_have_count(1)
        expect(page.locator("#warnings li")).to_contain_text("×3")
        page.keyboard.press("t")
        expect(page.locator("#refusal")).to_have_text("T refused: emergency stop: land, then T")


def test_the_real_app_stopped_shows_disconnected_within_two_seconds(page, tmp_path):
    from pose2drone.flight.flight import Flight, FlightOptions
    from pose2drone.config import load_config
    from pose2drone.sim.wall_clock import WallClockSim

    config = load_config()
    flight = Flight(config, FlightOptions(backend="sim", source=str(PHOTOS), out_dir=tmp_path / "flight",
                                          loops=0, takeoff=True, hud_port=0, duration_s=60), backend=WallClockSim(config))
    runner = threading.Thread(target=flight.run, daemon=True)
    runner.start()
    try:
        assert wait_until(lambda: flight.hud_url is not None, 30.0), "the app's HUD never served"
        page.clock.install()
        page.goto(flight.hud_url, wait_until="domcontentloaded")
        expect(page.locator("#flight")).to_have_text("in air", timeout=20_000)
        expect(page.locator("#link")).to_have_text("link ok")
        flight.interrupt()  # Ctrl-C: it hovers, lands, and the app exits
        runner.join(30.0)
        assert not runner.is_alive(), "the app did not stop"
        two_seconds_pass_on_the_page(page)
        expect(page.locator("#stale")).to_be_visible()
        expect(page.locator("#link")).to_have_text("link ?")
        expect(page.locator("#flight")).to_have_text("in air ?")
        page.screenshot(path=os.environ.get("POSE2DRONE_SCREENSHOT_DISCONNECTED") or str(tmp_path / "stopped.png"))
    finally:
        if runner.is_alive():
            flight.interrupt()
            runner.join(15.0)


def test_a_teaching_session_shows_its_prompt_in_place_of_the_flight_panels(page, tmp_path):
    from pose2drone.hud.teach import TeachHud, TeachProgress
    from pose2drone.config import AppConfig
    from pose2drone.types import Frame, View

    hud = TeachHud(AppConfig(), "127.0.0.1", 0)
    hud.start()
    stop = threading.Event()

    def camera() -> None:  # the session's side: a new frame every 1/30 s (a stream shows a frame once the next comes)
        n = 0
        while not stop.wait(1 / 30):
            hud.show(Frame(numbered_frame(n, 640, 480), n / 30, n), [], None, View.AMBIGUOUS)
            n += 1

    feeder = threading.Thread(target=camera, daemon=True)
    feeder.start()
    try:
        holding = TeachProgress("Wave", "ada", "webcam:0", phase=1, phases=4, prompt="keep holding it, turned left",
                                phase_s=4.0, seconds_left=2.6, frames=40, kept=31, seen=True)
        hud.update(holding)
        page.goto(hud.url, wait_until="domcontentloaded")
        expect(page.locator("#teaching")).to_be_visible()
        expect(page.locator("#teach-prompt")).to_have_text("keep holding it, turned left")
        expect(page.locator("#teach-phase")).to_have_text("phase 2 of 4 · 3 s left")
        expect(page.locator("#teach-kept")).to_have_text("31 frames of ada")
        expect(page.locator("#teach-unseen")).to_be_hidden()
        for flight_only in ("#battery", "#mode", "#emergency", "#fps"):  # nothing of a flight, no keys
            expect(page.locator(flight_only)).to_be_hidden()
        assert wait_until(lambda: page.evaluate("document.getElementById('video').naturalWidth") == 640, 10.0)
        hud.update(TeachProgress("Wave", "ada", "webcam:0", phase=1, phases=4, prompt="keep holding it, turned left",
                                 phase_s=4.0, seconds_left=1.2, frames=41, kept=31, seen=False))
        expect(page.locator("#teach-unseen")).to_have_text("ada not seen: step into the picture, face the camera")
        page.keyboard.press("t")  # no key does anything here: none is even sent, so none is refused
        page.keyboard.press("Space")
        expect(page.locator("#refusal")).to_be_hidden()
        page.screenshot(path=str(tmp_path / "teach.png"))
        stop.set()
        feeder.join()
        hud.update(TeachProgress("Wave", "ada", "webcam:0", frames=80, kept=60, stage="refused",
                                 outcome="refused: 'Wave' collides with the gesture 'Up'"))
        hud.close()  # a watching page gets the outcome before the server goes
        expect(page.locator("#teach-outcome")).to_have_text("refused: 'Wave' collides with the gesture 'Up'")
        expect(page.locator("#stale")).to_have_text("The teaching session is over: the command has ended")
        expect(page.locator("body")).not_to_have_class(re.compile(r"\bdisconnected\b"))
    finally:
        stop.set()
        feeder.join()
        hud.close()
