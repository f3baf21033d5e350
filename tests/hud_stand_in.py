"""A HUD served on loopback with a stand-in for the app: numbered frames, a press that records."""

from __future__ import annotations

import contextlib
import http.client
import threading
from collections.abc import Iterator
from dataclasses import dataclass, field

import cv2
import numpy as np

from pose2drone.config import AppConfig
from pose2drone.hud.feed import HudFeed
from pose2drone.hud.server import HudServer

TOKEN = "s3cret-token-for-tests-0123456789"


def numbered_frame(n: int, width: int = 320, height: int = 240) -> np.ndarray:
    """A frame that looks different for each n (its brightness and its number)."""
    image = np.full((height, width, 3), (n * 37) % 200 + 30, np.uint8)
    cv2.putText(image, str(n), (20, height // 2), cv2.FONT_HERSHEY_SIMPLEX, 2, (0, 0, 255), 3)
    return image


@dataclass
class Presses:
    """Stands in for the app's press(key): records each key."""

    keys: list[str] = field(default_factory=list)
    pressed: threading.Event = field(default_factory=threading.Event)

    def __call__(self, key: str) -> bool:
        self.keys.append(key)
        self.pressed.set()
        return True


@dataclass
class Hud:
    server: HudServer
    feed: HudFeed
    presses: Presses

    def request(self, method: str, path: str, body: bytes | None = None,
                headers: dict[str, str] | None = None) -> tuple[int, bytes]:
        connection = http.client.HTTPConnection("127.0.0.1", self.server.port, timeout=5)
        try:
            connection.request(method, path, body=body, headers=headers or {})
            response = connection.getresponse()
            return response.status, response.read()
        finally:
            connection.close()

    def post_key(self, key: str, headers: dict[str, str] | None = None) -> tuple[int, bytes]:
        base = {"Content-Type": "application/json"}
        return self.request("POST", "/api/key", f'{{"key": "{key}"}}'.encode(), {**base, **(headers or {})})


@contextlib.contextmanager
def serving(host: str = "127.0.0.1", token: str | None = None) -> Iterator[Hud]:
    feed = HudFeed(AppConfig())
    presses = Presses()
    server = HudServer(host, 0, feed, presses, token)
    server.start()
    try:
        yield Hud(server, feed, presses)
    finally:
        server.close()
        feed.close()
