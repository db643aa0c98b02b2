"""Whole-system figures: the daemon fed by the fake X-Plane at 100 Hz, over real UDP.

- ``xplane_to_frame_*_us``: in one process, the real Daemon (XPlaneFlight, pipeline, tick
  cap, TcuLink to the fake TCU process on a pty, and the recorder writing every tick and
  telemetry sample to its file) receives RREF datagrams from the fake X-Plane process at
  100 packets/s; each is taken through the logic in one pass in the datagram's callback
  and its frame handed to the link. Latency = wall clock at the end of the pass minus the
  kernel's receive stamp of the newest datagram on the socket (SIOCGSTAMP), so the wake-up
  of the event loop counts, and so does the tick cap's hold-back when a datagram came
  early.
- ``xplane_floor_*_us``: the physical floor of this machine, measured the same way in the
  same run over the same stream (the same subscriptions to the same fake X-Plane) and in the
  same company (a fake TCU process beside it, as beside the daemon): a bare asyncio datagram
  receiver (a reader callback on the socket) that only writes a fixed CMD_ALL frame to the
  fake TCU's pty. ``xplane_to_frame_p99_ratio`` = p99 over the floor's p99.
- ``daemon_cpu_pct`` / ``daemon_rss_mb``: the real daemon process (``tactile-hil run
  --source xplane``, fake TCU on a pty) against the fake X-Plane at 100 Hz; CPU from
  /proc/PID/stat (user + system ticks) over a steady window after start-up, RSS as VmRSS at
  the end and VmHWM (peak). The fake TCU and the fake X-Plane are separate processes and
  not counted. ``daemon_floor_cpu_pct``: the bare receiver above as its own process, fed
  by the same fake X-Plane at the same rate, measured beside the daemon in the same window.
"""

from __future__ import annotations

import argparse
import asyncio
import contextlib
import fcntl
import gc
import json
import os
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time
import tty
from pathlib import Path
from typing import Any

import numpy as np

from tactile_hil.tcu.children import stop_child
from tactile_hil.tcu.values import encode_command

RATE_HZ = 100
LATENCY_SAMPLES = 2000
CPU_WINDOW_S = 20.0
WARMUP_S = 5.0
SIOCGSTAMP = 0x8906  # linux/sockios.h: the kernel's receive time of the last datagram read


def kernel_rx_age_s(sock: socket.socket) -> float:
    """Seconds from the kernel's receive stamp of the last datagram read on ``sock`` to
    now (wall clock, the stamp's clock). Raises OSError before the first stamped one."""
    sec, usec = struct.unpack("@ll", fcntl.ioctl(sock.fileno(), SIOCGSTAMP, bytes(16)))
    return float(time.time() - (sec + usec * 1e-6))


class PtySink:
    """Where the bare receiver writes its frames, never blocking: a pty whose other end a
    thread drains (as a TCU would read them), or, with ``path``, the fake TCU's pty, whose
    telemetry a thread drains (as the daemon's link would read it)."""

    def __init__(self, path: str | None = None) -> None:
        if path is None:
            self._other, self.fd = os.openpty()
        else:
            self.fd = os.open(path, os.O_RDWR | os.O_NOCTTY)
            tty.setraw(self.fd)
            self._other = os.dup(self.fd)
        threading.Thread(target=self._drain, daemon=True).start()

    def _drain(self) -> None:
        with contextlib.suppress(OSError):
            while os.read(self._other, 4096):
                pass

    def close(self) -> None:
        os.close(self.fd)
        os.close(self._other)


def _subscriptions(port: int, rate_hz: int = RATE_HZ) -> list[bytes]:
    """The RREF requests the daemon's XPlaneFlight sends (same datarefs; rate 0 ends them)."""
    from tactile_hil.sim.xplane.codec import encode_rref_request
    from tactile_hil.sim.xplane.flight import XPlaneFlight
    from tactile_hil.sim.xplane.link import XPlaneConfig

    source = XPlaneFlight(XPlaneConfig(host="127.0.0.1", port=port, rate_hz=RATE_HZ))
    return [encode_rref_request(rate_hz, i, ref) for i, ref, _ in source._subscriptions()]


