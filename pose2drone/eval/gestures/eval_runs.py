"""The three evaluations of `pose2drone eval gestures`: figures (a dict), the text report,
and the PNGs they write."""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import numpy as np

from pose2drone.config import Config
from pose2drone.eval.gestures.datasets import openpose_samples, read_photo_labels
from pose2drone.eval.gestures.evaluation import Scores, count_events, score
from pose2drone.eval.gestures.photo_eval import evaluate_photos
from pose2drone.eval.gestures.plots import confusion_png, noise_png
from pose2drone.eval.gestures.sizes import SyntheticSizes
from pose2drone.eval.gestures.synthetic import (FORESHORTENED_VIEWS, SyntheticProtocol, everyday_samples,
                                                everyday_stream, foreshortened, gesture_samples, signal_stream)
from pose2drone.gestures.classifier import GestureClassifier
from pose2drone.gestures.learned_profile import LearnedClassifier
from pose2drone.gestures.profiles import frame_classifier
from pose2drone.gestures.recognizer import GestureRecognizer
from pose2drone.gestures.table import NO_GESTURE, GestureTable
from pose2drone.perception.view import ViewEstimator

PAPER = "paper"
# The foreshortened views and the arm signals draw from their own streams of the seed, so the
# standard set's figures stay what they were for it.
FORESHORTENED_STREAM, SIGNAL_STREAM = 1, 2


def _classifiers(config: Config, table: GestureTable) -> dict[str, GestureClassifier | LearnedClassifier]:
    """The configured profile, and the paper's beside it for comparison."""
    return {name: frame_classifier(config.gestures, table, name) for name in (config.gestures.profile, PAPER)}


def _recall(scores: Scores) -> dict[str, object]:
    return {"mean_accuracy": scores.mean_accuracy, "min_accuracy": scores.min_accuracy, "per_gesture": scores.per_gesture}


def _summary(scores: Scores) -> dict[str, object]:
    return {**_recall(scores), "false_trigger_rate": scores.false_trigger_rate}


def _events(events: dict[str, int], minutes: float) -> dict[str, object]:
    return {"false_events_10min": sum(events.values()) * 10.0 / minutes, "false_events": events}


def _table(title: str, scores: dict[str, Scores]) -> list[str]:
    """The paper's Table II layout: one row per gesture, accuracy at N = 1, then the mean."""
    names = list(scores)
    lines = [title, f"{'gesture':<12}" + "".join(f"{n:>10}" for n in names)]
    for gesture in next(iter(scores.values())).gestures:
        lines.append(f"{gesture:<12}" + "".join(f"{100 * scores[n].accuracy(gesture):>9.1f}%" for n in names))
    lines.append(f"{'Mean':<12}" + "".join(f"{100 * scores[n].mean_accuracy:>9.1f}%" for n in names))
    if next(iter(scores.values())).no_gesture_samples:
        lines.append(f"{'no gesture: false triggers':<26}" + "".join(f"{100 * scores[n].false_trigger_rate:>8.2f}%" for n in names)
                     + f"  (of {next(iter(scores.values())).no_gesture_samples} frames, N = 1)")
    return lines


def _untracked(items: Iterable[Any], desc: str, total: int | None = None) -> Iterable[Any]:
    return items


# track(items, desc, total) wraps a long loop's items (the CLI shows a progress bar with it).
Track = Callable[..., Iterable[Any]]


