"""One contract for the TCU link over every transport: in-process fake, pty, TCP, and a
pty behind an emulated XBee pair (small RF packets, so every TELEM arrives split), with the
host module in API mode 2 (``xbee``) and in API mode 1 (``xbee-ap1``).

Each transport runs the real link against the real fake TCU (a subprocess for pty and
TCP); the fake's JSON-lines log tells what the device actually received and did.
"""

from __future__ import annotations

import asyncio
import contextlib
import io
import json
import signal
import socket
import subprocess
import sys
from collections.abc import AsyncIterator, Callable
from pathlib import Path
from typing import Any

import pytest
from waiting import until

from tactile_hil.fake_tcu.inprocess import InProcessTcu
from tactile_hil.fake_tcu.runner import Faults
from tactile_hil.model import Cue, TactileFrame, TactorCommand
from tactile_hil.tactor.bank import TactorBank
from tactile_hil.tactor.params import load_tactor_params
from tactile_hil.tcu import protocol as p
from tactile_hil.tcu.link import SHUTDOWN_ACK_S, TcuLink
from tactile_hil.tcu.specs import url_endpoint
from tactile_hil.tcu.supervision import LinkState
from tactile_hil.tcu.transport import Connector, DataCallback, Endpoint, Port
from tactile_hil.tcu.xbee_port import XBeeConnector

FRAME = TactileFrame(0.0, (TactorCommand(150.0, 50, 0),) * 16, Cue.DISPLAY)
PARAMS = p.Params(0, controller=2, kp_per_s=20.0, ki_per_s2=100.0)
SUBSTEPS = 5  # a coarser plant: these tests are about the link, not motor physics


class ProcTcu:
    """The fake TCU as its own process, on a pty (reached through a stable symlink, as a
    /dev/serial/by-id path would be) or on TCP."""

    def __init__(self, mode: str, tmp: Path) -> None:
        self.mode = mode
        self.log_path = tmp / "fake-tcu.jsonl"
        self.link_path = tmp / "ttyTCU"
        self.proc: subprocess.Popen[str] | None = None
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            self.port = s.getsockname()[1]

    @property
    def url(self) -> str:
        if self.mode == "tcp":
            return f"socket://127.0.0.1:{self.port}"
        if self.mode.startswith("xbee"):
            return f"xbee:{self.link_path}" + ("?api=1" if self.mode == "xbee-ap1" else "")
        return str(self.link_path)

    async def start(self, *extra: str) -> None:
        wire = ["--pty", "--link", str(self.link_path)]
        if self.mode == "tcp":
            wire = ["--tcp", f"127.0.0.1:{self.port}"]
        if self.mode.startswith("xbee"):
            wire += ["--xbee", "--xbee-packet", "40", "--xbee-delay-ms", "5"]
            wire += ["--xbee-ap", "1" if self.mode == "xbee-ap1" else "2"]
        cmd = [sys.executable, "-m", "tactile_hil.fake_tcu", *wire, "--log", str(self.log_path)]
        cmd += ["--substeps", str(SUBSTEPS), *extra]
        self.proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True)
        assert self.proc.stdout is not None
        line = await asyncio.to_thread(self.proc.stdout.readline)
        assert line.split()[0] == ("TCP" if self.mode == "tcp" else "PTY"), line

    async def kill(self) -> None:
        """``kill -9``; its link goes too (see faultlib.FakeTcu.kill: a dangling one names
        a pty number any process may get next)."""
        if self.proc is not None:
            self.proc.kill()
            await asyncio.to_thread(self.proc.wait)
            self.proc = None
            self.link_path.unlink(missing_ok=True)

    def events(self) -> list[dict[str, Any]]:
        if not self.log_path.exists():
            return []
        return [json.loads(line) for line in self.log_path.read_text().splitlines()]

    def connector(self) -> Connector | None:
        return None


