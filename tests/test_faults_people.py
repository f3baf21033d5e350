"""Faults of the people in front of the camera: the user walking out of view (closed loop, on
simulated time, for the 3 s hover and the 20 s landing) and a second person making gestures
while the user makes none (the app, with the real perception after the pose model)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from app_support import SpyBackend
from fault_support import ScriptedCamera, fault_config, fly
from pose2drone.flightlog.reader import read_log
from pose2drone.runtime.perception_pipeline import PerceptionPipeline
from pose2drone.control.modes import Key, Mode
from pose2drone.geometry.body import BodyParams
from pose2drone.gestures.table import GestureTable
from pose2drone.perception.identity.templates import Templates
from pose2drone.sim.closed_loop import ClosedLoop, Scenario
from pose2drone.sim.gesture_poses import gesture_posture
from pose2drone.sim.kinematics import Placement, pose_person
from pose2drone.sim.observe import observe
from pose2drone.sim.posture import Posture
from pose2drone.sim.scenarios import ENGAGE_AT_S, SETTLE_S, TAKEOFF_AT_S
from pose2drone.sim.script import SCRIPTED_VARIATION, PersonScript, Stand, Walk
from pose2drone.sim.wall_clock import WallClockSim
from pose2drone.types import Frame, Skeleton
from test_identity_tracker import CAMERA, NOISE, FaceOracle, identities

CONFIG = fault_config()


def walking_past_the_drone() -> Scenario:
    """The user faces the drone 2 m away and, once followed, walks past it, half a metre to its
    side, and on behind it: out of view, where the drone's short search does not look."""
    steps = [Stand(SETTLE_S), Walk(14.0, speed_mps=2.5, accel_mps2=3.0), Stand(30.0)]
    script = PersonScript(steps, Placement(2.0, 0.5, 180.0), BodyParams(), np.random.default_rng(CONFIG.sim.seed))
    return Scenario(script, ((TAKEOFF_AT_S, Key.TAKEOFF), (ENGAGE_AT_S, Key.TOGGLE_FOLLOW)), duration_s=33.0)


def test_a_user_gone_from_view_hovers_after_3_s_and_lands_after_20_s(record_property):
    safety = CONFIG.safety
    trace = ClosedLoop(CONFIG, walking_past_the_drone()).run()
    samples = trace.samples
    tick_s = 1.0 / CONFIG.sim.control_hz
    out_of_view = [s.t for s in samples if s.t > ENGAGE_AT_S and not abs(s.centring) <= 0.5]
    assert out_of_view
    left_t = out_of_view[0]
    assert all(not abs(s.centring) <= 0.5 for s in samples if s.t >= left_t)  # gone for good
    hover_t = next(s.t for s in samples if s.reason.startswith(f"user lost for {safety.user_lost_hover_s:.0f} s"))
    land_t = next(s.t for s in samples if s.reason.startswith(f"user lost for {safety.user_lost_land_s:.0f} s"))
    record_property("time_to_hover_s", round(hover_t - left_t, 3))
    record_property("time_to_land_s", round(land_t - left_t, 3))
    # Perception latency and the frame period stand between the true exit and the last sighting.
    frame_s = 1.0 / CONFIG.sim.perception_fps
    lag_s = CONFIG.sim.perception_latency_s + frame_s + tick_s
    assert safety.user_lost_hover_s - lag_s <= hover_t - left_t <= safety.user_lost_hover_s + lag_s
    assert land_t - hover_t == pytest.approx(safety.user_lost_land_s - safety.user_lost_hover_s, abs=tick_s)
    assert all(s.setpoint.is_zero for s in samples if s.t >= hover_t)
    hovering = [s for s in samples if hover_t + 1.0 <= s.t < land_t]
    assert hovering and all(s.drone.speed_mps < 0.05 for s in hovering)
    assert samples[-1].drone.z == 0.0  # landed


class TwoPeople:
    """Stands in for the pose model: the registered user 3 m away, a second person 2.2 m away to
    the side, both facing the camera; `gesturer` ("user" or "other") holds Up, the other stands.
    It tells the face oracle whose face is where, frame by frame."""

    def __init__(self, gesturer: str, oracle: FaceOracle, rng: np.random.Generator) -> None:
        self._rng, self._oracle = rng, oracle
        self.user_face, self.other_face = identities(rng)
        up = gesture_posture(GestureTable.load().entry("Up"), rng, SCRIPTED_VARIATION)
        postures = (up, Posture()) if gesturer == "user" else (Posture(), up)
        self._people = [pose_person(BodyParams(height_m=1.80), postures[0], Placement(3.0, -0.4, 180.0)),
                        pose_person(BodyParams(height_m=1.70), postures[1], Placement(2.2, 0.9, 180.0))]

    def estimate(self, frame: Frame) -> list[Skeleton]:
        user, other = (observe(person, CAMERA, NOISE, self._rng, track_id) for track_id, person
                       in enumerate(self._people, start=1))
        self._oracle.faces = [(user, self.user_face), (other, self.other_face)]
        return [user, other]


def two_people_pipeline(gesturer: str) -> PerceptionPipeline:
    oracle, rng = FaceOracle(), np.random.default_rng(11)
    people = TwoPeople(gesturer, oracle, rng)
    templates = Templates().with_user("ada", people.user_face[None])
    config = dataclasses.replace(CONFIG, identity=dataclasses.replace(CONFIG.identity, user="ada"))
    return PerceptionPipeline(config, templates, oracle, pose=people)  # type: ignore[arg-type]


@pytest.mark.parametrize("gesturer", ["user", "other"])
def test_only_the_users_gestures_fly(tmp_path, gesturer):
    """The control: the user's own Up starts the maneuver. The other person's Up, with the user
    standing still, is never recognised and moves nothing."""
    spy = SpyBackend(WallClockSim(CONFIG))
    camera = ScriptedCamera(fps=15.0, size=(CAMERA.intrinsics.height, CAMERA.intrinsics.width))
    result = fly(tmp_path, CONFIG, spy, camera, two_people_pipeline(gesturer).process, duration_s=3.0,
                 mode=Mode.FOLLOW_GESTURE)

    assert result.code == 0
    flight = read_log(result.log_path)
    users = [frame["user"] for frame in flight.frames]
    named = [user["name"] for user in users if user is not None]
    assert len(named) >= 0.9 * len(users) and set(named) == {"ada"}  # the user, never the other person
    started = [tick["started"] for tick in flight.ticks if tick["started"]]
    gestures = [frame["gesture"] for frame in flight.frames if frame["gesture"]]
    if gesturer == "user":
        assert started == ["Up"] and "Up" in gestures
    else:
        assert started == [] and gestures == []
        assert all(tick["maneuver"] is None for tick in flight.ticks)