def synthetic(config: Config, out_dir: Path, seed: int, sizes: SyntheticSizes = SyntheticSizes(),
              protocol: SyntheticProtocol = SyntheticProtocol(), track: Track = _untracked) -> tuple[dict, str]:
    table = GestureTable.load(config.gestures.extra_tables)
    classifiers = _classifiers(config, table)
    views = ViewEstimator(config.view)
    rng = np.random.default_rng(seed)
    scores = score(track(itertools.chain(gesture_samples(table, sizes.per_gesture, rng, protocol),
                                         everyday_samples(sizes.per_everyday_pose, rng, protocol)),
                         "gesture samples"), classifiers, views)
    curves: dict[str, list[float]] = {name: [] for name in classifiers}
    for level in track(sizes.noise_levels, "noise levels", len(sizes.noise_levels)):
        noisy = dataclasses.replace(protocol, noise=dataclasses.replace(protocol.noise, joint_noise=level))
        for name, s in score(gesture_samples(table, sizes.per_gesture_per_noise, rng, noisy), classifiers, views).items():
            curves[name].append(s.mean_accuracy)
    recognizer = GestureRecognizer(config.gestures, table)
    events = count_events(track(everyday_stream(sizes.everyday_minutes * 60, sizes.fps, rng, protocol),
                                "everyday motion", round(sizes.everyday_minutes * 60 * sizes.fps)), recognizer, views)
    active = scores[config.gestures.profile]
    pngs = {
        "confusion_png": str(confusion_png(active, out_dir / "confusion_synthetic.png",
                                           f"synthetic, {config.gestures.profile} profile, N = 1")),
        "noise_png": str(noise_png(list(sizes.noise_levels), curves, out_dir / "accuracy_vs_noise.png",
                                   protocol.noise.joint_noise)),
    }
    figures = {
        "source": "synthetic",
        "profile": config.gestures.profile,
        **_summary(active),
        **_events(events, sizes.everyday_minutes),
        "everyday_minutes": sizes.everyday_minutes,
        "joint_noise": protocol.noise.joint_noise,
        "samples_per_gesture": sizes.per_gesture,
        "no_gesture_samples": active.no_gesture_samples,
        "noise_curve": {"joint_noise": list(sizes.noise_levels), **curves},
        "paper_profile": _summary(scores[PAPER]),
        **pngs,
    }
    fore, fore_lines = _foreshortened(config, table, classifiers, views, np.random.default_rng((seed, FORESHORTENED_STREAM)),
                                      sizes, protocol, out_dir, track)
    waving, waving_lines = _waving(config, table, list(classifiers), views, np.random.default_rng((seed, SIGNAL_STREAM)),
                                   sizes, protocol, track)
    figures.update(foreshortened=fore, waving=waving)
    lines = _table(f"Table II, synthetic: N = 1, joint noise {100 * protocol.noise.joint_noise:.1f}% of height, "
                   f"{sizes.per_gesture} per gesture", scores)
    lines.append(f"false events in {sizes.everyday_minutes:g} min of everyday motion "
                 f"(N = {config.gestures.stable_frames}, {sizes.fps:g} FPS): {sum(events.values())} {events or ''}")
    lines += fore_lines + waving_lines
    lines += [f"wrote {png}" for png in (pngs["confusion_png"], fore["confusion_png"], pngs["noise_png"])]
    return figures, "\n".join(lines)


def _foreshortened(config: Config, table: GestureTable, classifiers: dict[str, GestureClassifier | LearnedClassifier],
                   views: ViewEstimator, rng: np.random.Generator, sizes: SyntheticSizes, protocol: SyntheticProtocol,
                   out_dir: Path, track: Track) -> tuple[dict, list[str]]:
    """Recall of every gesture seen from above and below, the arms turned toward the camera."""
    fore_protocol = foreshortened(protocol)
    scores = score(track(gesture_samples(table, sizes.per_gesture, rng, fore_protocol), "foreshortened views",
                         sizes.per_gesture * len(table.names)), classifiers, views)
    profile = config.gestures.profile
    png = str(confusion_png(scores[profile], out_dir / "confusion_foreshortened.png",
                            f"foreshortened views, {profile} profile, N = 1"))
    low, high = FORESHORTENED_VIEWS.elevation_deg
    section = {"elevation_deg": [low, high], "arm_turn_deg": fore_protocol.arm_turn_deg,
               "samples_per_gesture": sizes.per_gesture, **_recall(scores[profile]),
               "paper_profile": _recall(scores[PAPER]), "confusion_png": png}
    lines = _table(f"foreshortened views: the camera {low:g}° to {high:g}° from the shoulders, the arms turned up to "
                   f"{fore_protocol.arm_turn_deg:g}° toward it, {sizes.per_gesture} per gesture", scores)
    return section, lines


def _waving(config: Config, table: GestureTable, profiles: list[str], views: ViewEstimator, rng: np.random.Generator,
            sizes: SyntheticSizes, protocol: SyntheticProtocol, track: Track) -> tuple[dict, list[str]]:
    """Gesture events over waving, beckoning and sweeping arms, by each profile's recognizer."""
    minutes = sizes.signal_minutes
    stream = list(track(signal_stream(minutes * 60, sizes.fps, rng, protocol), "arm signals", round(minutes * 60 * sizes.fps)))
    events = {name: count_events(stream, GestureRecognizer(dataclasses.replace(config.gestures, profile=name), table), views)
              for name in profiles}
    profile = config.gestures.profile
    section = {"minutes": minutes, **_events(events[profile], minutes), "paper_profile": _events(events[PAPER], minutes)}
    lines = [f"false events in {minutes:g} min of waving, beckoning and sweeping arms, {name} profile "
             f"(N = {config.gestures.stable_frames}): {sum(e.values())} {e or ''}" for name, e in events.items()]
    return section, lines


