"""Hostile input through real processes: the daemon (``run --source xplane``), the fake TCU
on a pty, and a scripted X-Plane on loopback UDP with a send port of its own
(tactile_hil.bench.hostile, the rig of ``bench --only hostile``). The device's own log and
the daemon's recording are the witnesses; bounds that depend on the machine's load are
held against the same measure in a quiet stretch of the same run."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from faultlib import query

from tactile_hil.bench.fuzzgen import counted_by_daemon
from tactile_hil.bench.hostile import Rig, flood, foreign, fuzz, poison_recovery, rig
from tactile_hil.logic.layout import load_layout

LAYOUT = load_layout("default")


def _recording(tmp: Path) -> Path:
    (path,) = (tmp / "runs").glob("*.sqlite")
    return path


def _cues(recording: Path) -> list[str]:
    return [cue for (cue,) in query(recording, "SELECT cue FROM tactor ORDER BY tick_id")]


def test_a_poisoned_reply_blanks_one_tick_and_the_next_good_one_shows_the_path(
    record_property: Callable[[str, object], None],
) -> None:
    with rig() as r:
        figures = poison_recovery(r, LAYOUT, recoveries=4)
        status = r.status()
        assert status is not None and status["sim"]["fresh"] and not status["sim"]["stale_fields"]
        assert status["logic"]["flc"]["nonfinite_inputs"] == 0  # the FLC never saw it
        assert status["sim"]["stats"]["rejected_values"] == 2 * figures["poison_sent"]
        ticks = query(
            _recording(r.tmp),
            "SELECT cue, state_bad, flight_stale_fields FROM tick "
            "JOIN tactor ON tactor.tick_id = tick.id ORDER BY tick.id",
        )
    # On the device: every poison that reached a tick blanked the display, and it came back.
    assert figures["poison_blanked"] >= 1, figures
    record_property("poison_recovery_ms", figures["poison_recovery_ms"])
    # In the daemon's record: each tick that took a poisoned state showed "no data", and
    # the very next one (the first good sample after it) the flight path again, unless the
    # loaded machine had stalled the whole stream meanwhile (every field old, pitch too).
    poisoned = [i for i, (_, bad, _) in enumerate(ticks) if "v_north_mps" in (bad or "")]
    assert 1 <= len(poisoned) <= figures["poison_sent"], poisoned
    assert all(ticks[i][0] == "no_data" for i in poisoned)
    after = [ticks[i + 1] for i in poisoned if i + 1 < len(ticks)]
    assert all(cue == "display" or "pitch_deg" in (stale or "") for cue, _, stale in after)
    assert any(cue == "display" for cue, _, _ in after), after


def test_foreign_datagrams_never_reach_the_display() -> None:
    with rig() as r:
        figures = foreign(r, LAYOUT, count=300)
        status = r.status()
    assert figures["foreign_accepted"] == 0 and figures["foreign_alerts"] == 0, figures
    assert status is not None and status["logic"]["alerts"]["alert_side"] == 0


def test_a_flood_is_capped_counted_and_the_display_keeps_its_pace(
    record_property: Callable[[str, object], None],
) -> None:
    with rig() as r:
        figures = flood(r, pps=5000.0, duration_s=3.0)
        assert r.peer is not None
        r.peer.paused = True  # nothing more: the count can be final
        status = r.wait("the count final", lambda: _settled(r), timeout_s=20.0)
        rows = len(_cues(_recording(r.tmp)))
    record_property("flood", figures)
    assert figures["flood_ticks_per_s"] <= 100.0 * 1.05, figures  # the cap: tick_cap_hz 100
    assert figures["flood_coalesced"] + figures["flood_kernel_dropped"] > 0, figures
    lapses, floor = (
        figures["flood_display_lost"] + figures["flood_trips"],
        (figures["flood_floor_display_lost"] + figures["flood_floor_trips"]),
    )
    # Lapses a loaded machine causes anyway: at most twice the quiet stretch's, plus one
    # a second (a flood that held the loop would lose the display every 100 ms).
    assert lapses <= 2 * floor + 3, figures
    # Rows follow ticks, not packets (the recorder flushes every 0.5 s); and every
    # datagram sent was counted somewhere (_settled waited for exactly that).
    ticks = status["logic"]["ticks"]
    assert ticks - 200 <= rows <= ticks < figures["flood_sent"]


def _settled(r: Rig) -> dict[str, Any] | None:
    """``status`` once the daemon has counted every datagram sent to it."""
    status = r.status()
    assert r.peer is not None
    if status is None or counted_by_daemon(status["sim"]["stats"]) != r.peer.sent:
        return None
    return status


def test_fuzzed_datagrams_are_all_counted_and_nothing_crashes() -> None:
    with rig() as r:
        figures = fuzz(r, 5000)
        assert r.daemon.poll() is None
        status = r.status()
    assert figures["fuzz_crashes"] == 0 and figures["fuzz_uncounted"] == 0, figures
    assert status is not None and status["sim"]["stats"]["foreign"] >= 500
