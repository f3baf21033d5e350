"""A real Tello's recorded flight (../shared/data/tello/) replayed to TelloBackend on loopback:
takeoff confirmed at its recorded "ok", in the air at every sample the range sensor shows it up,
the landing confirmed at touchdown, battery and height as recorded; also with the barometric
height drifted by -100 cm, which the old rule (flying exactly when h > 0) read as landed, and
through the whole loop mid-flight. Then the recording bent into faults: a land answered "ok"
at once, a descent that never ends, replies a millisecond past their deadline (docs/tello.md)."""

from __future__ import annotations

import contextlib
import threading
import time
from dataclasses import replace
from collections.abc import Callable

import pytest
from fakes.clock import SteerableClock
from fakes.loopback import LOOPBACK, free_udp_port
from fakes.tello_replay import HANG_GUARD_S, RecordedReply, RecordedState, Recording, TelloReplay

from bridges.base import CommandTimeout
from bridges.tello_udp import TelloBackend
from conftest import DATA
from pose2drone.runtime.command_runner import CommandRunner
from pose2drone.runtime.loop import ControlOutput, Loop
from pose2drone.config import Config, TelloConfig
from pose2drone.control.modes import Key, Mode
from pose2drone.control.safety import Action
from pose2drone.types import GestureEvent, Observation, Telemetry

AIRBORNE_TOF_CM = 40  # the acceptance's line: above it the range sensor shows the drone up


class Call:
    """A bridge call on its own thread: what and when (on the bridge's clock) it returned or raised."""

    def __init__(self, call: Callable[[], object], clock: SteerableClock) -> None:
        self.value: object = None
        self.returned_t: float | None = None
        self.error: BaseException | None = None
        self.raised_t: float | None = None
        self.started_t = clock()  # no later than the bridge starts counting its deadline
        self._done = threading.Event()

        def run() -> None:
            try:
                self.value = call()
                self.returned_t = clock()
            except BaseException as exc:  # noqa: BLE001 - the test reads it
                self.error, self.raised_t = exc, clock()
            finally:
                self._done.set()

        threading.Thread(target=run, daemon=True).start()

    def done(self) -> bool:
        return self._done.is_set()

    def result(self) -> float:
        assert self._done.wait(HANG_GUARD_S), "the call hung"
        if self.error is not None:
            raise self.error
        assert self.returned_t is not None
        return self.returned_t


@pytest.fixture(scope="module")
def recording() -> Recording:
    return Recording.load(DATA / "tello")


def replay_rig(recording: Recording, h_offset_cm: int = 0,
               **config: object) -> tuple[TelloReplay, TelloBackend, SteerableClock]:  # fmt: skip
    """config: TelloConfig fields over the default Tello's (the recording holds no streamon)."""
    clock = SteerableClock()
    clock.freeze()
    holder: list[TelloBackend] = []
    replay = TelloReplay(recording, clock, delivered=lambda n: holder[0].datagrams_handled >= n,
                         h_offset_cm=h_offset_cm)  # fmt: skip
    replay.state_port = free_udp_port()  # chosen once the stand-in holds its own port
    tello_config = TelloConfig(host=LOOPBACK, command_port=replay.port, local_host=LOOPBACK,
                               state_port=replay.state_port, stream_video=False, **config)  # type: ignore[arg-type]
    holder.append(TelloBackend(tello_config, clock=clock))
    return replay, holder[0], clock


def touchdown_index(recording: Recording) -> int:
    """The first state after the land command whose range reads the ground, as before takeoff."""
    ground_cm = recording.states[0].field("tof")
    return next(i for i, s in enumerate(recording.states) if s.anchor == "land" and s.field("tof") <= ground_cm)


