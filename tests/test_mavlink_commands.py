"""MAVLink exchanges that cannot run away: one overall deadline per command, an emergency that
latches the link and never waits on its caller's thread, cancel(), and a second takeoff that keeps
control. On the bridge's clock, frozen where a deadline is the point, so no wall-clock slack."""

from __future__ import annotations

import contextlib
import threading
import time
from collections.abc import Callable, Iterator

import pytest
from fakes.clock import SteerableClock
from fakes.fake_vehicle import FORCE_MAGIC
from fakes.harnesses import MavlinkHarness
from pymavlink.dialects.v20 import ardupilotmega as mav

from bridges.base import CommandInterrupted, CommandTimeout
from bridges.mavlink_protocol import Autopilot
from pose2drone.config import AppConfig
from pose2drone.types import Setpoint

AUTOPILOTS = pytest.mark.parametrize("autopilot", list(Autopilot), ids=lambda a: a.value)
HANG_GUARD_S = 10.0  # a call still running after this has hung; no timing rule rests on it


class Call:
    """A bridge call on a thread of its own, with what it raised."""

    def __init__(self, call: Callable[[], None]) -> None:
        self.error: BaseException | None = None
        self.returned = threading.Event()

        def run() -> None:
            try:
                call()
            except BaseException as exc:  # noqa: BLE001 - the test inspects it
                self.error = exc
            self.returned.set()

        self.thread = threading.Thread(target=run, daemon=True)
        self.thread.start()

    def outcome(self) -> BaseException | None:
        assert self.returned.wait(HANG_GUARD_S), "the call hung"
        return self.error


def commands(rig: MavlinkHarness, since: float = 0.0) -> list[object]:
    return [r.msg for r in rig.fake.messages("COMMAND_LONG") if r.t >= since
            and r.msg.command != mav.MAV_CMD_SET_MESSAGE_INTERVAL]  # type: ignore[attr-defined]  # fmt: skip


def is_force_disarm(msg: object) -> bool:
    return (msg.command, msg.param1, msg.param2) == (mav.MAV_CMD_COMPONENT_ARM_DISARM, 0, FORCE_MAGIC)  # type: ignore[attr-defined]


@contextlib.contextmanager
def arm_held(autopilot: Autopilot, knob: str) -> Iterator[tuple[MavlinkHarness, SteerableClock]]:
    """Connected to a fake that holds every arm request by `knob`, its `unanswered` (never acked)
    or `in_progress` (MAV_RESULT_IN_PROGRESS forever) set; the bridge's clock still running."""
    clock = SteerableClock()
    with MavlinkHarness(autopilot, clock=clock) as rig:
        getattr(rig.fake, knob).add(mav.MAV_CMD_COMPONENT_ARM_DISARM)
        rig.backend.connect()
        yield rig, clock


def got(rig: MavlinkHarness, command: int) -> Callable[[], bool]:
    return lambda: any(m.command == command for m in commands(rig))  # type: ignore[attr-defined]


@AUTOPILOTS
def test_a_takeoff_asked_after_the_emergency_sends_nothing_and_nothing_flies(autopilot: Autopilot) -> None:
    """Before the fix, ArduPilot's fake ended airborne: the takeoff read the emergency count when
    it started, after the emergency, and flew."""
    with MavlinkHarness(autopilot) as rig:
        rig.backend.connect()
        rig.backend.emergency()
        with pytest.raises(CommandInterrupted, match="emergency"):
            rig.backend.takeoff()
        assert rig.wait_for(lambda: len(commands(rig)) >= 1)
        assert all(is_force_disarm(m) for m in commands(rig))  # no mode change, no arm, no takeoff
        assert not rig.fake.armed and rig.fake.height_m == 0.0


@AUTOPILOTS
def test_a_takeoff_asked_before_the_emergency_sends_nothing_after_it(autopilot: Autopilot) -> None:
    """The takeoff waits for an arm ack that never comes; its retries would follow the emergency."""
    with arm_held(autopilot, "unanswered") as (rig, _):
        takeoff = Call(rig.backend.takeoff)
        assert rig.wait_for(got(rig, mav.MAV_CMD_COMPONENT_ARM_DISARM), HANG_GUARD_S)
        rig.backend.emergency()
        assert isinstance(takeoff.outcome(), CommandInterrupted)
        disarms = lambda: [r.t for r in rig.fake.messages("COMMAND_LONG") if is_force_disarm(r.msg)]  # noqa: E731
        assert rig.wait_for(disarms)
        disarm_t = disarms()[0]
        rig.fake.unanswered.clear()  # an arm retry, had one left, would now be obeyed
        time.sleep(3 * rig.config.ack_timeout_s)  # the retries' own pace: any would have gone by now
        assert all(is_force_disarm(m) for m in commands(rig, since=disarm_t))
        assert not rig.fake.armed


