"""Teaching a gesture by showing it: the user's demonstration frames are the positives; the
user's own everyday motion from the same session, every table gesture and everyday motion of the
synthetic multi-view person are the negatives. Before anything is saved the new gesture is
checked against the table: a pose the table's rules already read, or one the classifier cannot
tell from a table gesture, is refused naming that gesture."""

from __future__ import annotations

import collections
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from pose2drone.config import Config, GestureConfig
from pose2drone.errors import UserError
from pose2drone.eval.gestures.learning import TrainSpec, train_model
from pose2drone.eval.gestures.synthetic import everyday_samples, everyday_stream, gesture_samples
from pose2drone.gestures.keypoints import FEATURES, UPPER_BODY, features, mirrored
from pose2drone.gestures.profiles import frame_classifier
from pose2drone.gestures.recognizer import GestureRecognizer
from pose2drone.gestures.table import NO_GESTURE, GestureTable
from pose2drone.gestures.taught import TaughtGesture, check_action, pose_view, view_allows
from pose2drone.perception.view import ViewEstimator
from pose2drone.types import Skeleton, View
from pose2drone.wording import article, plural

Seen = tuple[Skeleton, View]


class TeachError(UserError):
    """A gesture that cannot be taught from what was shown; the message says why and what to do."""


class GestureCollision(TeachError):
    def __init__(self, name: str, collides_with: str, why: str) -> None:
        super().__init__(f"{name!r} collides with the gesture {collides_with!r} ({why}): show a pose that differs more")
        self.collides_with = collides_with


@dataclass(frozen=True)
class TeachSizes:
    """How much synthetic negative material a teaching session draws (a few seconds' work)."""

    per_table_gesture: int = 150
    per_everyday_pose: int = 60
    everyday_stream_s: float = 120.0
    fps: float = 30.0
    # Varied copies of every demonstration frame: a few takes from a few angles must stand for
    # every take from every angle between, so each copy is turned (in the image plane), squeezed
    # sideways (a heading a little off) and jittered joint by joint.
    jitter_copies: int = 4
    jitter: float = 0.03  # of the body size
    roll_deg: float = 6.0
    squeeze: float = 0.15
    min_frames: int = 20  # demonstration frames with a readable upper body
    # The table rules reading this share of the demonstration as one gesture: the same pose.
    rule_collision_share: float = 0.3
    # The taught classifier reading this share of a table gesture's synthetic samples: inseparable.
    model_collision_share: float = 0.05
    check_per_table_gesture: int = 100
    min_recall: float = 0.8  # of the demonstration itself, else the pose is too close to everyday motion
    # Hard negatives: a fresh draw of everyday motion, many times the first's, is read by the first
    # model; what it takes for the gesture (a shelf reached at an angle) is trained on again, weighted.
    mining_stream_s: float = 600.0
    mining_per_everyday_pose: int = 200
    hard_negative_weight: int = 5


def _rows(seen: Sequence[Seen], min_confidence: float) -> np.ndarray:
    rows = [r for r in (features(s, pose_view(v), min_confidence) for s, v in seen) if r is not None]
    return np.array(rows, dtype=np.float32).reshape(len(rows), FEATURES)  # (0, FEATURES) for none


def _synthetic(table: GestureTable, views: ViewEstimator, rng: np.random.Generator,
               sizes: TeachSizes) -> tuple[list[tuple[str, Seen]], list[Seen]]:
    """The table's gestures (labelled) and everyday motion of the synthetic person."""
    gestures = [(name, (s, views.estimate(s))) for name, s in gesture_samples(table, sizes.per_table_gesture, rng)]
    everyday = [(s, views.estimate(s)) for _, s in everyday_samples(sizes.per_everyday_pose, rng)]
    everyday += [(s, views.estimate(s)) for _, s in everyday_stream(sizes.everyday_stream_s, sizes.fps, rng)]
    return gestures, everyday


def _hard_negatives(taught: TaughtGesture, config: GestureConfig, table: GestureTable, views: ViewEstimator,
                    rng: np.random.Generator, sizes: TeachSizes) -> np.ndarray:
    """Rows of a fresh draw of synthetic everyday motion the taught gesture reads as itself: still
    poses, and the stream's frames the recogniser would count (held, so not the passing moments
    of a blend from one pose to another, which may truly be the pose)."""
    stills = [(s, views.estimate(s)) for _, s in everyday_samples(sizes.mining_per_everyday_pose, rng)]
    hard = [(s, v) for s, v in stills if taught.reads(s, v, config.joint_min_confidence)]
    recognizer = GestureRecognizer(config, table, taught=[taught])
    for k, (t, s) in enumerate(everyday_stream(sizes.mining_stream_s, sizes.fps, rng)):
        v = views.estimate(s)
        recognizer.update_skeleton(s, v, t, k)
        if recognizer.current == taught.name:
            hard.append((s, v))
    return _rows(hard, config.joint_min_confidence)


def _rule_collision(name: str, demo: Sequence[Seen], config: GestureConfig, table: GestureTable,
                    others: Sequence[TaughtGesture], sizes: TeachSizes) -> None:
    """The table's rules, or a gesture the user taught before, reading the pose shown."""
    rules = frame_classifier(config, table, "default")
    others = [o for o in others if o.name != name]  # teaching a gesture again replaces it

    def reading(s: Skeleton, v: View) -> str | None:
        return rules.classify(s, v) or next((o.name for o in others if o.reads(s, v, config.joint_min_confidence)), None)

    read = collections.Counter(g for g in (reading(s, v) for s, v in demo) if g is not None)
    if read:
        gesture, count = read.most_common(1)[0]
        if count >= sizes.rule_collision_share * len(demo):
            raise GestureCollision(name, gesture, f"the table reads {100 * count / len(demo):.0f}% of the frames shown as it")


