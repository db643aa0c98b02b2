"""tactile_hil.bench.stacks: the top entries of a real py-spy profile."""

from __future__ import annotations

import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

from tactile_hil.bench.stacks import main, top

BUSY = """
import time

def spin(until):
    while time.monotonic() < until:
        pass

def outer():
    spin(time.monotonic() + 1.5)
    time.sleep(0.5)

outer()
"""


def test_own_and_inclusive_counts_and_the_filters() -> None:
    lines = [
        'process 1:"x";a (tactile_hil/m.py:1);b (tactile_hil/m.py:5) 3\n',
        'process 1:"x";a (tactile_hil/m.py:2);b (tactile_hil/m.py:6) 1\n',
        'process 1:"x";a (tactile_hil/m.py:1);c (lib.py:9) 2\n',
        'process 1:"x";a (tactile_hil/m.py:1);select (selectors.py:468) 50\n',
    ]
    busy, own, anywhere = top(lines)
    assert busy == 6  # the waiting stack is not busy
    assert own["b (tactile_hil/m.py)"] == 4  # line numbers dropped: its two lines add up
    assert own["c (lib.py)"] == 2
    assert anywhere["a (tactile_hil/m.py)"] == 6
    assert "c (lib.py)" not in anywhere  # callees listed are the project's own
    assert top(lines, only="c (lib")[0] == 2
    assert top(lines, without="c (lib")[0] == 4


def test_a_real_profile_names_the_spinning_function(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    script = tmp_path / "busy.py"
    script.write_text(BUSY, encoding="utf-8")
    out = tmp_path / "profile.txt"
    py_spy = Path(sysconfig.get_path("scripts")) / "py-spy"
    subprocess.run(
        [str(py_spy), "record", "-r", "100", "-f", "raw", "-o", str(out), "--",
         sys.executable, str(script)],
        check=True, capture_output=True, timeout=60,
    )  # fmt: skip
    busy, own, _ = top(out.read_text().splitlines())
    assert busy > 0
    assert own.most_common(1)[0][0].startswith("spin (")
    assert main([str(out), "--top", "3"]) == 0
    assert "spin (" in capsys.readouterr().out
