"""The backend contract, run against every bridge and its fake endpoint on loopback."""

from __future__ import annotations

import math
import threading
import time

import pytest
from fakes.clock import SteerableClock
from fakes.harnesses import HARNESS_NAMES, Harness, Pose, make_harness

from bridges.base import Backend, BackendError, CommandDenied, ConnectFailed, NotConnected
from pose2drone.types import HOVER, Setpoint


@pytest.fixture(params=HARNESS_NAMES)
def rig(request: pytest.FixtureRequest):  # type: ignore[no-untyped-def]
    with make_harness(request.param) as harness:
        yield harness


@pytest.fixture
def flying(rig: Harness) -> Harness:
    rig.backend.connect()
    rig.backend.takeoff()
    assert rig.wait_for(lambda: rig.backend.telemetry().in_air)
    return rig


def wire_since(rig: Harness, t0: float) -> list[Setpoint]:
    return [sp for t, sp in rig.wire_setpoints() if t >= t0]


def zeros_from(rig: Harness, t0: float, count: int = 4) -> list[Setpoint]:
    """The wire from the first zero setpoint after t0 on, once `count` have gone: after a call that
    zeroes the stream, one motion setpoint may still have been on its way, never one after a zero."""
    def after_first_zero() -> list[Setpoint]:
        since = wire_since(rig, t0)
        first = next((i for i, sp in enumerate(since) if sp.is_zero), None)
        return [] if first is None else since[first:]

    assert rig.wait_for(lambda: len(after_first_zero()) >= count), "no zero setpoint streamed"
    return after_first_zero()


def test_handshake_gives_live_telemetry_of_the_right_vehicle(rig: Harness) -> None:
    assert isinstance(rig.backend, Backend)
    rig.backend.connect()
    telemetry = rig.backend.telemetry()
    assert telemetry.link_alive
    assert telemetry.vehicle == rig.vehicle
    assert 0 < telemetry.battery_pct <= 100
    assert not telemetry.in_air and not rig.motors_on()


def test_takeoff_flies_and_nothing_moves_before_it(rig: Harness) -> None:
    rig.backend.connect()
    rig.backend.send(Setpoint(forward=1.0))
    time.sleep(0.2)
    assert all(sp.is_zero for _, sp in rig.wire_setpoints()), "motion on the wire while on the ground"
    rig.backend.takeoff()
    assert rig.wait_for(lambda: rig.backend.telemetry().in_air)
    assert rig.backend.telemetry().height_m > 0.5
    assert rig.motors_on()


AXES = {
    # setpoint, the pose change it must cause (north, east, height, yaw; sign only)
    "forward": (Setpoint(forward=0.5), (1, 0, 0, 0)),
    "backward": (Setpoint(forward=-0.5), (-1, 0, 0, 0)),
    "right": (Setpoint(right=0.5), (0, 1, 0, 0)),
    "left": (Setpoint(right=-0.5), (0, -1, 0, 0)),
    "up": (Setpoint(up=0.4), (0, 0, 1, 0)),
    "down": (Setpoint(up=-0.4), (0, 0, -1, 0)),
    "clockwise": (Setpoint(yaw_rate_dps=45.0), (0, 0, 0, 1)),
    "counter-clockwise": (Setpoint(yaw_rate_dps=-45.0), (0, 0, 0, -1)),
}


@pytest.fixture(scope="module", params=HARNESS_NAMES)
def airborne(request: pytest.FixtureRequest):  # type: ignore[no-untyped-def]
    """One flight shared by the axis tests (each measures its own change in the body frame)."""
    with make_harness(request.param) as harness:
        harness.backend.connect()
        harness.backend.takeoff()
        assert harness.wait_for(lambda: harness.backend.telemetry().in_air)
        yield harness


def body_motion(before: Pose, after: Pose) -> tuple[float, float, float, float]:
    """forward, right, up and clockwise turn since `before`, in the heading `before` had."""
    heading = math.radians(before.yaw_deg)
    north, east = after.north_m - before.north_m, after.east_m - before.east_m
    return (north * math.cos(heading) + east * math.sin(heading),
            -north * math.sin(heading) + east * math.cos(heading),
            after.height_m - before.height_m, after.yaw_deg - before.yaw_deg)  # fmt: skip


