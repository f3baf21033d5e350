"""The kinematic drone and the simulator backend: response, conventions, limits, the contract."""

from __future__ import annotations

import math

import pytest

from bridges.base import Backend, NotConnected
from pose2drone.config import SimConfig
from pose2drone.control.commander import Confirmation
from pose2drone.control.modes import Command
from pose2drone.runtime.command_runner import CommandRunner
from pose2drone.sim.backend import SimBackend
from pose2drone.sim.drone import DroneState, FlightPhase, SimDrone
from pose2drone.types import Setpoint

DT = 0.005
HOVERING = DroneState(z=1.0)


def fly(drone: SimDrone, setpoint: Setpoint, seconds: float) -> None:
    drone.command = setpoint
    for _ in range(int(round(seconds / DT))):
        drone.step(DT)


def test_each_velocity_axis_responds_to_first_order() -> None:
    config = SimConfig(drag_per_m=0.0)
    drone = SimDrone(config, HOVERING)
    fly(drone, Setpoint(forward=1.0), config.velocity_tau_s)
    assert drone.state.velocity[0] == pytest.approx(1 - math.exp(-1), abs=0.02)
    fly(drone, Setpoint(forward=1.0), 5 * config.velocity_tau_s)
    assert drone.state.velocity[0] == pytest.approx(1.0, abs=0.01)


def test_yaw_rate_responds_to_first_order_and_clockwise_is_positive() -> None:
    config = SimConfig()
    drone = SimDrone(config, HOVERING)
    fly(drone, Setpoint(yaw_rate_dps=30.0), config.yaw_tau_s)
    assert drone.state.yaw_rate_ccw_dps == pytest.approx(-30.0 * (1 - math.exp(-1)), abs=1.0)
    fly(drone, Setpoint(yaw_rate_dps=30.0), 2.0)
    assert drone.state.yaw_deg < -50.0  # clockwise seen from above: the CCW yaw angle falls


@pytest.mark.parametrize("yaw_deg, setpoint, direction", [
    (0.0, Setpoint(forward=0.5), (1, 0)), (0.0, Setpoint(right=0.5), (0, -1)),
    (90.0, Setpoint(forward=0.5), (0, 1)), (90.0, Setpoint(right=0.5), (1, 0)),
])
def test_body_frame_setpoints_move_the_right_way(yaw_deg: float, setpoint: Setpoint, direction: tuple[int, int]) -> None:
    drone = SimDrone(SimConfig(), DroneState(z=1.0, yaw_deg=yaw_deg))
    fly(drone, setpoint, 2.0)
    moved = (drone.state.x, drone.state.y)
    assert moved[0] * direction[0] + moved[1] * direction[1] > 0.5
    assert abs(moved[0] * direction[1] - moved[1] * direction[0]) < 0.01


def test_up_climbs() -> None:
    drone = SimDrone(SimConfig(), HOVERING)
    fly(drone, Setpoint(up=0.5), 2.0)
    assert drone.state.z > 1.7


def test_limits_and_drag() -> None:
    config = SimConfig(max_horizontal_mps=2.0, drag_per_m=0.05)
    drone = SimDrone(config, HOVERING)
    fly(drone, Setpoint(forward=10.0), 5.0)
    assert 1.8 < drone.state.speed_mps < 2.0  # the limit, less what drag takes
    free = SimDrone(SimConfig(max_horizontal_mps=2.0, drag_per_m=0.0), HOVERING)
    fly(free, Setpoint(forward=10.0), 5.0)
    assert free.state.speed_mps == pytest.approx(2.0, abs=1e-3)


def test_the_camera_rides_on_the_drone() -> None:
    drone = SimDrone(SimConfig(), DroneState(x=1.0, y=2.0, z=1.4, yaw_deg=30.0))
    pose = drone.camera.pose
    assert (pose.x, pose.y, pose.z, pose.yaw_deg) == (1.0, 2.0, 1.4, 30.0)
    assert drone.camera.intrinsics.width == 960 and drone.camera.intrinsics.height == 720


def advance(backend: SimBackend, seconds: float) -> None:
    for _ in range(int(round(seconds / 0.01))):
        backend.advance(0.01)


def test_backend_honours_the_protocol_and_needs_connect() -> None:
    backend = SimBackend(SimDrone(SimConfig()))
    assert isinstance(backend, Backend)
    with pytest.raises(NotConnected):
        backend.start_takeoff()
    with pytest.raises(NotConnected):
        backend.send(Setpoint(forward=1.0))
    assert not backend.telemetry().link_alive