def fly_the_recording(recording: Recording, h_offset_cm: int) -> dict[str, object]:
    replay, backend, clock = replay_rig(recording, h_offset_cm)
    samples: list[tuple[RecordedState, Telemetry]] = []

    def observe(state: RecordedState) -> None:
        samples.append((state, backend.telemetry()))

    touchdown = recording.states[touchdown_index(recording)]
    with replay, contextlib.closing(backend):  # not `with backend`: it would connect on this thread
        connect = Call(backend.connect, clock)
        replay.play_until(connect.done, observe)
        connect.result()
        takeoff = Call(backend.takeoff, clock)
        replay.play_until(takeoff.done, observe)
        takeoff_t = takeoff.result()
        replay.play_until(lambda: replay.played[-1][1].anchor == "takeoff" and replay.waiting(), observe)
        land = Call(backend.land, clock)
        replay.play_until(lambda: replay.played[-1][1] is recording.states[touchdown_index(recording) - 1], observe)
        land_pending_before_touchdown = not land.done()
        replay.play_until(lambda: replay.played[-1][1] is touchdown, observe)
        land.result()
        replay.play_until(lambda: replay.played[-1][1] is recording.states[-1] and replay.waiting(), observe)
        for _ in range(5):  # and on, after the recording ended: the Tello keeps sending its last state
            replay.play_until(lambda n=len(samples): len(samples) > n, observe)
        return dict(samples=samples, takeoff_t=takeoff_t, takeoff_sent=replay.arrival("takeoff"),
                    land_pending_before_touchdown=land_pending_before_touchdown, unrecorded=list(replay.unrecorded),
                    drops=backend.drops())  # fmt: skip


@pytest.mark.parametrize("h_offset_cm", [0, -100])
def test_the_recorded_flight_reads_as_flown(recording: Recording, h_offset_cm: int) -> None:
    flown = fly_the_recording(recording, h_offset_cm)
    samples: list[tuple[RecordedState, Telemetry]] = flown["samples"]  # type: ignore[assignment]
    # Takeoff confirmed, and not before its recorded "ok".
    assert flown["takeoff_t"] >= flown["takeoff_sent"] + recording.replies["takeoff"].delay_s  # type: ignore[operator]
    # Landing confirmed at touchdown: not one sample before it.
    assert flown["land_pending_before_touchdown"]
    for state, telemetry in samples:  # each judged at its own time: the telemetry is that state's
        assert telemetry.extra["tof"] == state.field("tof") and telemetry.link_alive
        assert telemetry.battery_pct == state.field("bat")
        assert telemetry.height_m == pytest.approx((state.field("h") + h_offset_cm) / 100)
        assert telemetry.range_m == pytest.approx(state.field("tof") / 100)
    after_takeoff = [(s, t) for s, t in samples if s.anchor in ("takeoff", "land")]
    ground_while_up = [s for s, t in after_takeoff if s.field("tof") > AIRBORNE_TOF_CM and not t.in_air]
    touched = samples.index(next((s, t) for s, t in samples if s is recording.states[touchdown_index(recording)]))
    air_after_touchdown = [s for s, t in samples[touched:] if t.in_air]
    assert len(after_takeoff) > 150 and len(samples) - touched > 10  # the flight and the rest on the ground
    assert ground_while_up == [] and air_after_touchdown == []
    assert not [s for s, t in samples if s.anchor == "command" and t.in_air]  # on the ground before takeoff
    assert flown["unrecorded"] == []  # the bridge asked nothing the real Tello was not asked


# -- land and deadlines, on the recording ------------------------------------------------------------


def answered_at_once(recording: Recording, command: str) -> Recording:
    """The recording with `command` answered "ok" on arrival, as a Tello that says it before it does."""
    return replace(recording, replies={**recording.replies, command: RecordedReply("ok", 0.0)})


