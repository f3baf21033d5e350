"""Opening a HUD: its feed and its bound server, on the config's address unless told otherwise,
with a token whenever it listens beyond loopback; a port that cannot be had is one line."""

from __future__ import annotations

import secrets
from collections.abc import Callable

from pose2drone.app.hud.feed import HudFeed
from pose2drone.app.hud.guard import is_loopback
from pose2drone.app.hud.server import HudServer
from pose2drone.config import AppConfig
from pose2drone.errors import UserError


class HudUnavailable(UserError):
    def __init__(self, host: str, port: int, cause: BaseException) -> None:
        why = getattr(cause, "strerror", None) or str(cause)
        super().__init__(f"cannot serve the HUD on {host}:{port} ({why}): another `pose2drone fly` or "
                         f"`gestures teach` may hold the port; stop it, or pick another with --hud-port N "
                         f"(0: any free port) or --no-hud")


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
