"""The names a user gives (registered users, taught gestures), checked before anything is
recorded or stored: they become keys of the templates file, words on the HUD and arguments of
other commands (`fly --user NAME`, `gestures forget NAME`), so they must be plain and short."""

from __future__ import annotations

import re

from pose2drone.errors import UserError

MAX_CHARS = 32
_ALLOWED = re.compile(rf"[A-Za-z][A-Za-z0-9_-]{{0,{MAX_CHARS - 1}}}")
RULE = f"1 to {MAX_CHARS} letters, digits, '-' or '_', starting with a letter"


class BadName(UserError):
    pass


def check_name(name: str, what: str) -> str:
    """The name, if it is allowed; else BadName: one line saying what is allowed."""
    if not _ALLOWED.fullmatch(name):
        raise BadName(f"{name!r} cannot be a {what}'s name: use {RULE}")
    return name