class LocalTcu:
    """The fake TCU in this event loop."""

    def __init__(self) -> None:
        self.log = io.StringIO()
        params = load_tactor_params("set-a")
        self.tcu = InProcessTcu(lambda: TactorBank(params, substeps=SUBSTEPS), log=self.log)
        self.url = "in-process"

    async def start(self, *extra: str) -> None:
        faults = Faults(corrupt=float(extra[1])) if extra[:1] == ("--corrupt",) else None
        await self.tcu.start(faults)

    async def kill(self) -> None:
        await self.tcu.kill()

    def events(self) -> list[dict[str, Any]]:
        return [json.loads(line) for line in self.log.getvalue().splitlines()]

    def connector(self) -> Connector | None:
        return self.tcu.connect


Tcu = ProcTcu | LocalTcu


@pytest.fixture(params=["in-process", "pty", "tcp", "xbee", "xbee-ap1"])
async def tcu(request: pytest.FixtureRequest, tmp_path: Path) -> AsyncIterator[Tcu]:
    dev: Tcu = LocalTcu() if request.param == "in-process" else ProcTcu(request.param, tmp_path)
    yield dev
    await dev.kill()


@contextlib.asynccontextmanager
async def running(link: TcuLink, *, feed: bool = True) -> AsyncIterator[Callable[[bool], None]]:
    """Run ``link`` while a task submits FRAME every 20 ms (like the daemon); yields a
    switch that pauses and resumes the frames."""
    feeding = [feed]

    async def daemon() -> None:
        while True:
            if feeding[0]:
                link.submit(FRAME)
            await asyncio.sleep(0.02)

    def switch(on: bool) -> None:
        feeding[0] = on

    async with asyncio.TaskGroup() as tg:
        run = tg.create_task(link.run())
        frames = tg.create_task(daemon())
        try:
            yield switch
        finally:
            frames.cancel()
            await link.close()
            await run


def make_link(tcu: Tcu, connector: Connector | None = None, **kw: Any) -> TcuLink:
    own = connector or tcu.connector()
    endpoint = url_endpoint(tcu.url) if own is None else Endpoint(tcu.url, own)
    return TcuLink(endpoint, params=PARAMS, **kw)


def first_event(events: list[dict[str, Any]], kind: str, **fields: object) -> dict[str, Any]:
    """The first ``kind`` event with these ``fields``; AssertionError naming it if none."""
    for e in events:
        if e["event"] == kind and all(e.get(k) == v for k, v in fields.items()):
            return e
    raise AssertionError(f"the device logged no {kind} {fields or ''}: {kinds(events)[-10:]}")


def trip_after(events: list[dict[str, Any]], from_ms: int) -> tuple[dict[str, Any], ...]:
    """The first watchdog trip at or after ``from_ms`` (device clock), the "display lost"
    that led to it and the all-off it caused. A loaded machine can leave an earlier gap of
    100 ms (lost, then restored) or even an earlier trip: those are not this one."""
    trip = first_event([e for e in events if e["device_ms"] >= from_ms], "tripped")
    # In the log's order, not by device_ms: a late frame in the trip's own millisecond logs a
    # "display restored" after the trip with the same time.
    upto = events[: events.index(trip)]
    marks = [e for e in upto if e["event"] in ("display_lost", "display_restored")]
    assert marks and marks[-1]["event"] == "display_lost", ("no display lost before", trip)
    after = [e for e in events if e["device_ms"] >= trip["device_ms"]]
    return marks[-1], trip, first_event(after, "all_off")


def closed_cleanly(events: list[dict[str, Any]]) -> bool:
    """close(): the last command the device applied is all off, and an armed device was
    disarmed after it (one a loaded machine's stall had tripped was off already)."""
    cmds = [e for e in events if e["event"] == "cmd"]
    if not cmds or any(cmds[-1]["freq_hz"]):
        return False
    later = events[events.index(cmds[-1]) :]
    return not cmds[-1]["armed"] or any(e["event"] == "disarmed" for e in later)


