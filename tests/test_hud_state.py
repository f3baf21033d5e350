"""The HUD's state: warnings listed once each with count and times, ages never negative."""

from __future__ import annotations

from pose2drone.hud.state import WarningBoard, hud_state
from pose2drone.runtime.loop import ControlOutput
from pose2drone.control.modes import Mode
from pose2drone.control.safety import Action
from pose2drone.types import HOVER, Telemetry


class Clock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def test_a_repeated_warning_is_one_entry_with_its_count_and_first_and_last_time() -> None:
    clock = Clock()
    board = WarningBoard(limit=2, clock=clock)
    for _ in range(3):
        board.add("no fresh perception")
        clock.now += 1.0
    board.add("battery low")
    assert board.as_json() == [
        {"text": "battery low", "count": 1, "first": 103.0, "last": 103.0, "cleared": False},
        {"text": "no fresh perception", "count": 3, "first": 100.0, "last": 102.0, "cleared": False},
    ]
    clock.now += 1.0
    board.add("link slow")  # over the limit: the one heard of least recently goes
    assert [w["text"] for w in board.as_json()] == ["link slow", "battery low"]


def test_a_warning_that_cleared_says_so_until_it_comes_back() -> None:
    clock = Clock()
    board = WarningBoard(clock=clock)
    board.add("no fresh perception")
    board.cleared("no fresh perception")
    board.cleared("never seen")  # nothing to mark
    assert board.as_json() == [{"text": "no fresh perception", "count": 1, "first": 100.0, "last": 100.0,
                                "cleared": True}]
    clock.now += 5.0
    board.add("no fresh perception")
    assert board.as_json() == [{"text": "no fresh perception", "count": 2, "first": 100.0, "last": 105.0,
                                "cleared": False}]


def test_the_state_carries_its_own_time_and_ages_are_never_negative() -> None:
    out = ControlOutput(HOVER, HOVER, Mode.GESTURE, Action.HOVER, "stopping")  # a stop's hover: setpoint t = 0
    state = hud_state(out, Telemetry(), None, now=50.0, backend="sim", fps=0.0, latency_ms=None,
                      last_gesture={"name": "Up", "t": 40.0}, warnings=[], photo=None, fault=None)
    assert state["t"] == 50.0 and state["last_gesture"]["age_s"] == 10.0
    later = hud_state(out, Telemetry(), None, now=30.0, backend="sim", fps=0.0, latency_ms=None,
                      last_gesture={"name": "Up", "t": 40.0}, warnings=[], photo=None, fault=None)
    assert later["last_gesture"]["age_s"] == 0.0
