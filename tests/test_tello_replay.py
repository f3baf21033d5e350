"""A real Tello's recorded flight (../shared/data/tello/) replayed to TelloBackend on loopback:
takeoff confirmed at its recorded "ok", in the air at every sample the range sensor shows it up,
the landing confirmed at touchdown, battery and height as recorded; also with the barometric
height drifted by -100 cm, which the old rule (flying exactly when h > 0) read as landed."""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Callable

import pytest
from fakes.clock import SteerableClock
from fakes.loopback import LOOPBACK, free_udp_port
from fakes.tello_replay import HANG_GUARD_S, RecordedState, Recording, TelloReplay

from bridges.tello_udp import TelloBackend
from conftest import DATA
from pose2drone.config import TelloConfig
from pose2drone.types import Telemetry

AIRBORNE_TOF_CM = 40  # the acceptance's line: above it the range sensor shows the drone up


class Call:
    """A bridge call on its own thread; when it returned on the bridge's clock, or what it raised."""

    def __init__(self, call: Callable[[], None], clock: SteerableClock) -> None:
        self.returned_t: float | None = None
        self.error: BaseException | None = None
        self._done = threading.Event()

        def run() -> None:
            try:
                call()
                self.returned_t = clock()
            except BaseException as exc:  # noqa: BLE001 - the test reads it
                self.error = exc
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


def replay_rig(recording: Recording, h_offset_cm: int = 0) -> tuple[TelloReplay, TelloBackend, SteerableClock]:
    clock = SteerableClock()
    clock.freeze()
    holder: list[TelloBackend] = []
    replay = TelloReplay(recording, clock, delivered=lambda n: holder[0].states_received >= n, h_offset_cm=h_offset_cm)
    replay.state_port = free_udp_port()  # chosen once the stand-in holds its own port
    config = TelloConfig(host=LOOPBACK, command_port=replay.port, local_host=LOOPBACK, state_port=replay.state_port,
                         stream_video=False)  # the recording holds no streamon; the rest is the default Tello's
    holder.append(TelloBackend(config, clock=clock))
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
