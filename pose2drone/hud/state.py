"""The HUD's picture of one control tick, as JSON (the schema the page reads)."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Any

from pose2drone.runtime.records import FrameRecord, number, setpoint_json, telemetry_json
from pose2drone.runtime.loop import ControlOutput
from pose2drone.types import Telemetry


class WarningBoard:
    """The warnings the HUD lists: each text once, with how often it came, when first and last
    (wall-clock seconds, for the page to show as times of day) and whether it has cleared; the
    most recent `limit` texts."""

    def __init__(self, limit: int = 8, clock: Callable[[], float] = time.time) -> None:
        self._limit = limit
        self._clock = clock
        self._lock = threading.Lock()  # warnings come from any thread
        self._seen: dict[str, dict[str, Any]] = {}

    def add(self, text: str) -> None:
        now = self._clock()
        with self._lock:
            entry = self._seen.pop(text, None) or {"text": text, "count": 0, "first": now}
            entry["count"] += 1
            entry["last"] = now
            entry["cleared"] = False
            self._seen[text] = entry  # re-inserted: the dict stays ordered by last time
            while len(self._seen) > self._limit:
                del self._seen[next(iter(self._seen))]

    def cleared(self, text: str) -> None:
        """The warning has stopped coming (the page shows it as over); it comes back with add()."""
        with self._lock:
            if text in self._seen:
                self._seen[text]["cleared"] = True

    def as_json(self) -> list[dict[str, Any]]:
        """Newest first."""
        with self._lock:
            return [dict(entry) for entry in reversed(self._seen.values())]


def hud_state(out: ControlOutput, telemetry: Telemetry, record: FrameRecord | None, *, now: float, backend: str,
              fps: float, latency_ms: float | None, last_gesture: dict | None, warnings: list[dict[str, Any]],
              photo: dict | None, fault: str | None, recording_s: float | None = None) -> dict[str, Any]:
    """now: the app's clock at this state (it changes every state, so the page can tell a live app
    from a stalled one); ages are counted from it and never negative."""
    frame = None if record is None else record.to_json(skeletons=False)
    if last_gesture is not None:
        last_gesture = {**last_gesture, "age_s": max(0.0, now - last_gesture["t"])}
    return {
        "t": now, "backend": backend, "mode": out.mode.value, "action": out.action.value,
        "reason": out.reason, "maneuver": out.maneuver,
        "sent": setpoint_json(out.setpoint), "requested": setpoint_json(out.requested),
        # speed_scale: the Tello's "uncalibrated" / "calibrated <date>" (bridges/tello_udp.py);
        # failsafe: a MAVLink vehicle's own failsafe settings, with a line per unsafe one (bridges/mavlink.py).
        "telemetry": {**telemetry_json(telemetry), "speed_scale": telemetry.extra.get("speed_scale"),
                      "failsafe": telemetry.extra.get("failsafe"),
                      "failsafe_warnings": telemetry.extra.get("failsafe_warnings", [])},
        "frame": frame, "last_gesture": last_gesture,
        "fps": round(fps, 1), "latency_ms": number(None if latency_ms is None else round(latency_ms, 1)),
        "warnings": warnings, "photo": photo, "fault": fault,
        # How long the video has been recording (the page shows a red REC), None when it is not.
        "recording_s": None if recording_s is None else round(recording_s, 1),
    }
