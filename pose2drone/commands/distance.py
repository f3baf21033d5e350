"""`pose2drone distance collect|train|eval`: record, learn and measure the user's distance."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from pose2drone.commands.arg_types import non_negative_int, positive_float, positive_int
from pose2drone.commands.progress import progress
from pose2drone.config import Config, load_config
from pose2drone.errors import UserError
from pose2drone.perception.distance.model import METHODS
from pose2drone.video.factory import SOURCE_HELP
from pose2drone.wording import plural

if TYPE_CHECKING:
    from pose2drone.eval.distance.dataset import Dataset, SyntheticSpec

# Heavy imports (torch for training, OpenCV, the pose model) wait in the functions that need them:
# `pose2drone --help` loads every command module.

# The shipped models' training sets (the documented, reproducible command is the default of `train --synthetic`).
DEFAULT_ROWS = {"regression": 60000, "paper": 10000}


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("distance")
    actions = parser.add_subparsers(dest="distance_action", required=True)

    collect = actions.add_parser("collect", help="record feature rows of the user standing at a known distance")
    collect.add_argument("--cm", type=positive_float, required=True, help="the user's true distance from the camera")
    collect.add_argument("--source", required=True, help=SOURCE_HELP)
    collect.add_argument("--out", required=True, help="CSV file the rows are appended to")
    collect.add_argument("--height-cm", type=positive_float, help="the user's height, if known")
    collect.add_argument("--camera-height-m", type=float,
                         help="the camera's height above the ground the user stands on, if known")
    collect.add_argument("--camera-pitch-deg", type=float, help="the camera's pitch, + looking down (with --camera-height-m)")
    collect.add_argument("--frames", type=non_negative_int, default=0, help="stop after this many rows (0: until the source ends)")
    collect.add_argument("--save-frames", metavar="DIR", help="also write each used frame as a JPEG into DIR")
    collect.set_defaults(run=run_collect)

    fit = actions.add_parser("train", help="train a distance model (progress on stderr)")
    _add_data_arguments(fit)
    fit.add_argument("--method", choices=METHODS, default="regression")
    fit.add_argument("--rows", type=non_negative_int, default=0, help="synthetic rows (default: as the shipped model)")
    fit.add_argument("--epochs", type=positive_int, default=15)
    fit.add_argument("--seed", type=int, default=0)
    fit.add_argument("--out", required=True, help="the model file to write (.npz)")
    fit.set_defaults(run=run_train)

    evaluate = actions.add_parser("eval", help="the paper's Table I for the models and the geometric baseline")
    _add_data_arguments(evaluate)
    evaluate.add_argument("--per-class", type=positive_int, default=600, help="synthetic frames per distance (default 600)")
    evaluate.add_argument("--model", help="the regression model (default: the shipped one)")
    evaluate.add_argument("--paper-model", help="the paper's classifier (default: the shipped one)")
    evaluate.add_argument("--plot", metavar="PNG", help="write the W×H distribution per class and view (Fig. 6)")
    evaluate.add_argument("--json", action="store_true", help="print one JSON object")
    evaluate.set_defaults(run=run_eval)


def _add_data_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("data", nargs="*", help="CSV files from `distance collect`")
    parser.add_argument("--synthetic", action="store_true", help="the synthetic person seen through the Tello camera")


def _synthetic_spec(config: Config) -> SyntheticSpec:
    from pose2drone.eval.distance.dataset import SyntheticSpec

    return SyntheticSpec(head_box_margin=config.identity.head_box_margin, gamma=config.view.gamma)


def _read_data(paths: list[str]) -> Dataset:
    from pose2drone.eval.distance.dataset import Dataset, load_csv

    return Dataset.concatenate([load_csv(Path(p)) for p in paths])


def _fail(message: object) -> int:
    print(f"pose2drone: {message}", file=sys.stderr)
    return 1


def run_collect(args: argparse.Namespace) -> int:
    import cv2
    import numpy as np

    from pose2drone.eval.distance.dataset import Dataset, save_csv
    from pose2drone.geometry.camera import Intrinsics
    from pose2drone.perception.distance.anchors import GroundView, anchor_offsets
    from pose2drone.perception.distance.features import distance_features
    from pose2drone.perception.identity.face import FaceEmbedder
    from pose2drone.perception.identity.templates import load_templates
    from pose2drone.perception.identity.tracker import UserTracker
    from pose2drone.perception.pose import PoseEstimator
    from pose2drone.perception.view import ViewEstimator
    from pose2drone.commands.sources import expected_frames, open_source
    from pose2drone.video.factory import source_camera

    config = load_config(args.config)
    if (args.camera_height_m is None) != (args.camera_pitch_deg is None):
        raise UserError("give --camera-height-m and --camera-pitch-deg together (the geometry needs both)")
    templates = load_templates()
    embedder = FaceEmbedder() if templates.names else None
    estimator = PoseEstimator(config.pose)
    source = open_source(args.source, config)
    camera = source_camera(args.source, config)
    tracker = UserTracker(config.identity, templates, embedder)
    views = ViewEstimator(config.view)
    frames_dir = Path(args.save_frames) if args.save_frames else None
    if frames_dir:
        frames_dir.mkdir(parents=True, exist_ok=True)
    rows, offsets, skipped = [], [], 0
    total = args.frames or expected_frames(source)
    with source, progress(total=total, desc=f"collect at {args.cm:g} cm", unit="frame") as bar:
        for frame in source:
            bar.update()
            if source.independent_frames:
                estimator.reset()
            user = tracker.update(frame, estimator.estimate(frame))
            features = None if user is None else distance_features(user.skeleton, user.head_box,
                                                                   views.estimate(user.skeleton), frame.width, camera)
            if features is None:
                skipped += 1
                continue
            rows.append(features)
            offsets.append(anchor_offsets(user.skeleton, Intrinsics.of(camera, frame.width, frame.height)))
            if frames_dir:
                cv2.imwrite(str(frames_dir / f"{args.cm:g}cm_{frame.index:06d}.jpg"), frame.image)
            if args.frames and len(rows) >= args.frames:
                break
    if not rows:
        return _fail(f"no frame showed the user's head; nothing written ({plural(skipped, 'frame')} skipped)")
    height = args.height_cm if args.height_cm else np.nan
    known = args.camera_height_m is not None
    ground = GroundView(np.full(len(rows), args.camera_height_m if known else np.nan),
                        np.full(len(rows), args.camera_pitch_deg if known else np.nan), np.array(offsets))
    data = Dataset(np.array(rows), np.full(len(rows), args.cm), np.full(len(rows), height), ground,
                   ("collected",) * len(rows))
    save_csv(data, Path(args.out), append=True)
    print(f"{plural(len(rows), 'row')} at {args.cm:g} cm appended to {args.out} "
          f"({plural(skipped, 'frame')} without the user)")
    return 0


def _epochs(epochs: int):
    """The training's progress callback: a bar of epochs with the loss."""
    bar = progress(total=epochs, desc="train", unit="epoch")

    def report(epoch: int, _epochs: int, loss: float) -> None:
        bar.update(epoch - bar.n)
        bar.set_postfix(loss=f"{loss:.4f}")
        if epoch == epochs:
            bar.close()

    return report


