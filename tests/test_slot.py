"""The latest-value slot: readers see the newest value, never a backlog."""

from __future__ import annotations

import asyncio

from tactile_hil.slot import LatestSlot


async def test_reader_gets_only_the_newest_value() -> None:
    slot: LatestSlot[int] = LatestSlot()
    for i in range(5):
        slot.put(i)
    assert await slot.wait_newer(0, timeout_s=0.1)
    assert slot.value == 4
    assert slot.version == 5


async def test_wait_times_out_without_a_new_value() -> None:
    slot: LatestSlot[str] = LatestSlot()
    slot.put("a")
    assert not await slot.wait_newer(slot.version, timeout_s=0.01)


async def test_waiting_reader_wakes_on_put() -> None:
    slot: LatestSlot[int] = LatestSlot()
    waiter = asyncio.create_task(slot.wait_newer(0, timeout_s=5.0))
    await asyncio.sleep(0)
    slot.put(42)
    assert await waiter
    assert slot.value == 42


async def test_two_readers_both_wake() -> None:
    slot: LatestSlot[int] = LatestSlot()
    a = asyncio.create_task(slot.wait_newer(0, timeout_s=5.0))
    b = asyncio.create_task(slot.wait_newer(0, timeout_s=5.0))
    await asyncio.sleep(0)
    slot.put(1)
    assert await a and await b