def kinds(events: list[dict[str, Any]]) -> list[str]:
    return [e["event"] for e in events if e["event"] != "cmd"]


async def test_frames_acknowledged_and_telemetry_decoded(tcu: Tcu) -> None:
    await tcu.start()
    link = make_link(tcu)
    async with running(link):
        await until(lambda: link.state is LinkState.UP)
        await until(lambda: (t := link.latest_telemetry) is not None and t.armed)
        # The motors spin up to 2π·150 rad/s, reported in telemetry in rad/s.
        await until(lambda: min(link.latest_telemetry.speeds_rad_s) > 800)  # type: ignore[union-attr]
        await until(lambda: link.stats.frames_acked >= 5)
        t = link.latest_telemetry
        assert t is not None and link.stats.last_cmd_seq is not None
        assert max(t.speeds_rad_s) < 1100 and 0 < min(t.drive_v) <= 5.0
        assert link.stats.ack_latency_s is not None
        assert link.stats.frames_acked <= link.stats.commands_sent
    # The device got the last bytes (a fake starved of CPU reads them late).
    await until(lambda: closed_cleanly(tcu.events()), timeout_s=10.0)
    events = tcu.events()
    cmds = [e for e in events if e["event"] == "cmd"]
    # The ack is the command the device had applied when it sent that TELEM, on its clock
    # (the last one before it, or one in the same millisecond): true however loaded.
    before = [e["seq"] for e in cmds if e["device_ms"] < t.device_ms][-1:]
    same_ms = [e["seq"] for e in cmds if e["device_ms"] == t.device_ms]
    assert t.ack_seq in before + same_ms, (t, before, same_ms)
    assert cmds[0]["freq_hz"] == [150.0] * 16 and cmds[0]["on_ms"] == [50] * 16
    assert any(e["event"] == "params" and e["controller"] == 2 for e in events)
    # close(): all-off, then disarm, as the last things the device heard.
    assert cmds[-1]["freq_hz"] == [0.0] * 16 and kinds(events)[-1] in ("disarmed", "cmd")
    assert link.state is LinkState.DOWN


@pytest.mark.parametrize("every_s", [0.01, 0.02, None])
async def test_a_stream_of_frames_carries_the_command_period(every_s: float | None) -> None:
    """Frames submitted at or above the command rate (100 and 50 Hz) carry the command
    periods in their own pass, so the link's task does not wake for them; with none
    submitted, the task keeps the rate by itself. Either way 50 periods a second."""
    tcu = LocalTcu()
    await tcu.start()
    link = make_link(tcu)
    loop = asyncio.get_running_loop()
    try:
        async with running(link, feed=False):
            link.submit(FRAME)
            await until(lambda: (t := link.latest_telemetry) is not None and t.armed)
            start_s, before = loop.time(), link.stats
            while (now := loop.time()) < start_s + 2.0:
                if every_s is not None:
                    link.submit(FRAME)  # the same frame: never sent early as a change
                await asyncio.sleep(every_s or 0.05)
            after = link.stats
    finally:
        await tcu.kill()
    periods = sum(getattr(after, k) - getattr(before, k)
                  for k in ("commands_sent", "heartbeats_sent", "withheld_periods"))  # fmt: skip
    in_pass = after.pass_periods - before.pass_periods
    assert 40 <= periods / (now - start_s) <= 52, (periods, now - start_s)
    if every_s is None:
        assert in_pass == 0
    else:  # a loaded machine can make a pass late: then the task sends that period
        assert in_pass >= 0.6 * periods, (in_pass, periods)


