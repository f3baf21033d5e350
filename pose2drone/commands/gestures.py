"""`pose2drone gestures`: the gesture vocabulary, the built-in table, any of the config's and the
gestures users taught; `gestures teach NAME` and `gestures forget NAME`."""

from __future__ import annotations

import argparse
import json

from pose2drone.commands.arg_types import port
from pose2drone.config import load_config
from pose2drone.gestures.arm_state import ArmSide
from pose2drone.gestures.table import ACTIONS, FrontalGesture, GestureTable
from pose2drone.gestures.taught import TAUGHT_VIEWS
from pose2drone.perception.identity.templates import Templates, load_templates

COLUMNS = ("name", "right_arm", "left_arm", "view", "action", "table")


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("gestures")
    parser.add_argument("--json", action="store_true", help="print one JSON object: {\"gestures\": [...]}")
    parser.set_defaults(run=run)
    verbs = parser.add_subparsers(title="teaching", metavar="{teach,forget}")
    teach = verbs.add_parser("teach", help="teach a new gesture by showing it (a registered user, several angles)")
    teach.add_argument("name", help="the new gesture's name")
    teach.add_argument("--source", required=True, help="webcam:N (a guided session), or a video file or folder of "
                       "photos of the user holding the pose")
    teach.add_argument("--everyday", metavar="SOURCE", help="a file or folder of the same user moving as usual "
                       "(more negatives; a webcam session records its own)")
    teach.add_argument("--action", default="photo", help=f"what it makes the drone do: {', '.join(ACTIONS)} (default photo)")
    teach.add_argument("--view", choices=TAUGHT_VIEWS, default="any", help="the views it is read in (default any)")
    teach.add_argument("--user", default="", help="whose gesture (default: [identity] user, or the one registered)")
    teach.add_argument("--no-hud", action="store_true", help="serve no HUD (the terminal still prompts)")
    teach.add_argument("--hud-host", help="bind the HUD to this address (off loopback it needs the printed token)")
    teach.add_argument("--hud-port", type=port, help="port of the HUD that shows the camera and the prompts "
                       "(default: app.hud_port; 0: any free port)")
    teach.set_defaults(run=_lazy("run_teach"))
    forget = verbs.add_parser("forget", help="remove a taught gesture")
    forget.add_argument("name")
    forget.add_argument("--user", default="", help="only this user's (default: everyone's of that name)")
    forget.set_defaults(run=_lazy("run_forget"))


def _lazy(name: str):  # type: ignore[no-untyped-def]
    """Teaching loads the models; listing must not."""
    def run(args: argparse.Namespace) -> int:
        from pose2drone.commands import gestures_teach

        return getattr(gestures_teach, name)(args)
    return run


def rows(table: GestureTable) -> list[dict[str, str]]:
    """One row per gesture. A frontal gesture is read in any view but Side; a side gesture is one
    pointing arm seen from the side (the other arm hangs)."""
    out = []
    for entry in table.entries:
        if isinstance(entry, FrontalGesture):
            right, left, view = entry.right.value, entry.left.value, "not side"
        else:
            right, left = (("pointing ahead", "any") if entry.arm is ArmSide.RIGHT else ("any", "pointing ahead"))
            view = "side"
        out.append(dict(zip(COLUMNS, (entry.name, right, left, view, entry.action, entry.source))))
    return out


def taught_rows(templates: Templates, table: GestureTable) -> list[dict[str, str]]:
    """A taught gesture's arms are whatever the user showed; a table gesture's name wins."""
    return [dict(zip(COLUMNS, (name, "as shown", "as shown", data.get("view", "?"), data.get("action", "?"),
                               f"taught by {user}" + (" (hidden by the table's)" if name in table.names else ""))))
            for user, taught in templates.gestures.items() for name, data in taught.items()]


def run(args: argparse.Namespace) -> int:
    table = GestureTable.load(load_config(args.config).gestures.extra_tables)
    listed = rows(table) + taught_rows(load_templates(), table)
    if args.json:
        print(json.dumps({"gestures": listed}))
        return 0
    widths = {c: max(len(c), *(len(r[c]) for r in listed)) for c in COLUMNS}
    print("  ".join(c.replace("_", " ").ljust(widths[c]) for c in COLUMNS).rstrip())
    for row in listed:
        print("  ".join(row[c].ljust(widths[c]) for c in COLUMNS).rstrip())
    return 0
