"""Teaching a gesture by showing it: a pose the table lacks, recorded from three angles on the
synthetic person, taught, stored with the user's templates and then shown to the drone through
the whole closed loop on the sim backend (rendered skeletons → the app's perception pipeline →
the app's Loop → the sim vehicle)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from pose2drone.config import Config, ConfigError
from pose2drone.eval.gestures.sessions import SALUTE, Session, demonstration, teaching_session
from pose2drone.eval.gestures.teaching import GestureCollision, TeachError, teach
from pose2drone.geometry.body import BodyParams
from pose2drone.gestures.table import GestureTable
from pose2drone.gestures.taught import TaughtGesture
from pose2drone.perception.identity.templates import Templates, load_templates, save_templates
from pose2drone.sim.closed_loop import ClosedLoop, Scenario, Trace
from pose2drone.sim.perception import NoisyTruth
from pose2drone.sim.scenarios import SETTLE_S, _engage_keys, _start
from pose2drone.sim.script import Gesture, PersonScript, Stand, Step

CONFIG = dataclasses.replace(Config(), sim=dataclasses.replace(Config().sim, perception_fps=15.0))
TABLE = GestureTable.load()
USER = "ada"


@pytest.fixture(scope="module")
def session() -> Session:
    return teaching_session(np.random.default_rng(3))


@pytest.fixture(scope="module")
def taught(session: Session) -> TaughtGesture:
    return teach(SALUTE.name, SALUTE.action, "any", session.demo, session.everyday, CONFIG, TABLE)


def templates_with(taught: TaughtGesture) -> Templates:
    return Templates({USER: np.zeros((1, 128))}).with_gesture(USER, taught.name, taught.to_data())


def fly(templates: Templates, show_pose: bool) -> Trace:
    """The user stands before the hovering drone and shows the taught pose (or just stands)."""
    steps: list[Step] = [Stand(SETTLE_S), Gesture(SALUTE.name, after_s=6.0) if show_pose else Stand(7.7)]
    table = GestureTable([*TABLE.entries, SALUTE])  # only to render the scripted person
    script = PersonScript(steps, _start(), BodyParams(), np.random.default_rng(0), table)
    scenario = Scenario(script, _engage_keys(script.duration_s), duration_s=script.duration_s + 2.0)
    truth = NoisyTruth(0.02, np.random.default_rng(1))
    return ClosedLoop(CONFIG, scenario, truth, templates=templates).run()


def test_a_taught_pose_is_recognised_and_its_action_executed_once(taught: TaughtGesture) -> None:
    trace = fly(templates_with(taught), show_pose=True)
    assert [name for name, _ in trace.executed] == [SALUTE.name]
    cue = trace.cues[0]
    assert cue.start_t <= trace.executed[0][1] <= cue.end_t + 1.0
    yaws = [s.drone.yaw_deg for s in trace.samples if s.t > trace.executed[0][1]]
    assert max(yaws) - min(yaws) > 0.5 * CONFIG.maneuvers.rotate_deg  # rotate_cw flown


def test_the_same_flight_without_the_taught_frames_gives_no_event(taught: TaughtGesture) -> None:
    trace = fly(templates_with(taught), show_pose=False)
    assert trace.recognised == [] and trace.executed == []


def test_without_the_taught_gesture_the_pose_does_nothing() -> None:
    trace = fly(Templates(), show_pose=True)
    assert trace.recognised == [] and trace.executed == []


def test_the_taught_gesture_reads_a_new_take_of_the_pose_and_not_everyday_motion(
        taught: TaughtGesture, session: Session) -> None:
    rng = np.random.default_rng(11)
    held_out = demonstration(SALUTE, session.body, rng, 1.0, headings_deg=(-20.0, 15.0))
    assert np.mean([taught.reads(s, v, 0.1) for s, v in held_out]) >= 0.9
    assert np.mean([taught.reads(s, v, 0.1) for s, v in session.everyday]) <= 0.01


def test_a_recording_without_everyday_motion_is_taught_from_the_synthetic_negatives(session: Session) -> None:
    """A file source without --everyday gives no frames of the user's own motion."""
    alone = teach(SALUTE.name, SALUTE.action, "any", session.demo, [], CONFIG, TABLE)
    held_out = demonstration(SALUTE, session.body, np.random.default_rng(12), 1.0, headings_deg=(-10.0, 20.0))
    assert np.mean([alone.reads(s, v, 0.1) for s, v in held_out]) >= 0.9