async def test_watchdog_trips_on_silence_and_rearm_uses_new_token(tcu: Tcu) -> None:
    await tcu.start()
    link = make_link(tcu)
    async with running(link) as feed:
        await until(lambda: (t := link.latest_telemetry) is not None and t.armed)
        assert link.latest_telemetry is not None
        silent_from_ms = link.latest_telemetry.device_ms
        feed(False)  # the loop computing frames stalls: the link goes silent
        await until(lambda: (t := link.latest_telemetry) is not None and t.watchdog_tripped)
        tripped = link.latest_telemetry
        assert tripped is not None and not tripped.armed
        feed(True)
        await until(lambda: (t := link.latest_telemetry) is not None and t.armed)
        assert link.stats.withheld_periods > 0
    events = tcu.events()
    lost, trip, off = trip_after(events, silent_from_ms)
    assert lost["since_last_frame_ms"] == 100 and trip["since_last_frame_ms"] == 250
    assert off["device_ms"] == trip["device_ms"] and off["reason"] == "trip"
    # The re-arm echoed the trip count read after the trip.
    rearm = first_event([e for e in events if e["device_ms"] >= trip["device_ms"]], "armed")
    assert rearm["token"] == trip["trip_count"] >= 1


# The link repeats a frame for at most frame_max_age_s (0.25 s) after it was submitted, at
# the 50 Hz command rate (and once at once, on submit): at most 14 copies, however late the
# device reads them (a starved fake spreads their arrival over its clock, never adds one);
# ten times the max age would be 125. Then it goes silent and the device plays "display
# lost" 100 ms after the last (docs/protocol.md §5).
MAX_COPIES = int(0.25 * 50) + 2
LAST_HZ = 222.0
LAST = TactileFrame(0.0, (TactorCommand(LAST_HZ, 50, 0),) * 16, Cue.DISPLAY)


def _tripped_after(events: list[dict[str, Any]], hz: float) -> bool:
    """A trip after the device first applied a command at ``hz``."""
    cmds = [e for e in events if e["event"] == "cmd" and e["freq_hz"] == [hz] * 16]
    return bool(cmds) and any(
        e["event"] == "tripped" and e["device_ms"] >= cmds[0]["device_ms"] for e in events
    )


async def test_a_stale_frame_is_withheld_within_its_max_age(tcu: Tcu) -> None:
    await tcu.start()
    link = make_link(tcu)
    async with running(link) as feed:
        await until(lambda: (t := link.latest_telemetry) is not None and t.armed)
        feed(False)
        link.submit(LAST)  # the last frame before the loop computing them stalls
        await until(lambda: _tripped_after(tcu.events(), LAST_HZ), timeout_s=10.0)
    events = tcu.events()
    copies = [e for e in events if e["event"] == "cmd" and e["freq_hz"] == [LAST_HZ] * 16]
    assert 0 < len(copies) <= MAX_COPIES, len(copies)
    # The "display lost" that led to the trip: a loaded machine (or the radio's batching)
    # can leave a 100 ms gap earlier, restored by the next frame.
    lost, _, _ = trip_after(events, copies[0]["device_ms"])
    assert lost["device_ms"] - copies[-1]["device_ms"] >= 100, (copies[-1], lost)


class NoisyPort:
    """Wraps a port: garbage (no 0x00 in it, the worst case) before every 3rd write."""

    def __init__(self, port: Port) -> None:
        self._port = port
        self._n = 0
        self.lost = port.lost

    def write(self, data: bytes) -> None:
        self._n += 1
        if self._n % 3 == 0:
            self._port.write(bytes([0x55, 0xAA, 0x13, 0xFF] * 5))
        self._port.write(data)

    def pending_bytes(self) -> int:
        return self._port.pending_bytes()

    def close(self) -> None:
        self._port.close()