def sent_on_a_still_clock(replay: TelloReplay, backend_call: Callable[[], object], command: str,
                          clock: SteerableClock) -> Call:  # fmt: skip
    """Starts the call and waits, the clock standing, until `command` reached the stand-in: the
    bridge's send and the stand-in's arrival then share one instant, so deadlines are exact."""
    replay.play_until(lambda: clock() >= replay.received[-1][0] + 0.2)  # past the quiet gap
    seen = len([text for _, text in replay.received if text == command])
    call = Call(backend_call, clock)
    deadline = time.monotonic() + HANG_GUARD_S
    while len([text for _, text in replay.received if text == command]) == seen:
        assert time.monotonic() < deadline, f"{command} never went"
        time.sleep(0.001)
    return call


def taken_off(replay: TelloReplay, backend: TelloBackend, clock: SteerableClock) -> None:
    """Connected, and the takeoff confirmed at its recorded "ok", the clock standing there: the
    recording's hover lies ahead whatever the machine's load (a replay stepped on while the call
    was returning could play it all)."""
    connect = Call(backend.connect, clock)
    replay.play_until(connect.done)
    connect.result()
    takeoff = Call(backend.takeoff, clock)
    delay_s = replay.recording.replies["takeoff"].delay_s
    # Up to the "ok", sent and handled: from there the call returns without the clock moving.
    replay.play_until(lambda: (sent_t := replay.arrival("takeoff")) is not None and clock() >= sent_t + delay_s)
    takeoff.result()


def connected_in_the_air(replay: TelloReplay, backend: TelloBackend, clock: SteerableClock) -> None:
    taken_off(replay, backend, clock)
    replay.play_until(lambda: replay.played[-1][1].anchor == "takeoff" and replay.waiting())


def test_a_land_answered_ok_at_once_in_the_air_returns_only_at_touchdown(recording: Recording) -> None:
    replay, backend, clock = replay_rig(answered_at_once(recording, "land"))
    before_touchdown, touchdown = recording.states[touchdown_index(recording) - 1: touchdown_index(recording) + 1]
    with replay, contextlib.closing(backend):
        connected_in_the_air(replay, backend, clock)
        land = Call(backend.land, clock)
        replay.play_until(lambda: replay.played[-1][1] is before_touchdown)
        assert not land.done() and backend.telemetry().in_air  # "ok" long since, the range still high
        replay.play_until(land.done)
        returned_t = land.result()
    ok_t = replay.arrival("land")
    touchdown_t = next(t for t, s in replay.played if s is touchdown)
    assert ok_t is not None and touchdown_t - ok_t > 1.0  # the "ok" came seconds before touchdown
    assert returned_t >= touchdown_t


def test_a_land_answered_ok_at_once_that_never_touches_down_fails_at_its_deadline(recording: Recording) -> None:
    """The recording cut in the descent: the Tello keeps sending its last state, still 1 m up."""
    first_land = next(i for i, s in enumerate(recording.states) if s.anchor == "land")
    cut = replace(answered_at_once(recording, "land"), states=recording.states[: first_land + 3])
    assert cut.states[-1].field("tof") > AIRBORNE_TOF_CM
    timeout_s = 10.0  # longer than the recorded takeoff's 8.7 s, which uses the same window
    replay, backend, clock = replay_rig(cut, motion_timeout_s=timeout_s, retries=0)
    with replay, contextlib.closing(backend):
        connected_in_the_air(replay, backend, clock)
        land = Call(backend.land, clock)
        replay.play_until(land.done)
        with pytest.raises(CommandTimeout, match="land: not confirmed by the state stream"):
            land.result()
        assert backend.telemetry().in_air
    assert land.raised_t is not None and land.raised_t >= land.started_t + timeout_s  # one deadline, from the call
    assert [text for _, text in replay.received].count("land") == 1  # after its "ok", no second land


