"""Warnings a pilot can read: a warning that keeps coming back (the supervisor's "no fresh
perception", 57 times in ten minutes on a loaded machine) is one line, then one more when it has
cleared, with its count and how long it lasted; the console and the HUD show the message without
the logger's name. On the tap's own clock, set by the test."""

from __future__ import annotations

import io
import logging

import pytest

from pose2drone.flight.warning_tap import QUIET_S, WarningCollapse, WarningNote, WarningTap


class Clock:
    def __init__(self) -> None:
        self.now = 1000.0

    def __call__(self) -> float:
        return self.now


def test_a_repeated_warning_is_one_line_then_one_more_when_it_clears() -> None:
    collapse = WarningCollapse(quiet_s=10.0)
    notes = [collapse.add("safety: no fresh perception: hovering", 100.0 + 5.0 * i) for i in range(57)]
    assert [n.line for n in notes if n.line] == ["safety: no fresh perception: hovering"]
    assert collapse.cleared(100.0 + 5.0 * 56 + 9.9) == []  # not quiet long enough yet
    (cleared,) = collapse.cleared(100.0 + 5.0 * 56 + 10.0)
    assert cleared.cleared and cleared.line == "safety: no fresh perception: hovering: cleared (57 times in 4.7 min)"
    assert collapse.cleared(10_000.0) == []  # said once
    # It comes back later: a new line, and a one-off clears without a second line.
    assert collapse.add("safety: no fresh perception: hovering", 2000.0).line is not None
    assert collapse.cleared(2010.0) == []


def test_two_times_in_a_few_seconds_say_it_in_the_singular_and_plural_right() -> None:
    collapse = WarningCollapse(quiet_s=10.0)
    collapse.add("link slow", 0.0)
    collapse.add("link slow", 2.0)
    assert [n.line for n in collapse.cleared(12.0)] == ["link slow: cleared (2 times in 2 s)"]


@pytest.fixture()
def console():
    """A console handler on the root logger, as the CLI's logging.basicConfig sets it."""
    stream = io.StringIO()
    handler = logging.StreamHandler(stream)
    handler.setFormatter(logging.Formatter("%(levelname)s: %(message)s"))
    root = logging.getLogger()
    root.addHandler(handler)
    yield stream
    root.removeHandler(handler)


def test_the_tap_collapses_repeats_on_the_console_and_in_what_it_hands_on(console) -> None:
    clock, notes = Clock(), []
    tap = WarningTap(notes.append, clock)
    tap.attach()
    safety = logging.getLogger("pose2drone.control.safety")
    try:
        for _ in range(5):
            safety.warning("safety: %s", "no fresh perception: hovering")
            clock.now += 1.0
        tap.clear_due()  # 1 s after the last: still repeating
        clock.now += QUIET_S
        tap.clear_due()
        logging.getLogger("bridges.tello_udp").error("state garbled")
    finally:
        tap.detach()
    text = "safety: no fresh perception: hovering"
    assert notes == [WarningNote(text, text)] + [WarningNote(text, None)] * 4 + [
        WarningNote(text, f"{text}: cleared (5 times in 4 s)", cleared=True),
        WarningNote("error: state garbled", "error: state garbled")]
    lines = console.getvalue().splitlines()
    assert lines == [f"WARNING: {text}", f"WARNING: {text}: cleared (5 times in 4 s)", "ERROR: state garbled"]
    assert not any("pose2drone." in line for line in lines)


def test_detach_says_a_warning_still_repeating_as_cleared(console) -> None:
    clock, notes = Clock(), []
    tap = WarningTap(notes.append, clock)
    tap.attach()
    log = logging.getLogger("pose2drone.perception.pose")
    log.warning("no person")
    clock.now += 3.0
    log.warning("no person")
    tap.detach()
    assert [n.line for n in notes] == ["no person", None, "no person: cleared (2 times in 3 s)"]
    log.warning("after the flight")  # detached: nothing more comes to the tap
    assert len(notes) == 3


@pytest.mark.parametrize("verbose", [False, True])
def test_the_console_names_the_logger_only_when_verbose(verbose: bool) -> None:
    import subprocess
    import sys

    code = ("import logging; from pose2drone.cli import configure_logging; "
            f"configure_logging({verbose}); logging.getLogger('pose2drone.control.safety').warning('no fresh perception')")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    named = "WARNING pose2drone.control.safety: no fresh perception"
    assert result.stderr.strip() == (named if verbose else "WARNING: no fresh perception")
