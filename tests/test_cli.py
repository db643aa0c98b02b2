"""The command line as a user meets it: config errors, explain, bench, help."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from tactile_hil.cli import EXIT_CONFIG, main
from tactile_hil.config.loader import CONFIG_ROOT


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "tactile_hil.cli", *args],
        capture_output=True,
        text=True,
        timeout=120,
    )


def _bad_aircraft(tmp_path: Path, old: str, new: str) -> Path:
    text = (CONFIG_ROOT / "aircraft" / "c172p.yaml").read_text()
    assert old in text
    bad = tmp_path / "c172p-bad.yaml"
    bad.write_text(text.replace(old, new, 1))
    return bad


@pytest.mark.parametrize(
    ("old", "new", "key", "reason"),
    [
        ("vne_kt: 158", "vne_tk: 158", "vne_tk", "unknown key"),
        ("vne_kt: 158", "vne_kt: fast", "vne_kt", "number"),
        ("  ias_kt: 100", "  ias_kt: -100", "initial.ias_kt", "greater than"),
    ],
)
def test_a_mistake_in_an_aircraft_file_exits_2_naming_file_key_reason(
    tmp_path: Path, old: str, new: str, key: str, reason: str
) -> None:
    bad = _bad_aircraft(tmp_path, old, new)
    proc = _cli("run", "--aircraft", str(bad), "--live", "off")
    assert proc.returncode == EXIT_CONFIG
    lines = [x for x in proc.stderr.splitlines() if x.strip()]
    assert len(lines) == 1, proc.stderr
    assert str(bad) in lines[0] and key in lines[0] and reason in lines[0]


def test_broken_yaml_names_the_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = _bad_aircraft(tmp_path, "vne_kt: 158", "vne_kt: [158")
    assert main(["explain", "--aircraft", str(bad)]) == EXIT_CONFIG
    err = capsys.readouterr().err
    assert str(bad) in err and "not valid YAML" in err


def test_unknown_aircraft_name(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["explain", "--aircraft", "no-such-plane"]) == EXIT_CONFIG
    assert "no-such-plane.yaml" in capsys.readouterr().err


def test_explain_json_shows_every_stage(capsys: pytest.CaptureFixture[str]) -> None:
    assert (
        main(["explain", "--aircraft", "c172p", "--gamma-deg", "6", "--ias-kt", "70", "--json"])
        == 0
    )
    out = json.loads(capsys.readouterr().out)
    assert {"flight_data", "limits", "flc_inputs", "flc_output", "tactors", "cue"} <= set(out)
    assert len(out["tactors"]) == 16
    names = {lim["name"] for lim in out["limits"]}
    assert {"gamma_upper", "gamma_lower", "bank", "pitch_upper", "nz_upper"} <= names
    # A 6-degree climb is shown on the abdomen column (tactors 1-4, Table 1).
    lit = [t["tactor"] for t in out["tactors"] if t["frequency_hz"] > 0 and t["on_ms"] == 50]
    assert any(t in (2, 3, 4) for t in lit)


def test_explain_steep_bank_alerts_the_side_tactors(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["explain", "--bank-deg", "65", "--turn-rate-dps", "5", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["cue"] in ("alert_side", "alert_envelope")
    side = [t for t in out["tactors"] if t["tactor"] >= 9]
    assert all(t["on_ms"] == 150 for t in side)


def test_bench_prints_the_pipeline_tick_figures() -> None:
    proc = _cli("bench", "--json", "--only", "pipeline")
    assert proc.returncode == 0, proc.stderr
    figures = json.loads(proc.stdout)
    assert figures["tick_count"] >= 10_000
    assert 0 < figures["tick_median_us"] <= figures["tick_p99_us"]
    assert "pipeline" in figures["methods"]


def test_help_lists_the_stable_command_names() -> None:
    proc = _cli("--help")
    assert proc.returncode == 0
    for name in ("run", "bench", "explain", "plot", "export", "fake-tcu", "fake-xplane"):
        assert name in proc.stdout
