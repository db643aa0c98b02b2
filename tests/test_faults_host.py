"""Faults of the host itself, through real processes: the daemon frozen (SIGSTOP) and
resumed, and the daemon killed with SIGKILL (what the recording and the pidfile keep).

Times on the device side come from the fake TCU's log (its own clock, device_ms).
"""

from __future__ import annotations

import itertools
import os
import signal
import time
from collections.abc import Callable
from pathlib import Path

import pytest
from faultlib import (
    WATCHDOG_MS,
    Event,
    armed_after,
    cli,
    first_after,
    kinds,
    query,
    rearmed_after_every_trip,
    rig,
    wait_until,
)
from test_tcu_link_contract import closed_cleanly

from tactile_hil.service.control import IDLE_TIMEOUT_S, control_request_sync
from tactile_hil.service.runtime import RuntimePaths, read_pid

# docs/protocol.md §5: "display lost" starts after 100 ms of silence (the fake's default).
LOST_WARN_MS = 100
# The recorder flushes every 0.5 s; a kill -9 may lose what came after the last flush
# (docs/recording.md: at most the last second, which leaves a flush time on a loaded machine).
MAX_LOSS_S = 1.0
# A stop turns the motors off, closes the recording and exits well within this.
STOP_BOUND_S = 5.0


def _check_trip(events: list[Event], silent_from_ms: int) -> Event:
    """The watchdog trip after ``silent_from_ms``: on time, after "display lost", and the
    outputs went off."""
    trip = first_after(events, "tripped", silent_from_ms)
    assert trip is not None, "the device never tripped"
    assert trip["since_last_frame_ms"] == WATCHDOG_MS, trip
    last_cmd = [e for e in kinds(events, "cmd") if e["device_ms"] <= trip["device_ms"]][-1]
    # Not before the silence: the last command is at least the watchdog's time before it.
    assert trip["device_ms"] - last_cmd["device_ms"] >= WATCHDOG_MS, (last_cmd, trip)
    lost = [e for e in kinds(events, "display_lost") if e["device_ms"] <= trip["device_ms"]]
    assert lost and lost[-1]["since_last_frame_ms"] == LOST_WARN_MS, lost
    assert lost[-1]["device_ms"] > last_cmd["device_ms"]  # the warning came first
    off = [e for e in kinds(events, "all_off") if e["device_ms"] >= trip["device_ms"]]
    assert off and off[0]["reason"] == "trip" and off[0]["device_ms"] == trip["device_ms"]
    return trip


def test_host_frozen_half_a_second(
    tmp_path: Path, record_property: Callable[[str, object], None]
) -> None:
    with rig(tmp_path) as r:
        tcu = r.tcu("tcu")
        daemon = r.daemon(tcu.url)
        wait_until("armed", lambda: armed_after(tcu.events(), 0), 15.0)
        time.sleep(1.0)
        os.kill(daemon.proc.pid, signal.SIGSTOP)
        stopped_ms = tcu.device_ms_at(time.monotonic())
        time.sleep(0.5)
        os.kill(daemon.proc.pid, signal.SIGCONT)
        resumed_ms = tcu.device_ms_at(time.monotonic())
        trip = wait_until("the trip", lambda: first_after(tcu.events(), "tripped", stopped_ms), 5)
        arm = wait_until("re-armed", lambda: armed_after(tcu.events(), trip["device_ms"]), 5)
        wait_until(
            "frames shown again",
            lambda: sum(e["armed"] for e in kinds(tcu.events(), "cmd")[-20:]) == 20,
            5.0,
        )
        assert daemon.alive()
        assert daemon.stop() == 0
    events = tcu.events()
    trip = _check_trip(events, stopped_ms)
    assert arm["token"] == trip["trip_count"]
    assert not rearmed_after_every_trip(events)
    record_property("frozen_trip_since_last_frame_ms", trip["since_last_frame_ms"])
    record_property("frozen_rearm_after_resume_ms", arm["device_ms"] - resumed_ms)


