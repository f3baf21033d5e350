"""A real Tello's recorded flight, replayed on loopback: the stand-in for ../shared/data/tello/.

The recording (flight_log_2020-10-18.*, see that folder's README) holds the state strings a real
Tello sent, with their receive times, and the SDK exchange with each reply's time. The stand-in
answers each command with its recorded reply after its recorded delay, and plays the state
strings at their recorded times, each counted from the arrival here of the command it followed
in the recording (`command`, `takeoff`, `land`: the ones a bridge sends; the recording's
`forward 50`, ... a bridge flies as rc sticks, which get no reply). Where the bridge takes longer
between two of those than the pilot did, the last state string repeats at the recorded 10 Hz,
as a Tello keeps sending its state. A command the recording does not hold gets no reply.

Time is a fake clock the stand-in steps itself (`play_until`): to each next event, which it then
sends, and after each datagram (a state string or a reply) it waits until the bridge has dealt
with it (`delivered`), so each is judged at its own recorded time, however loaded the machine.
`h_offset_cm` shifts the barometric height of every state string (a drift).
"""

from __future__ import annotations

import re
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from fakes.clock import SteerableClock
from fakes.loopback import LoopbackEndpoint

ANCHORS = ("command", "takeoff", "land")
STATE_PERIOD_S = 0.1  # the recording's median gap between state strings
HANG_GUARD_S = 10.0  # the longest a step waits for the bridge, on the real clock: a hang, not a timing


@dataclass(frozen=True)
class RecordedState:
    anchor: str  # the command it followed
    offset_s: float  # after that command was sent
    text: str

    def field(self, key: str) -> float:
        match = re.search(rf"(?:^|;){key}:([^;]*)", self.text)
        assert match is not None, f"no {key} in {self.text!r}"
        return float(match.group(1))


@dataclass(frozen=True)
class RecordedReply:
    text: str
    delay_s: float


@dataclass(frozen=True)
class Recording:
    states: tuple[RecordedState, ...]
    replies: dict[str, RecordedReply]  # the first exchange of each command

    @classmethod
    def load(cls, folder: Path, name: str = "flight_log_2020-10-18") -> Recording:
        exchanges = [line.split("\t") for line in (folder / f"{name}.commands.txt").read_text().splitlines()]
        sent: list[tuple[float, str]] = []
        replies: dict[str, RecordedReply] = {}
        for (t, who, text), answer in zip(exchanges, exchanges[1:] + [["", "", ""]]):
            if who != "Station":
                continue
            sent.append((float(t), text))
            if answer[1] == "Tello" and text not in replies:
                replies[text] = RecordedReply(answer[2], float(answer[0]) - float(t))
        anchors = [(t, text) for t, text in sent if text in ANCHORS]
        states = []
        for line in (folder / f"{name}.states.txt").read_text().splitlines():
            t_text, text = line.split("\t")
            t = float(t_text)
            anchor_t, anchor = max((a for a in anchors if a[0] <= t), default=anchors[0])
            states.append(RecordedState(anchor, t - anchor_t, text))
        return cls(tuple(states), replies)


