"""CPU contention in the benches: hogs beside a run (``tactile-hil bench --hog-cores N``),
and the processes that stand for hardware kept out of it (:func:`device_priority`).

Each hog is a child process that spins a Python loop on one core (core ``k`` for the k-th
hog, by CPU affinity), so a figure can be measured while part of the machine is taken, the
way another job on a shared machine takes it. The hogs run for the whole bench run and are
stopped at its end, also when a group fails.
"""

from __future__ import annotations

import contextlib
import os
import subprocess
import sys
from collections.abc import Iterator

from tactile_hil.tcu.children import stop_child

SPIN = "while True: pass"


def usable_cores() -> list[int]:
    """The cores this process may run on, in order."""
    return sorted(os.sched_getaffinity(0))


def check_hog_cores(count: int) -> None:
    """Raises ValueError unless ``count`` is between 0 and the number of usable cores."""
    cores = len(usable_cores())
    if not 0 <= count <= cores:
        raise ValueError(f"--hog-cores must be between 0 and {cores} (the usable cores)")


@contextlib.contextmanager
def hogs(count: int) -> Iterator[list[int]]:
    """Run ``count`` spinning children, each pinned to its own core; yields their pids.

    Raises ValueError for a count that :func:`check_hog_cores` refuses.
    """
    check_hog_cores(count)
    cores = usable_cores()
    procs: list[subprocess.Popen[bytes]] = []
    try:
        for core in cores[:count]:
            proc = subprocess.Popen(
                [sys.executable, "-c", SPIN],
                stdin=subprocess.DEVNULL,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
            )
            procs.append(proc)
            os.sched_setaffinity(proc.pid, {core})
        yield [proc.pid for proc in procs]
    finally:
        for proc in procs:
            stop_child(proc, 5.0)


def device_priority(pid: int) -> str:
    """Run the fake TCU ``pid`` as the real-time task its hardware is: SCHED_FIFO 1, so a
    loaded host cannot hold its 1 kHz tick back (a TCU is its own microcontroller; the
    daemon, the thing under test, keeps the normal policy). Returns the policy it got:
    "fifo", or "normal" where the system refuses (no CAP_SYS_NICE); the figures say which.
    """
    try:
        os.sched_setscheduler(pid, os.SCHED_FIFO, os.sched_param(1))
    except PermissionError:
        return "normal"
    return "fifo"
