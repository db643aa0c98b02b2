"""``tactile-hil bench --only hostile``: the display never goes dark by accident.

One real daemon (``tactile-hil run --source xplane``) with the fake TCU process on a pty,
fed by a scripted X-Plane (:mod:`tactile_hil.bench.xpeer`: its own send port, level flight
at 50 Hz over loopback UDP). The device's log (the fake TCU's, on its own clock, mapped
to this process's monotonic clock within a few ms) is the witness; figures come from it,
the daemon's ``status`` and what this process sent:

- ``poison_recovery_ms``: a reply with -inf and NaN in the velocity goes out from
  X-Plane's port between two regular ones; from the first good reply after it to the
  first frame on the device that shows the flight path again (after the "no data" frame
  the poison caused). Median (and max) over ``recoveries`` poisons; the floor in the same
  run, ``poison_blank_ms``: from the poison itself to that "no data" frame on the device.
- ``foreign_accepted``: replies with a 70 deg roll (which would play the side alert) from
  other ports of this machine, counted by the daemon as anything but ``foreign``;
  ``foreign_alerts``: side-alert frames on the device meanwhile.
- ``flood_pps``: valid replies from X-Plane's port at 10,000/s for 10 s (the rate this
  process achieved); ``flood_display_lost`` and ``flood_trips`` on the device during the
  flood, beside the same counts over an equal quiet stretch before it
  (``flood_floor_display_lost``), and ``flood_ticks_per_s`` against the cap.
- ``fuzz_datagrams`` (>= 100,000: random, mutated from the real captures, and well formed
  with a non-finite or impossible number in each field in turn, 1 in 10 from a foreign
  port) at 5,000/s; ``fuzz_crashes``: the daemon gone, or a handler failure in its log;
  ``fuzz_uncounted``: every datagram this process sent to the daemon over the whole run
  minus the daemon's count of them (accepted + foreign + codec drops + unexpected +
  unsubscribed + kernel overflows).
- ``reload_max_gap_ms``: a JSBSim daemon ticking every 2 ms (``--tick-rate-hz 500
  --tick-cap-hz 1000``) gets SIGHUP reloads; per reload, the longest interval between two
  recorded ticks in the 400 ms after the signal; median over reloads (and the worst),
  beside the same statistic over quiet stretches between them
  (``reload_floor_gap_ms``).
- ``child_restart_s``: ``--tcu fake`` (the daemon's own child); the child is killed with
  SIGKILL; from the kill to ``status`` showing a frame acknowledged by the new child
  (``child_ready_s``: the daemon's own figure, exit to the new child ready).
"""

from __future__ import annotations

import contextlib
import itertools
import json
import os
import signal
import socket
import sqlite3
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from tactile_hil.bench.fuzzgen import counted_by_daemon, datagrams
from tactile_hil.bench.xpeer import XPlanePeer
from tactile_hil.errors import TransportUnavailable
from tactile_hil.logic.layout import Layout, load_layout
from tactile_hil.service.control import ControlError, control_request_sync
from tactile_hil.service.runtime import RuntimePaths
from tactile_hil.sim.xplane.codec import encode_rref_reply
from tactile_hil.tcu.children import fake_tcu_pty, spawn_fake_tcu, stop_child

READY_TIMEOUT_S = 60.0
Event = dict[str, Any]


def is_no_data(cmd: Event, layout: Layout) -> bool:
    """The device applied the "no data" pattern."""
    on = {i for i, f in enumerate(cmd["freq_hz"]) if f > 0}
    return on == set(layout.no_data_tactors) and all(
        (cmd["on_ms"][i], cmd["off_ms"][i]) == layout.no_data for i in on
    )


def is_side_alert(cmd: Event, layout: Layout) -> bool:
    return all(
        cmd["freq_hz"][i] > 0 and (cmd["on_ms"][i], cmd["off_ms"][i]) == layout.alert
        for i in layout.side_tactors
    )


def read_events(path: Path) -> list[Event]:
    out = []
    for line in path.read_text().splitlines():
        with contextlib.suppress(json.JSONDecodeError):
            out.append(json.loads(line))
    return out


