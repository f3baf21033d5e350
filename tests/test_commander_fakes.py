"""The commander and the command runner through the whole loop on the bridges, against the fake
Tello, fake PX4 and fake ArduPilot on loopback (issue 21's acceptance 1 to 5): the Loop
(controller, supervisor, commander) ticks on the bridge's clock, the runner thread carries its
rulings to the bridge, and the fake records what reached it. A slow takeoff is the fake's: the
Tello answers takeoff once done (`takeoff_s`, as a real Tello does), the MAVLink fake climbs at
CLIMB_MPS. Waits are for events (what the fake received, the runner going idle), with a bound
that is only a hang guard; the one wall-clock figure is the issue's own: 0.5 s from L to the land.
The emergency's one tick is the time the tick spent blocked, its queueing for a core left out."""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator
from dataclasses import replace

import pytest
from pymavlink.dialects.v20 import ardupilotmega as mav

from fakes.harnesses import HARNESS_NAMES, TAKEOFF_HEIGHT_M, Harness, MavlinkHarness, TelloHarness, make_harness
from pose2drone.config import Config
from pose2drone.control.commander import Phase, Verdict
from pose2drone.control.modes import Command, Key
from pose2drone.runtime.command_runner import CommandRunner
from pose2drone.runtime.loop import ControlOutput, Loop
from pose2drone.types import Observation

CONFIG = Config()
WAIT_S = 30.0  # a hang guard, never a pace
LAND_REACHES_S = 0.5  # the bound from the key to the land on the wire


class Flying:
    """The whole loop on one fake's bridge, with the runner's thread."""

    def __init__(self, harness: Harness, config: Config = CONFIG) -> None:
        self.harness = harness
        self.runner = CommandRunner(harness.backend)
        self.loop = Loop(config, harness.backend, self.runner)

    def __enter__(self) -> Flying:
        self.harness.__enter__()
        self.harness.backend.connect()
        self.runner.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.runner.stop()
        self.harness.__exit__()

    def tick(self, *keys: Key) -> ControlOutput:
        """One tick now, the user seen in a frame captured now (a takeoff needs a fresh one)."""
        t = time.monotonic()
        out, _ = self.loop.tick(t, Observation(t, 0.0, 0.0, 200.0), list(keys))
        return out


def slow_takeoff(name: str, monkeypatch: pytest.MonkeyPatch, seconds: float) -> Harness:
    """A fake whose takeoff takes `seconds`, the bridge's deadline well past it."""
    if name == "tello":
        harness = make_harness(name, motion_timeout_s=seconds + 10.0)
        harness.fake.takeoff_s = seconds  # type: ignore[attr-defined]
        return harness
    monkeypatch.setattr("fakes.fake_vehicle.CLIMB_MPS", TAKEOFF_HEIGHT_M / seconds)
    return make_harness(name, takeoff_timeout_s=seconds + 10.0)


def takeoff_times(harness: Harness, starts: bool = False) -> list[float]:
    """When each takeoff reached the fake; with `starts`, on MAVLink every arm and mode change too
    (nothing that starts a flight may follow the emergency)."""
    if isinstance(harness, TelloHarness):
        with harness.fake._lock:
            return [t for t, data in harness.fake.received if data == b"takeoff"]
    assert isinstance(harness, MavlinkHarness)
    kinds = {mav.MAV_CMD_NAV_TAKEOFF, *((mav.MAV_CMD_DO_SET_MODE,) if starts else ())}
    return [r.t for r in harness.fake.messages("COMMAND_LONG")
            if r.msg.command in kinds  # type: ignore[attr-defined]
            or (starts and r.msg.command == mav.MAV_CMD_COMPONENT_ARM_DISARM and r.msg.param1 == 1)]  # type: ignore[attr-defined]


def land_times(harness: Harness, since: float) -> list[float]:
    """When each land reached the fake after `since` (MAVLink: a mode change, to LAND)."""
    if isinstance(harness, TelloHarness):
        with harness.fake._lock:
            return [t for t, data in harness.fake.received if data == b"land" and t >= since]
    assert isinstance(harness, MavlinkHarness)
    return [r.t for r in harness.fake.messages("COMMAND_LONG")
            if r.msg.command == mav.MAV_CMD_DO_SET_MODE and r.t >= since]  # type: ignore[attr-defined]


def taking_off(f: Flying) -> None:
    """T, and the takeoff on the wire, its call still in progress."""
    assert f.tick(Key.TAKEOFF).command is Command.TAKEOFF
    assert f.harness.wait_for(lambda: takeoff_times(f.harness), WAIT_S), "no takeoff reached the fake"
    assert f.loop.commander.phase is Phase.TAKING_OFF and not f.runner.idle


