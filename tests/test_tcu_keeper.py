"""The keeper of the TCU child process, with real processes killed for real."""

from __future__ import annotations

import asyncio
import itertools
import os
import signal
import subprocess
import sys
from dataclasses import dataclass, field

import pytest
from waiting import until

from tactile_hil.errors import TransportUnavailable
from tactile_hil.tcu.keeper import ChildKeeper, wait_exit


@dataclass
class Proc:
    """A child process as the keeper sees it."""

    proc: subprocess.Popen[bytes]
    stopped: list[int] = field(default_factory=list)

    @property
    def pid(self) -> int:
        return self.proc.pid

    async def wait(self) -> int:
        return await wait_exit(self.proc)

    async def stop(self) -> None:
        self.proc.terminate()
        self.stopped.append(await wait_exit(self.proc))


def sleeper(seconds: float = 30.0) -> Proc:
    code = f"import time; time.sleep({seconds})"
    return Proc(subprocess.Popen([sys.executable, "-c", code]))


async def test_wait_exit_reports_the_signal_without_a_thread() -> None:
    child = sleeper()
    waiting = asyncio.create_task(child.wait())
    await asyncio.sleep(0.1)
    assert not waiting.done()
    os.kill(child.pid, signal.SIGKILL)
    assert await asyncio.wait_for(waiting, 5.0) == -signal.SIGKILL


async def test_a_killed_child_is_restarted_and_handed_over() -> None:
    started: list[Proc] = []
    handed: list[Proc] = []

    async def restart() -> Proc:
        started.append(sleeper())
        return started[-1]

    first = sleeper()
    keeper = ChildKeeper(first, restart, handed.append)
    task = asyncio.create_task(keeper.run())
    try:
        os.kill(first.pid, signal.SIGKILL)
        await until(lambda: handed)
        assert handed == started and keeper.child is started[0]
        stats = keeper.stats
        assert (stats.pid, stats.restarts, stats.exits) == (started[0].pid, 1, 1)
        assert stats.last_exit_status == -signal.SIGKILL
        assert stats.restart_s is not None and stats.restart_s < 5.0
    finally:
        await keeper.stop()
        await asyncio.wait_for(task, 5.0)
    assert started[0].stopped == [-signal.SIGTERM]  # stop() ends the child it keeps


async def test_a_child_that_keeps_dying_is_restarted_with_capped_backoff() -> None:
    loop = asyncio.get_running_loop()
    starts: list[float] = []

    async def restart() -> Proc:
        starts.append(loop.time())
        return sleeper(0.0)  # exits at once

    keeper = ChildKeeper(sleeper(0.0), restart, lambda _: None, backoff_min_s=0.1,
                         backoff_max_s=0.4)  # fmt: skip
    task = asyncio.create_task(keeper.run())
    try:
        await until(lambda: len(starts) >= 6, 20.0)
    finally:
        await keeper.stop()
        await asyncio.wait_for(task, 5.0)
    gaps = [b - a for a, b in itertools.pairwise(starts)]
    # 0 then 0.1, 0.2, 0.4, 0.4 s between restarts (plus each child's own life, ~0.1 s).
    assert all(g >= want for g, want in zip(gaps, (0.1, 0.2, 0.4, 0.4), strict=False)), gaps
    assert max(gaps) < 0.4 + 3.0, gaps  # capped (a loaded machine starts Python slowly)


async def test_a_failing_restart_is_counted_and_retried() -> None:
    attempts: list[int] = []
    handed: list[Proc] = []

    async def restart() -> Proc:
        attempts.append(1)
        if len(attempts) < 3:
            raise TransportUnavailable("fake TCU failed to start (said 'boom')")
        return sleeper()

    first = sleeper(0.0)
    keeper = ChildKeeper(first, restart, handed.append, backoff_min_s=0.05)
    task = asyncio.create_task(keeper.run())
    try:
        await until(lambda: handed)
        stats = keeper.stats
        assert (stats.start_failures, stats.restarts, len(attempts)) == (2, 1, 3)
        assert "boom" in stats.last_start_error
    finally:
        await keeper.stop()
        await asyncio.wait_for(task, 5.0)


@pytest.mark.parametrize("during", ["running", "backoff"])
async def test_stop_ends_it_at_once(during: str) -> None:
    async def restart() -> Proc:
        return sleeper(0.0 if during == "backoff" else 30.0)

    keeper = ChildKeeper(sleeper(0.0 if during == "backoff" else 30.0), restart, lambda _: None,
                         backoff_min_s=10.0)  # fmt: skip
    task = asyncio.create_task(keeper.run())
    await asyncio.sleep(0.5)
    await asyncio.wait_for(keeper.stop(), 5.0)
    await asyncio.wait_for(task, 1.0)
    assert keeper.child is None