class Rig:
    """The daemon, the fake TCU it drives and the scripted X-Plane it reads, in ``tmp``."""

    def __init__(self, tmp: Path, *daemon_args: str, xplane: bool = True) -> None:
        self.tmp = tmp
        self.env = dict(os.environ, TACTILE_HIL_RUNTIME_DIR=str(tmp / "run"))
        self.env |= {"XDG_STATE_HOME": str(tmp / "state"), "TACTILE_HIL_WEB": "off"}
        self.paths = RuntimePaths.resolve(self.env)
        self.tcu_log = tmp / "tcu.jsonl"
        self.tcu = spawn_fake_tcu(log_file=self.tcu_log, env=self.env)
        pty = fake_tcu_pty(self.tcu)
        self.tcu_ready_s = time.monotonic()
        self.peer = XPlanePeer() if xplane else None
        args = ["--tcu", pty, "--record-dir", str(tmp / "runs"), *daemon_args]
        if self.peer is not None:
            args += ["--source", "xplane", "--xplane-host", "127.0.0.1"]
            args += ["--xplane-port", str(self.peer.port)]
        self.stderr = tmp / "daemon.err"
        with open(self.stderr, "w") as err:
            self.daemon = subprocess.Popen(
                [sys.executable, "-m", "tactile_hil.cli", "run", "--live", "off", *args],
                env=self.env, stdout=subprocess.DEVNULL, stderr=err, text=True,
            )  # fmt: skip
        self.wait("the display", lambda: (s := self.status()) and s["logic"]["cue"] == "display")
        self.wait("the device armed", lambda: any(e["event"] == "armed" for e in self.events()))

    def status(self) -> dict[str, Any] | None:
        try:
            return control_request_sync(self.paths.control_socket, "status", timeout_s=5.0)
        except (TransportUnavailable, ControlError):
            return None

    def wait(
        self, what: str, probe: Callable[[], object], timeout_s: float = READY_TIMEOUT_S
    ) -> Any:
        deadline = time.monotonic() + timeout_s
        while not (value := probe()):
            if self.daemon.poll() is not None or time.monotonic() > deadline:
                raise TransportUnavailable(f"{what}: not within {timeout_s:.0f} s")
            time.sleep(0.05)
        return value

    def device_ms(self, monotonic_s: float) -> int:
        return int((monotonic_s - self.tcu_ready_s) * 1000.0)

    def events(self) -> list[Event]:
        return read_events(self.tcu_log)

    def close(self) -> None:
        stop_child(self.daemon, 20.0)
        stop_child(self.tcu, 10.0)
        if self.peer is not None:
            self.peer.close()


@contextlib.contextmanager
def rig(*daemon_args: str, xplane: bool = True) -> Iterator[Rig]:
    with tempfile.TemporaryDirectory(prefix="tactile-hil-hostile-") as tmp:
        r = Rig(Path(tmp), *daemon_args, xplane=xplane)
        try:
            yield r
        finally:
            r.close()


def _after(events: list[Event], device_ms: int, pred: Callable[[Event], bool]) -> Event | None:
    return next((e for e in events if e["device_ms"] >= device_ms and pred(e)), None)


def poison_recovery(r: Rig, layout: Layout, recoveries: int) -> dict[str, Any]:
    peer = r.peer
    assert peer is not None
    poisons = []
    for _ in range(recoveries):
        time.sleep(0.6)
        n = len(peer.replies_s)
        while len(peer.replies_s) == n:  # just after a regular reply
            time.sleep(0.001)
        bad = peer.pairs({"v_north_mps": float("-inf"), "v_east_mps": float("nan")})
        poisons.append(peer.to_daemon(encode_rref_reply(bad)))
    time.sleep(0.5)
    events = [e for e in r.events() if e["event"] == "cmd"]
    recovery_ms, blank_ms = [], []
    for sent_s in poisons:
        good_s = next(t for t in list(peer.replies_s) if t > sent_s)
        blank = _after(events, r.device_ms(sent_s), lambda e: is_no_data(e, layout))
        if blank is None:
            continue  # the poisoned state coalesced away before a tick: nothing blanked
        back = _after(events, blank["device_ms"], lambda e: not is_no_data(e, layout))
        if back is not None:
            recovery_ms.append(back["device_ms"] - r.device_ms(good_s))
            blank_ms.append(blank["device_ms"] - r.device_ms(sent_s))
    return {
        "poison_sent": len(poisons),
        "poison_blanked": len(recovery_ms),
        "poison_recovery_ms": _median(recovery_ms),
        "poison_recovery_max_ms": max(recovery_ms, default=None),
        # The floor: the same path's own time, from the poison to the blank it caused.
        "poison_blank_ms": _median(blank_ms),
    }