def _model_collision(taught: TaughtGesture, config: GestureConfig, table: GestureTable, views: ViewEstimator,
                     rng: np.random.Generator, sizes: TeachSizes) -> None:
    by_gesture: dict[str, list[bool]] = collections.defaultdict(list)
    for gesture, s in gesture_samples(table, sizes.check_per_table_gesture, rng):
        by_gesture[gesture].append(taught.reads(s, views.estimate(s), config.joint_min_confidence))
    share, gesture = max((float(np.mean(hits)), g) for g, hits in by_gesture.items())
    if share >= sizes.model_collision_share:
        raise GestureCollision(taught.name, gesture, f"{100 * share:.0f}% of its poses read as the new one")


def _augmented(rows: np.ndarray, view_rule: str, rng: np.random.Generator, sizes: TeachSizes) -> np.ndarray:
    """The demonstration, seen from behind too (unless a side gesture), and noisy copies of it:
    only the coordinates of seen joints move."""
    base = rows if view_rule == "side" else np.vstack([rows, mirrored(rows)])
    n = len(UPPER_BODY)
    seen = base[:, 2 * n: 3 * n].astype(bool)
    copies = [base]
    for _ in range(sizes.jitter_copies):
        xy = base[:, : 2 * n].reshape(len(base), n, 2).astype(np.float64)
        roll = np.radians(rng.normal(0.0, sizes.roll_deg, len(base)))
        cos, sin = np.cos(roll)[:, None], np.sin(roll)[:, None]
        x = xy[..., 0] * cos - xy[..., 1] * sin
        y = xy[..., 0] * sin + xy[..., 1] * cos
        x *= rng.uniform(1.0 - sizes.squeeze, 1.0 + sizes.squeeze, (len(base), 1))
        moved = np.stack([x, y], axis=-1) + rng.normal(0.0, sizes.jitter, xy.shape)
        copy = base.copy()
        copy[:, : 2 * n] = np.where(seen[..., None], moved, 0.0).reshape(len(base), 2 * n)
        copies.append(copy)
    return np.vstack(copies)


def check_gesture_name(name: str, table: GestureTable) -> None:
    """TeachError for a name the table already has, or the name of no gesture: before recording."""
    if not name.strip() or name.lower() == NO_GESTURE:
        raise TeachError(f"a gesture needs a name other than {NO_GESTURE!r}")
    if name in table.names:
        raise TeachError(f"{name!r} is already a gesture of the table: choose another name")


def teach(name: str, action: str, view_rule: str, demo: Sequence[Seen], everyday: Sequence[Seen],
          config: Config, table: GestureTable, seed: int = 0, sizes: TeachSizes = TeachSizes(),
          spec: TrainSpec = TrainSpec(), others: Sequence[TaughtGesture] = ()) -> TaughtGesture:
    """demo: the frames where the user held the new pose (skeleton and view); everyday: the
    user's own motion from the same session; others: the gestures the user taught before.
    TeachError where it cannot be taught."""
    check_action(action)
    check_gesture_name(name, table)
    g = config.gestures
    demo = [(s, v) for s, v in demo if view_allows(view_rule, v)]
    positives = _rows(demo, g.joint_min_confidence)
    if len(positives) < sizes.min_frames:
        raise TeachError(f"only {plural(len(positives), 'frame')} showed the pose with the upper body seen "
                         f"in {'any' if view_rule == 'any' else article(view_rule)} view "
                         f"(need {sizes.min_frames}): hold it longer, facing the camera, arms in the picture")
    _rule_collision(name, demo, g, table, others, sizes)
    rng = np.random.default_rng(seed)
    views = ViewEstimator(config.view)
    table_gestures, synthetic_everyday = _synthetic(table, views, rng, sizes)
    negatives = np.vstack([_rows(everyday, g.joint_min_confidence),
                           _rows([seen for _, seen in table_gestures], g.joint_min_confidence),
                           _rows(synthetic_everyday, g.joint_min_confidence)])
    shown = _augmented(positives, view_rule, rng, sizes)
    rows = np.vstack([shown, negatives])
    targets = np.concatenate([np.zeros(len(shown), np.int64), np.ones(len(negatives), np.int64)])
    model = train_model(rows, targets, (name, NO_GESTURE), spec)
    hard = _hard_negatives(TaughtGesture(name, action, view_rule, model), g, table, views, rng, sizes)
    if len(hard):
        rows = np.vstack([rows, np.repeat(hard, sizes.hard_negative_weight, axis=0)])
        targets = np.concatenate([targets, np.ones(len(hard) * sizes.hard_negative_weight, np.int64)])
        model = train_model(rows, targets, (name, NO_GESTURE), spec)
    taught = TaughtGesture(name, action, view_rule, model)
    recall = float(np.mean([r == name for r in model.classify_rows(positives)]))
    if recall < sizes.min_recall:
        raise TeachError(f"{name!r}: only {100 * recall:.0f}% of the frames shown could be told from everyday motion: "
                         "show a pose that differs more from how you usually stand and move")
    _model_collision(taught, g, table, views, rng, sizes)
    return taught
