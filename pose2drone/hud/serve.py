"""Opening a HUD: its feed and its bound server, on the config's address unless told otherwise,
with a token whenever it listens beyond loopback; a port that cannot be had is one line."""

from __future__ import annotations

import errno
import secrets
from collections.abc import Callable

from pose2drone.hud.feed import HudFeed
from pose2drone.hud.guard import is_loopback
from pose2drone.hud.server import HudServer
from pose2drone.config import AppConfig
from pose2drone.errors import UserError


# Binding fails on the port (taken, or privileged) or on the address (not this machine's, no such name).
_PORT_ERRNOS = (errno.EADDRINUSE, errno.EACCES)


class HudUnavailable(UserError):
    def __init__(self, host: str, port: int, cause: BaseException) -> None:
        why = getattr(cause, "strerror", None) or str(cause)
        if isinstance(cause, OSError) and cause.errno not in _PORT_ERRNOS:
            hint = "it is not an address of this machine; name one with --hud-host (or serve --no-hud)"
        else:
            hint = ("another `pose2drone fly` or `gestures teach` may hold the port; stop it, or pick another "
                    "with --hud-port N (0: any free port) or --no-hud")
        super().__init__(f"cannot serve the HUD on {host}:{port} ({why}): {hint}")


def open_hud(config: AppConfig, host: str | None, port: int | None,
             press: Callable[[str], bool]) -> tuple[HudFeed, HudServer]:
    """Bound at once (so a busy port is known before anything else starts), served from start()."""
    host = host or config.hud_host
    port = config.hud_port if port is None else port
    token = None if is_loopback(host) else secrets.token_urlsafe(18)
    feed = HudFeed(config)
    try:
        return feed, HudServer(host, port, feed, press, token)
    except (OSError, OverflowError) as exc:
        feed.close()
        raise HudUnavailable(host, port, exc) from exc
