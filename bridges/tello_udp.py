"""DJI/Ryze Tello over the SDK 2.0 UDP protocol.

Commands go as text to host:8889 and are answered from there ("ok", "error...", or a value).
The Tello sends its state string to port 8890 of the client about ten times a second; that stream
is our link: silent for `link_timeout_s` means link lost, and the rc stream falls to zero.
`rc` has no reply; it is streamed at `rc_rate_hz` while flying. A keep-alive `command` goes out
whenever no other command went for `keepalive_s`, as the Tello lands itself after 15 s without one.

Replies carry no id, so the exchange is built so that none can be taken for the wrong command:
- one command in flight at a time; a reply counts only if it arrives inside that command's
  window (after its send, before its timeout); any other reply is dropped and counted;
- a command that timed out (or a keep-alive given up for a waiting command) still owes its
  reply, and the Tello answers in order: the first reply after it is its late one and is
  dropped (`late_reply` in drops()), unless the command now waiting is the same (a retry takes
  it: it answers the same thing). Were that reply lost for good, the next command loses one
  reply and retries, or, for takeoff and land, is settled by the state stream;
- takeoff and land are done when the state stream says so (height and range sensor), never on
  "ok" alone, so even a reply taken wrongly cannot report a landing that did not happen;
- a command waits for `command_gap_s` of quiet on the wire (the rc stream pauses), as the Tello
  does not answer commands that follow another datagram that closely;
- emergency() latches before its datagrams leave, so a command waiting for its reply sees the
  latch before emergency's "ok" can reach it, and raises CommandInterrupted.

Speeds: until the config says the drone was calibrated, every stick is clamped to `rc_limit`
(telemetry's extra["speed_scale"] says "uncalibrated").
All times come from `clock` (monotonic seconds), so tests can drive them.
"""

from __future__ import annotations

import logging
import selectors
import socket
import threading
import time
from collections import Counter
from dataclasses import dataclass
from typing import Callable

from bridges.base import (
    BackendBase,
    BackendError,
    CommandDenied,
    CommandInterrupted,
    CommandTimeout,
    ConnectFailed,
    LinkLost,
    NotConnected,
)
from bridges.setpoint_stream import SetpointStream
from bridges.tello_protocol import (
    RC_LIMIT,
    FullScale,
    Reply,
    airborne,
    classify_reply,
    decode_reply,
    on_ground,
    parse_state,
    rc_command,
    rc_values,
    state_telemetry,
)
from pose2drone.config import TelloConfig
from pose2drone.types import HOVER, Setpoint, Telemetry

log = logging.getLogger(__name__)

_RECV_BUFFER = 65535  # read whole datagrams so oversized ones are seen as such, not truncated
_POLL_S = 0.02  # longest a waiter sleeps between looks at the clock (it is woken on every datagram)

State = dict[str, int | float | str]


@dataclass
class _InFlight:
    """The one command whose reply we wait for, and the window its reply must arrive in."""

    command: str
    sent_t: float
    deadline: float
    reply: str | None = None  # taken, not yet read by the waiter
    answered: bool = False  # some reply arrived in the window


@dataclass(frozen=True)
class _Done:
    """When a command counts as done (see TelloBackend._exchange)."""

    confirm: Callable[[State], bool] | None = None
    ok_first: bool = False
    value: bool = False


