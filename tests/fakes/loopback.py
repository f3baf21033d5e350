"""The plumbing both fake vehicles share: one UDP socket on 127.0.0.1 served by one thread."""

from __future__ import annotations

import socket
import threading

LOOPBACK = "127.0.0.1"


def free_udp_ports(count: int) -> list[int]:
    """Distinct loopback UDP ports free right now (for a client's ports, fixed before it binds).

    Probe after the fakes bound theirs: a port probed first could be handed to a fake's bind(0).
    """
    probes = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(count)]
    try:
        for probe in probes:  # held together, so no two probes can return the same port
            probe.bind((LOOPBACK, 0))
        return [probe.getsockname()[1] for probe in probes]
    finally:
        for probe in probes:
            probe.close()


def free_udp_port() -> int:
    return free_udp_ports(1)[0]


class LoopbackEndpoint:
    """Binds an ephemeral loopback port; `with` starts `_loop` on a thread and stops it after."""

    def __init__(self, name: str, poll_s: float) -> None:
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._sock.bind((LOOPBACK, 0))
        self._sock.settimeout(poll_s)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, name=name, daemon=True)

    @property
    def port(self) -> int:
        return self._sock.getsockname()[1]

    def _loop(self) -> None:
        raise NotImplementedError

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join(timeout=1.0)
        self._sock.close()
