"""Link loss as a ground station judges it: several missed heartbeats at the vehicle's own measured
rate, never sooner than the floor; on the bridge's clock, frozen and stepped beat by beat, so ten
minutes of 1 Hz heartbeats take a second and every bound is exact."""

from __future__ import annotations

import random
import time

import pytest
from fakes.clock import SteerableClock
from fakes.harnesses import MavlinkHarness
from pymavlink.dialects.v20 import ardupilotmega as mav

from bridges.base import LinkLost
from bridges.mavlink_protocol import Autopilot
from pose2drone.config import MavlinkConfig

# docs/safety.md, "Link loss": at PX4's and ArduPilot's 1 Hz the link is lost 3.5 s after the last
# heartbeat (three missed, half a period of grace), with a 3 s floor for faster vehicles.
LOST_AT_1_HZ_S = 3.5
FLOOR_S = 3.0
# A real ArduPilot log: 1.00 s median interval, 1.03 s at most.
LATE_UP_TO_S = 0.03


class SteppedVehicle:
    """The fake's own heartbeat train stopped; heartbeats sent one at a time, each stamped by the
    bridge at the time the test set, and waited for until the bridge has read it."""

    def __init__(self, rig: MavlinkHarness, clock: SteerableClock) -> None:
        self.rig, self.clock = rig, clock
        rig.backend.connect()
        self.t = clock.freeze()
        rig.fake.silent = True  # its loop's heartbeats stop; send_message still goes out

    def beat_at(self, t: float) -> None:
        self.clock.set(t)
        fake = self.rig.fake
        fake.send_message(mav.MAVLink_heartbeat_message(
            mav.MAV_TYPE_QUADROTOR, fake.mav_autopilot, mav.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, fake.custom_mode,
            mav.MAV_STATE_STANDBY, 3))  # fmt: skip
        deadline = time.monotonic() + 10.0  # a hang guard, not a timing rule
        while self.rig.link_age_s() != 0.0:
            assert time.monotonic() < deadline, "the bridge never read the heartbeat"
            time.sleep(0.0005)

    def alive_at(self, t: float) -> bool:
        self.clock.set(t)
        return self.rig.backend.telemetry().link_alive


@pytest.fixture(params=list(Autopilot), ids=lambda a: a.value)
def vehicle(request: pytest.FixtureRequest):  # type: ignore[no-untyped-def]
    clock = SteerableClock()
    with MavlinkHarness(request.param, clock=clock, link_timeout_s=MavlinkConfig().link_timeout_s) as rig:
        yield SteppedVehicle(rig, clock)


def test_the_defaults_are_the_documented_ones() -> None:
    config = MavlinkConfig()
    assert config.link_timeout_s == FLOOR_S
    assert (config.link_missed_heartbeats + 0.5) * 1.0 == LOST_AT_1_HZ_S


def test_ten_minutes_of_1_hz_heartbeats_with_5_percent_lost_never_read_as_a_lost_link(vehicle) -> None:
    rng = random.Random(1)
    beats = [(k + 1.0 + rng.uniform(0.0, LATE_UP_TO_S), rng.random() < 0.05) for k in range(600)]
    dropped = [lost for _, lost in beats]
    longest = max(len(run) for run in "".join("x" if d else " " for d in dropped).split(" "))
    assert sum(dropped) == 37 and longest == 2  # what the seed holds: two in a row, never three
    t0 = vehicle.t
    for offset, lost in beats:
        t = t0 + offset
        assert vehicle.alive_at(t - 1e-6), f"link read as lost {offset:.2f} s in, before a heartbeat was due"
        if not lost:
            vehicle.beat_at(t)
    assert vehicle.rig.backend.telemetry().extra["heartbeat_period_s"] == pytest.approx(1.0, abs=LATE_UP_TO_S)


def test_heartbeats_stopped_is_a_lost_link_at_the_documented_bound(vehicle) -> None:
    for k in range(1, 12):  # the vehicle's own rate, measured: 1 Hz
        vehicle.beat_at(vehicle.t + k)
    last = vehicle.t + 11
    assert vehicle.alive_at(last + LOST_AT_1_HZ_S - 1e-9)  # (less a rounding error of the sum)
    assert not vehicle.alive_at(last + LOST_AT_1_HZ_S + 0.001)
    with pytest.raises(LinkLost, match="3.5 s"):
        vehicle.rig.backend.takeoff()
    vehicle.beat_at(last + 10.0)
    assert vehicle.alive_at(last + 10.0)  # back with its next heartbeat


def test_a_fast_heartbeat_is_lost_at_the_floor_not_after_three_of_its_periods(vehicle) -> None:
    for k in range(1, 20):  # 10 Hz: three missed would be 0.35 s
        vehicle.beat_at(vehicle.t + k / 10)
    last = vehicle.t + 1.9
    assert vehicle.alive_at(last + FLOOR_S - 1e-9)
    assert not vehicle.alive_at(last + FLOOR_S + 0.001)
