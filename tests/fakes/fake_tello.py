"""A Tello on loopback, written from the Tello SDK 2.0 User Guide (Ryze, V1.0 2018.11,
https://dl-cdn.ryzerobotics.com/downloads/Tello/Tello%20SDK%202.0%20User%20Guide.pdf), not from the bridge.

What the guide says and the fake does: commands are text to port 8889, answered from there;
nothing but `command` is obeyed before `command` put it in SDK mode; control commands answer
"ok" or "error"; read commands (`sn?`, `battery?`) answer their value; `rc a b c d` (each
-100..100: left/right, back/forward, down/up, yaw) gets no answer; `emergency` stops the motors;
the state string (`pitch:..;yaw:..;vgx:..;vgy:..;vgz:..;templ:..;temph:..;tof:..;h:..;bat:..;
baro:..;time:..;agx:..;agy:..;agz:..;`) goes to port 8890 of the client, here at 10 Hz: h is the
height above the take-off point in cm, tof the downward range sensor in cm (about 10 on the
ground), vgx/vgy/vgz the speeds in dm/s (x forward and y right at the take-off heading; the guide
gives no sign for z, so vgz is taken positive down; calibration uses magnitudes), time the motor
time in s; without a command for 15 s it lands itself.
What the guide does not say, taken from a real Tello's recording (../shared/data/tello/
flight_log_2020-10-18.*, its README): takeoff and land answer only once done, takeoff's "ok"
after 8.7 s (hovering), land's after 4.2 s (`takeoff_s`, `land_s`; the contract suite, on the
real clock, sets both to 0); the range sensor reads 10 cm on the ground; `time` counts whole
seconds of motor time. From practice: a command that follows another datagram closer than
`min_gap_s` (djitellopy spaces commands 0.1 s) is not heard, except emergency, which the bridge
never delays. The full-stick speeds are this fake's own (`scale`), as they differ from Tello to Tello.

Clocks: motions, reply delays, motor time and the auto-land run on `clock` (a test's fake clock
skips a takeoff's seconds); the state stream paces and the arrival stamps stay on the real
monotonic clock, as the wire's timing is real.

Knobs for faults: `drop_rate` (each datagram either way is lost with that probability, seeded),
`error_replies` (answered "error"), `unanswered` (ignored as if lost), `unacknowledged` (carried
out, reply lost), `early_ok` (a takeoff or land answered "ok" on arrival while the motion carries
on), `late` (command word -> seconds its reply is held back), `twice` (answered twice), `silent`
(no replies, no state), `auto_land_s`. Every datagram received is recorded with its arrival time
(the kernel's, on the monotonic clock), and every state datagram delivered with its time, for the
tests to inspect.
"""

from __future__ import annotations

import math
import random
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

from fakes.loopback import LoopbackEndpoint

# The guide's rc command: "a: left/right (-100~100)", the same range for b, c and d.
STICK_FULL = 100
GROUND_TOF_CM = 10  # the recording's range sensor at rest on the ground
TAKEOFF_S = 8.7  # the recording: `takeoff` -> "ok"
LAND_S = 4.2  # the recording: `land` -> "ok"
# The recording's last range reading before rest is 13 cm, 3 above the ground's: lower is down.
TOUCHDOWN_M = 0.03


@dataclass(frozen=True)
class FullStickSpeeds:
    """What this fake flies at a full stick (100) per axis: m/s, and deg/s for yaw."""

    horizontal_mps: float = 1.0
    vertical_mps: float = 1.0
    yaw_dps: float = 100.0


