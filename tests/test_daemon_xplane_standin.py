"""The daemon against an X-Plane that shares no code with its X-Plane codec (the stand-in in
xplane_standin.py, written from Laminar's description of the UDP formats and datarefs),
through to the fake TCU process it starts: what the device applied must follow the flight
the stand-in flies, climb on the abdomen and a right turn on the right side.

The test sets the flight and waits, on deadlines that hold on a loaded machine, for the
device to show it; a failure says which cue never came.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
from xplane_standin import Flight, XPlaneStandIn

ABDOMEN, BACK, LEFT, RIGHT = range(0, 4), range(4, 8), range(8, 12), range(12, 16)
SHOW_TIMEOUT_S = 20.0  # the flight data low-pass and a loaded machine: shown within seconds
START_TIMEOUT_S = 60.0  # imports, the FLC and the link before the device is armed


def _lit(cmd: dict[str, Any], tactors: range) -> set[int]:
    """Display pulses (50 ms on) among ``tactors``, as 1-based tactor numbers."""
    return {t + 1 for t in tactors if cmd["freq_hz"][t] > 0 and cmd["on_ms"][t] == 50}


@pytest.fixture
def standin() -> Iterator[XPlaneStandIn]:
    xplane = XPlaneStandIn()
    yield xplane
    xplane.close()


class DeviceLog:
    """The fake TCU's JSON-lines log, read incrementally (so that polling it stays cheap
    and leaves the stand-in's thread its share of the interpreter)."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.cmds: list[dict[str, Any]] = []  # armed commands, in order
        self._done = 0  # bytes of complete lines read

    def poll(self) -> list[dict[str, Any]]:
        if self.path.exists():
            with open(self.path, "rb") as handle:
                handle.seek(self._done)
                chunk = handle.read()
            complete = chunk[: chunk.rfind(b"\n") + 1]
            self._done += len(complete)
            for line in complete.splitlines():
                event = json.loads(line)
                if event["event"] == "cmd" and event["armed"]:
                    self.cmds.append(event)
        return self.cmds

    def shows(self, what: str, seen: Callable[[dict[str, Any]], bool], from_n: int) -> int:
        """Wait until an armed command after the first ``from_n`` shows ``what``; its index."""
        deadline = time.monotonic() + SHOW_TIMEOUT_S
        while time.monotonic() < deadline:
            cmds = self.poll()
            hit = next((i for i in range(from_n, len(cmds)) if seen(cmds[i])), None)
            if hit is not None:
                return hit
            time.sleep(0.05)
        last = self.cmds[-1:]
        raise AssertionError(f"the device never showed {what} in {SHOW_TIMEOUT_S} s; last: {last}")


def test_the_device_follows_an_independent_xplane(tmp_path: Path, standin: XPlaneStandIn) -> None:
    device = DeviceLog(tmp_path / "tcu.jsonl")
    env = dict(os.environ, TACTILE_HIL_FAKE_TCU_LOG=str(device.path))
    cmd = [sys.executable, "-m", "tactile_hil.cli", "run", "--source", "xplane"]
    cmd += ["--xplane-host", "127.0.0.1", "--xplane-port", str(standin.port), "--live", "off"]
    cmd += ["--record-dir", str(tmp_path / "runs")]
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        # Level, heading north: row 1 of abdomen and back, zero turn on both sides.
        level = device.shows(
            "level flight",
            lambda c: _lit(c, ABDOMEN) == {1} and _lit(c, BACK) == {5} and _lit(c, LEFT) == {9},
            0,
        )
        assert _lit(device.cmds[level], RIGHT) == {13}
        # A steady 5 deg climb: rows 2-4 of the abdomen, nothing on the back.
        standin.fly(Flight(gamma_deg=5.0))
        climb = device.shows(
            "the climb", lambda c: bool(_lit(c, ABDOMEN) - {1}) and not _lit(c, BACK), level
        )
        # Level again, turning right at 3 deg/s: the right column beyond row 1, not the left.
        standin.fly(Flight(turn_dps=3.0))
        device.shows(
            "the right turn",
            lambda c: bool(_lit(c, RIGHT) - {13}) and not _lit(c, LEFT),
            climb,
        )
        assert standin.unknown == set(), "the daemon asked for datarefs X-Plane does not have"
        assert "sim/aircraft/view/acf_ICAO[39]" in standin.subscribed()  # --aircraft auto
        assert "sim/flightmodel/position/local_vz" in standin.subscribed()
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 0, err[-3000:]
    assert standin.subscribed() == set(), "subscriptions left behind (rate 0 on exit)"
    assert standin.error is None
    assert standin.replies_sent > 0 and standin.ignored_packets == 0
    (recording,) = (tmp_path / "runs").glob("*.sqlite")
    with contextlib.closing(sqlite3.connect(recording)) as db:
        rows = db.execute("SELECT detail_json FROM event WHERE kind = 'aircraft_changed'")
        changes = [json.loads(row[0]) for row in rows]
    # --aircraft auto: the stand-in's ICAO code (X-Plane 11: no .acf path) picks c172p.
    assert [(c["name"], c["how"], c["icao"], c["acf_file"]) for c in changes] == [
        ("c172p", "matched", "C172", "")
    ]
