"""Soak benchmark: the daemon flies two simulated hours while its memory and files are watched.

Real processes, as in production: ``tactile-hil run`` (JSBSim, the pipeline, the recorder,
the control socket) against the fake TCU process on a pty, with the long varied scenario
``config/scenarios/long/soak.yaml`` at a high speed-up. Every ``period_s`` of wall time
the daemon's resident memory (VmRSS) and open file descriptors are read from /proc, and
its sim time from its control socket. A leak shows as growth after the warm-up: the first
cycle of the scenario, when caches, the recorder's buffers and the allocator settle.

Linux only (/proc). Run it with ``python -m tactile_hil.bench.soak`` (prints JSON) or through
:func:`bench_figures` (``tactile-hil bench``).
"""

from __future__ import annotations

import contextlib
import json
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tactile_hil.bench.hog import device_priority
from tactile_hil.errors import TransportUnavailable
from tactile_hil.service.control import ControlError, control_request_sync
from tactile_hil.service.runtime import RuntimePaths
from tactile_hil.tcu.children import fake_tcu_pty, spawn_fake_tcu, stop_child

SOAK_SCENARIO = "long/soak"
# JSBSim alone flies the c172p at ~60x real time on the CI machine (tactile_hil.bench.jsbsim),
# and the daemon keeps up to ~50x, but then its event loop is never idle and the
# recorder's flush thread, which needs the same GIL, falls behind: at 49x it dropped 72,000
# rows and RSS followed its (bounded) backlog. At 30x with 25 logic ticks per simulated
# second (750 ticks/s of wall time, half the load of the default 50) the loop keeps slack
# on a shared machine too, nothing is dropped, and two hours take 4 minutes. The tick rate
# changes how often the same code runs, not which code: a leak still shows.
# The speed-up is chosen per machine: a short flat-out flight measures the rate the daemon
# sustains here, and the soak flies at SOAK_FRACTION of it, so that the loop keeps slack on
# a fast or a slow, quiet or shared machine alike. Half was not enough: on a quiet machine
# the loop reached 65x flat out (and the recorder wrote no row in 13 s of it: its share of
# rows kept cannot tell the safe rate), and at 33x the daemon took 97 % of a core and the
# recorder dropped 85,000 rows; at 20x (one core hogged: 40x flat out) it kept every row with
# the daemon at 71 %.
PROBE_SPEED = 1000.0  # as fast as it goes (the settings' upper bound)
PROBE_WALL_S = 20.0
SOAK_FRACTION = 0.3
MAX_SOAK_WALL_S = 300.0  # a slow machine flies less than 2 h rather than for an hour
MAX_RSS_GROWTH_MB = 5.0
SOAK_TICK_RATE_HZ = 25.0
WARMUP_SIM_S = 600.0  # the scenario's first 10-minute cycle
START_TIMEOUT_S = 60.0
STOP_TIMEOUT_S = 20.0  # from the end of the flight (or the stop request) to the exit

METHOD = """First the daemon flies the soak scenario flat out (--speed 1000) for 20 s of
wall time: the simulated seconds per wall second it reached is soak_sustained_rate_x, what
this machine sustains. Then the soak: the daemon (tactile-hil run, real process) flies
config/scenarios/long/soak.yaml (2 h of 10-minute cycles: climbs, descents, turns, the gamma
and bank limits, speed changes; at most 300 s of wall time) on the c172p at 0.3 of that
rate (soak_speed) with 25 logic ticks per simulated second, against the fake TCU process on a
pty, recording to a temporary folder, the web view on a free port. The fake TCU runs
SCHED_FIFO 1 where the system allows it (soak_tcu_priority: fifo, else normal), as the
microcontroller it stands for is never held back by the host's load; the daemon keeps the
normal policy. It fails (the group's error) if the recorder dropped a row, RSS grew more
than 5 MB after the warm-up, or the TCU tripped. soak_loop_wait_fraction: the share of wall
time the daemon's event-loop thread waited, runnable, for a core (/proc/PID/schedstat): a
trip beside a high one is the host starved by other jobs, and the fail-safe doing its work.
Once a second of wall time: VmRSS from /proc/PID/status, the number of entries in
/proc/PID/fd, then sim time from the control socket (fds first, so the status connection is
never counted). Growth = last sample while flying minus the first sample at or after 600 s
simulated (the first cycle is the warm-up). The RSS slope is a least-squares fit over the
samples after the warm-up. The recorder's backlog (entries buffered for the next flush) is
sampled with them: memory that a lagging flush holds is not a leak, so the floor growth
(lowest RSS of the last quarter of the samples after the warm-up minus the lowest of the
first quarter) is the figure a leak moves and a backlog does not."""


