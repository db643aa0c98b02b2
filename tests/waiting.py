"""Waiting in a test's event loop for a condition, with a deadline: a broken system fails
the test naming what never held, instead of hanging the suite."""

from __future__ import annotations

import asyncio
import inspect
from collections.abc import Callable


async def until(
    cond: Callable[[], object], timeout_s: float = 15.0, what: str | None = None,
    step_s: float = 0.005,
) -> None:  # fmt: skip
    """Return once ``cond()`` holds. After ``timeout_s`` of the loop's clock, an
    AssertionError naming ``what``, or else the source line of the condition."""
    loop = asyncio.get_running_loop()
    deadline = loop.time() + timeout_s
    while not cond():
        if loop.time() > deadline:
            where = what or _source(cond)
            raise AssertionError(f"not met within {timeout_s} s (loop clock): {where}")
        await asyncio.sleep(step_s)


def _source(cond: Callable[[], object]) -> str:
    try:
        return inspect.getsource(cond).strip()
    except (OSError, TypeError):  # no source file: a condition made outside one
        return repr(cond)
