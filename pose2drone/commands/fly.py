"""`pose2drone fly`: fly a vehicle with the whole pipeline, a web HUD and a flight log."""

from __future__ import annotations

import argparse
import dataclasses
import signal
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING

from pose2drone.flight.backends import BACKENDS, SIMULATOR
from pose2drone.commands.arg_types import non_negative_int, port, positive_float, positive_int
from pose2drone.config import Config, load_config
from pose2drone.control.modes import Mode
from pose2drone.errors import UserError
from pose2drone.video.factory import SOURCE_HELP

if TYPE_CHECKING:
    from pose2drone.sim.wall_clock import WallClockSim

# Heavy imports wait in the functions that need them: `pose2drone --help` loads every command module.


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("fly")
    parser.add_argument("--backend", choices=BACKENDS, required=True, help="the vehicle")
    parser.add_argument("--source", required=True, help=SOURCE_HELP)
    parser.add_argument("--connect", help="the Tello's HOST[:PORT], or a MAVLink connection string "
                                          "(default: tello.host / mavlink.connect)")
    parser.add_argument("--user", help="the registered user to follow (default: identity.user, else anyone registered)")
    parser.add_argument("--mode", choices=[m.value for m in Mode], default=Mode.MANUAL.value,
                        help="the mode to start in (default: manual; keys 1 and 2 toggle follow and gestures)")
    parser.add_argument("--takeoff", action="store_true", help="take off at start instead of waiting for the T key")
    parser.add_argument("--out", help="folder for the flight log and photos (default: app.out_dir/<date-time>)")
    parser.add_argument("--fps", type=positive_float, default=30.0,
                        help="the camera rate a recording is played at, at most (default 30)")
    parser.add_argument("--loops", type=non_negative_int, default=1, help="times a recording plays, 0 for ever (default 1)")
    parser.add_argument("--repeat", type=positive_int, default=1,
                        help="frames each image of a recording is shown for: photos as a video (default 1)")
    parser.add_argument("--drop-late", action="store_true",
                        help="a recording drops the frames perception is too slow for, as a live camera does "
                             "(default: every frame is perceived, the recording slowing down to perception's pace)")
    parser.add_argument("--duration", type=positive_float, help="end the flight after this many seconds")
    parser.add_argument("--no-hud", action="store_true", help="serve no HUD")
    parser.add_argument("--hud-host", help="bind the HUD to this address (off loopback it needs the printed token)")
    parser.add_argument("--hud-port", type=port, help="HUD port (default: app.hud_port)")
    parser.add_argument("--foxglove", type=port, nargs="?", const=-1, metavar="PORT",
                        help="serve the flight live to the Foxglove app (its WebSocket protocol) on PORT "
                             "(default: app.foxglove_port; 0: any free port)")
    parser.add_argument("--foxglove-host", help="bind the Foxglove server to this address (default: loopback); "
                                                "anyone who reaches it sees the camera")
    parser.set_defaults(run=run)


class UnknownUser(UserError):
    pass


def _config(args: argparse.Namespace) -> Config:
    config = load_config(args.config)
    if args.user:
        config = dataclasses.replace(config, identity=dataclasses.replace(config.identity, user=args.user))
    return config


def _simulator(config: Config) -> WallClockSim:
    """`--backend sim`: the simulated drone on the wall clock, handed to the app (which never imports sim)."""
    from pose2drone.sim.wall_clock import WallClockSim

    return WallClockSim(config)


def _check_user(config: Config) -> None:
    """Following someone never registered would take off and hover with nobody to follow."""
    from pose2drone.perception.identity.templates import load_templates

    name = config.identity.user
    if not name:
        return
    registered = load_templates().names
    if name not in registered:
        who = f"registered: {', '.join(registered)}" if registered else "nobody is registered"
        raise UnknownUser(f"user {name!r} is not registered ({who}); register them first: "
                          f"pose2drone register {name} --images DIR")


def run(args: argparse.Namespace) -> int:
    from bridges.base import BackendError
    from pose2drone.flight.flight import Flight, FlightOptions
    from pose2drone.commands.sources import no_frames, open_source

    config = _config(args)
    _check_user(config)
    if not args.source.startswith(("webcam:", "tello")):
        open_source(args.source, config).close()  # a missing file, a folder without photos: before any vehicle
    out = Path(args.out) if args.out else Path(config.app.out_dir) / time.strftime("%Y%m%d-%H%M%S")
    options = FlightOptions(
        backend=args.backend, source=args.source, out_dir=out, connect=args.connect, mode=Mode(args.mode),
        takeoff=args.takeoff, fps=args.fps, loops=args.loops, repeat=args.repeat, drop_late=args.drop_late,
        hud=not args.no_hud, hud_host=args.hud_host, hud_port=args.hud_port, duration_s=args.duration,
        foxglove_port=None if args.foxglove is None else config.app.foxglove_port if args.foxglove < 0 else args.foxglove,
        foxglove_host=args.foxglove_host,
    )
    try:
        if args.backend == SIMULATOR:
            sim = _simulator(config)
            # The simulated vehicle's pose for Foxglove's 3D panel (the user is in the photos, not in the world).
            flight = Flight(config, options, backend=sim, poses=lambda: (sim.pose(), None))
        else:
            flight = Flight(config, options)
    except (BackendError, OSError) as exc:  # no vehicle, a port taken: a failed start; bad input is a UserError (2)
        print(f"pose2drone: {exc}", file=sys.stderr)
        return 1
    previous = signal.signal(signal.SIGINT, lambda *_: flight.interrupt())
    try:
        if flight.live is not None:
            print(f"Foxglove: {flight.live.url}", flush=True)
        result = flight.run(announce=lambda url: print(f"HUD: {url}", flush=True))
    finally:
        signal.signal(signal.SIGINT, previous)
    if result.ticks == 0:  # it never flew (the vehicle did not answer): the reason is all there is to say
        print(f"pose2drone fly: {result.reason}", file=sys.stderr if result.code else sys.stdout)
        return result.code
    if result.code == 0 and result.frames == 0 and flight.source.recording:
        print(f"pose2drone fly: {no_frames(args.source)}", file=sys.stderr)
        return 1
    print(f"pose2drone fly: {result.reason}; {result.frames} frames in {result.duration_s:.1f} s, "
          f"log {result.log_path}", file=sys.stderr if result.code else sys.stdout)
    return result.code