@pytest.mark.parametrize("margin_s", [-0.001, 0.001])
def test_a_reply_a_millisecond_past_its_deadline_is_late_and_never_the_answer(recording: Recording,
                                                                             margin_s: float) -> None:  # fmt: skip
    """`command` is answered after its recorded 29 ms; its window closes 1 ms before or after."""
    delay_s = recording.replies["command"].delay_s
    replay, backend, clock = replay_rig(recording, command_timeout_s=delay_s + margin_s, retries=0)
    with replay, contextlib.closing(backend):
        connect = Call(backend.connect, clock)  # connect_timeout_s: the default's 2 s
        replay.play_until(connect.done)
        connect.result()
        query = sent_on_a_still_clock(replay, lambda: backend.query("command"), "command", clock)
        replay.play_until(query.done)
        if margin_s > 0:
            query.result()
            assert query.value == "ok" and "late_reply" not in backend.drops()
            return
        with pytest.raises(CommandTimeout):
            query.result()
        replay.play_until(lambda: backend.drops().get("late_reply") == 1)


def test_the_recorded_takeoff_ok_a_millisecond_late_is_dropped_and_the_state_decides(recording: Recording) -> None:
    delay_s = recording.replies["takeoff"].delay_s
    replay, backend, clock = replay_rig(recording, motion_timeout_s=delay_s - 0.001, retries=0)
    with replay, contextlib.closing(backend):
        connect = Call(backend.connect, clock)
        replay.play_until(connect.done)
        connect.result()
        takeoff = sent_on_a_still_clock(replay, backend.takeoff, "takeoff", clock)
        replay.play_until(takeoff.done)
        takeoff.result()  # at its deadline the state shows it up: done, without its "ok"
        replay.play_until(lambda: backend.drops().get("late_reply") == 1)
        assert backend.telemetry().in_air


# -- the whole loop, mid-flight, on a drifted barometer ----------------------------------------------


def test_a_drifted_barometer_mid_flight_lets_the_maneuver_and_follower_carry_on_and_admits_no_takeoff(
    recording: Recording,
) -> None:
    """h at -100 cm all through the hover: the old rule (flying exactly when h > 0) read landed,
    and the loop then dropped the maneuver and the follower, hovered, and admitted a takeoff."""
    replay, backend, clock = replay_rig(recording, h_offset_cm=-100)
    runner = CommandRunner(backend)  # never started: whatever the loop carries stays queued
    loop = Loop(Config(), backend, runner, mode=Mode.FOLLOW_GESTURE)
    ticks: list[tuple[RecordedState, ControlOutput, Telemetry]] = []

    def tick(state: RecordedState) -> None:
        t = clock()
        gesture = GestureEvent("Cw", t) if not ticks else None  # shown once, at the first tick aloft
        user = Observation(t, offset_x=0.15, offset_y=0.0, distance_cm=200.0, gesture=gesture)
        keys = [Key.TAKEOFF] if len(ticks) == 40 else []
        out, telemetry = loop.tick(t, user, keys)
        ticks.append((state, out, telemetry))

    with replay, contextlib.closing(backend):
        taken_off(replay, backend, clock)
        replay.play_until(lambda: replay.played[-1][1].anchor == "takeoff" and replay.waiting(), tick)
    assert len(ticks) > 50 and all(s.field("h") - 100 < 0 for s, _, _ in ticks)  # all below zero
    assert all(tel.in_air for _, _, tel in ticks)  # so the recorder never sees "landed" either
    assert all(out.action is Action.FLY for _, out, _ in ticks), {out.reason for _, out, _ in ticks}
    flying = [out.maneuver for _, out, _ in ticks]
    turned = flying.index(None)  # the quarter turn ran to its own end, then the follower flies
    assert turned > 10 and set(flying[:turned]) == {"Cw"} and set(flying[turned:]) == {None}
    assert all(out.requested.yaw_rate_dps > 0 for _, out, _ in ticks[turned:])  # towards the user, right
    refused = [out.refused for _, out, _ in ticks if out.refused]
    assert refused == ["takeoff refused: already in the air"] and runner.idle  # nothing carried
