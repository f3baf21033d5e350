"""The learned profile (the shipped classifier for the 11 gestures) and the learned classifier's
parts: features, the reject output and threshold, the float16 round trip."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pose2drone.cli import main
from pose2drone.config import Config, ConfigError, load_config
from pose2drone.eval.gestures.evaluation import score
from pose2drone.eval.gestures.synthetic import everyday_samples, foreshortened, gesture_samples
from pose2drone.gestures.keypoints import DEPTH_FEATURES, FEATURES, features, mirrored, with_depth
from pose2drone.gestures.learned import LearnedModel
from pose2drone.gestures.learned_profile import LearnedClassifier, load_learned_profile
from pose2drone.gestures.profiles import frame_classifier
from pose2drone.gestures.recognizer import GestureRecognizer
from pose2drone.gestures.table import NO_GESTURE, GestureTable
from pose2drone.perception.view import ViewEstimator
from pose2drone.types import Skeleton, View

TABLE = GestureTable.load()
CONFIG = Config()


def test_the_shipped_model_knows_the_table_and_rejects():
    model = load_learned_profile()
    assert model.labels == (*TABLE.names, NO_GESTURE) and 0.5 <= model.threshold < 1.0


def test_the_learned_profile_reads_unseen_synthetic_people_and_rejects_everyday_poses():
    rng = np.random.default_rng(77)  # the training seeds lie elsewhere
    samples = list(gesture_samples(TABLE, 30, rng)) + list(everyday_samples(20, rng))
    scores = score(samples, {"learned": frame_classifier(CONFIG.gestures, TABLE, "learned")}, ViewEstimator(CONFIG.view))
    assert scores["learned"].mean_accuracy >= 0.97 and scores["learned"].min_accuracy >= 0.9
    assert scores["learned"].false_trigger_rate <= 0.01


def test_the_learned_profile_reads_foreshortened_views_with_depth_and_without():
    rng = np.random.default_rng(78)
    samples = list(gesture_samples(TABLE, 30, rng, foreshortened()))
    flat = [(label, Skeleton(s.xy, s.confidence)) for label, s in samples]  # OpenPose's: no depth
    classifier = {"learned": frame_classifier(CONFIG.gestures, TABLE, "learned")}
    for tried in (samples, flat):
        scores = score(tried, classifier, ViewEstimator(CONFIG.view))["learned"]
        assert scores.mean_accuracy >= 0.97 and scores.min_accuracy >= 0.9


def test_the_profile_is_chosen_in_the_config(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text('[gestures]\nprofile = "learned"\n')
    recognizer = GestureRecognizer(load_config(path).gestures)
    assert isinstance(recognizer.classifier, LearnedClassifier)
    path.write_text('[gestures]\nprofile = "clever"\n')
    with pytest.raises(ConfigError, match="learned"):
        load_config(path)


def test_eval_gestures_scores_the_learned_profile_beside_the_papers(tmp_path, capsys):
    assert main(["eval", "gestures", "--synthetic", "--json", "--profile", "learned", "--per-gesture", "6",
                 "--minutes", "0.2", "--out", str(tmp_path)]) == 0
    figures = json.loads(capsys.readouterr().out)
    assert figures["profile"] == "learned" and set(figures["per_gesture"]) == set(TABLE.names)
    assert "mean_accuracy" in figures["paper_profile"]


def test_features_centre_on_the_neck_scale_by_the_body_and_need_the_shoulders():
    rng = np.random.default_rng(0)
    _, skeleton = next(iter(gesture_samples(TABLE, 1, rng)))
    row = features(skeleton, View.FRONT, 0.1)
    shifted = Skeleton(skeleton.xy * 2.0 + 40.0, skeleton.confidence)
    assert row is not None and row.shape == (FEATURES,)
    assert np.allclose(features(shifted, View.FRONT, 0.1), row, atol=1e-5)
    assert np.allclose(mirrored(mirrored(row[None])), row[None])
    blind = skeleton.confidence.copy()
    blind[2] = 0.0  # the right shoulder unseen
    assert features(Skeleton(skeleton.xy, blind), View.FRONT, 0.1) is None


def test_the_depth_block_reads_depth_from_the_neck_and_is_zero_without_it():
    rng = np.random.default_rng(0)
    _, skeleton = next(iter(gesture_samples(TABLE, 1, rng)))
    assert skeleton.depth is not None
    row = with_depth(skeleton, View.FRONT, 0.1)
    assert row is not None and row.shape == (FEATURES + DEPTH_FEATURES,)
    assert np.allclose(row[:FEATURES], features(skeleton, View.FRONT, 0.1)) and row[-1] == 1.0
    deeper = Skeleton(skeleton.xy, skeleton.confidence, depth=skeleton.depth + 100.0)
    assert np.allclose(with_depth(deeper, View.FRONT, 0.1), row, atol=1e-5)  # only the depth from the neck counts
    flat = with_depth(Skeleton(skeleton.xy, skeleton.confidence), View.FRONT, 0.1)
    assert np.allclose(flat[:FEATURES], row[:FEATURES]) and not flat[FEATURES:].any()


def test_the_learned_rows_put_back_a_hidden_shoulder():
    rng = np.random.default_rng(0)
    _, skeleton = next(iter(gesture_samples(TABLE, 1, rng)))
    blind = skeleton.confidence.copy()
    blind[2] = 0.0  # the right shoulder unseen: the neck and the left shoulder place it
    row = with_depth(Skeleton(skeleton.xy, blind, depth=skeleton.depth), View.FRONT, 0.1)
    assert row is not None and row[-1] == 1.0


def test_a_model_below_its_threshold_rejects_and_survives_float16():
    model = load_learned_profile()
    again = LearnedModel.from_arrays(model.to_arrays())
    rows = np.random.default_rng(1).normal(0, 1, (20, model.inputs)).astype(np.float32)
    assert again.classify_rows(rows) == model.classify_rows(rows)
    strict = LearnedModel(model.labels, model.weights, 1.01, model.inputs)
    assert strict.classify_rows(rows) == [None] * 20
