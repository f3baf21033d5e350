"""The paper's temporal stability: N frames make an event, repeats wait 625 ms, others do not."""

import numpy as np
import pytest
from gesture_skeletons import skeleton

from pose2drone.config import GestureConfig
from pose2drone.gestures.recognizer import GestureRecognizer
from pose2drone.gestures.temporal import Progress, TemporalFilter
from pose2drone.types import Box, IdentityState, Skeleton, User, View

UP = skeleton(right="forearm_up", left="forearm_up")
CHEESE = skeleton(right="raised", left="raised")


def user(sk: Skeleton) -> User:
    return User(skeleton=sk, head_box=Box(0, 0, 1, 1), name="u", state=IdentityState.MATCHED, confidence=1.0)


def event_frames(readings, times) -> list[tuple[int, str]]:
    f = TemporalFilter(GestureConfig(stable_frames=3, repeat_after_s=0.625))
    return [(k, e.name) for k, (r, t) in enumerate(zip(readings, times)) if (e := f.update(r, t, k)) is not None]


def test_n_minus_one_frames_give_nothing_and_n_give_one_event():
    f = TemporalFilter(GestureConfig(stable_frames=3, repeat_after_s=0.625))
    assert f.update("Up", 0.0, 0) is None
    assert f.update("Up", 1 / 30, 1) is None
    assert f.progress == Progress("Up", 2, 3)
    event = f.update("Up", 2 / 30, 2)
    assert event is not None and event.name == "Up" and event.frames == (0, 1, 2) and event.t == pytest.approx(2 / 30)
    assert f.progress == Progress("Up", 3, 3)


def test_holding_sixty_frames_gives_events_at_2_21_40_59():
    times = [k / 30 for k in range(60)]
    assert event_frames(["Up"] * 60, times) == [(2, "Up"), (21, "Up"), (40, "Up"), (59, "Up")]


def test_a_break_restarts_the_count_but_not_the_repeat_wait():
    readings = ["Up"] * 3 + [None] + ["Up"] * 3 + [None] * 20 + ["Up"] * 3
    events = event_frames(readings, [k / 30 for k in range(len(readings))])
    assert events == [(2, "Up"), (29, "Up")]  # frame 6 had its 3 frames but came 133 ms after the first


def test_alternating_gestures_each_fire_after_their_own_n_frames():
    readings = (["Up"] * 3 + ["Cheese"] * 3) * 3
    events = event_frames(readings, [k / 30 for k in range(len(readings))])
    assert events == [(2, "Up"), (5, "Cheese"), (8, "Up"), (11, "Cheese"), (14, "Up"), (17, "Cheese")]


def test_interleaved_frames_never_make_a_run():
    readings = ["Up", "Cheese"] * 10
    assert event_frames(readings, [k / 30 for k in range(20)]) == []


@pytest.mark.parametrize("n", [1, 2, 5])
def test_other_n(n):
    f = TemporalFilter(GestureConfig(stable_frames=n, repeat_after_s=0.625))
    events = [k for k in range(n) if f.update("Up", k / 30, k) is not None]
    assert events == [n - 1]


def test_recognizer_on_the_paper_protocol():
    r = GestureRecognizer(GestureConfig(profile="paper"))  # the default's hold check first watches a window
    events = [(k, e.name) for k in range(60) if (e := r.update(user(UP), View.FRONT, k / 30)) is not None]
    assert events == [(2, "Up"), (21, "Up"), (40, "Up"), (59, "Up")]


def test_recognizer_alternating_and_progress():
    r = GestureRecognizer(GestureConfig(profile="paper"))  # the paper's temporal rule alone
    seen = []
    for k, sk in enumerate([UP, UP, UP, CHEESE, CHEESE, CHEESE]):
        event = r.update(user(sk), View.FRONT, k / 30, frame_index=100 + k)
        seen.append((r.progress.count, event.name if event else None, event.frames if event else None))
    assert seen == [(1, None, None), (2, None, None), (3, "Up", (100, 101, 102)),
                    (1, None, None), (2, None, None), (3, "Cheese", (103, 104, 105))]
    assert r.current == "Cheese"


def test_no_user_or_bad_skeleton_breaks_the_run_without_raising():
    r = GestureRecognizer(GestureConfig(profile="paper"))
    nan = Skeleton(xy=np.full((18, 2), np.nan), confidence=np.zeros(18))
    inputs = [user(UP), user(UP), None, user(UP), user(nan), user(UP), user(UP)]
    events = [r.update(u, View.FRONT, k / 30) for k, u in enumerate(inputs)]
    assert events == [None] * 7
    assert r.progress == Progress("Up", 2, 3)


def settle_frames() -> int:
    """Frames at 30 FPS until arms that stopped moving are held: smoothed, then a whole window."""
    profile = GestureConfig().default
    return round((profile.hold_smoothing_s + profile.hold_window_s) * 30)


def test_default_profile_waits_for_a_held_pose():
    """An arm sweeping through Up on its way elsewhere is no gesture; the held pose then is."""
    r = GestureRecognizer(GestureConfig())
    frames = []
    for k in range(12):  # the wrists travel half a shoulder width per frame
        xy = UP.xy.copy()
        xy[[4, 7], 1] += 60.0 * np.sin(k)
        frames.append(Skeleton(xy=xy, confidence=UP.confidence))
    frames += [UP] * 40
    fired = [k for k, sk in enumerate(frames) if r.update(user(sk), View.FRONT, k / 30) is not None]
    paper = GestureRecognizer(GestureConfig(profile="paper"))
    fired_paper = [k for k, sk in enumerate(frames) if paper.update(user(sk), View.FRONT, k / 30) is not None]
    assert fired and 12 + 2 <= fired[0] <= 12 + settle_frames() + 3  # once held for the window, then N frames
    assert fired_paper and fired_paper[0] < 12


def test_default_profile_waits_until_arms_that_came_into_view_were_seen_still():
    """A body rising into view (standing up from a bend) shows arms already in a gesture's shape:
    not held until they were seen for the hold window."""
    r = GestureRecognizer(GestureConfig())
    unseen = UP.xy.copy()
    unseen[[3, 4, 6, 7]] = np.nan  # elbows and wrists out of view
    frames = [Skeleton(xy=unseen, confidence=UP.confidence)] * 10 + [UP] * 30
    fired = [k for k, sk in enumerate(frames) if r.update(user(sk), View.FRONT, k / 30) is not None]
    window = round(GestureConfig().default.hold_window_s * 30)
    assert fired and 10 + window <= fired[0] <= 10 + window + 3


def test_default_profile_switching_gestures_waits_for_the_hold_window():
    r = GestureRecognizer(GestureConfig())
    frames = [UP] * 30 + [CHEESE] * 40
    fired = [(k, e.name) for k, sk in enumerate(frames) if (e := r.update(user(sk), View.FRONT, k / 30)) is not None]
    window = round(GestureConfig().default.hold_window_s * 30)
    assert fired[0] == (window + 2, "Up")  # watched for a whole window, then N frames
    assert fired[1][1] == "Cheese" and 30 + 2 < fired[1][0] <= 30 + settle_frames() + 3