@dataclass(frozen=True, slots=True)
class Sample:
    wall_s: float  # since the daemon started
    sim_s: float
    rss_kb: int
    fds: int
    buffered: int  # recorder entries waiting for a flush (a lagging disk shows here)


def rss_kb(pid: int) -> int:
    """Resident set size of ``pid`` in KiB (VmRSS). Raises OSError if it has gone."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    raise OSError(f"no VmRSS for pid {pid}")


def fd_count(pid: int) -> int:
    """Open file descriptors of ``pid``. Raises OSError if it has gone."""
    return len(os.listdir(f"/proc/{pid}/fd"))


def cpu_s(pid: int) -> float:
    """User + system CPU time of ``pid`` so far, s. Raises OSError if it has gone."""
    # Fields after the command name, which may contain spaces: utime, stime are 14 and 15.
    fields = Path(f"/proc/{pid}/stat").read_text().rpartition(")")[2].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def run_queue_wait_s(pid: int) -> float:
    """Time ``pid``'s main thread (the event loop) has waited, runnable, for a core, s
    (/proc/PID/schedstat, second field). Raises OSError if it has gone."""
    return int(Path(f"/proc/{pid}/schedstat").read_text().split()[1]) / 1e9


def _slope_per_h(samples: list[Sample], value: str) -> float:
    """Least-squares slope of ``value`` against sim hours (0 for fewer than two samples)."""
    if len(samples) < 2:
        return 0.0
    xs = [s.sim_s / 3600.0 for s in samples]
    ys = [float(getattr(s, value)) for s in samples]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    if sxx == 0.0:
        return 0.0
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys, strict=True)) / sxx


def _floor_growth_kb(samples: list[Sample]) -> int:
    """Lowest RSS in the last quarter minus lowest in the first quarter of ``samples``.

    The floors compare the process without what it holds for a moment (the recorder's
    backlog when a flush lags, the allocator's high-water mark): a leak raises the floor.
    """
    quarter = max(1, len(samples) // 4)
    return min(s.rss_kb for s in samples[-quarter:]) - min(s.rss_kb for s in samples[:quarter])


def _status(paths: RuntimePaths) -> dict[str, Any] | None:
    try:
        return control_request_sync(paths.control_socket, "status", timeout_s=5.0)
    except (TransportUnavailable, ControlError):
        return None


def run_soak(
    *,
    speed: float,
    scenario: str = SOAK_SCENARIO,
    warmup_sim_s: float = WARMUP_SIM_S,
    stop_at_sim_s: float | None = None,
    period_s: float = 1.0,
    stop_after_wall_s: float | None = None,
) -> dict[str, Any]:
    """Fly ``scenario`` at ``speed`` to its end (or ``stop_at_sim_s``, or
    ``stop_after_wall_s`` of sampling) and sample the daemon.

    Returns the figures of :func:`bench_figures` plus ``samples`` (list of Sample).
    Raises TransportUnavailable if the fake TCU or the daemon does not come up, and
    RuntimeError if the daemon exits with an error.
    """
    with tempfile.TemporaryDirectory(prefix="tactile-hil-soak-") as tmp_name:
        tmp = Path(tmp_name)
        # A private runtime folder: never meet (or stop) a developer's daemon.
        env = dict(os.environ, TACTILE_HIL_RUNTIME_DIR=str(tmp / "run"))
        env["XDG_STATE_HOME"] = str(tmp / "state")
        paths = RuntimePaths.resolve(env)
        tcu_log = tmp / "tcu.jsonl"
        tcu = spawn_fake_tcu(log_file=tcu_log, env=env)
        tcu_priority = device_priority(tcu.pid)
        pty = fake_tcu_pty(tcu)
        try:
            # The web view on a port the kernel picks: never one another checkout holds.
            argv = ["run", "--live", "off", "--web", "127.0.0.1:0", "--tcu", pty]
            argv += ["--scenario", scenario]
            argv += ["--speed", str(speed), "--record-dir", str(tmp / "runs")]
            argv += ["--tick-rate-hz", str(SOAK_TICK_RATE_HZ)]
            daemon = subprocess.Popen(
                [sys.executable, "-m", "tactile_hil.cli", *argv],
                stdout=subprocess.PIPE,
                stderr=subprocess.DEVNULL,
                text=True,
                env=env,
            )
            try:
                samples, last = _sample(daemon, paths, period_s, stop_at_sim_s, stop_after_wall_s)
                out, _ = daemon.communicate(timeout=STOP_TIMEOUT_S)
            finally:
                stop_child(daemon, STOP_TIMEOUT_S)
        finally:
            stop_child(tcu, STOP_TIMEOUT_S)
        if daemon.returncode != 0:
            raise RuntimeError(f"daemon exited {daemon.returncode}: {out[-2000:]}")
        trips = sum(1 for line in tcu_log.read_text().splitlines() if '"tripped"' in line)
        recording_mb = sum(p.stat().st_size for p in (tmp / "runs").glob("*")) / 2**20
    figures = _figures(samples, last, warmup_sim_s, trips, recording_mb, out)
    figures["soak_tcu_priority"] = tcu_priority
    return figures


def _sample(
    daemon: subprocess.Popen[str],
    paths: RuntimePaths,
    period_s: float,
    stop_at: float | None,
    stop_after_wall_s: float | None = None,
) -> tuple[list[Sample], dict[str, Any]]:
    """Sample until the daemon exits (or is stopped at sim time ``stop_at``, or after
    ``stop_after_wall_s`` of samples); the last status too."""
    started = time.monotonic()
    deadline = started + START_TIMEOUT_S
    last: dict[str, Any] | None = None
    samples: list[Sample] = []
    stop_sent = False
    while daemon.poll() is None:
        try:
            fds, rss, cpu = fd_count(daemon.pid), rss_kb(daemon.pid), cpu_s(daemon.pid)
            waited = run_queue_wait_s(daemon.pid)
        except OSError:
            break  # it exited between poll() and the read
        status = _status(paths)
        if status is None:
            if last is None and time.monotonic() > deadline:
                raise TransportUnavailable("the daemon's control socket never answered")
            time.sleep(0.05)
            continue
        sim_s = status["sim"]["t_s"] or 0.0
        buffered = status["recording"]["stats"]["buffered"]
        samples.append(Sample(time.monotonic() - started, sim_s, rss, fds, buffered))
        last = {**status, "cpu_s": cpu, "wait_s": waited, "wall_s": time.monotonic() - started}
        late = stop_after_wall_s is not None and samples[-1].wall_s - samples[0].wall_s >= (
            stop_after_wall_s
        )
        if (late or (stop_at is not None and sim_s >= stop_at)) and not stop_sent:
            with contextlib.suppress(TransportUnavailable, ControlError):
                control_request_sync(paths.control_socket, "stop")
            stop_sent = True
        time.sleep(period_s)
    if last is None:
        raise TransportUnavailable("the daemon exited before its control socket answered")
    return samples, last


def _figures(
    samples: list[Sample],
    last: dict[str, Any],
    warmup_sim_s: float,
    trips: int,
    recording_mb: float,
    summary: str,
) -> dict[str, Any]:
    after = [s for s in samples if s.sim_s >= warmup_sim_s] or samples[-1:]
    warm, end = after[0], after[-1]
    link, rec = last["link"]["stats"], last["recording"]["stats"]
    wall_s = float(last["wall_s"])
    return {
        "soak_sim_hours": round(end.sim_s / 3600.0, 3),
        "soak_wall_s": round(wall_s, 1),
        "soak_rate_x": round(end.sim_s / wall_s, 1) if wall_s > 0 else 0.0,
        "soak_rss_mb_warm": round(warm.rss_kb / 1024.0, 1),
        "soak_rss_mb_end": round(end.rss_kb / 1024.0, 1),
        "soak_rss_mb_max": round(max(s.rss_kb for s in samples) / 1024.0, 1),
        "soak_rss_growth_mb": round((end.rss_kb - warm.rss_kb) / 1024.0, 2),
        "soak_rss_slope_mb_per_h": round(_slope_per_h(after, "rss_kb") / 1024.0, 2),
        "soak_rss_floor_growth_mb": round(_floor_growth_kb(after) / 1024.0, 2),
        "soak_fds_warm": warm.fds,
        "soak_fds_end": end.fds,
        "soak_fd_growth": end.fds - warm.fds,
        "soak_fds_max": max(s.fds for s in samples),
        "soak_cpu_core_fraction": round(float(last["cpu_s"]) / wall_s, 2) if wall_s else 0.0,
        "soak_loop_wait_fraction": round(float(last["wait_s"]) / wall_s, 3) if wall_s else 0.0,
        "soak_ticks": last["logic"]["ticks"],
        "soak_frames_sent": link["frames_sent"],
        "soak_frames_acked": link["frames_acked"],
        "soak_link_stale_events": link["stale_events"],
        "soak_tcu_trips": trips,
        "soak_recorder_rows": rec["rows_written"],
        "soak_recorder_dropped": rec["rows_dropped"],
        "soak_recorder_errors": rec["errors"],
        "soak_recorder_buffered_max": max(s.buffered for s in samples),
        "soak_recording_mb": round(recording_mb, 1),
        "soak_samples": len(samples),
        "soak_summary": " / ".join(x for x in summary.splitlines() if x.strip()),
        "samples": samples,
    }


def sustained_rate_x() -> float:
    """Simulated seconds per wall second the daemon reaches flying the soak flat out."""
    probe = run_soak(speed=PROBE_SPEED, warmup_sim_s=0.0, stop_after_wall_s=PROBE_WALL_S)
    samples: list[Sample] = probe["samples"]
    first, last = samples[len(samples) // 4], samples[-1]  # past the start-up
    return (last.sim_s - first.sim_s) / max(last.wall_s - first.wall_s, 1e-9)


def failures(figures: dict[str, Any]) -> list[str]:
    """What makes a soak fail: a dropped row, RSS growth after the warm-up, a TCU trip."""
    out = []
    if figures["soak_recorder_dropped"]:
        out.append(f"the recorder dropped {figures['soak_recorder_dropped']} rows")
    if figures["soak_rss_growth_mb"] > MAX_RSS_GROWTH_MB:
        out.append(f"RSS grew {figures['soak_rss_growth_mb']} MB after the warm-up")
    if figures["soak_tcu_trips"]:
        out.append(f"the TCU tripped {figures['soak_tcu_trips']} times")
    return out


def bench_figures() -> dict[str, object]:
    """The sustained rate, then the soak at SOAK_FRACTION of it (about 5-6 minutes of wall
    time)."""
    sustained = sustained_rate_x()
    speed = max(1.0, round(sustained * SOAK_FRACTION, 1))
    stop_at = min(2 * 3600.0, speed * MAX_SOAK_WALL_S)
    # Both bounds: a machine that gets busier during the soak flies slower than asked.
    soak = run_soak(speed=speed, stop_at_sim_s=stop_at, stop_after_wall_s=MAX_SOAK_WALL_S)
    figures: dict[str, object] = dict(soak)
    figures.pop("samples")
    figures["soak_sustained_rate_x"] = round(sustained, 1)
    figures["soak_speed"] = speed
    figures["failed"] = failures(figures)
    figures["method"] = METHOD
    return figures


if __name__ == "__main__":
    json.dump(bench_figures(), sys.stdout, indent=2)
    sys.stdout.write("\n")
