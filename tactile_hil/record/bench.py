"""Recorder benchmark figures (``tactile-hil bench``): throughput with flushes, tick cost."""

from __future__ import annotations

import statistics
import tempfile
import time
from pathlib import Path

from tactile_hil.record.export import export_csv
from tactile_hil.record.recorder import Recorder
from tactile_hil.record.sample import synthetic_run, synthetic_telemetry

RATE_HZ = 50.0  # the daemon's tick rate: one flush per RATE_HZ ticks is one flush a second


def bench_figures(duration_s: float = 60.0) -> dict[str, object]:
    """Record ``duration_s`` of synthetic flight (ticks at 50 Hz, telemetry at 50 Hz).

        ``record_ticks_per_s``: ticks per wall second sustained, recording and flushing
        (synchronous=FULL, one flush per 50 ticks, as the daemon does once a second) on the
        temporary folder's file system. ``record_tick_us_median``: what the tick path pays per
        call. ``flush_ms_median``: one second's batch, wall time (it waits for fsync: run it in a
    worker thread); ``flush_cpu_ms_median``: the CPU part of it. ``export_csv_ticks_per_s``.
    """
    ticks = list(synthetic_run(duration_s, RATE_HZ))
    tels = [synthetic_telemetry(int(t.t_s * 1000), t.frame) for t in ticks]
    per_flush = int(RATE_HZ)
    hot_ns: list[int] = []
    flush_ns: list[int] = []
    flush_cpu_ns: list[int] = []
    with tempfile.TemporaryDirectory(prefix="tactile-bench-") as tmp:
        path = Path(tmp) / "run.sqlite"
        start = time.perf_counter()
        rec = Recorder.open(path, {"aircraft": "c172p", "scenario": "bench"})
        for i, (tick, tel) in enumerate(zip(ticks, tels, strict=True)):
            t0 = time.perf_counter_ns()
            rec.record_tick(tick)
            hot_ns.append(time.perf_counter_ns() - t0)
            rec.record_telemetry(tick.t_s, tel)
            if (i + 1) % per_flush == 0:
                t0, c0 = time.perf_counter_ns(), time.thread_time_ns()
                rec.flush()
                flush_ns.append(time.perf_counter_ns() - t0)
                flush_cpu_ns.append(time.thread_time_ns() - c0)
        rec.close()
        elapsed = time.perf_counter() - start
        stats = rec.stats
        size = path.stat().st_size
        e0 = time.perf_counter()
        export_csv(path, Path(tmp) / "run.csv")
        export_s = time.perf_counter() - e0
    return {
        "record_ticks_per_s": round(len(ticks) / elapsed),
        "record_tick_us_median": round(statistics.median(hot_ns) / 1000, 2),
        "flush_ms_median": round(statistics.median(flush_ns) / 1e6, 2),
        "flush_ms_max": round(max(flush_ns) / 1e6, 2),
        "flush_cpu_ms_median": round(statistics.median(flush_cpu_ns) / 1e6, 2),
        "record_bytes_per_tick": round(size / len(ticks)),
        "record_rows_dropped": stats.rows_dropped,
        "record_errors": stats.errors,
        "export_csv_ticks_per_s": round(len(ticks) / export_s),
    }


if __name__ == "__main__":
    import json

    print(json.dumps(bench_figures(), indent=2))
