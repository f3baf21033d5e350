"""The operator app's web HUD: live video with overlays, the state panels and the keys, guarded."""

from pose2drone.app.hud.feed import HudFeed
from pose2drone.app.hud.server import HudServer

__all__ = ["HudFeed", "HudServer"]