def openpose(config: Config, root: Path, out_dir: Path) -> tuple[dict, str]:
    table = GestureTable.load(config.gestures.extra_tables)
    classifiers = _classifiers(config, table)
    samples = openpose_samples(root, table)
    scores = score(samples, classifiers, ViewEstimator(config.view))
    active = scores[config.gestures.profile]
    png = str(confusion_png(active, out_dir / "confusion_openpose.png", f"OpenPose keypoints, {config.gestures.profile} profile"))
    figures = {"source": "openpose", "profile": config.gestures.profile, **_summary(active),
               "false_events_10min": None, "samples": len(samples), "paper_profile": _summary(scores[PAPER]),
               "confusion_png": png}
    lines = _table(f"OpenPose keypoints from {root}: {len(samples)} files, N = 1", scores) + [f"wrote {png}"]
    return figures, "\n".join(lines)


def photos(config: Config, root: Path, out_dir: Path, track: Track = _untracked) -> tuple[dict, str]:
    from pose2drone.perception.pose import PoseEstimator  # the models load only for this mode

    table = GestureTable.load(config.gestures.extra_tables)
    classifier = _classifiers(config, table)[config.gestures.profile]
    labels = read_photo_labels(root)
    estimator = PoseEstimator(config.pose)
    results = evaluate_photos(root, track(labels, "photos", len(labels)), estimator.estimate, classifier,
                              ViewEstimator(config.view), estimator.reset)
    by_gesture: dict[str, list[bool]] = {}
    for r in results:
        if r.gesture_ok is not None:
            by_gesture.setdefault(r.label.expected_gesture, []).append(r.gesture_ok)
    per_gesture = {g: float(np.mean(ok)) for g, ok in by_gesture.items() if g != "none"}
    arm_checks = [ok for r in results for ok in r.arm_checks]
    silent = by_gesture.get("none", [])
    figures = {
        "source": "images", "profile": config.gestures.profile,
        "mean_accuracy": float(np.mean(list(per_gesture.values()))) if per_gesture else None,
        "min_accuracy": min(per_gesture.values(), default=None),
        "per_gesture": per_gesture,
        "false_trigger_rate": 1.0 - float(np.mean(silent)) if silent else None,
        "false_events_10min": None,
        "arm_state_accuracy": float(np.mean(arm_checks)) if arm_checks else None,
        "arm_states_labelled": len(arm_checks),
        "photos": len(results),
        "nobody_found": sum(not r.found for r in results),
        "confusion_png": str(confusion_png(_photo_scores(table, results), out_dir / "confusion_images.png",
                                           f"photos in {root.name}, {config.gestures.profile} profile")),
        "failures": [{"image": r.label.image, "expected": r.label.expected_gesture, "gesture": r.gesture,
                      "arms": [a.value for a in r.arms],
                      "labelled_arms": [a.value if a else None for a in (r.label.right_arm, r.label.left_arm)]}
                     for r in results if r.gesture_ok is False or not all(r.arm_checks)],
    }
    lines = [f"photos in {root} through the perception stack, {config.gestures.profile} profile: {len(results)} photos, "
             f"nobody found in {figures['nobody_found']}"]
    lines += [f"  {g:<10} {sum(ok)}/{len(ok)} photos right" for g, ok in by_gesture.items()]
    lines.append(f"  arm states {sum(arm_checks)}/{len(arm_checks)} labelled arms right")
    lines += [f"  FAIL {f['image']}: expected {f['expected']} {f['labelled_arms']}, got {f['gesture']} {f['arms']}"
              for f in figures["failures"]]
    lines.append(f"wrote {figures['confusion_png']}")
    return figures, "\n".join(lines)


def _photo_scores(table: GestureTable, results: list) -> Scores:
    labels = (*table.names, NO_GESTURE)
    index = {name: i for i, name in enumerate(labels)}
    confusion = np.zeros((len(labels), len(labels)), dtype=np.int64)
    for r in results:
        if r.label.expected_gesture in index:
            confusion[index[r.label.expected_gesture], index.get(r.gesture, index[NO_GESTURE])] += 1
    return Scores(labels, confusion)