@pytest.mark.parametrize("axis", list(AXES))
def test_setpoint_signs_and_scaling_on_every_axis(airborne: Harness, axis: str) -> None:
    flying = airborne
    setpoint, expected = AXES[axis]
    zeros_from(flying, time.monotonic())  # the previous axis' hold is on the wire
    before = flying.pose()
    t0 = time.monotonic()
    flying.backend.send(setpoint)
    thresholds = (0.1, 0.1, 0.08, 8.0)
    axis_index = next(i for i, sign in enumerate(expected) if sign)
    assert flying.wait_for(  # flown in the right direction until clearly moved, however long that takes
        lambda: body_motion(before, flying.pose())[axis_index] * expected[axis_index] > thresholds[axis_index], 3.0
    ), f"{axis}: moved {body_motion(before, flying.pose())}"
    flying.backend.hold()
    sent = [sp for sp in wire_since(flying, t0) if not sp.is_zero]
    assert sent, "the setpoint never reached the wire"
    for name, step in zip(("forward", "right", "up", "yaw_rate_dps"), vars(flying.resolution).values()):
        assert getattr(sent[0], name) == pytest.approx(getattr(setpoint, name), abs=step / 2 + 1e-9), name
    moved = body_motion(before, flying.pose())
    for delta, sign, threshold in zip(moved, expected, thresholds):
        if sign:
            assert delta * sign > threshold, f"{axis}: moved {moved}"
        else:
            assert abs(delta) < threshold, f"{axis}: moved {moved}"


def test_streams_the_latest_setpoint_at_its_fixed_rate(flying: Harness) -> None:
    t0 = time.monotonic()
    flying.backend.send(Setpoint(forward=0.2))
    flying.backend.send(Setpoint(right=0.3))
    newest = lambda: [t for t, sp in flying.wire_setpoints() if t >= t0 and sp.right > 0]  # noqa: E731
    assert flying.wait_for(lambda: len(newest()) >= 12, 3.0)
    times = newest()
    # The bridge's rate on average (a loaded machine may delay one), and never a gap near what the
    # vehicles give up on: PX4 leaves OFFBOARD below 2 Hz (docs.px4.io, Offboard Mode).
    assert (len(times) - 1) / (times[-1] - times[0]) >= 0.8 * flying.rate_hz
    assert max(b - a for a, b in zip(times, times[1:])) < 0.5
    last = flying.wire_setpoints()[-1][1]
    assert last.right == pytest.approx(0.3, abs=0.01) and last.forward == 0.0


def test_hold_puts_zero_on_the_wire_and_stops_the_vehicle(flying: Harness) -> None:
    flying.backend.send(Setpoint(forward=0.6))
    assert flying.wait_for(lambda: flying.pose().north_m > 0.05)
    t0 = time.monotonic()
    flying.backend.hold()
    after = zeros_from(flying, t0)
    assert all(sp.is_zero for sp in after)
    held = flying.pose()  # the zero has arrived: it stands still from here
    assert flying.wait_for(lambda: len(zeros_from(flying, t0)) >= len(after) + 4)
    assert abs(flying.pose().north_m - held.north_m) < 0.02


def test_land_brings_it_down_and_stops_streaming(flying: Harness) -> None:
    flying.backend.send(Setpoint(forward=0.3))
    flying.backend.land()
    assert flying.wait_for(lambda: not flying.backend.telemetry().in_air)
    assert flying.pose().height_m < 0.05
    t0 = time.monotonic()
    flying.backend.send(Setpoint(forward=0.5))
    time.sleep(0.3)
    assert not [sp for sp in wire_since(flying, t0) if not sp.is_zero]


def test_emergency_reaches_the_wire_at_once_and_stops_the_motors(flying: Harness) -> None:
    flying.backend.send(Setpoint(up=0.2))
    assert not flying.emergency_times()  # so the one seen next is this call's (no clock compared)
    flying.backend.emergency()
    returned = time.monotonic()
    assert flying.wait_for(lambda: bool(flying.emergency_times()), 1.0)
    assert flying.emergency_times()[0] <= returned  # on the wire within the call, not left to a thread
    assert flying.wait_for(lambda: not flying.motors_on(), 1.0)
    time.sleep(0.1)  # a motion setpoint would have gone by now
    # Both bridges stop their stream before the emergency leaves: nothing of it follows.
    assert not [sp for t, sp in flying.wire_setpoints() if t > flying.emergency_times()[0] and not sp.is_zero]