async def test_garbage_on_the_line_both_ways(tcu: Tcu) -> None:
    await tcu.start("--corrupt", "0.3")
    inner = tcu.connector() or url_endpoint(tcu.url).connector

    async def noisy(on_data: DataCallback) -> Port:
        return NoisyPort(await inner(on_data))

    link = make_link(tcu, connector=noisy)
    async with running(link):
        await until(lambda: link.stats.decoder.crc_errors + link.stats.decoder.resyncs >= 5)
        if isinstance(inner, XBeeConnector):
            # Garbage between API frames never reaches the TCU (the module resyncs on
            # 0x7E): commands keep being applied and acknowledged.
            await until(lambda: link.stats.frames_acked >= 20)
            assert inner.stats.tx_frames >= 20 and inner.stats.rx_frames > 0
        else:
            await until(lambda: (t := link.latest_telemetry) is not None and t.rx_errors >= 5)
        acked = link.latest_telemetry
        assert acked is not None and acked.armed and acked.rx_frames >= 10
        # Garbage before a frame costs nothing thanks to the leading delimiter.
        assert acked.rx_errors <= acked.rx_frames
    assert link.stats.decoder.frames > 0


# Link backoff at most 0.5 s, then a round trip and the ARM: well under 1 s on a quiet
# machine, 2 s seen with both cores overloaded. A link that stopped retrying misses it.
RECONNECT_BOUND_MS = 3000


async def test_device_killed_and_restarted(tcu: Tcu) -> None:
    await tcu.start()
    link = make_link(tcu)
    async with running(link):
        await until(lambda: (t := link.latest_telemetry) is not None and t.armed)
        await tcu.kill()
        await until(lambda: link.state is not LinkState.UP)
        await asyncio.sleep(0.3)  # it stays gone for a while: the link retries meanwhile
        await tcu.start()
        await until(lambda: link.state is LinkState.UP, timeout_s=10.0)
        # A reset device: trip count 0 again, re-armed with it, parameters resent. Read from
        # the device's log: the link's latest telemetry may still be the old device's.
        await until(lambda: kinds(tcu.events()).count("armed") == 2, timeout_s=10.0)
        assert link.stats.reconnects >= 1
    events = tcu.events()
    arms = [e for e in events if e["event"] == "armed"]
    assert [e["token"] for e in arms] == [0, 0]
    # Re-armed soon after the new device came up, on its own clock (which starts with it).
    assert arms[1]["device_ms"] < RECONNECT_BOUND_MS, arms
    assert sum(1 for e in events if e["event"] == "params") == 2


@pytest.mark.parametrize("mode", ["pty", "tcp", "xbee", "xbee-ap1"])
async def test_port_vanishes_mid_flight_and_comes_back(mode: str, tmp_path: Path) -> None:
    tcu = ProcTcu(mode, tmp_path)
    await tcu.start("--disconnect-after", "0.6", "--down-for", "0.4")
    link = make_link(tcu)
    try:
        async with running(link):
            await until(lambda: (t := link.latest_telemetry) is not None and t.armed)
            await until(lambda: link.stats.reconnects == 1, timeout_s=3.0)
            # Same device, still running: it tripped while unplugged; re-armed with token 1.
            await until(lambda: (t := link.latest_telemetry) is not None and t.trip_count == 1)
            await until(lambda: (t := link.latest_telemetry) is not None and t.armed)
            assert link.state is LinkState.UP and link.stats.device_resets == 0
    finally:
        await tcu.kill()
    assert [e["token"] for e in tcu.events() if e["event"] == "armed"] == [0, 1]


class OtherVersionPort:
    """A peer that answers HELLO as a TCU of our version, then streams TELEM of the next
    protocol version (a TCU whose telemetry this host cannot read)."""

    def __init__(self, on_data: DataCallback) -> None:
        loop = asyncio.get_running_loop()
        self.lost: asyncio.Future[BaseException | None] = loop.create_future()
        self.written = p.FrameDecoder()
        self._on_data = on_data
        self._task = loop.create_task(self._talk(on_data))

    async def _talk(self, on_data: DataCallback) -> None:
        for seq in range(1000):
            zeros = (0,) * 16
            version = p.PROTO_VERSION + 1
            on_data(p.encode(p.Telem(seq % 256, version, 0, 0, 0, seq * 20, 0, zeros, zeros, 0, 0)))
            await asyncio.sleep(0.02)

    def write(self, data: bytes) -> None:
        for msg in self.written.feed(data):
            if isinstance(msg, p.Hello):
                ident = p.Ident(0, p.PROTO_VERSION, msg.nonce, 16, p.BOARD_FAKE_TCU, 0)
                asyncio.get_running_loop().call_soon(self._on_data, p.encode(ident))

    def pending_bytes(self) -> int:
        return 0

    def close(self) -> None:
        self._task.cancel()
        if not self.lost.done():
            self.lost.set_result(None)