def _median(values: list[int]) -> float | None:
    return statistics.median(values) if values else None


def foreign(r: Rig, layout: Layout, count: int = 500) -> dict[str, Any]:
    peer = r.peer
    assert peer is not None
    before = r.status()
    assert before is not None
    alert = encode_rref_reply(peer.pairs({"roll_deg": 70.0}))
    start = time.monotonic()
    socks = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(10)]
    try:
        for k in range(count):
            peer.to_daemon(alert, socks[k % len(socks)])
            time.sleep(0.002)
    finally:
        for s in socks:
            s.close()
    time.sleep(0.5)
    after = r.status()
    assert after is not None
    counted = after["sim"]["stats"]["foreign"] - before["sim"]["stats"]["foreign"]
    cmds = [e for e in r.events() if e["event"] == "cmd" and e["device_ms"] >= r.device_ms(start)]
    return {
        "foreign_sent": count,
        "foreign_accepted": count - counted,
        "foreign_alerts": sum(1 for e in cmds if is_side_alert(e, layout)),
    }


def _lapses(events: list[Event], lo_ms: int, hi_ms: int) -> tuple[int, int]:
    inside = [e for e in events if lo_ms <= e["device_ms"] < hi_ms]
    return (
        sum(1 for e in inside if e["event"] == "display_lost"),
        sum(1 for e in inside if e["event"] == "tripped"),
    )


def flood(r: Rig, pps: float, duration_s: float) -> dict[str, Any]:
    peer = r.peer
    assert peer is not None
    quiet_from = time.monotonic()
    time.sleep(duration_s)
    before = r.status()
    start = time.monotonic()
    sent, achieved = peer.flood(pps, duration_s)
    end = time.monotonic()
    after = r.status()
    assert before is not None and after is not None
    events = r.events()
    lost, trips = _lapses(events, r.device_ms(start), r.device_ms(end) + 250)
    floor_lost, floor_trips = _lapses(events, r.device_ms(quiet_from), r.device_ms(start))
    ticks = after["logic"]["ticks"] - before["logic"]["ticks"]
    return {
        "flood_sent": sent,
        "flood_pps": round(achieved),
        "flood_display_lost": lost,
        "flood_trips": trips,
        "flood_floor_display_lost": floor_lost,
        "flood_floor_trips": floor_trips,
        "flood_ticks_per_s": round(ticks / (end - start), 1),
        "flood_coalesced": after["logic"]["coalesced"] - before["logic"]["coalesced"],
        "flood_kernel_dropped": after["sim"]["stats"]["kernel_dropped"],
    }


def fuzz(r: Rig, n: int, rate_pps: float = 5000.0) -> dict[str, Any]:
    peer = r.peer
    assert peer is not None
    indices = sorted(peer.subs)
    other = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    start = time.monotonic()
    try:
        for k, pkt in enumerate(datagrams(n, indices)):
            peer.to_daemon(pkt, other if k % 10 == 9 else None)
            if k % 50 == 49:
                time.sleep(max(0.0, start + (k + 1) / rate_pps - time.monotonic()))
    finally:
        other.close()
    sent_s = time.monotonic() - start
    peer.paused = True  # nothing more: the daemon's count can catch up and be final

    def all_counted() -> bool:
        status = r.status()
        return status is not None and counted_by_daemon(status["sim"]["stats"]) >= peer.sent

    with contextlib.suppress(TransportUnavailable):  # a starved daemon lags: up to 15 s
        r.wait("every datagram counted", all_counted, 15.0)
    status = r.status()
    failures = r.stderr.read_text(errors="replace").count("handler_failed")
    alive = status is not None and r.daemon.poll() is None
    counted = 0 if status is None else counted_by_daemon(status["sim"]["stats"])
    return {
        "fuzz_datagrams": n,
        "fuzz_crashes": failures + (0 if alive else 1),
        "fuzz_uncounted": peer.sent - counted,
        "fuzz_rate_pps": round(n / sent_s),
    }