async def floor_receiver(
    port: int, n: int | None, duration_s: float | None, pty_path: str | None = None
) -> list[float]:
    """The bare receiver: subscribe, then per datagram only write a fixed frame to a pty
    (``pty_path``, or one of its own). Returns the kernel-stamp-to-written latencies of
    ``n`` datagrams (or for ``duration_s``)."""
    from tactile_hil.model import TactileFrame

    loop = asyncio.get_running_loop()
    frame = encode_command(TactileFrame.all_off(0.0), 0)
    sink = PtySink(pty_path)
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.setblocking(False)
    sock.bind(("127.0.0.1", 0))
    out: list[float] = []
    done = loop.create_future()

    def readable() -> None:
        with contextlib.suppress(BlockingIOError):
            sock.recv(2048)
            os.write(sink.fd, frame)
            with contextlib.suppress(OSError):
                out.append(kernel_rx_age_s(sock))
            if n is not None and len(out) >= n and not done.done():
                done.set_result(None)

    for pkt in _subscriptions(port):
        sock.sendto(pkt, ("127.0.0.1", port))
    loop.add_reader(sock.fileno(), readable)
    try:
        await asyncio.wait_for(done, timeout=duration_s or (n or 0) / RATE_HZ * 3 + 10)
    except TimeoutError:
        if duration_s is None:
            raise
    finally:
        loop.remove_reader(sock.fileno())
        for pkt in _subscriptions(port, 0):
            sock.sendto(pkt, ("127.0.0.1", port))
        sock.close()
        sink.close()
    return out[RATE_HZ:]


def _start_fake_xplane(rate_hz: int) -> tuple[subprocess.Popen[str], int]:
    proc = subprocess.Popen(
        [sys.executable, "-m", "tactile_hil.sim.xplane.fake", "--port", "0", "--no-beacon",
         "--frame-rate", str(rate_hz), "--scenario", "paper"],
        stdout=subprocess.PIPE,
        text=True,
    )  # fmt: skip
    assert proc.stdout is not None
    ready = json.loads(proc.stdout.readline())
    return proc, int(ready["port"])


async def _latencies(port: int, n: int, record_dir: Path) -> list[float]:
    """The real Daemon (X-Plane side, pipeline, TcuLink to the fake TCU on a pty, and the
    recorder, writing under ``record_dir``, as ``tactile-hil run`` has them): per pass, the
    kernel's receipt of the newest datagram to the end of the pass."""
    from tactile_hil.daemon import Daemon
    from tactile_hil.lifecycle import open_recorder
    from tactile_hil.logic.pipeline import build_pipeline
    from tactile_hil.settings import RunSettings
    from tactile_hil.sim.sides import XPlaneSide
    from tactile_hil.tcu.children import fake_tcu_pty, spawn_fake_tcu
    from tactile_hil.tcu.link import TcuLink
    from tactile_hil.tcu.specs import url_endpoint

    settings = RunSettings(source="xplane", xplane_host="127.0.0.1", xplane_port=port,
                           xplane_rate_hz=RATE_HZ, live="off", record_dir=record_dir)  # fmt: skip
    sim = XPlaneSide(settings)
    out: list[float] = []

    class StampedDaemon(Daemon):
        def _pass(self) -> None:
            super()._pass()
            raw = sim.flight.link._raw  # the link's socket: its kernel stamp is the reference
            if raw is not None:
                with contextlib.suppress(OSError):
                    out.append(kernel_rx_age_s(raw))
            if len(out) >= n + RATE_HZ:
                self.request_stop("enough samples")

    with contextlib.closing(open_recorder(settings)) as recorder:
        tcu = spawn_fake_tcu()
        try:
            daemon = StampedDaemon(settings, build_pipeline(settings), sim, recorder)
            link = TcuLink(url_endpoint(fake_tcu_pty(tcu)), on_telemetry=daemon.on_telemetry)
            gc.freeze()  # as `tactile-hil run` does once it flies (lifecycle.py)
            await asyncio.wait_for(daemon.run(link), timeout=n / RATE_HZ * 3 + 30)
        finally:
            stop_child(tcu)
    return out[RATE_HZ:]  # the first second: subscription set-up and warm-up


def _floor_beside_a_tcu(port: int, n: int) -> list[float]:
    """The bare receiver's latencies in the daemon's company: a fake TCU process runs beside
    it and takes its frames, as one does beside the daemon in ``_latencies`` (its 1 ms grid
    wakes ~900 times a second on the same two cores, idle or not)."""
    from tactile_hil.tcu.children import fake_tcu_pty, spawn_fake_tcu

    tcu = spawn_fake_tcu()
    try:
        return asyncio.run(floor_receiver(port, n, None, fake_tcu_pty(tcu)))
    finally:
        stop_child(tcu)


def _cpu_ticks(pid: int) -> int:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return int(fields[11]) + int(fields[12])  # utime + stime (fields 14, 15 of stat)


def _status_kb(pid: int, key: str) -> int:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith(key + ":"):
            return int(line.split()[1])
    raise KeyError(key)


