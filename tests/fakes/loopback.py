"""The plumbing both fake vehicles share: one UDP socket on 127.0.0.1 served by one thread."""

from __future__ import annotations

import socket
import struct
import threading
import time

LOOPBACK = "127.0.0.1"
# Linux's SO_TIMESTAMPNS: the kernel stamps each datagram on arrival, so a fake records when a
# datagram reached it, not how late its thread got round to reading it (the socket module does
# not name the option).
_SO_TIMESTAMPNS = 35
OFFSET_TRIES = 3


def wall_to_monotonic(wall_ns: int) -> float:
    """A wall-clock stamp (the kernel's, in ns) on the monotonic clock, in seconds. The offset is
    read between two wall-clock reads, the narrowest of a few tries (a preemption between the
    reads would shift it), in integer ns: a float of wall seconds resolves only 0.24 µs."""
    _, offset = min(_clock_offset() for _ in range(OFFSET_TRIES))
    return (wall_ns - offset) / 1e9


def _clock_offset() -> tuple[int, int]:
    before = time.time_ns()
    mono = time.monotonic_ns()
    after = time.time_ns()
    return after - before, (before + after) // 2 - mono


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
        try:
            self._sock.setsockopt(socket.SOL_SOCKET, _SO_TIMESTAMPNS, 1)
            self._stamped = True
        except OSError:
            self._stamped = False
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, name=name, daemon=True)

    @property
    def port(self) -> int:
        return self._sock.getsockname()[1]

    def _loop(self) -> None:
        raise NotImplementedError

    def _receive_stamped(self) -> tuple[bytes, tuple[str, int], float] | None:
        """The next datagram, its sender and its arrival on the monotonic clock; None when the
        poll ran out. Raises OSError once the socket is closed."""
        try:
            data, ancillary, _, source = self._sock.recvmsg(65535, socket.CMSG_SPACE(16))
        except TimeoutError:
            return None
        read = time.monotonic()
        for level, kind, stamp in ancillary:
            if self._stamped and level == socket.SOL_SOCKET and kind == _SO_TIMESTAMPNS:
                seconds, nanoseconds = struct.unpack("qq", stamp[:16])
                # Never later than the read: the offset's own error must not put it in the future.
                return data, source, min(read, wall_to_monotonic(seconds * 1_000_000_000 + nanoseconds))
        return data, source, read

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join(timeout=1.0)
        self._sock.close()
