"""Faults on the TCU side, through real processes: the device killed and restarted, the
cable pulled and replugged, garbage on the line, frame loss and bit errors.

The daemon runs the paper scenario in real time against a fake TCU process; each test
injects one fault and reads what the device applied (its --log), what the daemon says
(its control socket, as ``status --json``) and what the recording holds.
"""

from __future__ import annotations

import json
import os
import signal
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from faultlib import (
    WATCHDOG_MS,
    Event,
    FakeTcu,
    armed_after,
    cli,
    first_after,
    kinds,
    query,
    read_jsonl,
    rearmed_after_every_trip,
    rig,
    wait_until,
)

# The link must be back and the device re-armed this soon after the device returns, on the
# device's clock. Quiet machine: 60-340 ms (docs/faults.md); 2 s was seen with both cores
# overloaded. A link that stopped retrying, or backed off for long, misses it.
RECONNECT_BOUND_MS = 3000


def _armed_cmds(events: list[Event], from_ms: int = 0) -> list[Event]:
    return [e for e in kinds(events, "cmd") if e["armed"] and e["device_ms"] >= from_ms]


def _wait_armed(tcu: FakeTcu, from_ms: int = 0, timeout_s: float = 15.0) -> Event:
    return wait_until(
        f"{tcu.log.stem} armed after {from_ms} ms",
        lambda: armed_after(tcu.events(), from_ms),
        timeout_s,
    )


def _link_events(recording: Path) -> list[str]:
    return [k for (k,) in query(recording, "SELECT kind FROM event ORDER BY id")]


def test_tcu_killed_then_restarted_at_the_same_path(
    tmp_path: Path, record_property: Callable[[str, object], None]
) -> None:
    link = tmp_path / "tcu"
    with rig(tmp_path) as r:
        first = r.tcu("tcu-first", link=link)
        daemon = r.daemon(str(link))
        _wait_armed(first)
        time.sleep(0.5)
        first.kill()
        time.sleep(0.8)  # the path is gone meanwhile; the daemon keeps retrying it
        assert daemon.alive()
        second = r.tcu("tcu-second", link=link)
        arm = _wait_armed(second)
        # Measured on the new device's own clock, which starts before it serves the pty.
        record_property("rearmed_after_restart_ms", arm["device_ms"])
        assert arm["device_ms"] <= RECONNECT_BOUND_MS, (arm, daemon.log_tail(30))
        # A new device starts disarmed; only an explicit ARM with its token arms it.
        assert arm["token"] == 0
        before = [e for e in kinds(second.events(), "cmd") if e["device_ms"] < arm["device_ms"]]
        assert not any(e["armed"] for e in before)
        wait_until("frames shown again", lambda: len(_armed_cmds(second.events())) > 25, 5.0)
        status = daemon.status()
        assert status is not None and status["link"]["state"] == "up"
        assert status["link"]["stats"]["reconnects"] >= 1
        assert daemon.stop() == 0
    events = _link_events(daemon.recording())
    ups = [i for i, k in enumerate(events) if k == "link_up"]
    downs = [i for i, k in enumerate(events) if k == "link_down"]
    assert len(ups) >= 2 and downs and ups[0] < downs[0] < ups[-1], events


def test_cable_pulled_and_replugged(
    tmp_path: Path, record_property: Callable[[str, object], None]
) -> None:
    unplug_s, down_s = 2.0, 1.0
    link = tmp_path / "tcu"
    # The daemon comes up first, on a path that is no serial port yet (it retries every
    # 0.5 s at most), so that however slowly it starts, it is flying before the unplug.
    link.symlink_to("/dev/null")
    with rig(tmp_path) as r:
        daemon = r.daemon(str(link))
        tcu = r.tcu(
            "tcu", "--disconnect-after", str(unplug_s), "--down-for", str(down_s), link=link
        )
        first = _wait_armed(tcu)
        assert first["device_ms"] < unplug_s * 1000, "armed too late to test the unplug"
        replug_ms = int((unplug_s + down_s) * 1000)
        arm = _wait_armed(tcu, replug_ms)
        wait_until("frames shown again", lambda: len(_armed_cmds(tcu.events(), replug_ms)) > 25, 5)
        assert daemon.alive()
        assert daemon.stop() == 0
    events = tcu.events()
    trips = kinds(events, "tripped")
    # The watchdog trips on time, every time (also any trip a loaded machine causes).
    assert trips and all(t["since_last_frame_ms"] == WATCHDOG_MS for t in trips), trips
    # Nobody wrote to the device while unplugged: it played "display lost", then tripped.
    # The trip that kept it off is the first after its last arm before the unplug (a loaded
    # machine's stall can trip it just before, too soon to re-arm it).
    last_arm = [e for e in kinds(events, "armed") if e["device_ms"] < unplug_s * 1000][-1]
    trip = first_after(events, "tripped", last_arm["device_ms"])
    assert trip is not None and trip["device_ms"] < replug_ms, trips
    lost = first_after(events, "display_lost", last_arm["device_ms"])
    assert lost is not None and lost["device_ms"] < trip["device_ms"]
    off = first_after(events, "all_off", trip["device_ms"])
    assert off is not None and off["reason"] == "trip"
    record_property("trip_since_last_frame_ms", [t["since_last_frame_ms"] for t in trips])
    record_property("rearmed_after_replug_ms", arm["device_ms"] - replug_ms)
    assert arm["device_ms"] - replug_ms <= RECONNECT_BOUND_MS, arm
    assert arm["token"] == trip["trip_count"]  # re-armed explicitly, with the new token
    assert not rearmed_after_every_trip(events)
    assert "link_down" in _link_events(daemon.recording())