def _cpu_pcts(procs: list[subprocess.Popen[Any]], window_s: float) -> list[float]:
    """CPU % of one core of each of ``procs`` over the same ``window_s`` after the warm-up."""
    hz = os.sysconf("SC_CLK_TCK")
    time.sleep(WARMUP_S)
    c0, t0 = [_cpu_ticks(proc.pid) for proc in procs], time.monotonic()
    time.sleep(window_s)
    c1, t1 = [_cpu_ticks(proc.pid) for proc in procs], time.monotonic()
    return [round(100.0 * (b - a) / hz / (t1 - t0), 2) for a, b in zip(c0, c1, strict=True)]


def start_daemon(port: int, tmp: str, web: list[str], stdout: int | None) -> subprocess.Popen[str]:
    """The daemon fed by the fake X-Plane on ``port``, with private folders under ``tmp``."""
    env = dict(os.environ, TACTILE_HIL_RUNTIME_DIR=f"{tmp}/run", XDG_STATE_HOME=f"{tmp}/st")
    return subprocess.Popen(
        [sys.executable, "-m", "tactile_hil.cli", "run", "--source", "xplane",
         "--xplane-host", "127.0.0.1", "--xplane-port", str(port),
         "--xplane-rate-hz", str(RATE_HZ), "--live", "off", "--log-level", "warning", *web],
        env=env, stdout=stdout, stderr=subprocess.DEVNULL, text=True,
    )  # fmt: skip


def _daemon_load(port: int, window_s: float) -> dict[str, float]:
    """The daemon and the bare receiver, both fed by the fake X-Plane on ``port``, measured
    over one window: the same conditions for both, and one warm-up instead of two."""
    with tempfile.TemporaryDirectory() as tmp:
        proc = start_daemon(port, tmp, ["--web", "off"], subprocess.DEVNULL)
        floor = subprocess.Popen(
            [sys.executable, "-m", "tactile_hil.bench.system", "--floor-port", str(port),
             "--seconds", str(WARMUP_S + window_s + 5.0)],
            stdout=subprocess.DEVNULL,
        )  # fmt: skip
        try:
            cpu, floor_cpu = _cpu_pcts([proc, floor], window_s)
            rss_kb, hwm_kb = _status_kb(proc.pid, "VmRSS"), _status_kb(proc.pid, "VmHWM")
        finally:
            stop_child(floor, 20.0, signal.SIGINT)
            stop_child(proc, 20.0, signal.SIGINT)
    return {
        "daemon_cpu_pct": cpu,
        "daemon_floor_cpu_pct": floor_cpu,
        "daemon_rss_mb": round(rss_kb / 1024, 1),
        "daemon_rss_peak_mb": round(hwm_kb / 1024, 1),
    }


def _p(values_us: Any, q: float) -> float:
    return round(float(np.percentile(values_us, q)), 1)


def bench_figures(
    cpu_window_s: float = CPU_WINDOW_S, latency_samples: int = LATENCY_SAMPLES
) -> dict[str, Any]:
    fake, port = _start_fake_xplane(RATE_HZ)
    try:
        with tempfile.TemporaryDirectory() as tmp:
            lat_us = np.array(asyncio.run(_latencies(port, latency_samples, Path(tmp)))) * 1e6
        floor_us = np.array(_floor_beside_a_tcu(port, latency_samples)) * 1e6
        load = _daemon_load(port, cpu_window_s)
    finally:
        stop_child(fake, 20.0, signal.SIGINT)
    return {
        "xplane_to_frame_median_us": _p(lat_us, 50),
        "xplane_to_frame_p99_us": _p(lat_us, 99),
        "xplane_to_frame_samples": int(lat_us.size),
        "xplane_floor_median_us": _p(floor_us, 50),
        "xplane_floor_p99_us": _p(floor_us, 99),
        "xplane_to_frame_p99_ratio": round(_p(lat_us, 99) / max(_p(floor_us, 99), 1e-9), 2),
        **load,
        "daemon_input_hz": RATE_HZ,
        "method": " ".join((__doc__ or "").split()),
    }


def main(argv: list[str] | None = None) -> int:
    """``--floor-port P``: be the bare receiver (the CPU floor's process) for ``--seconds``."""
    parser = argparse.ArgumentParser(prog="system-bench")
    parser.add_argument("--floor-port", type=int, required=True)
    parser.add_argument("--seconds", type=float, default=30.0)
    args = parser.parse_args(argv)
    signal.signal(signal.SIGINT, lambda *_: sys.exit(0))
    asyncio.run(floor_receiver(args.floor_port, None, args.seconds))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