def reload_gaps(reloads: int) -> dict[str, Any]:
    """SIGHUP reloads against a JSBSim daemon ticking every 2 ms; tick gaps from its recording."""
    fast = ["--tick-rate-hz", "500", "--tick-cap-hz", "1000"]
    with rig(*fast, xplane=False) as r:
        status = r.status()
        assert status is not None
        signals = []
        for _ in range(reloads):
            time.sleep(0.5)
            signals.append(time.time())
            os.kill(status["pid"], signal.SIGHUP)
        time.sleep(0.6)
        final = r.status()
        stop_child(r.daemon, 20.0)
        (recording,) = (r.tmp / "runs").glob("*.sqlite")
        with contextlib.closing(sqlite3.connect(recording)) as db:
            walls = [w for (w,) in db.execute("SELECT wall_s FROM tick ORDER BY id")]
    busy = [_longest_gap_ms(walls, t, t + 0.4) for t in signals]
    quiet = [_longest_gap_ms(walls, t - 0.45, t - 0.05) for t in signals[1:]]
    return {
        "reload_count": reloads,
        "reload_errors": 0 if final is None or final["reload_error"] is None else 1,
        "reload_max_gap_ms": round(statistics.median(busy), 1),
        "reload_worst_gap_ms": round(max(busy), 1),
        "reload_floor_gap_ms": round(statistics.median(quiet), 1),
    }


def _longest_gap_ms(walls: list[float], lo_s: float, hi_s: float) -> float:
    inside = [w for w in walls if lo_s <= w <= hi_s]
    return max((b - a for a, b in itertools.pairwise(inside)), default=0.0) * 1e3


def child_restart(timeout_s: float = 30.0) -> dict[str, Any]:
    """``--tcu fake``: the daemon's own fake TCU killed; until a frame acknowledged by the
    new one (as tests/test_faults_link.py measures it)."""
    with tempfile.TemporaryDirectory(prefix="tactile-hil-restart-") as tmp:
        env = dict(os.environ, TACTILE_HIL_RUNTIME_DIR=f"{tmp}/run", XDG_STATE_HOME=f"{tmp}/st")
        env["TACTILE_HIL_WEB"] = "off"
        paths = RuntimePaths.resolve(env)
        daemon = subprocess.Popen(
            [sys.executable, "-m", "tactile_hil.cli", "run", "--live", "off", "--tcu", "fake",
             "--record-dir", f"{tmp}/runs"],
            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, text=True,
        )  # fmt: skip

        def status() -> dict[str, Any] | None:
            try:
                return control_request_sync(paths.control_socket, "status", timeout_s=5.0)
            except (TransportUnavailable, ControlError):
                return None

        def up(restarts: int, acked: int) -> dict[str, Any] | None:
            s = status()
            if s is None or s["link"]["state"] != "up" or not s.get("tcu_child"):
                return None
            done = s["tcu_child"]["restarts"] >= restarts
            return s if done and s["link"]["stats"]["frames_acked"] > acked else None

        after: dict[str, Any] | None = None
        try:
            before = _poll(lambda: up(0, 0), READY_TIMEOUT_S)
            if before is None:
                raise TransportUnavailable("the daemon's link never came up")
            os.kill(before["tcu_child"]["pid"], signal.SIGKILL)
            killed = time.monotonic()
            after = _poll(lambda: up(1, before["link"]["stats"]["frames_acked"]), timeout_s)
            restart_s = time.monotonic() - killed
        finally:
            stop_child(daemon, 20.0)
            if after is not None:  # the new child is the daemon's: gone with it, or ended here
                with contextlib.suppress(ProcessLookupError):
                    os.kill(after["tcu_child"]["pid"], signal.SIGTERM)
    return {
        "child_restart_s": None if after is None else round(restart_s, 2),
        "child_ready_s": None if after is None else after["tcu_child"]["restart_s"],
    }


def _poll(probe: Callable[[], dict[str, Any] | None], timeout_s: float) -> dict[str, Any] | None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if (value := probe()) is not None:
            return value
        time.sleep(0.01)
    return None


def bench_figures(
    fuzz_n: int = 100_000,
    flood_pps: float = 10_000.0,
    flood_s: float = 10.0,
    recoveries: int = 10,
    reloads: int = 10,
) -> dict[str, object]:
    layout = load_layout("default")
    with rig() as r:
        figures: dict[str, object] = poison_recovery(r, layout, recoveries)
        figures |= foreign(r, layout)
        figures |= flood(r, flood_pps, flood_s)
        figures |= fuzz(r, fuzz_n)
    figures |= reload_gaps(reloads)
    figures |= child_restart()
    figures["method"] = __doc__.split("\n\n", 1)[1].strip() if __doc__ else ""
    return figures