@pytest.fixture(params=HARNESS_NAMES)
def name(request: pytest.FixtureRequest) -> Iterator[str]:
    yield request.param


def test_t_then_space_during_a_slow_takeoff_lets_nothing_of_the_takeoff_out_after_the_emergency(
        name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    with Flying(slow_takeoff(name, monkeypatch, 5.0)) as f:
        taking_off(f)
        assert f.tick(Key.TAKEOFF).refused == "takeoff refused: a takeoff is already in progress"  # not queued
        f.tick(Key.EMERGENCY)
        assert f.runner.wait_idle(WAIT_S), "the takeoff was not cut short"
        assert f.tick(Key.TAKEOFF).refused == "takeoff refused: the emergency stop is latched: restart pose2drone to fly again"
        assert f.harness.wait_for(f.harness.emergency_times, WAIT_S), "no emergency reached the fake"
        assert f.harness.wait_for(lambda: not f.harness.motors_on(), WAIT_S)
        [stopped, *_] = f.harness.emergency_times()
        assert [t for t in takeoff_times(f.harness, starts=True) if t > stopped] == []
        assert f.loop.commander.phase is Phase.EMERGENCY


def test_t_t_sends_exactly_one_takeoff(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    with Flying(slow_takeoff(name, monkeypatch, 1.0)) as f:
        taking_off(f)
        assert f.tick(Key.TAKEOFF).refused == "takeoff refused: a takeoff is already in progress"
        assert f.runner.wait_idle(WAIT_S), "the takeoff never ended"
        f.tick()  # the runner's word: the takeoff returned
        assert f.loop.commander.phase is Phase.AIR
        assert f.tick(Key.TAKEOFF).refused == "takeoff refused: already in the air"
        assert f.runner.idle and len(takeoff_times(f.harness)) == 1


def test_a_land_during_a_20_s_takeoff_reaches_the_vehicle_within_half_a_second(
        name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    with Flying(slow_takeoff(name, monkeypatch, 20.0)) as f:
        taking_off(f)
        pressed = time.monotonic()
        out = f.tick(Key.LAND)
        assert [(r.verdict, r.send) for r in out.rulings] == [(Verdict.SUPERSEDE, Command.LAND)]
        assert f.harness.wait_for(lambda: land_times(f.harness, pressed), WAIT_S), "the land never reached the fake"
        assert land_times(f.harness, pressed)[0] - pressed <= LAND_REACHES_S
        assert f.loop.commander.phase is Phase.LANDING


def deny_land(harness: Harness, denied: bool) -> None:
    """The vehicle refuses to land, or stops refusing: the Tello answers "error", PX4 and
    ArduPilot deny their land mode."""
    if isinstance(harness, TelloHarness):
        refusals, land = harness.fake.error_replies, "land"
    else:
        assert isinstance(harness, MavlinkHarness)
        refusals, land = harness.fake.deny_modes, "AUTO_LAND" if harness.fake.autopilot == "px4" else "LAND"
    (refusals.add if denied else refusals.discard)(land)


def test_a_land_the_vehicle_denies_twice_is_asked_again_with_a_warning_each_time_and_lands(name: str) -> None:
    config = replace(CONFIG, safety=replace(CONFIG.safety, land_retry_s=0.1))  # asked again soon
    with Flying(make_harness(name), config) as f:
        assert f.tick(Key.TAKEOFF).command is Command.TAKEOFF
        assert f.runner.wait_idle(WAIT_S), "the takeoff never ended"
        f.tick()
        assert f.loop.commander.phase is Phase.AIR
        deny_land(f.harness, True)
        pressed = time.monotonic()
        out = f.tick(Key.LAND)
        warned = []
        guard = pressed + WAIT_S
        while f.loop.commander.phase is not Phase.GROUND and time.monotonic() < guard:
            assert f.runner.wait_idle(WAIT_S), "a land never ended"  # its answer before the next tick
            if len(land_times(f.harness, pressed)) == 2:  # denied twice: the third is let through
                deny_land(f.harness, False)
            time.sleep(1.0 / config.app.control_hz)  # the loop's pace, not a wait for anything
            out = f.tick()
            warned += [r.text for r in out.rulings if r.verdict is Verdict.WARN]
        assert f.loop.commander.phase is Phase.GROUND
        assert len(land_times(f.harness, pressed)) == 3
        assert len(warned) == 2 and all("did not land" in text for text in warned), warned
        # An autopilot reports on the ground a moment before it disarms itself.
        assert f.harness.wait_for(lambda: not f.harness.motors_on(), WAIT_S)


def unanswered_takeoff(name: str) -> Harness:
    """A fake that leaves the takeoff's first try unanswered (a reply lost), the bridge waiting 1 s for it."""
    if name == "tello":
        harness = make_harness(name, command_timeout_s=1.0, motion_timeout_s=1.0)
        harness.fake.unanswered.add("takeoff")  # type: ignore[attr-defined]
        return harness
    harness = make_harness(name, ack_timeout_s=1.0)
    harness.fake.ignore_first[mav.MAV_CMD_NAV_TAKEOFF] = 1  # type: ignore[attr-defined]
    return harness


def test_space_while_a_takeoff_waits_for_its_reply_lets_no_retry_of_it_out(name: str) -> None:
    with Flying(unanswered_takeoff(name)) as f:
        taking_off(f)
        f.tick(Key.EMERGENCY)
        assert f.runner.wait_idle(WAIT_S), "the takeoff was not cut short"
        assert f.harness.wait_for(f.harness.emergency_times, WAIT_S), "no emergency reached the fake"
        assert f.harness.wait_for(lambda: not f.harness.motors_on(), WAIT_S)
        [stopped, *_] = f.harness.emergency_times()
        f.tick()
        assert [t for t in takeoff_times(f.harness, starts=True) if t > stopped] == []
        assert f.loop.commander.phase is Phase.EMERGENCY


class BlockedTime:
    """How long the calling thread has spent blocked (asleep or waiting, not runnable) since it was
    made: wall time less its CPU time and its time queued for a core (Linux's schedstat), so a
    loaded machine's queueing is not counted as the code waiting."""

    def __init__(self) -> None:
        self._wall, self._cpu, self._queued = time.monotonic(), *self._schedstat()

    @staticmethod
    def _schedstat() -> tuple[float, float]:
        with open("/proc/thread-self/schedstat", encoding="ascii") as f:
            on_cpu_ns, queued_ns, _ = (int(v) for v in f.read().split())
        return on_cpu_ns / 1e9, queued_ns / 1e9

    def so_far(self) -> float:
        cpu, queued = self._schedstat()
        return (time.monotonic() - self._wall) - (cpu - self._cpu) - (queued - self._queued)


class InProgressForever(threading.Thread):
    """The vehicle answers `command` with MAV_RESULT_IN_PROGRESS every 0.1 s and never with a result
    (target system 0: every client takes it), as a busy autopilot may; its own ack is withheld."""

    def __init__(self, harness: Harness, command: int) -> None:
        super().__init__(name="in-progress-forever", daemon=True)
        self.fake = harness.fake  # type: ignore[attr-defined]
        self.fake.unanswered.add(command)
        self.command = command
        self.stopping = threading.Event()

    def __enter__(self) -> InProgressForever:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stopping.set()

    def run(self) -> None:
        while not self.stopping.wait(0.1):
            self.fake.send_message(mav.MAVLink_command_ack_message(self.command, mav.MAV_RESULT_IN_PROGRESS, 0, 0, 0, 0))


@pytest.mark.parametrize("autopilot", ["px4", "ardupilot"])
def test_a_takeoff_answered_in_progress_forever_fails_at_its_deadline(autopilot: str) -> None:
    harness = make_harness(autopilot)
    with Flying(harness) as f, InProgressForever(harness, mav.MAV_CMD_NAV_TAKEOFF):
        assert f.tick(Key.TAKEOFF).command is Command.TAKEOFF
        assert f.runner.wait_idle(6.0), "the takeoff never gave up"  # a guard: the harness's deadlines are 2 s
        f.tick()
        assert f.loop.commander.phase is Phase.GROUND


@pytest.mark.parametrize("autopilot", ["px4", "ardupilot"])
def test_the_emergency_returns_to_the_loop_within_one_tick_though_its_ack_never_comes(autopilot: str) -> None:
    harness = make_harness(autopilot)
    returned = threading.Event()
    raised: list[BaseException] = []
    with Flying(harness) as f, InProgressForever(harness, mav.MAV_CMD_COMPONENT_ARM_DISARM):
        f.tick()

        blocked: list[float] = []

        def tick() -> None:
            waited = BlockedTime()  # here, not before the thread starts: the tick alone is timed
            try:
                f.tick(Key.EMERGENCY)
            except BaseException as exc:  # noqa: BLE001 - asserted below, on the test's thread
                raised.append(exc)
            blocked.append(waited.so_far())
            returned.set()

        threading.Thread(target=tick, daemon=True).start()
        assert returned.wait(WAIT_S), "the tick never came back"
        assert raised == [] and blocked[0] <= 1.0 / CONFIG.app.control_hz
        assert f.harness.wait_for(f.harness.emergency_times, WAIT_S), "no emergency reached the fake"
