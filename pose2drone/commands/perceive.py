"""`pose2drone perceive SOURCE`: the people in each frame, their track ids, views, arm states, the
gesture each forms (this frame alone, before the temporal filter) and joints."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import cv2

from pose2drone.commands.arg_types import non_negative_int
from pose2drone.commands.progress import progress, say
from pose2drone.commands.sources import expected_frames, no_frames, open_source
from pose2drone.config import load_config
from pose2drone.gestures.classifier import GestureClassifier
from pose2drone.gestures.table import GestureTable
from pose2drone.perception.drawing import draw_skeleton, person_label
from pose2drone.perception.pose import PoseEstimator
from pose2drone.perception.view import ViewEstimator
from pose2drone.types import Frame, Joint, Skeleton, View
from pose2drone.video.factory import SOURCE_HELP
from pose2drone.video.source import FrameSource
from pose2drone.wording import plural


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("perceive")
    parser.add_argument("source", help=SOURCE_HELP)
    parser.add_argument("--json", action="store_true", help="one JSON object per frame (JSON Lines)")
    parser.add_argument("--annotate", metavar="OUT", help="write each frame with skeletons drawn into OUT")
    parser.add_argument("--max-frames", type=non_negative_int, default=0, help="stop after this many frames (0: all)")
    parser.set_defaults(run=run)


def person_record(skeleton: Skeleton, view: View, gestures: GestureClassifier | None = None) -> dict:
    joints = {
        joint.name.lower(): (
            [round(float(skeleton.xy[joint, 0]), 1), round(float(skeleton.xy[joint, 1]), 1),
             round(float(skeleton.confidence[joint]), 3)]
            if skeleton.seen(joint) else None
        )
        for joint in Joint
    }
    record = {"track_id": skeleton.track_id, "view": view.value}
    if gestures is not None:
        right, left = gestures.arm_states(skeleton)
        record |= {"arms": {"right": right.value, "left": left.value}, "gesture": gestures.classify(skeleton, view)}
    return record | {"joints": joints}


def frame_name(source: FrameSource, frame: Frame) -> str:
    paths = getattr(source, "paths", None)
    return str(paths[frame.index]) if paths else f"frame {frame.index}"


def _text(name: str, people: list[dict]) -> str:
    lines = [f"{name}: {len(people)} {'person' if len(people) == 1 else 'people'}"]
    for person in people:
        seen = {k: v for k, v in person["joints"].items() if v is not None}
        joints = " ".join(f"{k}=({v[0]:.0f},{v[1]:.0f})" for k, v in seen.items())
        arms = person["arms"]
        lines.append(f"  #{person['track_id']} {person['view']}, right arm {arms['right']}, left arm {arms['left']}, "
                     f"gesture {person['gesture'] or 'none'}; {len(seen)}/18 joints: {joints}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    config = load_config(args.config)
    estimator = PoseEstimator(config.pose)
    source = open_source(args.source, config)
    views = ViewEstimator(config.view)
    table = GestureTable.load(config.gestures.extra_tables)
    gestures = GestureClassifier(config.gestures.active_profile, table, config.gestures.joint_min_confidence)
    out = Path(args.annotate) if args.annotate else None
    if out:
        out.mkdir(parents=True, exist_ok=True)
    count = 0
    total = expected_frames(source)
    if total is not None and args.max_frames:
        total = min(total, args.max_frames)
    with source, progress(total=total, desc="perceive", unit="frame", quiet=args.json) as bar:
        for frame in source:
            if source.independent_frames:
                estimator.reset()
            skeletons = estimator.estimate(frame)
            people = [person_record(s, views.estimate(s), gestures) for s in skeletons]
            name = frame_name(source, frame)
            if args.json:
                print(json.dumps({"frame": frame.index, "source": name, "t": frame.t, "people": people}))
            else:
                say(_text(name, people), bar)
            bar.update()
            if out:
                image = frame.image.copy()
                for skeleton in skeletons:
                    draw_skeleton(image, skeleton, person_label(skeleton, views.estimate(skeleton)))
                cv2.imwrite(str(out / f"frame_{frame.index:06d}.jpg"), image)
            count += 1
            if args.max_frames and count >= args.max_frames:
                break
        stats = source.stats()
    if count == 0:
        raise no_frames(args.source)
    pose = estimator.stats
    print(f"{plural(count, 'frame')}; detector ran on {pose.detector_runs}, {pose.frames_rejected} rejected; "
          f"source dropped {stats.frames_dropped_stale} stale, {stats.files_unreadable} unreadable",
          file=sys.stderr)
    return 0