def test_garbage_both_ways_on_the_line(
    tmp_path: Path, record_property: Callable[[str, object], None]
) -> None:
    with rig(tmp_path) as r:
        tcu = r.tcu("tcu", tcp=True)
        proxy = r.proxy(tcu.port, p_chunk=0.3)
        daemon = r.daemon(proxy.url)
        arm = _wait_armed(tcu)
        time.sleep(4.0)
        shown_json = cli("status", "--json")  # what a user sees
        assert daemon.alive() and shown_json.returncode == 0, shown_json.stderr
        decoder = json.loads(shown_json.stdout)["link"]["stats"]["decoder"]
        assert daemon.stop() == 0
    assert proxy.stats.garbage_bytes["up"] > 0 and proxy.stats.garbage_bytes["down"] > 0
    # The host's decoder met the garbage and counted it instead of failing.
    assert decoder["crc_errors"] + decoder["bad_length"] + decoder["oversize"] > 0, decoder
    assert decoder["frames"] > 100, decoder
    events = tcu.events()
    # The display converges: frames keep being applied at more than half the 50 Hz rate.
    shown = _armed_cmds(events, arm["device_ms"])
    span_s = (shown[-1]["device_ms"] - shown[0]["device_ms"]) / 1000.0
    record_property("garbage_applied_hz", round(len(shown) / span_s, 1))
    record_property("garbage_decoder", decoder)
    assert len(shown) > 25 * span_s, (len(shown), span_s)
    # (A trip after the last applied command is the daemon gone: its all-off and disarm can
    # be garbled too.)
    assert not rearmed_after_every_trip(events), events[-8:]
    # The device counted the garbage too (its rx_errors, as its telemetry reported them).
    ((rx_errors,),) = query(daemon.recording(), "SELECT MAX(rx_errors) FROM telemetry")
    record_property("garbage_device_rx_errors", rx_errors)
    assert rx_errors > 0


def test_frame_loss_and_bit_errors(
    tmp_path: Path, record_property: Callable[[str, object], None]
) -> None:
    with rig(tmp_path) as r:
        tcu = r.tcu("tcu", "--drop", "0.1", "--corrupt", "0.1", "--seed", "3")
        daemon = r.daemon(tcu.url)
        arm = _wait_armed(tcu)
        time.sleep(4.0)
        status = daemon.status()
        assert daemon.alive() and status is not None
        assert daemon.stop() == 0
    stats = status["link"]["stats"]
    assert stats["decoder"]["crc_errors"] > 0, stats  # the flipped bits were caught
    assert status["link"]["state"] == "up"
    events = tcu.events()
    shown = _armed_cmds(events, arm["device_ms"])
    span_s = (shown[-1]["device_ms"] - shown[0]["device_ms"]) / 1000.0
    # 10 % of frames lost on the way in: most of the 50 Hz still arrive.
    record_property("lossy_applied_hz", round(len(shown) / span_s, 1))
    record_property("lossy_trips", len(kinds(events, "tripped")))
    record_property("lossy_crc_errors", stats["decoder"]["crc_errors"])
    assert len(shown) > 35 * span_s, (len(shown), span_s)
    # Twelve frames in a row would have to be lost to trip the watchdog; if it ever does,
    # the host must have re-armed it.
    assert not rearmed_after_every_trip(events)


def test_the_fake_tcu_child_killed_is_restarted_by_the_daemon(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, record_property: Callable[[str, object], None]
) -> None:
    """``--tcu fake``: the daemon's own child, killed with SIGKILL, is started again and the
    link follows it to its new pty; the devices' shared log is the witness."""
    log = tmp_path / "fake-tcu.jsonl"
    monkeypatch.setenv("TACTILE_HIL_FAKE_TCU_LOG", str(log))
    with rig(tmp_path) as r:
        daemon = r.daemon("fake")
        wait_until("armed", lambda: kinds(read_jsonl(log), "armed"), 20.0)
        status = daemon.status()
        assert status is not None
        pid, acked = status["tcu_child"]["pid"], status["link"]["stats"]["frames_acked"]
        killed_s = time.monotonic()
        os.kill(pid, signal.SIGKILL)

        def acked_again() -> dict[str, Any] | None:
            s = daemon.status()
            if s is None or s["tcu_child"]["restarts"] < 1:
                return None
            up = s["link"]["state"] == "up" and s["link"]["stats"]["frames_acked"] > acked
            return s if up else None

        after = wait_until("a frame acknowledged by the new child", acked_again, 20.0)
        restart_s = time.monotonic() - killed_s
        child = after["tcu_child"]
        assert child["pid"] != pid and child["last_exit_status"] == -signal.SIGKILL
        assert after["link"]["stats"]["reconnects"] >= 1
        r.adopt(child["pid"])
        assert daemon.stop() == 0
    record_property("child_restart_s", round(restart_s, 3))
    record_property("child_ready_s", child["restart_s"])
    # The device log: the second device heard a HELLO first, was armed with token 0 (it
    # is a fresh device) and then shown frames.
    events = read_jsonl(log)
    hellos = [i for i, e in enumerate(events) if e["event"] == "hello"]
    second = events[hellos[-1] :]
    assert len(hellos) >= 2 and second[0]["device_ms"] < 5000
    arm = next(e for e in second if e["event"] == "armed")
    assert arm["token"] == 0
    assert any(e["event"] == "cmd" and e["armed"] for e in second)
    # Generous for a loaded 2-core machine; the figure is reported, the target is 1.0 s.
    assert restart_s < 10.0, restart_s