def test_nothing_moves_before_takeoff_then_it_flies_and_lands() -> None:
    with SimBackend(SimDrone(SimConfig())) as backend:
        backend.send(Setpoint(forward=1.0, up=1.0))
        advance(backend, 1.0)
        s = backend.drone.state
        assert (s.x, s.y, s.z) == (0.0, 0.0, 0.0) and not backend.telemetry().in_air
        backend.start_takeoff()
        advance(backend, 5.0)
        telemetry = backend.telemetry()
        assert telemetry.in_air and telemetry.armed and telemetry.height_m >= 1.0
        assert telemetry.vehicle == "sim" and 0 < telemetry.battery_pct < 100
        backend.send(Setpoint(forward=0.5))
        advance(backend, 2.0)
        assert backend.drone.state.x > 0.5
        backend.start_land()
        advance(backend, 5.0)
        assert backend.drone.phase is FlightPhase.GROUNDED and not backend.telemetry().in_air


def test_emergency_cuts_the_motors_from_any_phase() -> None:
    for prepare in (lambda b: None, lambda b: b.start_takeoff(), lambda b: (b.start_takeoff(), advance(b, 4.0)),
                    lambda b: (b.start_takeoff(), advance(b, 4.0), b.start_land())):
        backend = SimBackend(SimDrone(SimConfig()))
        backend.connect()
        prepare(backend)
        backend.emergency()
        advance(backend, 2.0)
        assert backend.drone.state.z == 0.0 and not backend.telemetry().in_air and not backend.telemetry().armed
        backend.send(Setpoint(forward=1.0))
        advance(backend, 1.0)
        assert backend.drone.state.speed_mps == 0.0


def test_a_garbled_setpoint_is_rejected_as_hover() -> None:
    backend = SimBackend(SimDrone(SimConfig(), HOVERING))
    backend.connect()
    backend.send(Setpoint(forward=0.5))
    backend.send(Setpoint(forward=math.nan))
    backend.send("forward 1")  # type: ignore[arg-type]
    assert backend.drone.command.is_zero
    assert backend.drops() == {"rejected_setpoints": 2}


def settle(backend: SimBackend, runner: CommandRunner) -> None:
    """Until the runner is idle or its call waits for simulated time (an event, not a sleep)."""
    with backend.changed:
        assert backend.changed.wait_for(lambda: runner.idle or backend.parked, 10.0), "the runner never settled"


def fly_for(backend: SimBackend, runner: CommandRunner, seconds: float, dt: float = 0.02) -> None:
    for _ in range(int(round(seconds / dt))):
        settle(backend, runner)
        backend.advance(dt)
    settle(backend, runner)


def half_a_second_into_a_takeoff() -> tuple[SimBackend, CommandRunner]:
    backend = SimBackend(SimDrone(SimConfig()))
    backend.connect()
    runner = CommandRunner(backend)
    runner.start()
    runner.carry(Command.TAKEOFF)
    fly_for(backend, runner, 0.5)
    return backend, runner


def test_a_takeoff_on_the_runner_takes_simulated_time_and_a_land_supersedes_it_at_once() -> None:
    backend, runner = half_a_second_into_a_takeoff()
    assert backend.parked and backend.drone.phase is FlightPhase.TAKING_OFF and runner.drain() == []
    runner.supersede(Command.LAND)
    settle(backend, runner)
    [cut] = runner.drain()
    assert (cut.command, cut.ok, cut.interrupted) == (Command.TAKEOFF, False, True)
    assert backend.drone.phase is FlightPhase.LANDING  # no simulated time passed: the land is on its way
    fly_for(backend, runner, 3.0)
    assert runner.drain() == [Confirmation(Command.LAND, True)] and backend.drone.phase is FlightPhase.GROUNDED
    runner.stop()


def test_the_emergency_cuts_a_takeoff_short_and_nothing_is_carried_after_it() -> None:
    backend, runner = half_a_second_into_a_takeoff()
    runner.emergency()
    settle(backend, runner)
    assert [c.interrupted for c in runner.drain()] == [True]
    runner.carry(Command.TAKEOFF)
    assert runner.idle
    fly_for(backend, runner, 2.0)
    assert backend.drone.phase is FlightPhase.OFF and backend.drone.state.z == 0.0
    runner.stop()
