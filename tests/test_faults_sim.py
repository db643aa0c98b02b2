"""The sim stream stopping and resuming: X-Plane (the fake, on loopback UDP) goes silent
for a while; the pilot must feel the "no data" cue within 0.5 s, and the display must
come back by itself when the stream does.

The daemon comes up first and asks a silent port for data (it re-subscribes every 0.5 s
while nothing arrives), then the fake X-Plane starts there: its stall, timed from its own
start, then always falls after the display is up, however slowly the daemon started.

Clocks: the fake X-Plane stalls at a fixed time after its "ready" line, and the fake
TCU's log is on its own clock; both are mapped onto time.monotonic() within a few ms
(faultlib.FakeTcu.device_ms_at).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

from faultlib import (
    Event,
    armed_after,
    free_udp_port,
    kinds,
    query,
    rearmed_after_every_trip,
    rig,
    wait_until,
)

from tactile_hil.logic.layout import Layout, load_layout

NO_DATA_BOUND_MS = 500


def _is_no_data(cmd: Event, layout: Layout) -> bool:
    """The fake TCU applied the "no data" pattern (config/layout/default.yaml no_data)."""
    on = {i for i, f in enumerate(cmd["freq_hz"]) if f > 0}
    return on == set(layout.no_data_tactors) and all(
        cmd["freq_hz"][i] == layout.no_data_hz
        and (cmd["on_ms"][i], cmd["off_ms"][i]) == layout.no_data
        for i in on
    )


def _first(cmds: list[Event], from_ms: int, match: Callable[[Event], bool], what: str) -> Event:
    """The first command from ``from_ms`` on (device clock) that matches; says what is missing."""
    found = next((c for c in cmds if c["device_ms"] >= from_ms and match(c)), None)
    last = cmds[-1]["device_ms"] if cmds else None
    assert found is not None, f"no {what} from {from_ms} ms on (last command at {last} ms)"
    return found


def test_sim_stream_stalls_then_resumes(
    tmp_path: Path, record_property: Callable[[str, object], None]
) -> None:
    stall_after_s, stall_for_s = 4.0, 1.5
    layout = load_layout("default")
    with rig(tmp_path) as r:
        tcu = r.tcu("tcu")
        port = free_udp_port()
        xplane_args = ["--xplane-host", "127.0.0.1", "--xplane-port", str(port)]
        daemon = r.daemon(tcu.url, "--source", "xplane", *xplane_args)
        wait_until("armed", lambda: armed_after(tcu.events(), 0), 15.0)
        stall = ["--stall-after", str(stall_after_s), "--stall-for", str(stall_for_s)]
        xplane = r.xplane(*stall, port=port)
        stall_s = xplane.started_s + stall_after_s
        resume_s = stall_s + stall_for_s
        time.sleep(resume_s + 1.5 - time.monotonic())
        assert daemon.alive()
        assert daemon.stop() == 0
        wall_minus_mono_s = time.time() - time.monotonic()
    stall_ms, resume_ms = tcu.device_ms_at(stall_s), tcu.device_ms_at(resume_s)
    cmds = [c for c in kinds(tcu.events(), "cmd") if c["armed"]]
    # Data shown before the stall: for most of the second before it, not necessarily all of
    # it (a loaded machine can starve the fake X-Plane past sim_stale_s: a real no-data blip).
    before = [c for c in cmds if stall_ms - 1000 <= c["device_ms"] < stall_ms]
    blips = sum(_is_no_data(c, layout) for c in before)
    assert before and blips <= 0.2 * len(before), f"no data before the stall: {blips}/{len(before)}"
    first_cue = _first(
        cmds, stall_ms, lambda c: _is_no_data(c, layout), "no-data cue after the stall"
    )
    cue_ms = first_cue["device_ms"] - stall_ms
    assert cue_ms <= NO_DATA_BOUND_MS, cue_ms
    # The cue holds for the whole silence (the device stays armed: no watchdog trip) ...
    during = [c for c in cmds if first_cue["device_ms"] <= c["device_ms"] < resume_ms]
    assert len(during) > 30 * stall_for_s * 0.5 and all(_is_no_data(c, layout) for c in during)
    # (A daemon that withheld frames would trip it and leave too few; a loaded machine can
    # stall the daemon past the watchdog too: such a trip is re-armed.)
    assert not rearmed_after_every_trip(tcu.events())
    # ... and the display comes back by itself once the stream does.
    back = _first(cmds, resume_ms, lambda c: not _is_no_data(c, layout), "display after the resume")
    back_ms = back["device_ms"] - resume_ms
    assert back_ms <= NO_DATA_BOUND_MS, back_ms
    assert not any(_is_no_data(c, layout) for c in cmds[-20:])
    # The daemon's own record agrees: its first no_data tick after the stall, on its clock.
    ((nd_wall_s,),) = query(
        daemon.recording(),
        "SELECT MIN(wall_s) FROM tick JOIN tactor ON tactor.tick_id = tick.id "
        f"WHERE cue = 'no_data' AND wall_s >= {stall_s + wall_minus_mono_s}",
    )
    daemon_ms = round((nd_wall_s - wall_minus_mono_s - stall_s) * 1000)
    assert daemon_ms <= NO_DATA_BOUND_MS, daemon_ms
    record_property("no_data_cue_at_device_ms", cue_ms)
    record_property("no_data_tick_in_daemon_ms", daemon_ms)
    record_property("display_back_ms", back_ms)
