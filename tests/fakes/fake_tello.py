"""A Tello on loopback that answers SDK 2.0 commands, streams state and flies rc sticks.

It binds 127.0.0.1 only. Knobs: `drop_rate` (each datagram in either direction is lost with
that probability, seeded), `error_replies` (commands answered "error"), `unanswered` (commands
ignored as if lost), `unacknowledged` (carried out, but the reply is lost), `silent` (no replies
and no state), `auto_land_s` (lands after that long without a non-rc command, as a Tello does
after 15 s). Every datagram received is recorded with its arrival time, for the tests to inspect.
"""

from __future__ import annotations

import math
import random
import threading
import time
from dataclasses import dataclass

from bridges.tello_protocol import RC_LIMIT, FullScale
from fakes.loopback import LoopbackEndpoint



@dataclass
class FakeTelloPose:
    x_m: float = 0.0  # forward of the take-off point, at yaw 0
    y_m: float = 0.0  # right of it
    height_m: float = 0.0
    yaw_deg: float = 0.0  # clockwise from above


class FakeTello(LoopbackEndpoint):
    TAKEOFF_HEIGHT_M = 0.8

    def __init__(
        self,
        state_port: int,
        state_rate_hz: float = 10.0,
        scale: FullScale = FullScale(),
        drop_rate: float = 0.0,
        seed: int = 0,
        auto_land_s: float = 15.0,
        battery_pct: int = 87,
    ) -> None:
        super().__init__("fake-tello", poll_s=0.02)
        self.state_port = state_port
        self.scale = scale
        self.drop_rate = drop_rate
        self.error_replies: set[str] = set()
        self.unanswered: set[str] = set()
        self.unacknowledged: set[str] = set()
        self.silent = False
        self.auto_land_s = auto_land_s
        self.battery_pct = battery_pct
        self.pose = FakeTelloPose()
        self.flying = False
        self.motors_stopped = False
        self.received: list[tuple[float, bytes]] = []
        self._rc = (0, 0, 0, 0)
        self._client: tuple[str, int] | None = None
        self._last_command_t = time.monotonic()
        self._random = random.Random(seed)
        self._lock = threading.Lock()
        self._state_period_s = 1.0 / state_rate_hz

    # -- what tests read ----------------------------------------------------------------------

    def commands(self) -> list[bytes]:
        with self._lock:
            return [data for _, data in self.received]

    def rc_times(self) -> list[float]:
        with self._lock:
            return [t for t, data in self.received if data.startswith(b"rc ")]

    def rc(self) -> tuple[int, int, int, int]:
        with self._lock:
            return self._rc

    def snapshot(self) -> FakeTelloPose:
        with self._lock:
            return FakeTelloPose(**vars(self.pose))

    def send_raw_state(self, data: bytes) -> None:
        """Inject a datagram on the state stream (garbage tests)."""
        if self._client is not None:
            self._sock.sendto(data, (self._client[0], self.state_port))

    def send_raw_reply(self, data: bytes) -> None:
        if self._client is not None:
            self._sock.sendto(data, self._client)

    # -- the drone ------------------------------------------------------------------------------

    def _loop(self) -> None:
        last = time.monotonic()
        next_state = last
        while not self._stop.is_set():
            try:
                data, source = self._sock.recvfrom(65535)
            except TimeoutError:
                data = None
            except OSError:
                return
            now = time.monotonic()
            with self._lock:
                self._integrate(now - last)
                last = now
                if data is not None and not self._lost():
                    self.received.append((now, data))
                    text = data.decode("utf-8", "replace").strip()
                    reply = self._handle(text, source, now)
                    if text.split(" ")[0] in self.unacknowledged:
                        reply = None
                else:
                    reply = None
                if self.flying and now - self._last_command_t > self.auto_land_s:
                    self._land()
                state = self._state_text() if now >= next_state and self._client and not self.silent else None
            if reply is not None and not self.silent and not self._lost():
                self._sock.sendto(reply.encode(), source)
            if state is not None:
                next_state = now + self._state_period_s
                if not self._lost():
                    self._sock.sendto(state.encode(), (self._client[0], self.state_port))

    def _lost(self) -> bool:
        return self.drop_rate > 0 and self._random.random() < self.drop_rate

    def _handle(self, text: str, source: tuple[str, int], now: float) -> str | None:
        word = text.split(" ")[0]
        if word == "rc":
            self._rc = self._parse_rc(text) or self._rc
            return None  # rc gets no reply
        self._last_command_t = now
        if word in self.unanswered:
            return None
        if word in self.error_replies:
            return "error"
        if word == "command":
            self._client = source
            return "ok"
        if self._client is None:
            return None  # not in SDK mode yet: a Tello ignores everything else
        if word == "streamon" or word == "streamoff":
            return "ok"
        if word == "takeoff":
            if not self.flying:
                self.flying, self.motors_stopped = True, False
                self.pose.height_m = self.TAKEOFF_HEIGHT_M
            return "ok"
        if word == "land":
            self._land()
            return "ok"
        if word == "emergency":
            self._land()
            self.motors_stopped = True
            return "ok"
        return f"unknown command: {text[:32]}"

    @staticmethod
    def _parse_rc(text: str) -> tuple[int, int, int, int] | None:
        parts = text.split(" ")[1:]
        try:
            values = tuple(int(p) for p in parts)
        except ValueError:
            return None
        if len(values) != 4 or any(abs(v) > RC_LIMIT for v in values):
            return None
        return values  # type: ignore[return-value]

    def _land(self) -> None:
        self.flying = False
        self.pose.height_m = 0.0
        self._rc = (0, 0, 0, 0)

    def _integrate(self, dt: float) -> None:
        if not self.flying or dt <= 0:
            return
        a, b, c, d = self._rc
        right = a / RC_LIMIT * self.scale.horizontal_mps
        forward = b / RC_LIMIT * self.scale.horizontal_mps
        yaw = math.radians(self.pose.yaw_deg)
        self.pose.x_m += (forward * math.cos(yaw) - right * math.sin(yaw)) * dt
        self.pose.y_m += (forward * math.sin(yaw) + right * math.cos(yaw)) * dt
        self.pose.height_m = max(0.1, self.pose.height_m + c / RC_LIMIT * self.scale.vertical_mps * dt)
        self.pose.yaw_deg += d / RC_LIMIT * self.scale.yaw_dps * dt

    def _state_text(self) -> str:
        h_cm = round(self.pose.height_m * 100)
        yaw = (self.pose.yaw_deg + 180.0) % 360.0 - 180.0
        return (
            f"pitch:0;roll:0;yaw:{round(yaw)};vgx:0;vgy:0;vgz:0;templ:60;temph:62;"
            f"tof:{h_cm + 10};h:{h_cm};bat:{self.battery_pct};baro:12.34;time:0;"
            "agx:0.00;agy:0.00;agz:-1000.00;\r\n"
        )