@pytest.mark.parametrize("table_gesture", ["Up", "Cheese", "Left"])
def test_teaching_a_table_gesture_is_refused_naming_it(session: Session, table_gesture: str) -> None:
    demo = demonstration(TABLE.entry(table_gesture), session.body, np.random.default_rng(5), 1.0)
    with pytest.raises(GestureCollision, match=f"collides with the gesture '{table_gesture}'") as caught:
        teach("Mine", "photo", "any", demo, session.everyday, CONFIG, TABLE)
    assert caught.value.collides_with == table_gesture


def test_an_unknown_action_or_a_table_name_is_refused(session: Session) -> None:
    with pytest.raises(ConfigError, match="unknown action 'dance'"):
        teach("Mine", "dance", "any", session.demo, session.everyday, CONFIG, TABLE)
    with pytest.raises(TeachError, match="'Up' is already a gesture of the table"):
        teach("Up", "climb", "any", session.demo, session.everyday, CONFIG, TABLE)


def test_too_few_frames_are_refused_saying_to_hold_longer(session: Session) -> None:
    with pytest.raises(TeachError, match="hold it longer"):
        teach("Mine", "photo", "any", session.demo[:5], session.everyday, CONFIG, TABLE)


def test_taught_gestures_are_saved_with_the_user_and_forgotten(taught: TaughtGesture, tmp_path) -> None:
    path = save_templates(templates_with(taught), tmp_path / "users.json")
    loaded = load_templates(path)
    again = TaughtGesture.from_data(SALUTE.name, loaded.taught(USER)[SALUTE.name])
    assert again.action == "rotate_cw" and math.isclose(again.model.threshold, taught.model.threshold)
    assert load_templates(save_templates(loaded.without_gesture(USER, SALUTE.name), path)).taught(USER) == {}


def test_the_hud_sees_a_taught_gesture_forming_k_of_n(taught: TaughtGesture, session: Session) -> None:
    from pose2drone.sim.perception import SimCamera
    from pose2drone.sim.kinematics import pose_person
    from pose2drone.sim.gesture_poses import gesture_posture
    from pose2drone.sim.scene import place_facing
    from pose2drone.types import Telemetry

    rng = np.random.default_rng(8)
    camera_step = SimCamera(CONFIG, rng, NoisyTruth(0.0, rng), templates=templates_with(taught))
    posture = gesture_posture(SALUTE, rng)
    placement, camera = place_facing(session.body, 0.0, rng)
    person = pose_person(session.body, posture, placement)
    records = [camera_step.capture(person, camera, k / 15.0, Telemetry(), 200.0) for k in range(20)]  # the hold window first
    counts = [r.forming.count for r in records if r.forming is not None and r.forming.name == SALUTE.name]
    assert counts[:3] == [1, 2, 3] and next(r.forming for r in records if r.forming).needed == CONFIG.gestures.stable_frames
    assert [r.gesture for r in records].count(SALUTE.name) == 1  # then the refractory time


def test_teaching_a_pose_the_user_already_taught_under_another_name_is_refused(
        taught: TaughtGesture, session: Session) -> None:
    again = demonstration(SALUTE, session.body, np.random.default_rng(6), 1.0)
    with pytest.raises(GestureCollision, match="collides with the gesture 'Salute'"):
        teach("Salute2", "photo", "any", again, session.everyday, CONFIG, TABLE, others=[taught])