@AUTOPILOTS
def test_in_progress_forever_fails_the_command_at_its_overall_deadline(autopilot: Autopilot) -> None:
    with arm_held(autopilot, "in_progress") as (rig, clock):
        overall_s = (1 + rig.config.retries) * rig.config.ack_timeout_s
        t0 = clock.freeze()
        takeoff = Call(rig.backend.takeoff)
        link = rig.backend._link
        assert rig.wait_for(lambda: link._acks.get(mav.MAV_CMD_COMPONENT_ARM_DISARM, (0, 0))[0] >= 1, HANG_GUARD_S)
        clock.set(t0 + overall_s - 0.001)
        link.wake()
        assert not takeoff.returned.wait(0.2)  # IN_PROGRESS holds it up to the deadline, not less
        clock.set(t0 + overall_s + 0.001)
        link.wake()
        error = takeoff.outcome()
        assert isinstance(error, CommandTimeout) and "IN_PROGRESS at its overall deadline" in str(error)
        arms = [m for m in commands(rig) if m.command == mav.MAV_CMD_COMPONENT_ARM_DISARM]  # type: ignore[attr-defined]
        assert len(arms) == 1  # IN_PROGRESS: the vehicle has it, no resend


@AUTOPILOTS
def test_emergency_returns_at_once_against_a_vehicle_that_answers_in_progress_forever(
    autopilot: Autopilot, record_property: Callable[[str, object], None]
) -> None:
    """On the bridge's clock frozen: had emergency() waited for its ack on this thread, it could
    never return, for no deadline of its could ever pass."""
    clock = SteerableClock()
    with MavlinkHarness(autopilot, clock=clock) as rig:
        rig.backend.connect()
        rig.backend.takeoff()
        rig.fake.in_progress.add(mav.MAV_CMD_COMPONENT_ARM_DISARM)
        clock.freeze()
        started = time.perf_counter()
        emergency = Call(rig.backend.emergency)
        assert emergency.outcome() is None
        record_property("emergency_return_s", round(time.perf_counter() - started, 4))
        record_property("control_tick_s", 1.0 / AppConfig().control_hz)
        assert rig.wait_for(lambda: any(is_force_disarm(m) for m in commands(rig)))


@AUTOPILOTS
def test_cancel_abandons_the_command_sends_nothing_and_a_land_goes_out_at_once(autopilot: Autopilot) -> None:
    with arm_held(autopilot, "unanswered") as (rig, clock):
        clock.freeze()  # the arm's deadline never comes: only cancel() can end the wait
        takeoff = Call(rig.backend.takeoff)
        assert rig.wait_for(got(rig, mav.MAV_CMD_COMPONENT_ARM_DISARM), HANG_GUARD_S)
        sent = len(commands(rig))
        rig.backend.cancel()
        error = takeoff.outcome()
        assert isinstance(error, CommandInterrupted) and "cancel()" in str(error)
        assert len(commands(rig)) == sent  # cancel() sent nothing
        rig.backend.land()  # not latched: the land is asked and answered
        last = commands(rig)[-1]
        land_mode = 6 if autopilot is Autopilot.PX4 else 9  # PX4 AUTO sub mode LAND; Copter mode LAND
        assert last.command == mav.MAV_CMD_DO_SET_MODE and land_mode in (int(last.param2), int(last.param3))  # type: ignore[attr-defined]


@AUTOPILOTS
def test_a_second_takeoff_keeps_control_and_sends_nothing(autopilot: Autopilot) -> None:
    with MavlinkHarness(autopilot) as rig:
        rig.backend.connect()
        rig.backend.takeoff()
        sent = len(commands(rig))
        rig.fake.deny[mav.MAV_CMD_NAV_TAKEOFF] = mav.MAV_RESULT_DENIED  # a second try would now fail
        rig.backend.takeoff()
        assert len(commands(rig)) == sent
        t = time.monotonic()
        rig.backend.send(Setpoint(forward=0.7))
        assert rig.wait_for(lambda: any(sp.forward == pytest.approx(0.7) for ts, sp in rig.wire_setpoints() if ts >= t))