def run_train(args: argparse.Namespace) -> int:
    from pose2drone.eval.distance.dataset import synthetic_training_set
    from pose2drone.eval.distance.training import TrainSpec, architecture_for, train
    from pose2drone.perception.distance.features import FEATURE_NAMES, PAPER_FEATURES

    config = load_config(args.config)
    if bool(args.synthetic) == bool(args.data):
        raise UserError("give either --synthetic or dataset CSV files")
    if args.synthetic:
        rows = args.rows or DEFAULT_ROWS[args.method]
        print(f"making {rows} synthetic rows (seed {args.seed}) ...", file=sys.stderr)
        data = synthetic_training_set(args.method, rows, args.seed, config.distance.classes_cm, _synthetic_spec(config))
        source = {"synthetic": True, "requested_rows": rows, "head_box_margin": config.identity.head_box_margin,
                  "gamma": config.view.gamma}
    else:
        data = _read_data(args.data)
        source = {"synthetic": False, "files": args.data}
    data_words = f"--synthetic --rows {source['requested_rows']}" if args.synthetic else " ".join(args.data)
    card = {"trained_on": source, "features": list(PAPER_FEATURES if args.method == "paper" else FEATURE_NAMES),
            "command": f"pose2drone distance train {data_words} --method {args.method} --epochs {args.epochs} --seed {args.seed}"}
    spec = TrainSpec(method=args.method, architecture=architecture_for(args.method, config.distance),
                     classes_cm=config.distance.classes_cm, epochs=args.epochs, seed=args.seed)
    model = train(data, spec, card, _epochs(args.epochs))
    model.save(Path(args.out))
    print(f"{args.method} model trained on {model.card['rows']} rows, saved to {args.out}")
    return 0


