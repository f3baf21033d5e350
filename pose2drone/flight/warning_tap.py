"""Every warning the program logs (perception, bridges, control) reaches the flight log and the
HUD as well as the console, in words a pilot reads: the message, no logger name, and a warning
that keeps coming back (the supervisor's "no fresh perception" on a loaded machine) said once,
then once more when it has stopped for QUIET_S, with how often and for how long it came. Its
repeats in between are counted (the HUD shows the count) and kept off the console."""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable
from dataclasses import dataclass

from pose2drone.wording import plural

# The loggers whose warnings the flight records: the whole package and the bridges.
TAPPED = ("pose2drone", "bridges")
# A warning not repeated for this long has cleared.
QUIET_S = 10.0
_REPEAT = "pose2drone_repeat"  # set on a record the tap counted as a repeat: the console leaves it out
_SUMMARY = "pose2drone_summary"  # set on the tap's own cleared line: it passes through as it is
_logger = logging.getLogger("pose2drone.warnings")


@dataclass(frozen=True)
class WarningNote:
    """One warning as the tap saw it: its text, and the line to log for it (None: a repeat,
    counted only); cleared: it has stopped coming."""

    text: str
    line: str | None
    cleared: bool = False


@dataclass
class _Run:
    first_t: float
    last_t: float
    count: int = 1


def _duration(seconds: float) -> str:
    return f"{seconds:.0f} s" if seconds < 90 else f"{seconds / 60:.1f} min"


class WarningCollapse:
    """Pure, on the caller's clock: which occurrences of a warning to say, and when it cleared."""

    def __init__(self, quiet_s: float = QUIET_S) -> None:
        self._quiet_s = quiet_s
        self._runs: dict[str, _Run] = {}

    def add(self, text: str, now: float) -> WarningNote:
        run = self._runs.get(text)
        if run is not None and now - run.last_t < self._quiet_s:
            run.count += 1
            run.last_t = now
            return WarningNote(text, None)
        self._runs[text] = _Run(now, now)
        return WarningNote(text, text)

    def cleared(self, now: float) -> list[WarningNote]:
        """The warnings quiet for QUIET_S since their last time: a line for each that repeated."""
        done = [(text, run) for text, run in self._runs.items() if now - run.last_t >= self._quiet_s]
        notes = []
        for text, run in done:
            del self._runs[text]
            if run.count > 1:
                line = (f"{text}: cleared ({plural(run.count, 'time')} in "
                        f"{_duration(run.last_t - run.first_t)})")
                notes.append(WarningNote(text, line, cleared=True))
        return notes


class WarningTap(logging.Handler):
    def __init__(self, sink: Callable[[WarningNote], None], clock: Callable[[], float],
                 quiet_s: float = QUIET_S) -> None:
        super().__init__(logging.WARNING)
        self._sink = sink
        self._clock = clock
        self._collapse = WarningCollapse(quiet_s)
        self._lock = threading.Lock()  # warnings come from any thread
        self._inside = threading.local()  # the sink may log; that must not come back here
        self._console = _ConsoleFilter()

    def emit(self, record: logging.LogRecord) -> None:
        if getattr(self._inside, "busy", False) or getattr(record, _SUMMARY, False):
            return
        text = record.getMessage()
        if record.levelno >= logging.ERROR:
            text = f"{record.levelname.lower()}: {text}"
        with self._lock:
            note = self._collapse.add(text, self._clock())
        if note.line is None:
            setattr(record, _REPEAT, True)
        self._send(note, record)

    def clear_due(self) -> None:
        """Says the warnings that have cleared (the control loop calls it every tick)."""
        self._clear(self._clock())

    def attach(self) -> None:
        for name in TAPPED:
            logging.getLogger(name).addHandler(self)
        for handler in logging.getLogger().handlers:
            handler.addFilter(self._console)

    def detach(self) -> None:
        """Says every warning still repeating as cleared (the flight is over), then lets go."""
        self._clear(float("inf"))
        for name in TAPPED:
            logging.getLogger(name).removeHandler(self)
        for handler in logging.getLogger().handlers:
            handler.removeFilter(self._console)

    def _clear(self, now: float) -> None:
        with self._lock:
            notes = self._collapse.cleared(now)
        for note in notes:
            self._send(note, None)
            _logger.warning("%s", note.line, extra={_SUMMARY: True})

    def _send(self, note: WarningNote, record: logging.LogRecord | None) -> None:
        self._inside.busy = True
        try:
            self._sink(note)
        except Exception:  # noqa: BLE001 - a failing sink must not break the code that logged
            if record is not None:
                self.handleError(record)
        finally:
            self._inside.busy = False


class _ConsoleFilter(logging.Filter):
    """On the console's handlers while the tap is attached: a counted repeat is not printed."""

    def filter(self, record: logging.LogRecord) -> bool:
        return not getattr(record, _REPEAT, False)
