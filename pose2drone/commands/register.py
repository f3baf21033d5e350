"""`pose2drone register NAME --images DIR | --source SPEC`, `pose2drone users`, `pose2drone unregister NAME`."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from pose2drone.commands.arg_types import positive_float, positive_int
from pose2drone.commands.names import check_name
from pose2drone.commands.progress import progress, say
from pose2drone.commands.sources import expected_frames, open_source
from pose2drone.config import load_config
from pose2drone.errors import UserError
from pose2drone.perception.identity.face import FaceEmbedder
from pose2drone.perception.identity.head_box import face_box
from pose2drone.perception.identity.templates import load_templates, save_templates, templates_path
from pose2drone.perception.pose import PoseEstimator
from pose2drone.types import Box, Frame, Skeleton
from pose2drone.video.factory import SOURCE_HELP
from pose2drone.video.source import SourceError
from pose2drone.wording import plural


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("register")
    parser.add_argument("name", help="the user's name")
    given = parser.add_mutually_exclusive_group(required=True)
    given.add_argument("--images", metavar="PATH", help="a photo or a folder of photos of the user")
    given.add_argument("--source", help=f"a live camera or video; several frames are taken ({SOURCE_HELP})")
    parser.add_argument("--frames", type=positive_int, default=5, help="templates to take from --source (default 5)")
    parser.add_argument("--every", type=positive_int, default=10, help="take a --source frame every N frames (default 10)")
    parser.add_argument("--replace", action="store_true", help="replace the user's templates instead of adding")
    parser.add_argument("--height-cm", type=positive_float, help="the user's height: sharpens the distance estimate")
    parser.set_defaults(run=run_register)

    users = subparsers.add_parser("users")
    users.set_defaults(run=run_users)

    unregister = subparsers.add_parser("unregister")
    unregister.add_argument("name")
    unregister.set_defaults(run=run_unregister)


def _largest_face(frame: Frame, skeletons: list[Skeleton], min_face_px: int) -> tuple[Box | None, int]:
    """The biggest face among the people (the user stands closest when registering), and how many there are."""
    faces = [f for s in skeletons if (f := face_box(s, frame.width, frame.height, min_face_px)) is not None]
    return max(faces, key=lambda box: box.area, default=None), len(faces)


def _sources(args: argparse.Namespace) -> tuple[str, int, int]:
    """What make_source opens, how many templates at most, and the frame stride."""
    if args.images:
        if not Path(args.images).exists():
            raise SourceError(f"no such file or folder: {args.images}")
        return args.images, 0, 1
    return args.source, max(1, args.frames), max(1, args.every)


class NotRegistered(UserError):
    """A name that is not a registered user's: the user's mistake (exit 2), as `fly --user` has it."""


def run_register(args: argparse.Namespace) -> int:
    check_name(args.name, "user")  # before a frame is read
    config = load_config(args.config)
    if args.height_cm is not None and not 50 <= args.height_cm <= 250:
        print(f"pose2drone: --height-cm {args.height_cm:g} is not a person's height (50-250)", file=sys.stderr)
        return 2
    templates = load_templates()
    embedder = FaceEmbedder()
    estimator = PoseEstimator(config.pose)
    spec, wanted, every = _sources(args)
    source = open_source(spec, config)
    embeddings = []
    total = expected_frames(source) if not wanted else wanted * every
    with source, progress(total=total, desc=f"register {args.name}", unit="frame") as bar:
        for count, frame in enumerate(source):
            bar.update()
            if source.independent_frames:
                estimator.reset()
            skeletons = estimator.estimate(frame)
            if count % every:
                continue
            paths = getattr(source, "paths", None)
            name = str(paths[frame.index]) if paths else f"frame {frame.index}"
            face, faces = _largest_face(frame, skeletons, config.identity.min_face_px)
            embedding = embedder.embed(frame.image, face) if face is not None else None
            if embedding is None:
                say(f"  {name}: no face to read, skipped", bar, sys.stderr)
                continue
            if faces > 1:
                say(f"  {name}: {faces} faces, took the largest", bar, sys.stderr)
            embeddings.append(embedding)
            if wanted and len(embeddings) >= wanted:
                break
    if not embeddings:
        print(f"pose2drone: no face found; {args.name} is not registered", file=sys.stderr)
        return 1
    templates = templates.with_user(args.name, np.array(embeddings), replace=args.replace, height_cm=args.height_cm)
    path = save_templates(templates)
    print(f"registered {args.name}: {plural(len(embeddings), 'new template')}, "
          f"{len(templates.users[args.name])} in all, in {path}")
    return 0


def run_users(args: argparse.Namespace) -> int:
    templates = load_templates()
    print(f"templates: {templates_path()}")
    if not templates.names:
        print("  nobody registered: the largest person in view is followed (pose2drone register NAME)")
    for name, rows in templates.users.items():
        height = templates.heights_cm.get(name)
        print(f"  {name}: {plural(len(rows), 'template')}" + (f", {height:g} cm tall" if height else ""))
    return 0


def run_unregister(args: argparse.Namespace) -> int:
    templates = load_templates()
    if args.name not in templates.users:
        raise NotRegistered(f"{args.name!r} is not registered: `pose2drone users` lists who is")
    save_templates(templates.without_user(args.name))
    print(f"unregistered {args.name}")
    return 0
