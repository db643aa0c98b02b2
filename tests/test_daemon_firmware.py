"""The whole daemon against the C firmware under QEMU (``--tcu qemu``): a TCU that shares no
code with the Python codec (tcu/protocol.py) on either side. What the firmware reported
back, as the daemon recorded it, must follow what the daemon commanded.

(tests/test_firmware_pil.py drives the same firmware through the daemon's link class alone,
with finer checks of timing and control.)
"""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from tactile_hil.record.reader import RunReader

RUN_S = 8.0  # wall seconds of flight once the daemon answers
START_TIMEOUT_S = 90.0  # imports, JSBSim, the firmware build and QEMU's start
SPIN_RAD_S = 100.0  # a motor that was driven at all; a commanded tactor reaches 150+ Hz


def test_the_daemon_flies_against_the_firmware_in_qemu(tmp_path: Path) -> None:
    runs = tmp_path / "runs"
    cmd = [sys.executable, "-m", "tactile_hil.cli", "run", "--tcu", "qemu", "--speed", "4"]
    proc = subprocess.Popen(
        [*cmd, "--live", "off", "--record-dir", str(runs)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        deadline = time.monotonic() + START_TIMEOUT_S
        while not _telemetry_rows(runs) and time.monotonic() < deadline:
            assert proc.poll() is None, proc.communicate()[1][-3000:]
            time.sleep(0.2)
        assert _telemetry_rows(runs), f"no firmware telemetry recorded in {START_TIMEOUT_S} s"
        time.sleep(RUN_S)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 0, err[-3000:]
    (recording,) = runs.glob("*.sqlite")
    with RunReader.open(recording) as run:
        tel = run.columns("telemetry")
        tactor = run.columns("tactor")
    # The firmware took the host's frames: armed, counting valid frames, and no CRC or
    # framing error in either codec's output.
    assert tel["armed"].astype(bool).mean() > 0.8, tel["armed"]
    assert tel["rx_frames"][-1] > 100 and tel["rx_errors"].max() == 0
    assert len(set(tel["ack_seq"].tolist())) > 50  # it acknowledged a stream of commands
    # Its simulated motors spun where the daemon commanded a tactor. Elsewhere only as all 16
    # at once: the "display lost" pattern the firmware plays through a gap in the frames
    # (a loaded machine can make one).
    spinning = np.stack([np.abs(tel[f"speed{i + 1}_rad_s"]) > SPIN_RAD_S for i in range(16)])
    commanded = [i for i in range(16) if (tactor[f"t{i + 1}_hz"] > 0).any()]
    others = [i for i in range(16) if i not in commanded]
    assert commanded and others
    assert spinning[commanded].any(axis=1).all(), spinning[commanded].mean(axis=1)
    # Each run of such samples holds one where all 16 spin: its first and last samples can
    # catch the motors spinning up or down a little apart.
    stray = np.flatnonzero(spinning[others].any(axis=0))
    all_16 = spinning.all(axis=0)
    for run in np.split(stray, np.flatnonzero(np.diff(stray) > 1) + 1):
        assert run.size == 0 or all_16[run].any(), (run, spinning[:, run].sum(axis=0))


def _telemetry_rows(runs: Path) -> int:
    files = list(runs.glob("*.sqlite"))
    if not files:
        return 0
    try:
        with RunReader.open(files[0]) as run:
            return run.count("telemetry")
    except Exception:  # not written yet (the schema comes with the first flush)
        return 0
