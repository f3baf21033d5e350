"""`pose2drone gestures teach NAME --source SPEC`: record the registered user holding a new pose
(a webcam session guides them through three angles, then a stretch of everyday motion, in the
terminal and on the HUD), train its classifier and save it with the user's templates."""

from __future__ import annotations

import argparse
import time
from typing import TYPE_CHECKING

from pose2drone.config import Config, load_config
from pose2drone.commands.names import check_name
from pose2drone.errors import UserError
from pose2drone.gestures.taught import check_action
from pose2drone.perception.identity.templates import Templates, load_templates, save_templates
from pose2drone.wording import plural

if TYPE_CHECKING:
    from pose2drone.hud.teach import TeachHud


def pick_user(templates: Templates, wanted: str) -> str:
    if wanted:
        if wanted not in templates.users:
            raise UserError(f"{wanted!r} is not registered: run `pose2drone register {wanted} --source ...` first")
        return wanted
    if len(templates.names) != 1:
        raise UserError("a taught gesture belongs to a registered user: register one with `pose2drone register NAME`"
                        if not templates.names else f"several users are registered ({', '.join(templates.names)}): "
                        "say whose gesture it is with --user NAME")
    return templates.names[0]


def run_teach(args: argparse.Namespace) -> int:
    from pose2drone.hud.teach import TeachHud

    from pose2drone.eval.gestures.teaching import check_gesture_name
    from pose2drone.gestures.table import GestureTable

    # The name and the action before any frame is recorded: a session is minutes of someone's time.
    check_name(args.name, "gesture")
    check_action(args.action)
    config = load_config(args.config)
    check_gesture_name(args.name, GestureTable.load(config.gestures.extra_tables))
    templates = load_templates()
    user = pick_user(templates, args.user or config.identity.user)
    hud = None if args.no_hud else TeachHud(config.app, args.hud_host, args.hud_port)  # a busy port: before the models load
    try:
        if hud is not None:
            hud.start()
            print(f"HUD: {hud.url}", flush=True)
        return teach_session(args, config, templates, user, hud)
    finally:
        if hud is not None:
            hud.close()


def teach_session(args: argparse.Namespace, config: Config, templates: Templates, user: str,
                  hud: TeachHud | None) -> int:
    """Records, trains and saves; the HUD (None: none) shows each step and the outcome."""
    from pose2drone.commands.teach_recording import Phases, Recorder, Seen
    from pose2drone.eval.gestures.teaching import TeachError, teach
    from pose2drone.gestures.table import GestureTable
    from pose2drone.gestures.taught import TaughtGesture

    recorder = Recorder(config, templates, user, args.name, hud)
    phases = Phases() if args.source.startswith("webcam") else None
    demo: list[Seen] = []
    everyday: list[Seen] = []
    for phase, seen in recorder.frames(args.source, phases):
        (everyday if phases is not None and phase == len(phases) - 1 else demo).append(seen)
    if args.everyday:
        everyday += [seen for _, seen in recorder.frames(args.everyday, None)]
    print(f"{user} seen in {plural(len(demo), 'frame')} of the pose, {len(everyday)} of everyday motion; training ...")
    start = time.perf_counter()
    others = [TaughtGesture.from_data(name, data) for name, data in templates.taught(user).items()]
    try:
        with recorder.training():
            taught = teach(args.name, args.action, args.view, demo, everyday, config,
                           GestureTable.load(config.gestures.extra_tables), others=others)
    except TeachError as exc:
        recorder.tell(stage="refused", outcome=f"refused: {exc}")
        raise
    path = save_templates(templates.with_gesture(user, taught.name, taught.to_data()))
    line = (f"taught {taught.name!r} ({taught.action}, {taught.view} view) to {user} in "
            f"{time.perf_counter() - start:.0f} s; saved in {path}")
    recorder.tell(stage="taught", outcome=line)
    print(line)
    return 0


def run_forget(args: argparse.Namespace) -> int:
    templates = load_templates()
    owners = [u for u, taught in templates.gestures.items() if args.name in taught and (not args.user or u == args.user)]
    if not owners:
        raise UserError(f"no taught gesture {args.name!r}: `pose2drone gestures` lists them")
    for user in owners:
        templates = templates.without_gesture(user, args.name)
    save_templates(templates)
    print(f"forgot {args.name!r} ({', '.join(owners)})")
    return 0