@pytest.mark.parametrize("name", HARNESS_NAMES)
def test_link_loss_is_reported_within_the_timeout_and_motion_stops(name: str) -> None:
    """On the bridge's clock, frozen once motion flows and stepped past the bound (a MAVLink
    vehicle's is seconds at its real 1 Hz heartbeat): no real wait stands in for the timeout."""
    clock = SteerableClock()
    with make_harness(name, clock=clock) as flying:
        flying.backend.connect()
        flying.backend.takeoff()
        flying.backend.send(Setpoint(forward=0.4))
        assert flying.wait_for(lambda: any(not sp.is_zero for _, sp in flying.wire_setpoints()))
        frozen = clock.freeze()
        flying.set_silent(True)
        clock.set(frozen + flying.link_bound_s() + 0.001)
        assert not flying.backend.telemetry().link_alive
        t_lost = time.monotonic()
        after = zeros_from(flying, t_lost)
        assert all(sp.is_zero for sp in after), "motion still streamed after link loss"
        with pytest.raises(BackendError):
            flying.backend.takeoff()
        flying.set_silent(False)
        assert flying.wait_for(lambda: flying.backend.telemetry().link_alive)


@pytest.mark.parametrize("name", HARNESS_NAMES)
def test_link_loss_is_reported_exactly_at_the_timeout(name: str) -> None:
    """The bound, on the bridge's own clock frozen: every datagram still arriving is stamped at the
    freeze, so the link is alive link_bound_s after it and lost just past it."""
    clock = SteerableClock()
    with make_harness(name, clock=clock) as rig:
        rig.backend.connect()
        frozen = clock.freeze()
        assert rig.wait_for(lambda: rig.link_age_s() == 0.0)  # heard at the freeze
        rig.set_silent(True)
        bound = rig.link_bound_s()
        clock.set(frozen + bound - 1e-9)  # (less a rounding error of the sum)
        assert rig.backend.telemetry().link_alive
        clock.set(frozen + bound + 0.001)
        assert not rig.backend.telemetry().link_alive


def test_denied_takeoff_raises_and_streams_no_motion(rig: Harness) -> None:
    rig.refuse_takeoff()
    rig.backend.connect()
    rig.backend.send(Setpoint(forward=0.5))
    with pytest.raises(CommandDenied) as denied:
        rig.backend.takeoff()
    assert "takeoff" in str(denied.value)
    rig.backend.send(Setpoint(forward=0.5))
    time.sleep(0.2)
    assert not [sp for _, sp in rig.wire_setpoints() if not sp.is_zero]


def test_garbage_from_the_endpoint_is_counted_and_changes_nothing(flying: Harness) -> None:
    flying.backend.send(Setpoint(right=0.2))
    flying.send_garbage()
    time.sleep(0.2)
    assert sum(v for k, v in flying.backend.drops().items() if k != "rejected_setpoints") > 0
    telemetry = flying.backend.telemetry()
    assert telemetry.link_alive and telemetry.in_air
    flying.backend.hold()
    flying.backend.land()
    assert flying.wait_for(lambda: not flying.backend.telemetry().in_air)


@pytest.mark.parametrize("bad", [Setpoint(forward=math.nan), Setpoint(yaw_rate_dps=math.inf), "fast", None])
def test_bad_setpoint_streams_zero_never_the_stale_motion(flying: Harness, bad: object) -> None:
    flying.backend.send(Setpoint(forward=0.5))
    assert flying.wait_for(lambda: any(not sp.is_zero for _, sp in flying.wire_setpoints()))
    t0 = time.monotonic()
    flying.backend.send(bad)  # type: ignore[arg-type]
    assert all(sp.is_zero for sp in zeros_from(flying, t0))
    assert flying.backend.drops()["rejected_setpoints"] == 1


def test_calls_before_connect_and_after_close_raise_not_connected(rig: Harness) -> None:
    for call in (rig.backend.takeoff, rig.backend.land, rig.backend.emergency, lambda: rig.backend.send(HOVER)):
        with pytest.raises(NotConnected):
            call()
    assert not rig.backend.telemetry().link_alive
    with rig.backend as backend:
        assert backend.telemetry().link_alive
    rig.backend.close()  # twice is fine
    with pytest.raises(NotConnected):
        rig.backend.send(HOVER)


def test_a_silent_endpoint_fails_connect_in_bounded_time(rig: Harness) -> None:
    rig.set_silent(True)
    t0 = time.monotonic()
    with pytest.raises(ConnectFailed):
        rig.backend.connect()
    assert time.monotonic() - t0 < 3.0


def test_is_safe_to_drive_from_many_threads(flying: Harness) -> None:
    errors: list[BaseException] = []

    def drive(k: int) -> None:
        try:
            for i in range(50):
                flying.backend.send(Setpoint(forward=0.01 * k, t=i))
                flying.backend.telemetry()
        except BaseException as exc:  # noqa: BLE001 - the test reports any
            errors.append(exc)

    threads = [threading.Thread(target=drive, args=(k,)) for k in range(1, 5)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert not errors
    flying.backend.hold()
    time.sleep(0.15)
    assert flying.wire_setpoints()[-1][1].is_zero
