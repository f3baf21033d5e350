"""The evaluation's scoring and the `eval gestures` command, on small synthetic runs."""

import json

import numpy as np
import pytest

from pose2drone.cli import main
from pose2drone.config import GestureConfig, ViewConfig
from pose2drone.eval.gestures.evaluation import Scores, count_events, score
from pose2drone.eval.gestures.synthetic import everyday_samples, everyday_stream, gesture_samples
from pose2drone.gestures.classifier import GestureClassifier
from pose2drone.gestures.recognizer import GestureRecognizer
from pose2drone.gestures.table import NO_GESTURE, GestureTable
from pose2drone.perception.view import ViewEstimator

TABLE = GestureTable.load()


def test_scores_read_the_confusion_matrix():
    labels = ("Up", "Down", NO_GESTURE)
    s = Scores(labels, np.array([[8, 0, 2], [1, 3, 0], [1, 0, 99]]))
    assert s.per_gesture == {"Up": 0.8, "Down": 0.75}
    assert s.mean_accuracy == pytest.approx(0.775) and s.min_accuracy == 0.75
    assert s.false_trigger_rate == pytest.approx(0.01) and s.no_gesture_samples == 100
    assert Scores(labels, np.array([[0, 0, 0], [0, 4, 0], [0, 0, 0]])).gestures == ("Down",)


def test_synthetic_samples_are_labelled_and_mostly_right():
    rng = np.random.default_rng(11)
    samples = list(gesture_samples(TABLE, 20, rng)) + list(everyday_samples(4, rng))
    assert len(samples) == 20 * len(TABLE.names) + 4 * 15
    classifiers = {p: GestureClassifier(getattr(GestureConfig(), p), TABLE, 0.1) for p in ("default", "paper")}
    scores = score(samples, classifiers, ViewEstimator(ViewConfig()))
    assert scores["default"].mean_accuracy > 0.9 and scores["default"].false_trigger_rate < 0.05
    assert scores["default"].confusion.sum() == len(samples)


def test_everyday_stream_is_timed_at_the_frame_rate():
    rng = np.random.default_rng(3)
    times = [t for t, _ in everyday_stream(2.0, 30.0, rng)]
    assert len(times) == 60 and np.allclose(np.diff(times), 1 / 30)


def test_count_events_counts_each_event():
    from gesture_skeletons import skeleton

    up = skeleton(right="forearm_up", left="forearm_up")
    stream = [(k / 30, up) for k in range(60)]
    paper = GestureRecognizer(GestureConfig(profile="paper"))  # no hold window to watch first
    assert count_events(stream, paper, ViewEstimator(ViewConfig())) == {"Up": 4}


def test_the_command_prints_one_json_object_with_the_issues_keys(tmp_path, capsys):
    code = main(["eval", "gestures", "--synthetic", "--json", "--per-gesture", "6", "--minutes", "0.2",
                 "--out", str(tmp_path)])
    assert code == 0
    figures = json.loads(capsys.readouterr().out)
    for key in ("mean_accuracy", "min_accuracy", "per_gesture", "false_trigger_rate", "false_events_10min"):
        assert key in figures
    assert set(figures["per_gesture"]) == set(TABLE.names)
    assert 0.0 <= figures["min_accuracy"] <= figures["mean_accuracy"] <= 1.0
    assert (tmp_path / "confusion_synthetic.png").read_bytes()[:4] == b"\x89PNG"
    assert (tmp_path / "accuracy_vs_noise.png").read_bytes()[:4] == b"\x89PNG"
    assert figures["noise_curve"]["joint_noise"][0] == 0.0


def test_the_json_has_the_foreshortened_views_and_the_waving_arms_beside_the_standard_set(tmp_path, capsys):
    assert main(["eval", "gestures", "--synthetic", "--json", "--per-gesture", "4", "--minutes", "0.2",
                 "--out", str(tmp_path)]) == 0
    figures = json.loads(capsys.readouterr().out)
    fore = figures["foreshortened"]
    assert fore["elevation_deg"] == [-40.0, 40.0] and fore["arm_turn_deg"] == 60.0 and fore["samples_per_gesture"] == 4
    for recall in (fore, fore["paper_profile"]):
        assert set(recall["per_gesture"]) == set(TABLE.names)
        assert recall["min_accuracy"] == min(recall["per_gesture"].values())
        assert recall["mean_accuracy"] == pytest.approx(np.mean(list(recall["per_gesture"].values())))
    assert (tmp_path / "confusion_foreshortened.png").read_bytes()[:4] == b"\x89PNG"
    waving = figures["waving"]
    assert waving["minutes"] == 0.2
    for events in (waving, waving["paper_profile"]):
        assert set(events["false_events"]) <= set(TABLE.names)
        assert events["false_events_10min"] == pytest.approx(sum(events["false_events"].values()) * 10 / 0.2)


def test_the_new_sets_draw_from_their_own_streams_so_the_standard_figures_stay(tmp_path):
    from dataclasses import replace

    from pose2drone.config import Config
    from pose2drone.eval.gestures import eval_runs
    from pose2drone.eval.gestures.sizes import SyntheticSizes

    sizes = SyntheticSizes(per_gesture=3, per_everyday_pose=1, noise_levels=(0.0,), per_gesture_per_noise=1,
                           everyday_minutes=0.05, signal_minutes=0.05)
    standard = lambda figures: {k: v for k, v in figures.items() if k not in ("foreshortened", "waving")}
    short, _ = eval_runs.synthetic(Config(), tmp_path, 7, sizes)
    longer, _ = eval_runs.synthetic(Config(), tmp_path, 7, replace(sizes, signal_minutes=0.1))
    assert standard(short) == standard(longer) and short["foreshortened"] == longer["foreshortened"]
    assert longer["waving"]["minutes"] == 0.1


def test_the_command_prints_the_table_ii_layout(tmp_path, capsys):
    assert main(["eval", "gestures", "--synthetic", "--per-gesture", "3", "--minutes", "0.05", "--out", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    assert "Table II" in text and "Mean" in text and "Side-Right" in text and "paper" in text


def test_the_photo_evaluation_writes_its_confusion_matrix_into_out(tmp_path, capsys):
    from conftest import DATA

    assert main(["eval", "gestures", "--images", str(DATA / "gestures"), "--json", "--out", str(tmp_path)]) == 0
    figures = json.loads(capsys.readouterr().out)
    assert figures["confusion_png"] == str(tmp_path / "confusion_images.png")
    assert (tmp_path / "confusion_images.png").read_bytes()[:4] == b"\x89PNG"
