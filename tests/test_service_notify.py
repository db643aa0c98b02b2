"""The notify protocol against a real unix datagram socket standing in for systemd."""

from __future__ import annotations

import asyncio
import os
import socket
import time
import uuid
from collections.abc import Iterator
from pathlib import Path

import pytest

from tactile_hil.service.notify import Notifier, watchdog_forever


@pytest.fixture
def manager(tmp_path: Path) -> Iterator[tuple[socket.socket, str]]:
    """A bound datagram socket, as systemd's notify socket is."""
    sock = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    path = str(tmp_path / "notify")
    sock.bind(path)
    sock.settimeout(5.0)
    yield sock, path
    sock.close()


def _recv(sock: socket.socket) -> list[str]:
    return sock.recv(4096).decode().split("\n")


def test_ready_status_stopping(manager: tuple[socket.socket, str]) -> None:
    sock, path = manager
    notifier = Notifier.from_env({"NOTIFY_SOCKET": path})
    assert notifier.enabled and notifier.watchdog_period_s is None
    assert notifier.ready("flying c172p")
    assert _recv(sock) == ["READY=1", "STATUS=flying c172p"]
    assert notifier.status("link lost\nretrying")
    assert _recv(sock) == ["STATUS=link lost retrying"]  # one line: no bogus key
    assert notifier.stopping()
    assert _recv(sock) == ["STOPPING=1"]
    assert not notifier.watchdog()  # no WatchdogSec: nothing sent
    assert notifier.stats.sent == 3
    notifier.close()


def test_reloading_carries_monotonic_usec(manager: tuple[socket.socket, str]) -> None:
    sock, path = manager
    notifier = Notifier.from_env({"NOTIFY_SOCKET": path})
    before = time.clock_gettime_ns(time.CLOCK_MONOTONIC) // 1000
    assert notifier.reloading()
    first, second = _recv(sock)
    assert first == "RELOADING=1"
    key, value = second.split("=")
    assert key == "MONOTONIC_USEC" and int(value) >= before
    assert notifier.reloading(monotonic_usec=42)
    assert _recv(sock)[1] == "MONOTONIC_USEC=42"


def test_abstract_socket() -> None:
    name = f"tactile-hil-test-{uuid.uuid4().hex}"
    sock = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    sock.bind("\0" + name)
    sock.settimeout(5.0)
    try:
        notifier = Notifier.from_env({"NOTIFY_SOCKET": "@" + name})
        assert notifier.ready()
        assert _recv(sock) == ["READY=1"]
    finally:
        sock.close()


def test_watchdog_for_us_and_for_someone_else(manager: tuple[socket.socket, str]) -> None:
    sock, path = manager
    ours = Notifier.from_env(
        {"NOTIFY_SOCKET": path, "WATCHDOG_USEC": "5000000", "WATCHDOG_PID": str(os.getpid())}
    )
    assert ours.watchdog_period_s == 2.5
    assert ours.watchdog()
    assert _recv(sock) == ["WATCHDOG=1"]
    theirs = Notifier.from_env(
        {"NOTIFY_SOCKET": path, "WATCHDOG_USEC": "5000000", "WATCHDOG_PID": "1"}
    )
    assert theirs.watchdog_period_s is None and not theirs.watchdog()
    assert Notifier.from_env({"NOTIFY_SOCKET": path, "WATCHDOG_USEC": "x"}).watchdog_usec is None


def test_not_under_systemd_is_a_no_op() -> None:
    for env in ({}, {"WATCHDOG_USEC": "1000000"}, {"NOTIFY_SOCKET": "vsock:2:1234"}):
        notifier = Notifier.from_env(env)
        assert not notifier.enabled
        assert not notifier.ready() and not notifier.watchdog() and not notifier.stopping()
        assert notifier.stats.sent == 0 and notifier.stats.errors == 0


def test_a_vanished_manager_is_counted_not_raised(tmp_path: Path) -> None:
    notifier = Notifier.from_env({"NOTIFY_SOCKET": str(tmp_path / "gone")})
    assert not notifier.ready()
    assert not notifier.status("x")
    assert notifier.stats.errors == 2 and "FileNotFoundError" in notifier.stats.last_error


async def test_watchdog_forever_pings_only_while_healthy(
    manager: tuple[socket.socket, str],
) -> None:
    sock, path = manager
    sock.setblocking(False)
    notifier = Notifier.from_env({"NOTIFY_SOCKET": path, "WATCHDOG_USEC": "2000"})  # 1 ms pings
    healthy = True
    task = asyncio.create_task(watchdog_forever(notifier, lambda: healthy))
    loop = asyncio.get_running_loop()
    assert (await loop.sock_recv(sock, 64)) == b"WATCHDOG=1"
    healthy = False
    await asyncio.sleep(0.01)
    sent = notifier.stats.sent
    await asyncio.sleep(0.01)
    assert notifier.stats.sent == sent  # a wedged daemon stops pinging
    task.cancel()
    with pytest.raises(asyncio.CancelledError):
        await task
    await watchdog_forever(Notifier.from_env({}), lambda: True)  # returns: no watchdog