def test_daemon_killed_keeps_its_recording_and_the_next_start_cleans_up(
    tmp_path: Path, record_property: Callable[[str, object], None]
) -> None:
    link, runs = tmp_path / "tcu", tmp_path / "runs"
    paths = RuntimePaths.resolve()
    with rig(tmp_path) as r:
        tcu = r.tcu("tcu", link=link)
        started = cli("start", "--tcu", str(link), "--record-dir", str(runs))
        assert started.returncode == 0, started.stderr
        pid = read_pid(paths.pidfile)
        assert pid is not None
        r.adopt(pid)
        wait_until("armed", lambda: armed_after(tcu.events(), 0), 15.0)
        time.sleep(1.0)
        counted = control_request_sync(paths.control_socket, "status")["logic"]["ticks"]
        answered_wall_s = time.time()
        time.sleep(MAX_LOSS_S)  # every tick counted by now is older than the loss bound
        os.kill(pid, signal.SIGKILL)
        killed_wall_s = time.time()
        killed_ms = tcu.device_ms_at(time.monotonic())
        (recording,) = runs.glob("*.sqlite")
        # The file a killed writer left opens, is intact, and holds all but the last second.
        assert query(recording, "PRAGMA integrity_check") == [("ok",)]
        ((ticks, last_wall_s),) = query(recording, "SELECT COUNT(*), MAX(wall_s) FROM tick")
        lost_s = killed_wall_s - last_wall_s
        assert 0.0 <= lost_s <= MAX_LOSS_S, lost_s
        # Nothing missing before that: a row for every tick the daemon had counted when it
        # answered (its own count, not one from the wall clock: a starved daemon ticks less
        # often, and a starved sim repeats a state, then jumps), in the order of sim time.
        sql = f"SELECT COUNT(*) FROM tick WHERE wall_s <= {answered_wall_s}"
        ((rows,),) = query(recording, sql)
        assert ticks >= rows >= counted > 0, (ticks, rows, counted)
        sim_s = [t for (t,) in query(recording, "SELECT t_s FROM tick ORDER BY id")]
        assert all(b >= a for a, b in itertools.pairwise(sim_s)), "ticks out of sim-time order"
        assert query(recording, "SELECT COUNT(*) FROM telemetry")[0][0] > 0
        # The device noticed the silence and turned itself off in time.
        wait_until("the trip", lambda: first_after(tcu.events(), "tripped", killed_ms), 5.0)
        trip = _check_trip(tcu.events(), killed_ms)

        assert paths.pidfile.exists()  # stale: nobody removed it
        assert cli("status").returncode == 3
        again = cli("start", "--tcu", str(link), "--record-dir", str(runs))
        assert again.returncode == 0, again.stderr
        new_pid = read_pid(paths.pidfile)
        assert new_pid is not None and new_pid != pid
        r.adopt(new_pid)
        # The new daemon re-arms the tripped device with the token it reports.
        arm = wait_until("re-armed", lambda: armed_after(tcu.events(), trip["device_ms"]), 10)
        assert arm["token"] == trip["trip_count"]
        assert cli("stop").returncode == 0
    record_property("killed_recording_loss_s", round(lost_s, 3))
    record_property("killed_trip_since_last_frame_ms", trip["since_last_frame_ms"])


@pytest.mark.parametrize("how", ["control", "sigterm"])
def test_stop_at_a_high_speed_up_ends_the_daemon(tmp_path: Path, how: str) -> None:
    # At --speed 60 a new state arrives every 0.3 ms, so a stop nearly always lands on
    # one: Python 3.11's wait_for used to swallow that cancel and the daemon never exited.
    with rig(tmp_path) as r:
        tcu = r.tcu("tcu")
        daemon = r.daemon(tcu.url, "--speed", "60")
        wait_until("armed", lambda: armed_after(tcu.events(), 0), 15.0)
        time.sleep(0.5)
        if how == "control":
            control_request_sync(RuntimePaths.resolve().control_socket, "stop")
        else:
            daemon.proc.send_signal(signal.SIGTERM)
        assert daemon.proc.wait(STOP_BOUND_S) == 0
        # The daemon exits once the device reported its all-off and disarm applied (one a
        # loaded machine's stall had tripped was off already and needs no disarm).
        events = tcu.events()
        assert closed_cleanly(events), (kinds(events, "cmd")[-1:], daemon.log_tail(10))