def stick_velocity(speeds: FullStickSpeeds, sticks: tuple[int, int, int, int]) -> tuple[float, float, float, float]:
    """rc a b c d (right, forward, up, clockwise) as forward, right, up m/s and yaw deg/s."""
    a, b, c, d = sticks
    return (b / STICK_FULL * speeds.horizontal_mps, a / STICK_FULL * speeds.horizontal_mps,
            c / STICK_FULL * speeds.vertical_mps, d / STICK_FULL * speeds.yaw_dps)  # fmt: skip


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
        scale: FullStickSpeeds = FullStickSpeeds(),
        drop_rate: float = 0.0,
        seed: int = 0,
        auto_land_s: float = 15.0,
        battery_pct: int = 87,
        takeoff_s: float = TAKEOFF_S,
        land_s: float = LAND_S,
        min_gap_s: float = 0.1,
        serial: str = "0TQZK5DED02Y7A",
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        super().__init__("fake-tello", poll_s=0.005)
        self.state_port = state_port
        self.scale = scale
        self.drop_rate = drop_rate
        self.error_replies: set[str] = set()
        self.unanswered: set[str] = set()
        self.unacknowledged: set[str] = set()
        self.early_ok: set[str] = set()
        self.late: dict[str, float] = {}
        self.twice: set[str] = set()
        self.silent = False
        self.auto_land_s = auto_land_s
        self.battery_pct = battery_pct
        self.takeoff_s = takeoff_s
        self.land_s = land_s
        self._clock = clock
        self.min_gap_s = min_gap_s
        self.serial = serial
        self.pose = FakeTelloPose()
        self.flying = False
        self.motors_stopped = False
        self.received: list[tuple[float, bytes]] = []
        self.not_heard: list[tuple[float, bytes]] = []  # commands that came too close after another datagram
        self.states_sent: list[float] = []  # when each state datagram that was not lost left
        self._rc = (0, 0, 0, 0)
        self._client: tuple[str, int] | None = None
        self._last_command_t = clock()
        self._last_datagram_t = -math.inf
        self._motor_s = 0.0
        # A takeoff or land under way: (word, from and to height m, who to answer, when it began, how long).
        self._motion: tuple[str, float, float, tuple[str, int], float, float] | None = None
        self._outbox: list[tuple[float, bytes, tuple[str, int]]] = []  # (due, data, to)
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

    def velocity(self) -> tuple[float, float, float, float]:
        """What the sticks fly now: forward, right, up m/s and yaw deg/s (clockwise)."""
        with self._lock:
            return self._velocity()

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
        last = self._clock()
        next_state = time.monotonic()
        while not self._stop.is_set():
            try:
                datagram = self._receive_stamped()
            except OSError:
                return
            real = time.monotonic()
            now = self._clock()
            with self._lock:
                self._integrate(now - last)
                last = now
                if datagram is not None and not self._lost():
                    data, source, arrived = datagram  # recorded at its arrival on the wire, not when read
                    self.received.append((arrived, data))
                    self._receive(data.decode("utf-8", "replace").strip(), source, now, arrived)
                self._move(now)
                if self.flying and now - self._last_command_t > self.auto_land_s:
                    self._land()
                due = [(data_out, to) for t, data_out, to in self._outbox if t <= now]
                self._outbox = [entry for entry in self._outbox if entry[0] > now]
                state = None
                if real >= next_state and self._client and not self.silent:
                    state, next_state = self._state_text(), real + self._state_period_s
            for data_out, to in due:
                if not self.silent and not self._lost():
                    self._sock.sendto(data_out, to)
            if state is not None and not self._lost():
                self._sock.sendto(state.encode(), (self._client[0], self.state_port))  # type: ignore[index]
                self.states_sent.append(real)

    def _lost(self) -> bool:
        return self.drop_rate > 0 and self._random.random() < self.drop_rate

    def _receive(self, text: str, source: tuple[str, int], now: float, arrived: float) -> None:
        word = text.split(" ")[0]
        too_close = arrived - self._last_datagram_t < self.min_gap_s
        self._last_datagram_t = arrived
        if word == "rc":
            self._rc = self._parse_rc(text) or self._rc
            return  # rc gets no reply
        if too_close and word != "emergency":
            self.not_heard.append((now, text.encode()))
            return
        self._last_command_t = now
        if word in self.unanswered:
            return
        reply = "error" if word in self.error_replies else self._handle(word, text, source, now)
        if reply is None and word in self.early_ok and self._motion is not None:
            reply = "ok"  # said at once; the motion carries on, and its own "ok" follows when done
        if reply is not None:
            self._answer(word, reply, source, now)

    def _answer(self, word: str, reply: str, to: tuple[str, int], now: float) -> None:
        if word in self.unacknowledged:
            return
        due = now + self.late.get(word, 0.0)
        for _ in range(2 if word in self.twice else 1):
            self._outbox.append((due, reply.encode(), to))

    def _handle(self, word: str, text: str, source: tuple[str, int], now: float) -> str | None:
        """The reply now, or None (none, or one that comes when a motion ends)."""
        if word == "command":
            self._client = source
            return "ok"
        if self._client is None:
            return None  # not in SDK mode yet: a Tello ignores everything else
        if word in ("streamon", "streamoff"):
            return "ok"
        if word == "sn?":
            return self.serial
        if word == "battery?":
            return str(self.battery_pct)
        if word == "takeoff":
            if self.flying:
                return "error"
            self.flying, self.motors_stopped = True, False
            return self._start_motion("takeoff", self.TAKEOFF_HEIGHT_M, source, now)
        if word == "land":
            if not self.flying:
                return "ok"
            return self._start_motion("land", 0.0, source, now)
        if word == "emergency":
            self._land()
            self.motors_stopped = True
            return "ok"
        return f"unknown command: {text[:32]}"

    def _start_motion(self, word: str, height_m: float, source: tuple[str, int], now: float) -> str | None:
        duration_s = self.takeoff_s if word == "takeoff" else self.land_s
        if duration_s <= 0:
            self.pose.height_m = height_m
            if word == "land":
                self._land()
            return "ok"
        self._motion = (word, self.pose.height_m, height_m, source, now, duration_s)
        return None

    def _move(self, now: float) -> None:
        if self._motion is None:
            return
        word, start, target, source, began, duration_s = self._motion
        progress = min(1.0, (now - began) / duration_s)
        self.pose.height_m = start + (target - start) * progress
        if progress >= 1.0 or (word == "land" and self.pose.height_m < TOUCHDOWN_M):
            self._motion = None
            if word == "land":
                self._land()
            self._answer(word, "ok", source, now)

    @staticmethod
    def _parse_rc(text: str) -> tuple[int, int, int, int] | None:
        parts = text.split(" ")[1:]
        try:
            values = tuple(int(p) for p in parts)
        except ValueError:
            return None
        if len(values) != 4 or any(abs(v) > STICK_FULL for v in values):
            return None
        return values  # type: ignore[return-value]

    def _land(self) -> None:
        self.flying = False
        self._motion = None
        self.pose.height_m = 0.0
        self._rc = (0, 0, 0, 0)

    def _velocity(self) -> tuple[float, float, float, float]:
        if not self.flying or self._motion is not None:
            return 0.0, 0.0, 0.0, 0.0  # rc is not obeyed during takeoff and land
        return stick_velocity(self.scale, self._rc)

    def _integrate(self, dt: float) -> None:
        if not self.flying or dt <= 0:
            return
        self._motor_s += dt
        forward, right, up, yaw_rate = self._velocity()
        yaw = math.radians(self.pose.yaw_deg)
        self.pose.x_m += (forward * math.cos(yaw) - right * math.sin(yaw)) * dt
        self.pose.y_m += (forward * math.sin(yaw) + right * math.cos(yaw)) * dt
        if self._motion is None:
            self.pose.height_m = max(0.1, self.pose.height_m + up * dt)
        self.pose.yaw_deg += yaw_rate * dt

    def _state_text(self) -> str:
        h_cm = round(self.pose.height_m * 100)
        yaw = (self.pose.yaw_deg + 180.0) % 360.0 - 180.0
        forward, right, up, _ = self._velocity()
        heading = math.radians(self.pose.yaw_deg)
        vgx = round(10 * (forward * math.cos(heading) - right * math.sin(heading)))
        vgy = round(10 * (forward * math.sin(heading) + right * math.cos(heading)))
        vgz = round(-10 * up)
        return (
            f"pitch:0;roll:0;yaw:{round(yaw)};vgx:{vgx};vgy:{vgy};vgz:{vgz};templ:60;temph:62;"
            f"tof:{h_cm + GROUND_TOF_CM};h:{h_cm};bat:{self.battery_pct};baro:12.34;time:{int(self._motor_s)};"
            "agx:0.00;agy:0.00;agz:-1000.00;\r\n"
        )
