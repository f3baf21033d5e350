"""Who may use the HUD: the rules a request must pass before it reaches the feed or the vehicle.

The HUD is a control surface, so a web page on another site must not be able to fly the drone
through the operator's browser: no cross-origin control (Origin, Sec-Fetch-Site, a JSON content
type no plain HTML form can send), no DNS rebinding on loopback (Host), and a secret token
whenever the HUD listens beyond loopback."""

from __future__ import annotations

import hmac
import ipaddress
from collections.abc import Mapping
from dataclasses import dataclass

TOKEN_HEADER = "X-Pose2drone-Token"


@dataclass(frozen=True)
class Refusal:
    status: int
    reason: str


def is_loopback(host: str) -> bool:
    if host.lower() == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


class Guard:
    """Checks for one server: its port, whether it is bound to loopback, its token (or None)."""

    def __init__(self, port: int, loopback: bool, token: str | None) -> None:
        self._token = None if token is None else token.encode()
        self._hosts = None if not loopback else {f"127.0.0.1:{port}", f"localhost:{port}", f"[::1]:{port}"}

    def check_host(self, headers: Mapping[str, str]) -> Refusal | None:
        """On loopback the Host must name loopback: a rebound DNS name of another site does not."""
        if self._hosts is not None and (headers.get("Host") or "").lower() not in self._hosts:
            return Refusal(403, "Host is not this loopback server")
        return None

    def check_token(self, headers: Mapping[str, str], query_token: str | None = None) -> Refusal | None:
        """query_token: from `?token=`, only where a header cannot be set (an <img> stream)."""
        if self._token is None:
            return None
        given = headers.get(TOKEN_HEADER) or query_token
        if given is None or not hmac.compare_digest(given.encode(), self._token):
            return Refusal(403, "missing or wrong token")
        return None

    def check_control(self, headers: Mapping[str, str]) -> Refusal | None:
        """For requests that act: same origin only, and a content type a form cannot send."""
        origin = headers.get("Origin")
        if origin is not None and origin.lower() != f"http://{headers.get('Host') or ''}".lower():
            return Refusal(403, "cross-origin request")
        if (headers.get("Sec-Fetch-Site") or "same-origin") not in ("same-origin", "none"):
            return Refusal(403, "cross-site request")
        content_type = (headers.get("Content-Type") or "").split(";")[0].strip().lower()
        if content_type != "application/json":
            return Refusal(415, "expected Content-Type: application/json")
        return None
