"""``--aircraft auto`` end to end: the daemon (its own process) against the fake X-Plane
(its own process, real loopback UDP) naming a Cessna 172, then an aircraft no file
matches; asserted from ``status`` (the control socket) and the recording's events."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from faultlib import Daemon, cli, query, rig, wait_until

C172 = "C172|Aircraft/Laminar Research/Cessna 172 SP/Cessna_172SP.acf|158,48,40,85,3.8,-1.52"
# acf_Vs, acf_Gpos and acf_Gneg left empty: the fallback alerts for each.
B738 = "B738|Aircraft/Laminar Research/Boeing 737-800/b738.acf|340,,,250"
SWITCH_TIMEOUT_S = 30.0  # a bound to fail on (the switch itself takes ~1-2 s)


def _aircraft(daemon: Daemon, how: str) -> dict[str, Any] | None:
    status = daemon.status()
    flown = None if status is None else status["aircraft"]
    return flown if flown is not None and flown["how"] == how else None


def _events(path: Path, kind: str) -> list[dict[str, Any]]:
    rows = query(path, f"SELECT detail_json FROM event WHERE kind = '{kind}' ORDER BY id")
    return [json.loads(row[0]) for row in rows]


def test_auto_picks_the_matching_file_then_switches_to_the_fallback(tmp_path: Path) -> None:
    with rig(tmp_path) as r:
        xplane = r.xplane("--identity", C172, "--identity", B738, "--change-after", "6")
        daemon = r.daemon("fake", "--source", "xplane", "--xplane-port", str(xplane.port))
        first = wait_until("the C172 matched", lambda: _aircraft(daemon, "matched"), 30.0)
        assert (first["name"], first["icao"], first["acf_file"]) == (
            "c172p", "C172", "Cessna_172SP.acf",
        )  # fmt: skip
        assert first["warnings"] == [] and first["alerts"] == []
        fallback = wait_until("the fallback", lambda: _aircraft(daemon, "fallback"), 30.0)
        status = daemon.status()
        assert status is not None and status["settings"]["aircraft"] == "auto"
        assert status["sim"]["stats"]["rejected_values"] == 0
        shown = cli("status").stdout  # what a user reads
        assert "aircraft: generic (X-Plane) (fallback: B738, b738.acf)" in shown
        assert "warning: no aircraft file matches" in shown and "ALERT: X-Plane reports no" in shown
        assert daemon.stop() == 0
        recording = daemon.recording()
    assert fallback["name"] == "generic (X-Plane)" and fallback["icao"] == "B738"
    assert fallback["limits"]["vne_kt"] == 340.0  # X-Plane's acf_Vne
    assert fallback["xplane_limits"]["vfe_kt"] == 250.0  # shown, not a limit of the envelope
    assert fallback["xplane_limits"]["vs_kt"] is None  # not reported
    assert fallback["limits"]["vs_kt"] == 60.0  # generic.yaml's: X-Plane gave no acf_Vs
    assert "no aircraft file matches ICAO B738, b738.acf" in fallback["warnings"][0]
    assert len(fallback["alerts"]) == 3 and "acf_Vs" in fallback["alerts"][0]
    changes = _events(recording, "aircraft_changed")
    assert [(c["name"], c["how"], c["was"]) for c in changes] == [
        ("c172p", "matched", "generic"),
        ("generic (X-Plane)", "fallback", "c172p"),
    ]
    assert _events(recording, "aircraft_alert") == [{"alerts": fallback["alerts"]}]
    log = daemon.stderr.read_text()
    assert "aircraft_warning" in log and "aircraft_alert" in log


def test_a_named_aircraft_wins_over_auto(tmp_path: Path) -> None:
    with rig(tmp_path) as r:
        log = tmp_path / "xplane.jsonl"
        xplane = r.xplane("--identity", C172, "--log", str(log))
        daemon = r.daemon(
            "fake", "--source", "xplane", "--xplane-port", str(xplane.port), "--aircraft", "f16"
        )
        wait_until("states", lambda: (daemon.status() or {}).get("sim", {}).get("states"), 30.0)
        status = daemon.status()
        assert daemon.stop() == 0
    assert status is not None
    assert status["aircraft"]["name"] == "f16" and status["aircraft"]["how"] == "configured"
    asked = [json.loads(line)["dataref"] for line in log.read_text().splitlines()]
    assert asked and not any("acf_ICAO" in d for d in asked)  # X-Plane is not even asked
