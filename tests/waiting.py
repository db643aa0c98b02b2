"""Waiting in a test's event loop for something to become true, with a deadline: a broken
system fails the test naming what it waited for, instead of hanging the suite."""

from __future__ import annotations

import asyncio
import time
from collections.abc import Callable


async def until(predicate: Callable[[], object], what: str, timeout_s: float = 15.0,
                step_s: float = 0.01) -> None:  # fmt: skip
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        await asyncio.sleep(step_s)
