"""Every warning the program logs (perception, bridges, control) reaches the flight log and the
HUD as well as the console."""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable

# The loggers whose warnings the flight records: the whole package and the bridges.
TAPPED = ("pose2drone", "bridges")


class WarningTap(logging.Handler):
    def __init__(self, sink: Callable[[str], None]) -> None:
        super().__init__(logging.WARNING)
        self._sink = sink
        self._inside = threading.local()  # the sink may log; that must not come back here

    def emit(self, record: logging.LogRecord) -> None:
        if getattr(self._inside, "busy", False):
            return
        self._inside.busy = True
        try:
            self._sink(f"{record.levelname.lower()} {record.name}: {record.getMessage()}")
        except Exception:  # noqa: BLE001 - a failing sink must not break the code that logged
            self.handleError(record)
        finally:
            self._inside.busy = False

    def attach(self) -> None:
        for name in TAPPED:
            logging.getLogger(name).addHandler(self)

    def detach(self) -> None:
        for name in TAPPED:
            logging.getLogger(name).removeHandler(self)
