"""The MAVLink read thread outlives any exception the parser or our handling raises on odd input."""

from __future__ import annotations

import logging
import socket
import struct
import threading
from collections.abc import Iterator
from typing import Any

import pytest
from fakes.loopback import LOOPBACK, free_udp_port
from pymavlink.dialects.v20 import ardupilotmega as mav

from bridges.mavlink_link import MavlinkLink

PX4_HEARTBEAT = mav.MAVLink_heartbeat_message(mav.MAV_TYPE_QUADROTOR, mav.MAV_AUTOPILOT_PX4, 0, 0,
                                              mav.MAV_STATE_STANDBY, 3)  # fmt: skip


@pytest.fixture
def link() -> Iterator[MavlinkLink]:
    link = MavlinkLink(f"udpin:{LOOPBACK}:{free_udp_port()}", 245, 191)
    yield link
    link.close()


def read_in_thread(link: MavlinkLink) -> threading.Thread:
    """Only the read thread: start() would also send heartbeats, which this test has no use for."""
    thread = threading.Thread(target=link._read_loop, name="mavlink-read", daemon=True)
    link._threads.append(thread)  # joined by close()
    thread.start()
    return thread


def send_heartbeat(link: MavlinkLink) -> None:
    vehicle = mav.MAVLink(None, srcSystem=1, srcComponent=1)
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.sendto(bytes(PX4_HEARTBEAT.pack(vehicle)), link._conn.port.getsockname())


def raising_once(real: Any, exc: Exception) -> Any:
    calls = []

    def wrapper(*args: Any, **kwargs: Any) -> Any:
        calls.append(1)
        if len(calls) <= 2:  # twice: the second must be counted but not logged again
            raise exc
        return real(*args, **kwargs)

    return wrapper


@pytest.mark.parametrize("exc", [struct.error("unpack requires a buffer"), IndexError("index out of range"),
                                 KeyError(77), TypeError("unsupported operand")])
def test_an_unforeseen_parser_exception_is_bad_data_and_reading_goes_on(link, exc, caplog):
    link._conn.recv_match = raising_once(link._conn.recv_match, exc)  # type: ignore[method-assign]
    thread = read_in_thread(link)
    send_heartbeat(link)
    assert link.wait_vehicle(5.0) is not None  # the heartbeat after the failures still got through
    assert thread.is_alive()
    assert link.drops()["bad_data"] == 2
    logged = [r for r in caplog.records if r.exc_info and r.exc_info[1] is exc]
    assert len(logged) == 1 and logged[0].levelno == logging.ERROR


def test_an_exception_in_our_handling_is_logged_once_and_reading_goes_on(link, caplog):
    bug = AttributeError("'MAVLink_heartbeat_message' object has no attribute 'autopilot'")
    link._on_message = raising_once(link._on_message, bug)  # type: ignore[method-assign]
    thread = read_in_thread(link)
    for _ in range(3):
        send_heartbeat(link)
    assert link.wait_vehicle(5.0) is not None
    assert thread.is_alive()
    assert link.drops()["bad_data"] == 2
    assert [r.exc_info[1] for r in caplog.records if r.exc_info] == [bug]