class TelloReplay(LoopbackEndpoint):
    def __init__(
        self,
        recording: Recording,
        clock: SteerableClock,
        delivered: Callable[[int], bool],
        h_offset_cm: int = 0,
    ) -> None:
        """delivered(n): whether the bridge has dealt with n datagrams from here (the pacing's signal)."""
        super().__init__("tello-replay", poll_s=0.005)
        self.recording = recording
        self.state_port = 0
        self._clock = clock
        self._delivered = delivered
        self._h_offset_cm = h_offset_cm
        self._changed = threading.Condition()
        self._client: tuple[str, int] | None = None
        self._anchored: dict[str, float] = {}  # command -> when it arrived here, on the clock
        self._outbox: list[tuple[float, str]] = []  # (due, reply)
        self._next = 0  # the next recorded state to play
        self._last_state_t = -float("inf")
        self._sent = 0  # datagrams sent: states and replies
        self.received: list[tuple[float, str]] = []  # (clock time, text) of every datagram
        self.unrecorded: list[str] = []  # commands the recording holds no reply for
        self.played: list[tuple[float, RecordedState]] = []  # (clock time, state) as sent

    # -- what tests call ----------------------------------------------------------------------

    def play_until(self, done: Callable[[], bool], after_state: Callable[[RecordedState], None] = lambda s: None,
                   max_steps: int = 5000) -> None:  # fmt: skip
        """Steps the clock from event to event until done(); after_state(s) runs once the bridge
        counted state s, with the clock still at its time."""
        for _ in range(max_steps):
            if done():
                return
            state = self._step()
            if state is not None:
                after_state(state)
        raise AssertionError(f"replay: not done after {max_steps} steps")

    def waiting(self) -> bool:
        """Whether the recording waits: played to its end, or to a command not yet sent."""
        with self._changed:
            states = self.recording.states
            return self._next >= len(states) or states[self._next].anchor not in self._anchored

    def arrival(self, command: str) -> float | None:
        """When `command` first arrived, on the clock."""
        with self._changed:
            return self._anchored.get(command)

    # -- the stand-in -----------------------------------------------------------------------------

    def _step(self) -> RecordedState | None:
        """Advance to the next event and send it; the state sent, if it was one."""
        with self._changed:
            if not self._changed.wait_for(lambda: self._client is not None, HANG_GUARD_S):
                raise AssertionError("replay: the bridge never sent `command`")
            client = self._client
            assert client is not None
            state_due, state, recorded = self._next_state()
            reply_due = min((due for due, _ in self._outbox), default=float("inf"))
            now = self._clock()
            if reply_due <= state_due:
                self._clock.set(max(now, reply_due))
                replies = [text for due, text in self._outbox if due <= reply_due]
                self._outbox = [entry for entry in self._outbox if entry[0] > reply_due]
                for text in replies:
                    self._sock.sendto(text.encode(), client)
                self._sent += len(replies)
                sent: RecordedState | None = None
            else:
                self._clock.set(max(now, state_due))
                self._next += recorded
                self._last_state_t = self._clock()
                self._sent += 1
                self.played.append((self._last_state_t, state))
                self._sock.sendto(self._shifted(state.text).encode() + b"\r\n", (client[0], self.state_port))
                sent = state
            count = self._sent
        deadline = time.monotonic() + HANG_GUARD_S
        while not self._delivered(count):
            assert time.monotonic() < deadline, "replay: the bridge did not take a datagram"
            time.sleep(0.001)
        return sent

    def _next_state(self) -> tuple[float, RecordedState, bool]:
        """The next state to send, when it is due, and whether it is the next recorded one (else
        the last one sent again, while its successor waits for a command that has not come)."""
        states = self.recording.states
        if self._next < len(states) and states[self._next].anchor in self._anchored:
            state = states[self._next]
            return self._anchored[state.anchor] + state.offset_s, state, True
        return self._last_state_t + STATE_PERIOD_S, self.played[-1][1], False

    def _shifted(self, text: str) -> str:
        if not self._h_offset_cm:
            return text
        return re.sub(r"(^|;)h:(-?\d+)", lambda m: f"{m.group(1)}h:{int(m.group(2)) + self._h_offset_cm}", text)

    def _loop(self) -> None:
        while not self._stop.is_set():
            try:
                data, source = self._sock.recvfrom(65535)
            except TimeoutError:
                continue
            except OSError:
                return
            text = data.decode("utf-8", "replace").strip()
            with self._changed:
                now = self._clock()
                self.received.append((now, text))
                if text.startswith("rc "):
                    continue  # sticks get no reply
                if text == "command":
                    self._client = source
                if text in ANCHORS:
                    self._anchored.setdefault(text, now)
                reply = self.recording.replies.get(text)
                if reply is None:
                    self.unrecorded.append(text)
                else:
                    self._outbox.append((now + reply.delay_s, reply.text))
                self._changed.notify_all()
