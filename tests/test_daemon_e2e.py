"""The whole daemon end to end: real JSBSim, the real fake-TCU process on a pty.

The assertions read what the fake TCU *received* (its --log), not the daemon's own view.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest
from test_tcu_link_contract import closed_cleanly

ABDOMEN = range(0, 4)  # tactors 1-4 (0-based)
BACK = range(4, 8)
LEFT = range(8, 12)
RIGHT = range(12, 16)


def _env(tmp_path: Path) -> dict[str, str]:
    env = dict(os.environ)
    env["TACTILE_HIL_FAKE_TCU_LOG"] = str(tmp_path / "tcu.jsonl")
    env["TACTILE_HIL_RECORD_DIR"] = str(tmp_path / "runs")
    return env


def _events(tmp_path: Path) -> list[dict[str, Any]]:
    lines = (tmp_path / "tcu.jsonl").read_text().splitlines()
    return [json.loads(x) for x in lines if x.strip()]


def _display_on(cmd: dict[str, Any], tactors: range) -> bool:
    """A display pulse (50 ms), not an alert, on one of ``tactors``."""
    return any(cmd["freq_hz"][i] > 0 and cmd["on_ms"][i] == 50 for i in tactors)


def _commands(events: list[dict[str, Any]]) -> list[dict[str, Any]]:
    return [e for e in events if e["event"] == "cmd"]


@pytest.fixture(scope="module")
def paper_run(
    tmp_path_factory: pytest.TempPathFactory,
) -> tuple[subprocess.CompletedProcess[str], Path]:
    tmp = tmp_path_factory.mktemp("paper")
    proc = subprocess.run(
        [sys.executable, "-m", "tactile_hil.cli", "run", "--speed", "20", "--live", "off"],
        env=_env(tmp),
        capture_output=True,
        text=True,
        # About 10 s on a quiet machine; a run that cannot keep 20x flies as fast as it can,
        # and a 2-core machine shared with many jobs has taken over 120 s.
        timeout=600,
    )
    return proc, tmp


def test_paper_run_exits_0_with_a_summary(paper_run: tuple[Any, Path]) -> None:
    proc, _ = paper_run
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "run ended (scenario finished)" in proc.stdout
    assert "TCU frames sent" in proc.stdout


def test_fake_tcu_received_valid_frames_and_was_armed(paper_run: tuple[Any, Path]) -> None:
    _, tmp = paper_run
    events = _events(tmp)
    cmds = _commands(events)
    assert len(cmds) > 100
    assert any(e["event"] == "armed" for e in events)
    assert any(c["armed"] for c in cmds)


def test_climb_shows_on_the_abdomen_then_the_left_turn_on_the_left(
    paper_run: tuple[Any, Path],
) -> None:
    _, tmp = paper_run
    cmds = [c for c in _commands(_events(tmp)) if c["armed"]]
    climb = [i for i, c in enumerate(cmds) if _display_on(c, ABDOMEN[1:])]
    left = [i for i, c in enumerate(cmds) if _display_on(c, LEFT[1:])]
    assert climb, "the climb from t=33 s never lit the abdomen column"
    assert left, "the left turn never lit the left column"
    # The paper's order: climb first (33-47 s), the left turn later (~60-70 s).
    assert min(climb) < min(left)
    # While the left column shows the turn, the right column shows no turn.
    assert not any(_display_on(cmds[i], RIGHT[1:]) for i in left)


def test_motors_all_off_at_the_end(paper_run: tuple[Any, Path]) -> None:
    _, tmp = paper_run
    events = _events(tmp)
    assert closed_cleanly(events), [e["event"] for e in events[-6:]]


def test_ctrl_c_midway_exits_0_and_the_tcu_saw_all_off(tmp_path: Path) -> None:
    proc = subprocess.Popen(
        [sys.executable, "-m", "tactile_hil.cli", "run", "--speed", "2", "--live", "off"],
        env=_env(tmp_path),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    log = tmp_path / "tcu.jsonl"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:  # wait until the device is armed and running
        if log.exists() and '"armed"' in log.read_text():
            break
        time.sleep(0.1)
    time.sleep(1.0)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=30)
    assert proc.returncode == 0, err[-2000:]
    assert "run ended (SIGINT)" in out
    events = _events(tmp_path)
    # All off, and disarmed if it was still armed (a loaded machine's stall may have tripped
    # it just before); the daemon's log says if the device never confirmed it.
    assert closed_cleanly(events), ([e["event"] for e in events[-6:]], err[-1500:])