def test_a_hostile_local_client_cannot_wedge_the_control_socket(tmp_path: Path) -> None:
    """400 connections held open, deep JSON, garbage: every bad line gets a JSON error
    reply, the daemon keeps answering ``status`` and keeps the display running."""
    import json
    import socket

    with rig(tmp_path) as r:
        tcu = r.tcu("tcu")
        daemon = r.daemon(tcu.url)
        arm = wait_until("armed", lambda: armed_after(tcu.events(), 0), 15.0)
        path = RuntimePaths.resolve().control_socket
        held = []
        try:
            for _ in range(400):
                s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
                s.connect(str(path))  # blocking: waits while the listen backlog is full
                s.settimeout(10.0)
                held.append(s)
            # The CLI still gets through: each new connection closed the one that had waited
            # longest, so the held ones cannot lock it out (the daemon accepts the backlog
            # of connections first).
            status = wait_until("status through 400 held connections", daemon.status, 15.0)
            assert status["link"]["state"] == "up"
            replies = []
            for raw in (b"[" * 3000 + b"]" * 3000 + b"\n", b"\xff\x00\x01\n", b"{\n"):
                with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as s:
                    s.connect(str(path))
                    s.settimeout(10.0)
                    s.sendall(raw)
                    replies.append(json.loads(s.makefile("rb").readline()))
            # One the daemon did not evict gets its idle_timeout reply IDLE_TIMEOUT_S after
            # the daemon accepted it: later than that on a loaded machine.
            for s in held:
                s.settimeout(IDLE_TIMEOUT_S + 20.0)
            told = sum(1 for s in held if b'"evicted"' in s.recv(4096))
        finally:
            for s in held:
                s.close()
        assert [r["error"]["type"] for r in replies] == ["bad_request"] * 3, replies
        assert told >= 400 - 16  # told why, not left hanging
        assert daemon.alive() and daemon.stop() == 0
    assert "Traceback" not in daemon.log_tail(200)
    # The display kept running: armed commands all along; a trip that a loaded machine
    # may cause (the loop late by 250 ms) was re-armed.
    events = tcu.events()
    shown = [e for e in kinds(events, "cmd") if e["armed"] and e["device_ms"] > arm["device_ms"]]
    assert len(shown) > 50, len(shown)
    assert not rearmed_after_every_trip(events)


def test_a_trip_counts_unless_it_came_after_the_daemon_was_gone() -> None:
    def ev(kind: str, ms: int, **fields: object) -> Event:
        return {"event": kind, "device_ms": ms, **fields}

    def cmd(ms: int, hz: float, armed: bool) -> Event:
        return ev("cmd", ms, armed=armed, freq_hz=[hz] * 16)

    shown, trip = cmd(100, 150.0, True), ev("tripped", 400, trip_count=1)
    # The daemon gone, or stopping: the trip, then nothing shown (its all-off at most).
    assert not rearmed_after_every_trip([shown, trip])
    assert not rearmed_after_every_trip([shown, trip, cmd(420, 0.0, False)])
    # A daemon still flying, sending frames to the tripped device without re-arming it.
    never = rearmed_after_every_trip([shown, trip, cmd(420, 150.0, False)])
    assert never == ["trip at 400 ms never re-armed"]
    rearmed = [shown, trip, ev("armed", 430, token=1), cmd(440, 150.0, True)]
    assert not rearmed_after_every_trip(rearmed)