def run_eval(args: argparse.Namespace) -> int:
    from pose2drone.eval.distance.dataset import synthetic_test_set
    from pose2drone.eval.distance.evaluation import draw_area_distribution, format_table, table
    from pose2drone.perception.distance.altitude import regression_with_altitude
    from pose2drone.perception.distance.methods import GeometricBaseline
    from pose2drone.perception.distance.model import load_model, shipped_model_path

    config = load_config(args.config)
    if bool(args.synthetic) == bool(args.data):
        raise UserError("give either --synthetic or dataset CSV files")
    data = synthetic_test_set(args.per_class, _synthetic_spec(config)) if args.synthetic else _read_data(args.data)
    regression = load_model(Path(args.model) if args.model else shipped_model_path("regression"))
    paper = load_model(Path(args.paper_model) if args.paper_model else shipped_model_path("paper"))
    truth = data.distance_cm
    fused, used = regression_with_altitude(regression, data.features, data.ground)
    figures = table(fused.distance_cm, truth)
    figures["method"] = ("regression fused with the camera's height above the ground, the user's height not known; "
                         "the regression alone where the camera's height is not known")
    figures["altitude_rows"] = int(used.sum())
    figures["height_known"] = table(regression_with_altitude(regression, data.features, data.ground,
                                                             data.height_cm)[0].distance_cm, truth)
    figures["no_altitude"] = table(regression.estimate(data.features).distance_cm, truth)
    figures["no_altitude_height_known"] = table(regression.estimate(data.features, data.height_cm).distance_cm, truth)
    figures["paper"] = table(paper.estimate(data.features).distance_cm, truth)
    figures["baseline"] = table(GeometricBaseline(config.identity.head_box_margin).estimate(data.features).distance_cm, truth)
    if args.plot:
        draw_area_distribution(data, Path(args.plot))
    if args.json:
        print(json.dumps(figures))
        return 0
    print(f"{plural(len(data), 'row')}; distances in cm; MSD = mean signed deviation (estimate - truth)")
    print(f"{plural(figures['altitude_rows'], 'row')} fused with the camera's height above the ground")
    for name, result in (("regression + camera height (default), user's height not known", figures),
                         ("regression + camera height, user's height known", figures["height_known"]),
                         ("regression alone, user's height not known", figures["no_altitude"]),
                         ("regression alone, user's height known", figures["no_altitude_height_known"]),
                         ("paper: classifier + continuous post-processing", figures["paper"]),
                         ("geometric baseline", figures["baseline"])):
        print(format_table(name, result))
    if args.plot:
        print(f"W×H distribution written to {args.plot}")
    return 0
