"""CPU of the TCU link's two steady callbacks inside the running daemon, per call.

The real Daemon (X-Plane side fed by the fake X-Plane process at 100 Hz, pipeline, TcuLink
to the fake TCU process on a pty) runs for a window; a TcuLink subclass takes the thread
CPU time (``time.thread_time_ns``) around each call of

- ``_repeat``: the unchanged frame written again right after a pass (one command period),
- ``_on_data``: bytes from the TCU (a TELEM: decode, device session, Telemetry, consumer).

These run between wake-ups of the event loop, with caches cold after sleeps: the figures
are what they cost in the daemon, several times a back-to-back microbenchmark's.
"""

from __future__ import annotations

import asyncio
import signal
import statistics
import time

from tactile_hil.tcu.link import TcuLink

WINDOW_S = 20.0
WARMUP_S = 2.0  # subscriptions, first frames, identification: not counted


class _TimedLink(TcuLink):
    """A TcuLink that keeps the thread CPU of each ``_repeat`` and ``_on_data`` call."""

    counting = False
    repeat_ns: list[int]
    read_ns: list[int]

    def _repeat(self) -> None:
        t0 = time.thread_time_ns()
        super()._repeat()
        if self.counting:
            self.repeat_ns.append(time.thread_time_ns() - t0)

    def _on_data(self, data: bytes) -> None:
        t0 = time.thread_time_ns()
        super()._on_data(data)
        if self.counting:
            self.read_ns.append(time.thread_time_ns() - t0)


async def _run(port: int, window_s: float) -> tuple[list[int], list[int]]:
    from tactile_hil.daemon import Daemon
    from tactile_hil.logic.pipeline import build_pipeline
    from tactile_hil.settings import RunSettings
    from tactile_hil.sim.sides import XPlaneSide
    from tactile_hil.tcu.children import fake_tcu_pty, spawn_fake_tcu, stop_child
    from tactile_hil.tcu.specs import url_endpoint

    settings = RunSettings(source="xplane", xplane_host="127.0.0.1", xplane_port=port,
                           xplane_rate_hz=100, live="off")  # fmt: skip
    tcu = spawn_fake_tcu()
    try:
        daemon = Daemon(settings, build_pipeline(settings), XPlaneSide(settings))
        link = _TimedLink(url_endpoint(fake_tcu_pty(tcu)), on_telemetry=daemon.on_telemetry)
        link.repeat_ns, link.read_ns = [], []
        loop = asyncio.get_running_loop()
        loop.call_later(WARMUP_S, setattr, link, "counting", True)
        loop.call_later(WARMUP_S + window_s, daemon.request_stop, "window over")
        await asyncio.wait_for(daemon.run(link), timeout=WARMUP_S + window_s + 30)
    finally:
        stop_child(tcu)
    return link.repeat_ns, link.read_ns


def call_figures(window_s: float = WINDOW_S) -> dict[str, float]:
    """Median thread CPU per call of the repeat and of the telemetry read, and their rates."""
    from tactile_hil.bench.system import _start_fake_xplane
    from tactile_hil.tcu.children import stop_child

    fake, port = _start_fake_xplane(100)
    try:
        repeat_ns, read_ns = asyncio.run(_run(port, window_s))
    finally:
        stop_child(fake, 20.0, signal.SIGINT)
    return {
        "tcu_repeat_cpu_us": round(statistics.median(repeat_ns) / 1e3, 1),
        "tcu_repeats_per_s": round(len(repeat_ns) / window_s, 1),
        "tcu_telemetry_read_cpu_us": round(statistics.median(read_ns) / 1e3, 1),
        "tcu_telemetry_reads_per_s": round(len(read_ns) / window_s, 1),
    }
