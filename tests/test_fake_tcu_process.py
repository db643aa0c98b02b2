"""The fake TCU process's fault injection, seen by the real link over a pty."""

from __future__ import annotations

import asyncio
import os
import stat
import subprocess
import sys
from pathlib import Path

from test_tcu_link_contract import ProcTcu, running
from waiting import until

from tactile_hil.tcu.link import TcuLink
from tactile_hil.tcu.specs import url_endpoint
from tactile_hil.tcu.supervision import LinkState


async def test_stall_makes_link_stale_device_trips_then_rearmed(tmp_path: Path) -> None:
    tcu = ProcTcu("pty", tmp_path)
    await tcu.start("--stall-after", "0.8", "--stall-for", "0.5")
    link = TcuLink(url_endpoint(tcu.url))
    try:
        async with running(link):
            await until(lambda: (t := link.latest_telemetry) is not None and t.armed)
            await until(lambda: link.state is LinkState.STALE)
            await until(lambda: (t := link.latest_telemetry) is not None and t.trip_count == 1)
            await until(lambda: (t := link.latest_telemetry) is not None and t.armed)
            # An RF fade with the port open is not a reconnect.
            assert link.stats.stale_events == 1 and link.stats.reconnects == 0
    finally:
        await tcu.kill()
    events = tcu.events()
    trip = next(e for e in events if e["event"] == "tripped")
    assert trip["since_last_frame_ms"] == 250
    assert [e["token"] for e in events if e["event"] == "armed"] == [0, 1]


async def test_drop_counts_gaps_but_link_keeps_working(tmp_path: Path) -> None:
    tcu = ProcTcu("pty", tmp_path)
    await tcu.start("--drop", "0.2", "--seed", "4")
    link = TcuLink(url_endpoint(tcu.url))
    try:
        async with running(link):
            await until(lambda: link.stats.decoder.seq_gaps >= 3)
            await until(lambda: (t := link.latest_telemetry) is not None and t.armed)
            await until(lambda: link.stats.frames_acked >= 10)
    finally:
        await tcu.kill()
    # Dropped host frames never reach the device: fewer cmd lines than commands sent.
    cmds = [e for e in tcu.events() if e["event"] == "cmd"]
    assert 0 < len(cmds) < link.stats.commands_sent


async def test_die_after_exits_abruptly(tmp_path: Path) -> None:
    link_path = tmp_path / "tty"
    cmd = [sys.executable, "-m", "tactile_hil.fake_tcu", "--pty", "--link", str(link_path)]
    proc = subprocess.Popen([*cmd, "--die-after", "0.2"], stdout=subprocess.PIPE, text=True)
    assert proc.stdout is not None
    line = await asyncio.to_thread(proc.stdout.readline)
    assert line.startswith("PTY /dev/pts/") and link_path.resolve() == Path(line.split()[1])
    assert await asyncio.to_thread(proc.wait, 10) == 3


async def test_its_log_is_private_whatever_the_umask(tmp_path: Path) -> None:
    # What the device applied is a flight's display: 0600 like the daemon's recordings, a
    # new file as well as one an older version left readable by everyone.
    new, loose = tmp_path / "new" / "tcu.jsonl", tmp_path / "loose.jsonl"
    loose.write_text("")
    loose.chmod(0o644)
    old_umask = os.umask(0o022)  # the usual shell's: the child inherits it
    try:
        for log in (new, loose):
            cmd = [sys.executable, "-m", "tactile_hil.fake_tcu", "--pty", "--log", str(log)]
            proc = subprocess.Popen([*cmd, "--die-after", "0.1"], stdout=subprocess.PIPE)
            assert await asyncio.to_thread(proc.wait, 30) == 3
    finally:
        os.umask(old_umask)
    assert stat.S_IMODE(new.stat().st_mode) == 0o600
    assert stat.S_IMODE(new.parent.stat().st_mode) == 0o700
    assert stat.S_IMODE(loose.stat().st_mode) == 0o600