async def test_unknown_protocol_version_is_never_armed() -> None:
    ports: list[OtherVersionPort] = []

    async def connect(on_data: DataCallback) -> Port:
        ports.append(OtherVersionPort(on_data))
        return ports[-1]

    link = TcuLink(Endpoint("v2", connect))
    async with running(link):
        await until(lambda: link.stats.bad_version >= 5)
        assert link.state is LinkState.CONNECTING
        assert link.latest_telemetry is None
    assert link.stats.arms_sent == 1  # only close()'s disarm
    assert ports[0].written.stats.frames == link.stats.frames_sent


async def test_cancelled_link_turns_outputs_off(tmp_path: Path) -> None:
    tcu = ProcTcu("pty", tmp_path)
    await tcu.start()
    link = make_link(tcu)
    try:
        task = asyncio.create_task(link.run())
        for _ in range(200):
            link.submit(FRAME)
            await asyncio.sleep(0.02)
            if (t := link.latest_telemetry) is not None and t.armed:
                break
        task.cancel()  # e.g. the daemon's task group failing: no close() call
        with contextlib.suppress(asyncio.CancelledError):
            await task
        assert task.cancelled() and link.state is LinkState.DOWN
        await until(lambda: closed_cleanly(tcu.events()), timeout_s=10.0)
    finally:
        await tcu.kill()
    assert closed_cleanly(tcu.events())


async def _close_while_frozen(tcu: ProcTcu, link: TcuLink, frozen_s: float) -> float | None:
    """close() an armed link while the device process is stopped for ``frozen_s`` (as a
    machine starving it would); how long close() took (loop clock) if it returned while
    the device was still frozen, else None."""
    assert tcu.proc is not None
    loop = asyncio.get_running_loop()
    run = asyncio.create_task(link.run())
    deadline_s = loop.time() + 30.0
    while (t := link.latest_telemetry) is None or not t.armed:
        assert loop.time() < deadline_s, "the device was not armed within 30 s"
        link.submit(FRAME)
        await asyncio.sleep(0.02)
    tcu.proc.send_signal(signal.SIGSTOP)
    try:
        start_s = loop.time()
        close = asyncio.create_task(link.close())
        done, _ = await asyncio.wait([close], timeout=frozen_s)
        took_s = loop.time() - start_s if done else None
    finally:
        tcu.proc.send_signal(signal.SIGCONT)
    await close
    await run
    return took_s


async def test_close_returns_once_the_device_applied_all_off(tmp_path: Path) -> None:
    tcu = ProcTcu("pty", tmp_path)
    await tcu.start()
    try:
        took_s = await _close_while_frozen(tcu, make_link(tcu), 0.15)
        assert took_s is None, f"close() returned after {took_s} s, the device still frozen"
        # No waiting here: a daemon stops its fake TCU right after close() returns.
        assert closed_cleanly(tcu.events()), kinds(tcu.events())[-5:]
    finally:
        await tcu.kill()


async def test_close_gives_up_on_a_device_that_never_answers(tmp_path: Path) -> None:
    tcu = ProcTcu("pty", tmp_path)
    await tcu.start()
    try:
        took_s = await _close_while_frozen(tcu, make_link(tcu), SHUTDOWN_ACK_S + 5.0)
    finally:
        await tcu.kill()
    # Bounded by SHUTDOWN_ACK_S, not by the device (frozen 5 s longer than that).
    assert took_s is not None and took_s >= SHUTDOWN_ACK_S, took_s
