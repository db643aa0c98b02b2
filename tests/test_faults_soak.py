"""A short soak: two simulated minutes at --speed 60, daemon and fake TCU as processes.

The full two hours are a benchmark (tactile_hil.bench.soak.bench_figures, ``tactile-hil bench``);
here only what must hold exactly: no file descriptor opened per tick, per flush or per
status request stays open, and a stop at a high speed-up ends the daemon (exit 0).
"""

from __future__ import annotations

import os
import subprocess
import sys

from tactile_hil.bench.hog import device_priority
from tactile_hil.bench.soak import run_soak
from tactile_hil.tcu.children import stop_child


def test_two_minutes_at_speed_60_keep_the_fds_flat() -> None:
    figures = run_soak(speed=60.0, stop_at_sim_s=120.0, warmup_sim_s=30.0, period_s=0.2)
    # The figure is rounded to 0.001 h (3.6 s): compare at that resolution.
    assert figures["soak_sim_hours"] >= round(120.0 / 3600.0, 3)
    assert figures["soak_samples"] >= 5
    after_warmup = [s.fds for s in figures["samples"] if s.sim_s >= 30.0]
    assert len(set(after_warmup)) == 1, after_warmup
    assert figures["soak_fd_growth"] == 0
    assert figures["soak_ticks"] > 1000 and figures["soak_frames_acked"] > 50
    assert figures["soak_recorder_errors"] == 0 and figures["soak_recorder_dropped"] == 0
    assert figures["soak_tcu_priority"] == ("fifo" if os.geteuid() == 0 else "normal")
    assert 0.0 <= figures["soak_loop_wait_fraction"] < 1.0


def test_the_fake_tcu_gets_the_real_time_policy_where_allowed() -> None:
    child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"])
    try:
        got = device_priority(child.pid)
        policy = os.sched_getscheduler(child.pid)
    finally:
        stop_child(child, 5.0)
    if os.geteuid() == 0:  # CI and the developers' machines run as root
        assert (got, policy) == ("fifo", os.SCHED_FIFO)
    else:
        assert (got, policy) == ("normal", os.SCHED_OTHER)