class TelloBackend(BackendBase):
    def __init__(self, config: TelloConfig | None = None, clock: Callable[[], float] = time.monotonic) -> None:
        self._config = config or TelloConfig()
        self._clock = clock
        self._scale = FullScale(
            self._config.full_scale_horizontal_mps,
            self._config.full_scale_vertical_mps,
            self._config.full_scale_yaw_dps,
        )
        self._rc_limit = RC_LIMIT if self._config.calibrated else self._config.rc_limit
        self._drone = (self._config.host, self._config.command_port)
        # Guards everything below, sockets included; waiters sleep on it and are woken by every
        # reply, state datagram and emergency.
        self._changed = threading.Condition()
        self._command_lock = threading.Lock()  # one command in flight
        self._in_flight: _InFlight | None = None
        # The last command that got no reply in its window: its reply may still come, and the
        # Tello answers in order, so the next reply is that one (None: nothing owed).
        self._owed: str | None = None
        self._command_waiting = 0  # commands queued for the line; a keep-alive yields to them
        # Orders emergency's latch and stream stop against takeoff's stream start. Never taken
        # inside _changed: the rc emitter takes _changed while the stream holds its own lock.
        self._emergency_lock = threading.Lock()
        self._rc_held = False  # a command waits for quiet on the wire
        self._last_sent_t = -float("inf")  # anything we put on the wire, rc included
        self._last_command_t = -float("inf")
        self._state: State | None = None
        self._state_t = 0.0
        self._states = 0  # state datagrams accepted so far
        self._emergencies = 0  # latched before emergency's sends; a waiter seeing it change stops
        self._cancels = 0  # cancel(): as the emergency's count, for the command in progress only
        self._drops: Counter[str] = Counter()
        self._command_sock: socket.socket | None = None
        self._state_sock: socket.socket | None = None
        self._stop = threading.Event()
        self._threads: list[threading.Thread] = []
        self._stream = SetpointStream(self._send_rc, self._config.rc_rate_hz, self._link_alive, "tello-rc")

    # -- contract ---------------------------------------------------------------------------

    def connect(self) -> None:
        with self._changed:
            if self._command_sock is not None:
                return
            self._stop.clear()
            try:
                self._command_sock = self._bind(self._config.local_host, self._config.local_command_port)
                self._state_sock = self._bind(self._config.local_host, self._config.state_port)
            except OSError as exc:
                self._close_sockets()
                raise ConnectFailed(f"cannot open the Tello sockets on {self._config.local_host}: {exc}") from exc
        self._start_thread(self._receive_loop, "tello-receive")
        try:
            self._handshake()
        except BaseException:
            self.close()
            raise
        if not self._config.calibrated:
            log.warning("tello: speeds uncalibrated, sticks clamped to ±%d (pose2drone calibrate --backend tello)",
                        self._rc_limit)  # fmt: skip
        self._stream.start()
        self._start_thread(self._keepalive_loop, "tello-keepalive")

    def takeoff(self) -> None:
        self._require_link("takeoff")
        mark = self._emergency_mark()
        # Its "ok" comes once it hovers; without one, an airborne state at the window's end will do.
        self._exchange("takeoff", self._config.motion_timeout_s, confirm=airborne, ok_first=True, mark=mark)
        with self._emergency_lock:  # emergency() latches and disables under the same lock
            self._check_not_overtaken("takeoff", mark)
            self._stream.enable()

    def land(self) -> None:
        self._require_open()
        self._stream.disable()
        self._zero_sticks()
        self._exchange("land", self._config.motion_timeout_s, confirm=on_ground, ok_first=False)

    def emergency(self) -> None:
        sock = self._require_open()
        with self._emergency_lock:  # the latch first: nothing waiting can take emergency's "ok"
            with self._changed:
                self._emergencies += 1
                self._changed.notify_all()
            self._stream.disable()
        for _ in range(self._config.emergency_repeats):
            self._sendto(sock, b"emergency", "emergency")
        with self._changed:  # it goes at once, but the next command keeps its distance
            self._last_sent_t = self._clock()
        log.warning("tello: emergency sent, motors stop")

    def cancel(self) -> None:
        """The command in progress stops at its next look (CommandInterrupted); nothing is sent or
        latched, so the next command (a land superseding a takeoff) has the line at once."""
        with self._changed:
            self._cancels += 1
            self._changed.notify_all()

    def send(self, setpoint: Setpoint) -> None:
        self._require_open()
        self._stream.update(setpoint)

    def telemetry(self) -> Telemetry:
        with self._changed:
            state, state_t = self._state, self._state_t
        if state is None:
            return Telemetry(link_alive=False, vehicle="tello", t=self._clock())
        telemetry = state_telemetry(state, self._link_alive(), state_t)
        telemetry.extra["speed_scale"] = self.speed_scale
        return telemetry

    def drops(self) -> dict[str, int]:
        """What was received and thrown away, by reason; rejected setpoints included."""
        with self._changed:
            counts = dict(self._drops)
        counts["rejected_setpoints"] = self._stream.rejected
        return counts

    def close(self) -> None:
        if self._stream.enabled and self._link_alive():
            self._zero_sticks()  # leave the drone hovering, not on the last stick values
        self._stream.stop()
        self._stop.set()
        with self._changed:
            self._changed.notify_all()
        for thread in self._threads:
            if thread is not threading.current_thread():
                thread.join(timeout=1.0)
        self._threads.clear()
        with self._changed:
            self._close_sockets()
            self._state = None

    # -- beyond the contract: calibration ------------------------------------------------------

    @property
    def scale(self) -> FullScale:
        return self._scale

    @property
    def rc_limit(self) -> int:
        return self._rc_limit

    @property
    def speed_scale(self) -> str:
        """"calibrated YYYY-MM-DD" or "uncalibrated" (then sticks are clamped to rc_limit)."""
        return f"calibrated {self._config.calibrated_on}" if self._config.calibrated else "uncalibrated"

    def query(self, command: str) -> str:
        """A read command (`sn?`, `battery?`, ...) and the value it is answered with."""
        self._require_link(command)
        return self._exchange(command, self._config.command_timeout_s, value=True)

    def next_state(self, timeout_s: float) -> tuple[float, State] | None:
        """The next state datagram to arrive (its arrival time and fields), or None after timeout_s."""
        deadline = self._clock() + timeout_s
        with self._changed:
            seen = self._states
            while self._states == seen:
                remaining = deadline - self._clock()
                if remaining <= 0 or self._stop.is_set():
                    return None
                self._changed.wait(min(remaining, _POLL_S))
            assert self._state is not None
            return self._state_t, dict(self._state)

    # -- commands ---------------------------------------------------------------------------

    def _handshake(self) -> None:
        try:
            self._exchange("command", self._config.connect_timeout_s)
        except (CommandTimeout, LinkLost) as exc:
            raise ConnectFailed(f"Tello at {self._drone[0]}:{self._drone[1]} did not enter SDK mode: {exc}") from exc
        deadline = self._clock() + self._config.link_timeout_s
        with self._changed:
            while not self._link_alive_locked():
                if self._clock() > deadline:
                    raise ConnectFailed(
                        f"Tello answered but sent no state to port {self._config.state_port} "
                        f"within {self._config.link_timeout_s} s"
                    )
                self._changed.wait(_POLL_S)
        if self._config.stream_video:
            self._exchange("streamon", self._config.command_timeout_s)

    def _exchange(
        self,
        command: str,
        timeout_s: float,
        confirm: Callable[[State], bool] | None = None,
        ok_first: bool = False,
        value: bool = False,
        mark: int | None = None,
    ) -> str:
        """Send until answered; returns the reply. A refusal raises at once, silence retries.

        `confirm`: the command is done only once a state received after its send satisfies it;
        "ok" alone never is. With `ok_first` it also waits for the "ok" until its window ends.
        `value`: a read command; any reply but a refusal is its answer.
        """
        mark = self._emergency_mark() if mark is None else mark
        with self._changed:
            self._command_waiting += 1
        try:
            self._command_lock.acquire()
        finally:
            with self._changed:
                self._command_waiting -= 1
        try:
            return self._exchange_locked(
                command, timeout_s, _Done(confirm, ok_first, value), mark, self._config.retries
            )
        finally:
            self._command_lock.release()

    def _exchange_locked(
        self, command: str, timeout_s: float, done: _Done, mark: int, retries: int, yields: bool = False
    ) -> str:
        sock = self._require_open()
        attempts = 1 + retries
        odd_reply = ""
        first_sent: float | None = None
        for _ in range(attempts):
            self._check_not_overtaken(command, mark)
            if first_sent is not None and self._confirmed(done, first_sent):
                return "ok"  # it happened after an earlier try, its reply lost: no second one
            sent_t = self._send_command(sock, command, timeout_s)
            # Any state after the first send that shows it done counts: the drone did as asked.
            first_sent = sent_t if first_sent is None else first_sent
            outcome = self._await(command, first_sent, done, mark, yields)
            if isinstance(outcome, str):
                return outcome
            odd_reply = outcome[1] or odd_reply
            if outcome[0] == "yielded":
                return ""
        self._check_not_overtaken(command, mark)
        last = f"; last odd reply {odd_reply!r}" if odd_reply else ""
        what = "not confirmed by the state stream" if done.confirm is not None else "no 'ok'"
        raise CommandTimeout(
            f"{command}: {what} from {self._drone[0]}:{self._drone[1]} after {attempts} tries of {timeout_s} s{last}"
        )

    def _send_command(self, sock: socket.socket, command: str, timeout_s: float) -> float:
        """Waits for quiet on the wire (rc held off), sends, and opens the reply window."""
        with self._changed:
            self._rc_held = True
            try:
                while (quiet_at := self._last_sent_t + self._config.command_gap_s) > self._clock():
                    if self._stop.is_set():
                        raise NotConnected(f"{command}: the bridge is closing")
                    self._changed.wait(min(quiet_at - self._clock(), _POLL_S))
                self._sendto(sock, command.encode("ascii"), command)
                sent_t = self._clock()
                self._last_sent_t = self._last_command_t = sent_t
                self._in_flight = _InFlight(command, sent_t, sent_t + timeout_s)
            finally:
                self._rc_held = False
        return sent_t

    def _confirmed(self, done: _Done, since: float) -> bool:
        """Whether a state received after `since` shows the command done (callable under _changed:
        a Condition's lock is re-entrant)."""
        with self._changed:
            return (done.confirm is not None and self._state is not None and self._state_t > since
                    and done.confirm(self._state))  # fmt: skip

    def _await(self, command: str, sent_t: float, done: _Done, mark: int, yields: bool) -> str | tuple[str, str]:
        """The reply (or "ok" once confirmed), or ("timeout" | "yielded", odd reply text); the
        window closes in the same breath, so a reply after it is never taken for this command."""
        with self._changed:
            flight = self._in_flight
            assert flight is not None
            try:
                return self._await_locked(command, flight, sent_t, done, mark, yields)
            finally:
                self._in_flight = None
                if not flight.answered:  # its reply may still come
                    self._owed = command

    def _await_locked(
        self, command: str, flight: _InFlight, sent_t: float, done: _Done, mark: int, yields: bool
    ) -> str | tuple[str, str]:
        odd_reply = ""
        said_ok = False
        while True:
            if self._emergencies + self._cancels != mark:
                raise CommandInterrupted(f"{command}: cut short by emergency() or cancel()")
            if flight.reply is not None:
                reply, flight.reply = flight.reply, None
                kind = classify_reply(reply)
                if kind in (Reply.ERROR, Reply.UNKNOWN_COMMAND):
                    if self._confirmed(done, sent_t):
                        return "ok"  # a retry refused because the first try did it (a takeoff in the air)
                    raise CommandDenied(command, reply)
                if done.value or (kind is Reply.OK and done.confirm is None):
                    return reply
                if kind is Reply.OK:
                    if said_ok:
                        self._count_locked("duplicate_reply")
                    said_ok = True  # done once the state agrees: a stray "ok" cannot finish it
                else:
                    odd_reply = reply
                    self._count_locked("unexpected_reply")
            # An "ok" in the window gets up to link_timeout_s more for the state to agree with it.
            deadline = flight.deadline + (self._config.link_timeout_s if said_ok else 0.0)
            remaining = deadline - self._clock()
            if self._confirmed(done, sent_t) and (said_ok or not done.ok_first or remaining <= 0):
                if not said_ok:
                    log.info("tello: %s confirmed by the state stream without its reply", command)
                return "ok"
            if yields and self._command_waiting:
                return ("yielded", odd_reply)
            if remaining <= 0 or self._stop.is_set():
                return ("timeout", odd_reply)
            self._changed.wait(min(remaining, _POLL_S))

    def _check_not_overtaken(self, command: str, mark: int) -> None:
        with self._changed:
            if self._emergencies + self._cancels != mark:
                raise CommandInterrupted(f"{command}: cut short by emergency() or cancel()")

    def _emergency_mark(self) -> int:
        """Changes on the next emergency() or cancel(): a command holding it stops then."""
        with self._changed:
            return self._emergencies + self._cancels

    def _zero_sticks(self) -> None:
        try:
            self._send_rc(HOVER)
        except OSError as exc:
            log.warning("tello: could not centre the sticks: %s", exc)

    def _send_rc(self, setpoint: Setpoint) -> None:
        data = rc_command(rc_values(setpoint, self._scale, self._rc_limit))
        with self._changed:  # sent under the lock, so a command's quiet gap sees every rc datagram
            sock = self._command_sock
            if sock is None or self._rc_held:
                return  # a command is about to go: the stream resumes right after it
            sock.sendto(data, self._drone)
            self._last_sent_t = self._clock()

    # -- threads ----------------------------------------------------------------------------

    def _receive_loop(self) -> None:
        with self._changed:
            command_sock, state_sock = self._command_sock, self._state_sock
        if command_sock is None or state_sock is None:
            return
        with selectors.DefaultSelector() as selector:
            selector.register(command_sock, selectors.EVENT_READ, self._on_reply)
            selector.register(state_sock, selectors.EVENT_READ, self._on_state)
            while not self._stop.is_set():
                try:
                    events = selector.select(timeout=0.05)
                    for key, _ in events:
                        data, source = key.fileobj.recvfrom(_RECV_BUFFER)  # type: ignore[union-attr]
                        key.data(data, source)
                except (OSError, ValueError):
                    return  # sockets closed under us: close() is running

    def _on_reply(self, data: bytes, source: tuple[str, int]) -> None:
        if source != self._drone:
            self._count("foreign_datagram")
            return
        text = decode_reply(data)
        if text is None:
            self._count("garbage_reply")
            return
        with self._changed:
            now = self._clock()
            flight, owed = self._in_flight, self._owed
            if owed is not None:
                self._owed = None
                if flight is None or flight.command != owed:
                    self._count_locked("late_reply")  # the answer to a command that gave up on it
                    return
            if flight is None:
                self._count_locked("unsolicited_reply")  # no command waits for it (a repeat, ...)
                return
            if now > flight.deadline:  # its window closed: the command's late reply, owed no more
                flight.answered = True
                self._count_locked("late_reply")
                return
            if flight.reply is not None:  # a second one before the waiter read the first
                self._count_locked("duplicate_reply")
                return
            flight.reply, flight.answered = text, True
            self._changed.notify_all()

    def _on_state(self, data: bytes, source: tuple[str, int]) -> None:
        if source[0] != self._drone[0]:
            self._count("foreign_datagram")
            return
        state = parse_state(data)
        if state is None:
            self._count("malformed_state")
            return
        with self._changed:
            self._state = state
            self._state_t = self._clock()
            self._states += 1
            self._changed.notify_all()

    def _keepalive_loop(self) -> None:
        while not self._stop.wait(min(0.1, self._config.keepalive_s / 4)):
            with self._changed:
                idle_s = self._clock() - self._last_command_t
            if idle_s < self._config.keepalive_s or not self._command_lock.acquire(blocking=False):
                continue  # a command in flight keeps the drone awake by itself
            try:  # it gives way to any command that wants the line; its reply is then owed
                self._exchange_locked("command", self._config.command_timeout_s, _Done(),
                                      self._emergency_mark(), 0, yields=True)  # fmt: skip
            except (BackendError, OSError) as exc:
                log.warning("tello: keep-alive failed: %s", exc)
            finally:
                self._command_lock.release()

    # -- helpers ----------------------------------------------------------------------------

    def _start_thread(self, target: Callable[[], None], name: str) -> None:
        thread = threading.Thread(target=target, name=name, daemon=True)
        self._threads.append(thread)
        thread.start()

    @staticmethod
    def _bind(host: str, port: int) -> socket.socket:
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            sock.bind((host, port))
        except OSError:
            sock.close()
            raise
        return sock

    def _close_sockets(self) -> None:
        for sock in (self._command_sock, self._state_sock):
            if sock is not None:
                sock.close()
        self._command_sock = self._state_sock = None

    def _require_open(self) -> socket.socket:
        with self._changed:
            sock = self._command_sock
        if sock is None:
            raise NotConnected("Tello bridge is not connected: call connect() first")
        return sock

    def _require_link(self, action: str) -> None:
        self._require_open()
        if not self._link_alive():
            raise LinkLost(f"{action}: no Tello state for over {self._config.link_timeout_s} s")

    def _link_alive(self) -> bool:
        with self._changed:
            return self._link_alive_locked()

    def _link_alive_locked(self) -> bool:
        return self._state is not None and self._clock() - self._state_t <= self._config.link_timeout_s

    def _sendto(self, sock: socket.socket, data: bytes, what: str) -> None:
        try:
            sock.sendto(data, self._drone)
        except OSError as exc:  # no route (not on the Tello's Wi-Fi), unresolvable host, ...
            raise LinkLost(f"{what}: cannot send to {self._drone[0]}:{self._drone[1]}: {exc}") from exc

    def _count(self, reason: str) -> None:
        with self._changed:
            self._count_locked(reason)

    def _count_locked(self, reason: str) -> None:
        self._drops[reason] += 1
        # Warn once per kind so a babbling endpoint cannot flood the log; drops() has the counts.
        level = logging.WARNING if self._drops[reason] == 1 else logging.DEBUG
        log.log(level, "tello: dropped a datagram: %s", reason)

    @property
    def state_port(self) -> int:
        """The local port the state arrives on (useful when configured as 0)."""
        with self._changed:
            return self._state_sock.getsockname()[1] if self._state_sock is not None else self._config.state_port
