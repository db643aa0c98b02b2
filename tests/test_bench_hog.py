"""``tactile-hil bench``: --hog-cores N (real spinning children, pinned, stopped at the end),
and every group says how it measured."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tactile_hil.bench.hog import check_hog_cores, hogs, usable_cores
from tactile_hil.bench.runner import GROUPS, run_groups


def _cpu_s(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def test_a_hog_spins_on_its_own_core_and_is_gone_afterwards() -> None:
    with hogs(1) as pids:
        (pid,) = pids
        assert os.sched_getaffinity(pid) == {usable_cores()[0]}
        start = _cpu_s(pid)
        time.sleep(0.5)
        spent = _cpu_s(pid) - start
    # A spinning child takes most of a core even on a loaded machine; a sleeping one ~0.
    assert spent >= 0.05
    assert not Path(f"/proc/{pid}").exists()  # stopped and reaped


def test_hogs_are_stopped_when_the_run_fails() -> None:
    with pytest.raises(RuntimeError), hogs(1) as pids:
        raise RuntimeError("a group broke")
    assert not Path(f"/proc/{pids[0]}").exists()


def test_counts_outside_the_usable_cores_are_refused() -> None:
    check_hog_cores(0)
    check_hog_cores(len(usable_cores()))
    for bad in (-1, len(usable_cores()) + 1):
        with pytest.raises(ValueError, match="--hog-cores"):
            check_hog_cores(bad)


def test_the_run_says_how_many_hogs_ran() -> None:
    out = run_groups(["tactor"], quick=True, hog_cores=1)
    assert out["bench_hog_cores"] == 1
    assert "pinned" in out["methods"]["hog"]
    assert out["fake_tcu_realtime_factor"] > 0 and "errors" not in out


def test_the_command_line_refuses_a_bad_count_with_exit_2() -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "tactile_hil.cli", "bench", "--hog-cores", "99"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 2
    assert "--hog-cores must be between 0 and" in proc.stderr


def test_every_group_says_how_it_measured() -> None:
    # Each group's dict carries "method" (moved to the run's "methods" by the runner).
    for group, module in GROUPS.items():
        source = Path(importlib.util.find_spec(module).origin or "").read_text()  # type: ignore[union-attr]
        assert '"method"' in source, group
