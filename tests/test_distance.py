"""Distance: features, the paper's post-processing, the regression's pinhole scaling, model files,
training a tiny model, datasets, and the eval command on a small file."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from pose2drone.cli import main
from pose2drone.config import DistanceConfig, IdentityConfig, ViewConfig
from pose2drone.eval.distance.dataset import (CLASSES_CM, Dataset, DatasetError, load_csv, save_csv,
                                              synthetic_dataset, synthetic_training_set)
from pose2drone.eval.distance.training import TrainSpec, architecture_for, train
from pose2drone.geometry.body import BodyParams
from pose2drone.geometry.camera import CameraPose, PinholeCamera
from pose2drone.perception.distance.estimator import DistanceEstimator
from pose2drone.perception.distance.features import (FEATURE_NAMES, HEAD_AREA, HEAD_HEIGHT, HEAD_WIDTH, NECK_HIP,
                                                     distance_features)
from pose2drone.perception.distance.methods import GeometricBaseline, paper_distance
from pose2drone.errors import ModelError
from pose2drone.perception.distance.model import Architecture, load_model, shipped_model_path
from pose2drone.perception.identity.head_box import head_box
from pose2drone.perception.view import ViewEstimator
from pose2drone.sim.kinematics import Placement, pose_person
from pose2drone.sim.observe import ObservationNoise, observe
from pose2drone.sim.posture import Posture
from pose2drone.types import Box, IdentityState, Joint, Skeleton, User, View

SIZE_COLUMNS = [i for i, name in enumerate(FEATURE_NAMES) if name.endswith("_px")]


def person_at(distance_m: float, heading_deg: float = 180.0, seed: int = 0) -> Skeleton:
    body = BodyParams()
    camera = PinholeCamera(pose=CameraPose(z=0.936 * body.height_m))
    noise = ObservationNoise(joint_noise=0.002, drop_probability=0.0)
    return observe(pose_person(body, Posture(), Placement(distance_m, 0.0, heading_deg)), camera, noise,
                   np.random.default_rng(seed))


def user_of(skeleton: Skeleton, box: Box | None = None) -> User:
    return User(skeleton, box or head_box(skeleton, 0.1), "ada", IdentityState.MATCHED, 1.0)


@pytest.fixture(scope="module")
def small_set() -> Dataset:
    return synthetic_dataset([cm for cm in CLASSES_CM for _ in range(40)], np.random.default_rng(7))


def test_features_are_the_papers_seven_then_body_lengths():
    skeleton = person_at(2.0)
    box = head_box(skeleton, 0.1)
    f = distance_features(skeleton, box, View.FRONT, 960)
    assert f is not None and f.shape == (len(FEATURE_NAMES),)
    assert f[HEAD_WIDTH] == pytest.approx(box.width) and f[HEAD_HEIGHT] == pytest.approx(box.height)
    assert f[HEAD_AREA] == pytest.approx(box.width * box.height)
    assert f[NECK_HIP] == pytest.approx(np.hypot(*(skeleton.xy[Joint.NECK] - skeleton.xy[Joint.L_HIP])))
    assert list(f[4:7]) == [1.0, 0.0, 0.0]
    half = distance_features(skeleton, box, View.BACK, 1920)  # a twice as wide frame: half the pixels
    assert half[HEAD_WIDTH] == pytest.approx(f[HEAD_WIDTH] / 2) and list(half[4:7]) == [0.0, 0.0, 1.0]


@pytest.mark.parametrize("box", [None, Box(5, 5, 5, 30), Box(0, 0, math.nan, 10)])
def test_no_head_box_no_distance(box):
    skeleton = person_at(2.0)
    assert distance_features(skeleton, box, View.FRONT, 960) is None
    if box is not None:
        assert DistanceEstimator(DistanceConfig(), IdentityConfig().head_box_margin).estimate(user_of(skeleton, box), View.FRONT, 960) is None


def test_nan_features_give_nan_not_a_number():
    model = load_model(shipped_model_path("regression"))
    features = distance_features(person_at(2.0), head_box(person_at(2.0), 0.1), View.FRONT, 960)
    bad = np.tile(features, (3, 1))
    bad[0, HEAD_HEIGHT] = np.nan
    bad[1, 4:7] = 0.0  # no view
    result = model.estimate(bad)
    assert np.isnan(result.distance_cm[:2]).all() and np.isfinite(result.distance_cm[2])


def test_paper_post_processing_shares_close_scores():
    classes = np.array(CLASSES_CM)
    scores = np.array([[0.05, 0.45, 0.40, 0.05, 0.05], [0.0, 0.0, 0.0, 0.1, 0.9]])
    result = paper_distance(scores, classes)
    assert result.distance_cm[0] == pytest.approx((150 * 0.45 + 200 * 0.40) / 0.85)
    assert result.distance_cm[1] == pytest.approx(300.0)  # 0.1 is 0.8 below the best: no share


@pytest.mark.parametrize("method", ["regression", "paper"])
def test_shipped_models_read_the_synthetic_person(method):
    estimator = DistanceEstimator(DistanceConfig(method=method), IdentityConfig().head_box_margin)
    for metres in (1.2, 2.0, 2.8):
        skeleton = person_at(metres)
        view = ViewEstimator(ViewConfig()).estimate(skeleton)
        estimate = estimator.estimate(user_of(skeleton), view, 960)
        assert estimate is not None and abs(estimate.distance_cm - 100 * metres) < 30
        assert estimate.spread_cm > 0


def test_regression_is_a_pinhole_k_times_smaller_is_k_times_farther():
    model = load_model(shipped_model_path("regression"))
    skeleton = person_at(1.5)
    features = distance_features(skeleton, head_box(skeleton, 0.1), View.FRONT, 960)
    scaled = np.tile(features, (3, 1))
    for row, k in zip(scaled, (1.0, 1.5, 2.0)):
        row[SIZE_COLUMNS] /= k
        row[HEAD_AREA] = features[HEAD_AREA] / k**2
    d = model.estimate(scaled).distance_cm
    np.testing.assert_allclose(d / d[0], [1.0, 1.5, 2.0], rtol=1e-4)


def test_a_known_height_scales_the_regression():
    model = load_model(shipped_model_path("regression"))
    skeleton = person_at(2.0)
    features = distance_features(skeleton, head_box(skeleton, 0.1), View.FRONT, 960)[None, :]
    average, tall = model.estimate(features).distance_cm[0], model.estimate(features, 1.1 * 172.5).distance_cm[0]
    assert tall == pytest.approx(1.1 * average)


def test_baseline_is_a_pinhole_with_average_sizes():
    skeleton = person_at(2.0)
    features = distance_features(skeleton, head_box(skeleton, 0.1), View.FRONT, 960)[None, :]
    estimate = GeometricBaseline(IdentityConfig().head_box_margin).estimate(features).distance_cm[0]
    assert 160 < estimate < 240
    features[0, NECK_HIP] = np.nan  # the head box alone still says something
    assert np.isfinite(GeometricBaseline(IdentityConfig().head_box_margin).estimate(features).distance_cm[0])


def test_a_tiny_model_learns_and_survives_its_file(tmp_path, small_set):
    train_set = synthetic_training_set("regression", 600, 3, CLASSES_CM)
    spec = TrainSpec(method="regression", architecture=Architecture(width=32, layers=2, dropout=0.0), classes_cm=CLASSES_CM,
                     epochs=6, batch_size=64)
    model = train(train_set, spec, {"purpose": "test"})
    errors = np.abs(model.estimate(small_set.features).distance_cm - small_set.distance_cm)
    constant = np.abs(train_set.distance_cm.mean() - small_set.distance_cm)
    assert errors.mean() < 0.6 * constant.mean()
    path = tmp_path / "m.npz"
    model.save(path)
    loaded = load_model(path)
    assert loaded.card["purpose"] == "test" and loaded.card["rows"] == len(train_set)
    np.testing.assert_allclose(loaded.estimate(small_set.features).distance_cm,
                               model.estimate(small_set.features).distance_cm, rtol=0.02)


def test_the_paper_classifier_trains_on_its_classes(small_set):
    train_set = synthetic_training_set("paper", 500, 4, CLASSES_CM)
    assert set(train_set.distance_cm) <= set(CLASSES_CM)
    spec = TrainSpec(method="paper", architecture=Architecture(width=32, layers=2, dropout=0.0), classes_cm=CLASSES_CM,
                     epochs=4, batch_size=64)
    model = train(train_set, spec, {})
    estimate = model.estimate(small_set.features).distance_cm
    assert np.all((estimate >= 100) & (estimate <= 300))


@pytest.mark.parametrize("content, message", [(b"not a zip", "corrupt"), (None, "not found")])
def test_bad_model_files_are_refused(tmp_path, content, message):
    path = tmp_path / "m.npz"
    if content is not None:
        path.write_bytes(content)
    with pytest.raises(ModelError, match=message):
        load_model(path)


def test_an_old_model_file_is_refused(tmp_path):
    path = tmp_path / "old.npz"
    np.savez(path, meta=np.array(json.dumps({"format": "pose2drone-distance-model", "version": 0})))
    with pytest.raises(ModelError, match="version 0"):
        load_model(path)


def test_csv_round_trip_and_bad_csv(tmp_path, small_set):
    path = tmp_path / "rows.csv"
    save_csv(small_set, path)
    save_csv(small_set, path, append=True)
    loaded = load_csv(path)
    assert len(loaded) == 2 * len(small_set)
    np.testing.assert_allclose(loaded.features[: len(small_set)], small_set.features, rtol=1e-5, equal_nan=True)
    np.testing.assert_allclose(loaded.height_cm[: len(small_set)], small_set.height_cm, rtol=1e-5)
    (tmp_path / "bad.csv").write_text("a,b\n1,2\n")
    with pytest.raises(DatasetError, match="not a distance dataset"):
        load_csv(tmp_path / "bad.csv")


def test_eval_command_prints_table_one_as_json(tmp_path, small_set, capsys):
    path = tmp_path / "rows.csv"
    save_csv(small_set, path)
    png = tmp_path / "fig6.png"
    assert main(["distance", "eval", str(path), "--json", "--plot", str(png)]) == 0
    figures = json.loads(capsys.readouterr().out)
    for result in (figures, figures["baseline"], figures["paper"]):
        assert {"mae_cm", "msd_cm", "mae_cm_per_class", "mae_cm_between_classes"} <= set(result)
        assert set(result["mae_cm_per_class"]) == {f"{c:g}" for c in CLASSES_CM}
    assert figures["mae_cm"] < 30
    assert png.stat().st_size > 1000
    assert main(["distance", "eval", str(tmp_path / "missing.csv")]) == 2  # a bad file: a usage error


def test_numpy_forward_pass_is_the_networks():
    import torch

    from pose2drone.eval.distance.network import DistanceNet, numpy_weights
    from pose2drone.perception.distance.network import NumpyNet

    torch.manual_seed(0)
    net = DistanceNet(5, 3, width=16, layers=3, dropout=0.5).eval()
    x = np.random.default_rng(0).normal(size=(4, 5))
    with torch.no_grad():
        expected = net(torch.from_numpy(x.astype(np.float32))).numpy()
    np.testing.assert_allclose(NumpyNet(numpy_weights(net), 5, 3, 16, 3)(x), expected, rtol=1e-5, atol=1e-6)


def test_training_builds_the_network_and_classes_the_config_gives():
    assert architecture_for("paper", DistanceConfig()) == Architecture(width=1000, layers=4, dropout=0.2)  # the paper's
    mine = DistanceConfig(classes_cm=(120.0, 240.0), regression_layers=2, regression_width=64, dropout=0.1)
    assert architecture_for("regression", mine) == Architecture(width=64, layers=2, dropout=0.1)
    assert set(synthetic_training_set("paper", 40, 5, mine.classes_cm).distance_cm) == {120.0, 240.0}




@pytest.mark.parametrize("change", ["drop a layer", "reshape a weight"])
def test_weights_that_do_not_fit_the_network_are_refused(tmp_path, change):
    with np.load(shipped_model_path("regression")) as data:
        arrays = {name: data[name] for name in data.files}
    if change == "drop a layer":
        del arrays["net.hidden.0.bias"]
    else:
        arrays["net.out.weight"] = arrays["net.out.weight"][:, :-1]
    path = tmp_path / "m.npz"
    np.savez(path, **arrays)
    with pytest.raises(ModelError, match="does not fit its network"):
        load_model(path)


def test_flying_never_imports_torch():
    import subprocess
    import sys

    code = ("import sys, pose2drone.flight.flight, pose2drone.cli; pose2drone.cli.build_parser(); from pose2drone.perception.distance.model import "
            "load_model, shipped_model_path; load_model(shipped_model_path('regression')); "
            "print(sorted(m for m in ('torch', 'matplotlib') if m in sys.modules))")
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip() == "[]"


def test_eval_reports_every_distance_the_data_holds(tmp_path, capsys):
    """The README's own collection runs 150-400 cm: 350 and 400 are no class, and are reported too."""
    distances = [150.0, 200.0, 250.0, 300.0, 350.0, 400.0]
    data = synthetic_dataset([cm for cm in distances for _ in range(12)], np.random.default_rng(5))
    path = tmp_path / "rows.csv"
    save_csv(data, path)
    assert main(["distance", "eval", str(path), "--json"]) == 0
    figures = json.loads(capsys.readouterr().out)
    for result in (figures, figures["paper"], figures["baseline"]):
        assert result["rows_per_distance"] == {f"{cm:g}": 12 for cm in distances}
        assert set(result["mae_cm_per_distance"]) == {f"{cm:g}" for cm in distances}
        assert result["off_class_rows"] == 24 and sum(result["rows_per_distance"].values()) == result["rows"] == 72
        # The paper's classes stay a section of their own, of the classes present.
        assert set(result["mae_cm_per_class"]) == {"150", "200", "250", "300"}
    assert figures["mae_cm_per_distance"]["200"] == figures["mae_cm_per_class"]["200"]
    assert main(["distance", "eval", str(path)]) == 0
    text = capsys.readouterr().out
    assert "the paper's classes" in text
    assert "every distance in the data (72 rows, 24 at no class distance, 0 without an estimate)" in text
    [row] = {line for line in text.splitlines() if line.strip().startswith("cm") and "350" in line}
    assert row.split()[1:] == ["150", "200", "250", "300", "350", "400"]
