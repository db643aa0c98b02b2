"""Recorder benchmark figures (``tactile-hil bench``): what the writer sustains, tick cost."""

from __future__ import annotations

import statistics
import tempfile
import threading
import time
from pathlib import Path

from tactile_hil.model import Telemetry, TickRecord
from tactile_hil.record.export import export_csv
from tactile_hil.record.recorder import DEFAULT_MAX_BUFFER, FLUSH_PERIOD_S, Recorder
from tactile_hil.record.sample import synthetic_run, synthetic_telemetry

RATE_HZ = 50.0  # the synthetic flight's tick rate (sim time; the bench runs it flat out)

METHOD = (
    "record_ticks_per_s: ticks of a synthetic flight (telemetry beside each tick) recorded "
    "as fast as the recorder takes them, on one thread, while a worker thread flushes "
    "whatever is buffered, batch after batch (the daemon's flush task does the same every "
    f"{FLUSH_PERIOD_S} s; synchronous=FULL, WAL, on the temporary folder's file system); the "
    f"recording thread waits 1 ms whenever more than {DEFAULT_MAX_BUFFER // 2} entries are "
    "buffered, so nothing is dropped and the rate is the writer's: ticks over the CPU time "
    "of this process (both threads) from the first record to the end of close(), so that "
    "other jobs on a shared machine do not count; record_ticks_per_wall_s: the same over "
    "wall time. record_flush_cpu_us_per_tick: the "
    "flushing thread's CPU time per tick. "
    "record_tick_us_median: one record_tick call, what the event loop pays. "
    "export_csv_ticks_per_s: tactile-hil export of the same file."
)


def _flight(duration_s: float) -> tuple[list[TickRecord], list[Telemetry]]:
    ticks = list(synthetic_run(duration_s, RATE_HZ))
    return ticks, [synthetic_telemetry(int(t.t_s * 1000), t.frame) for t in ticks]


def _flusher(rec: Recorder, done: threading.Event, cpu_ns: list[int]) -> None:
    start = time.thread_time_ns()
    while not done.is_set():
        if rec.buffered:
            rec.flush()
        else:
            time.sleep(0.001)
    cpu_ns.append(time.thread_time_ns() - start)


def bench_figures(duration_s: float = 600.0) -> dict[str, object]:
    """Record ``duration_s`` of synthetic flight at 50 Hz (30,001 ticks by default)."""
    ticks, tels = _flight(duration_s)
    hot_ns: list[int] = []
    cpu_ns: list[int] = []
    with tempfile.TemporaryDirectory(prefix="tactile-bench-") as tmp:
        path = Path(tmp) / "run.sqlite"
        rec = Recorder.open(path, {"aircraft": "c172p", "scenario": "bench"})
        done = threading.Event()
        flusher = threading.Thread(target=_flusher, args=(rec, done, cpu_ns))
        start, cpu0 = time.perf_counter(), time.process_time()
        flusher.start()
        for tick, tel in zip(ticks, tels, strict=True):
            while rec.buffered > DEFAULT_MAX_BUFFER // 2:
                time.sleep(0.001)
            t0 = time.perf_counter_ns()
            rec.record_tick(tick)
            hot_ns.append(time.perf_counter_ns() - t0)
            rec.record_telemetry(tick.t_s, tel)
        done.set()
        flusher.join()
        c0 = time.thread_time_ns()
        rec.close()
        cpu_ns.append(time.thread_time_ns() - c0)
        elapsed, cpu_s = time.perf_counter() - start, time.process_time() - cpu0
        stats = rec.stats
        size = path.stat().st_size
        e0 = time.perf_counter()
        export_csv(path, Path(tmp) / "run.csv")
        export_s = time.perf_counter() - e0
    return {
        "record_ticks_per_s": round(len(ticks) / cpu_s),
        "record_ticks_per_wall_s": round(len(ticks) / elapsed),
        "record_flush_cpu_us_per_tick": round(sum(cpu_ns) / len(ticks) / 1000, 1),
        "record_tick_us_median": round(statistics.median(hot_ns) / 1000, 2),
        "record_flushes": stats.flushes,
        "record_bytes_per_tick": round(size / len(ticks)),
        "record_rows_dropped": stats.rows_dropped,
        "record_errors": stats.errors,
        "export_csv_ticks_per_s": round(len(ticks) / export_s),
        "method": METHOD,
    }


if __name__ == "__main__":
    import json

    print(json.dumps(bench_figures(), indent=2))
