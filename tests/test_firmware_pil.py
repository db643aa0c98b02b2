"""Processor in the loop: the real firmware on an emulated Cortex-M3 (QEMU mps2-an385) with
its motors simulated on the same CPU, driven through the daemon's own link (TcuLink over
``socket://``). Device-side times come from the firmware's own clock (TELEM device_ms), never
from the host's, because QEMU's clock follows the host's load.
"""

from __future__ import annotations

import asyncio
import contextlib
import dataclasses
import itertools
import socket
import subprocess
import time
from collections.abc import AsyncIterator, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest
from waiting import until

from tactile_hil.model import Cue, TactileFrame, TactorCommand
from tactile_hil.tactor.bank import TactorBank
from tactile_hil.tactor.params import load_tactor_params
from tactile_hil.tcu import protocol as p
from tactile_hil.tcu.children import stop_child
from tactile_hil.tcu.link import TcuLink
from tactile_hil.tcu.qemu import (
    INSTRUCTION_CLOCK,
    build_firmware,
    firmware_qemu_command,
    start_qemu_tcu,
)
from tactile_hil.tcu.supervision import LinkState
from tactile_hil.tcu.transport import Connector, DataCallback, Endpoint, Port, serial_connector

TELEM_MS = 5  # fine-grained telemetry: 14 kB/s, within what the emulated UART carries
PARAMS = p.Params(0, controller=3, kp_per_s=354.0, ki_per_s2=31343.0, telem_period_ms=TELEM_MS)
STEP_HZ = 111.4  # 700 rad/s, the physics note's reference step
STEP = TactileFrame(0.0, (TactorCommand(STEP_HZ, 50, 0),) * 16, Cue.DISPLAY)


@pytest.fixture(scope="module")
def elf() -> Path:
    return build_firmware()


# The PIL target and the second machine, whose PL011 UARTs have FIFOs and no backpressure.
MACHINES = ["mps2-an385", "lm3s6965evb"]


def firmware_on(machine: str, *extra: str) -> Iterator[tuple[subprocess.Popen[bytes], str]]:
    proc, url = start_qemu_tcu(build_firmware(machine), *extra, machine=machine)
    try:
        yield proc, url
    finally:
        stop_child(proc)


@pytest.fixture(params=MACHINES)
def qemu(request: pytest.FixtureRequest) -> Iterator[tuple[subprocess.Popen[bytes], str]]:
    yield from firmware_on(request.param)


@pytest.fixture(params=MACHINES)
def qemu_counted(request: pytest.FixtureRequest) -> Iterator[tuple[subprocess.Popen[bytes], str]]:
    """The firmware with its clock counted in instructions: no control update skipped when
    the host is starved (a skipped one showed as a 28 rad/s higher peak with both cores busy)."""
    yield from firmware_on(request.param, *INSTRUCTION_CLOCK)


@dataclass
class Tap:
    """Every TELEM the link receives, decoded a second time on the side (the link itself
    keeps only the newest)."""

    decoder: p.FrameDecoder = field(default_factory=p.FrameDecoder)
    telems: list[p.Telem] = field(default_factory=list)

    def connector(self, url: str) -> Connector:
        inner = serial_connector(url)

        async def connect(on_data: DataCallback) -> Port:
            def both(data: bytes) -> None:
                self.telems += [m for m in self.decoder.feed(data) if isinstance(m, p.Telem)]
                on_data(data)

            return await inner(both)

        return connect


@dataclass
class Daemon:
    """What the daemon would submit every 20 ms; None: its loop stalls, nothing is submitted."""

    frame: TactileFrame | None = STEP


@contextlib.asynccontextmanager
async def running(link: TcuLink, daemon: Daemon | None = None) -> AsyncIterator[Daemon]:
    """Run ``link`` while a task submits ``daemon.frame`` every 20 ms, as the daemon does."""
    state = daemon or Daemon()

    async def submit() -> None:
        while True:
            if state.frame is not None:
                link.submit(state.frame)
            await asyncio.sleep(0.02)

    async with asyncio.TaskGroup() as tg:
        run = tg.create_task(link.run())
        frames = tg.create_task(submit())
        try:
            yield state
        finally:
            frames.cancel()
            await link.close()
            await run


def tapped_link(url: str, tap: Tap) -> TcuLink:
    return TcuLink(Endpoint(url, tap.connector(url)), params=PARAMS)


def armed(link: TcuLink) -> bool:
    t = link.latest_telemetry
    return t is not None and t.armed


def acks_keep_up(link: TcuLink) -> bool:
    sent, telem = link.stats.last_cmd_seq, link.latest_telemetry
    return sent is not None and telem is not None and (sent - telem.ack_seq) % 256 <= 3


async def test_frames_acknowledged_and_telemetry_decoded(qemu: tuple[object, str]) -> None:
    tap = Tap()
    link = tapped_link(qemu[1], tap)
    async with running(link):
        await until(lambda: link.state is LinkState.UP)
        await until(lambda: armed(link))
        await until(lambda: min(link.latest_telemetry.speeds_rad_s) > 650)  # type: ignore[union-attr]
        await until(lambda: link.stats.frames_acked >= 20)
        # Commands came back as ack_seq; one superseded before any TELEM reported it is never
        # acknowledged (the link then forgets it), which a loaded host makes more likely.
        # The acks keep up: within 3 seqs of the newest command once QEMU gets the CPU (a
        # starved one falls further behind for a while; one that stopped acking never does).
        await until(lambda: acks_keep_up(link))
        stats = link.stats
        assert stats.frames_acked >= stats.commands_sent // 2 and stats.ack_latency_s is not None
        flying = list(tap.telems)  # close() then waits for TELEMs after its all-off: coasting
    t = tap.telems
    assert all(m.proto_version == p.PROTO_VERSION for m in t)
    # At most the one partial TELEM the host joined in the middle of (QEMU has no DTR: the
    # firmware talks whether or not anyone listens).
    assert tap.decoder.stats.seq_gaps == 0 and tap.decoder.stats.errors <= 1
    # PARAMS applied: telemetry every TELEM_MS of device time. When QEMU wakes the vCPU more
    # than a tick late (a loaded host) the firmware skips that update and the TELEM due in it
    # comes a little later; it never comes early.
    gaps = [b.device_ms - a.device_ms for a, b in zip(t[-40:], t[-39:], strict=False)]
    assert min(gaps) == TELEM_MS and sorted(gaps)[len(gaps) // 2] == TELEM_MS
    spinning = [m for m in flying if m.state & p.STATE_ARMED and min(m.speed_drad_s) > 6500]
    assert spinning and all(0 < d <= 250 for m in spinning for d in m.drive_20mv)
    assert t[0].trip_count == 0 and spinning[-1].rx_errors == 0


async def test_watchdog_in_device_time(qemu: tuple[object, str]) -> None:
    tap = Tap()
    link = tapped_link(qemu[1], tap)
    async with running(link) as daemon:
        await until(lambda: armed(link) and min(link.latest_telemetry.speeds_rad_s) > 600)  # type: ignore[union-attr]
        daemon.frame = None  # the daemon's loop stalls: the link stops sending (it never
        # heartbeats on its own while armed without a fresh frame)
        await until(lambda: link.latest_telemetry.watchdog_tripped)  # type: ignore[union-attr]
        # A few latched TELEMs before frames flow again (the speeds' fall below needs two):
        # on a loaded host the re-arm could otherwise come within one telemetry period.
        await until(lambda: sum(m.state & p.STATE_TRIPPED > 0 for m in tap.telems) >= 3)
        n_trip = len(tap.telems)
        daemon.frame = STEP
        await until(lambda: armed(link))  # re-armed with the new token
        assert link.latest_telemetry is not None and link.latest_telemetry.trip_count == 1
    t = tap.telems[:n_trip]
    trip = next(i for i, m in enumerate(t) if m.state & p.STATE_TRIPPED)
    last_rx = next(i for i in range(trip, 0, -1) if t[i].rx_frames != t[i - 1].rx_frames)
    # The last host frame arrived after TELEM last_rx-1 and by TELEM last_rx; the trip
    # happened after TELEM trip-1 and by TELEM trip. So the silence D before the trip lies in
    # (t[trip-1] - by, t[trip] - after): 250 ms must be inside that window, which is two
    # telemetry periods wide (the exact 250 ms is tests/test_supervisor.c's and test_tcu.c's).
    after_ms, by_ms = t[last_rx - 1].device_ms, t[last_rx].device_ms
    assert t[trip].device_ms - after_ms <= 250 + 2 * TELEM_MS  # off within 250 ms
    assert t[trip - 1].device_ms - by_ms < 250  # and not earlier than the watchdog
    assert all(d == 0 for d in t[trip].drive_20mv) and t[trip].trip_count == 1
    assert not t[trip].state & p.STATE_ARMED
    # First stage: the display-lost pattern from lost_warn_ms (100 ms) on, until the trip.
    lost = [m for m in t[last_rx:trip] if m.state & p.STATE_DISPLAY_LOST]
    assert lost and lost[0].device_ms - after_ms >= 100
    assert lost[-1].device_ms == t[trip - 1].device_ms
    # Motors shorted after the trip: speeds fall until the link re-arms.
    latched = itertools.takewhile(lambda m: m.state & p.STATE_TRIPPED, tap.telems[trip:])
    tripped = [max(m.speed_drad_s) for m in latched]
    assert len(tripped) >= 2 and tripped[-1] < tripped[0]


def raw_client(url: str) -> socket.socket:
    host, port = url.removeprefix("socket://").split(":")
    return socket.create_connection((host, int(port)), timeout=2.0)


def read_telems(sock: socket.socket, decoder: p.FrameDecoder, for_s: float) -> list[p.Telem]:
    out: list[p.Telem] = []
    deadline = time.monotonic() + for_s
    sock.settimeout(0.05)
    while time.monotonic() < deadline:
        with contextlib.suppress(TimeoutError):
            out += [m for m in decoder.feed(sock.recv(4096)) if isinstance(m, p.Telem)]
    return out


def test_garbage_on_the_line(qemu: tuple[object, str]) -> None:
    rng = np.random.default_rng(7)
    cmd = p.CmdAll(9, freq_dhz=(1114,) * 16, on_10ms=(5,) * 16, off_10ms=(0,) * 16)
    flipped = bytearray(p.encode(cmd))
    flipped[20] ^= 0x10
    stream = (
        bytes(rng.integers(0, 256, 1500, dtype=np.uint8))  # random, with 0x00s: many runs
        + bytes(flipped)
        + b"\x41" * 300  # oversize
        + p.encode(p.Arm(8, True, 0))
        + b"\x13\x37"  # garbage without a 0x00 right before a frame
        + p.encode(cmd)
    )
    reference = p.FrameDecoder()
    assert len(reference.feed(stream)) == 2
    with raw_client(qemu[1]) as sock:
        dec = p.FrameDecoder()
        sock.sendall(stream)
        t: list[p.Telem] = []
        deadline = time.monotonic() + 5.0  # the emulated UART moves about 15 kB/s
        while not (t and t[-1].ack_seq == 9) and time.monotonic() < deadline:
            t += read_telems(sock, dec, 0.05)
    last = t[-1]
    # The firmware's C receiver counts exactly what the Python codec counts on these bytes.
    assert (last.rx_frames, last.rx_errors) == (2, reference.stats.errors)
    assert reference.stats.errors >= 5
    assert last.ack_seq == 9 and last.state & p.STATE_ARMED
    assert dec.stats.errors == 0  # and nothing came back garbled


async def test_host_reconnects_while_the_firmware_runs(qemu: tuple[object, str]) -> None:
    url = qemu[1]
    with raw_client(url) as sock:  # a host that arms, commands, then vanishes mid-flight
        dec = p.FrameDecoder()
        cmd = p.CmdAll(2, freq_dhz=(1114,) * 16, on_10ms=(5,) * 16, off_10ms=(0,) * 16)
        sock.sendall(p.encode(p.Params(0, 3, 354.0, 31343.0, TELEM_MS, 100)))
        sock.sendall(p.encode(p.Arm(1, True, 0)) + p.encode(cmd))
        before = read_telems(sock, dec, 0.2)
    assert before[-1].state & p.STATE_ARMED and before[-1].ack_seq == 2
    await asyncio.sleep(0.5)  # the firmware keeps running alone and trips
    tap = Tap()
    link = tapped_link(url, tap)
    async with running(link):
        await until(lambda: armed(link))
        await until(lambda: min(link.latest_telemetry.speeds_rad_s) > 600)  # type: ignore[union-attr]
    first = tap.telems[0]
    # Same boot: its clock went on, and it tripped 250 ms after the last frame it got, which
    # arrived after the TELEM before the first one counting it (a starved QEMU may have run
    # far less device time than the 0.2 s read and the 0.5 s sleep took on the host's).
    i = next(i for i, m in enumerate(before) if m.rx_frames == before[-1].rx_frames)
    after_ms = before[i - 1].device_ms if i else 0
    assert first.device_ms > max(before[-1].device_ms, after_ms + 250), (after_ms, first)
    assert first.trip_count == 1 and first.state & p.STATE_TRIPPED
    assert link.stats.device_resets == 0


def one_arming(telems: list[p.Telem]) -> list[p.Telem]:
    """The newest unbroken run of armed TELEMs with one trip count: a host starved past the
    watchdog trips the device, and its re-arm starts the rhythm at a new phase."""
    runs: list[list[p.Telem]] = []
    broken = True  # the next armed TELEM starts a run
    for m in telems:
        armed_now = bool(m.state & p.STATE_ARMED)
        if armed_now and (broken or m.trip_count != runs[-1][-1].trip_count):
            runs.append([])
        if armed_now:
            runs[-1].append(m)
        broken = not armed_now
    return runs[-1] if runs else []


def shown_for_ms(telems: list[p.Telem]) -> int:
    """Device ms from the first TELEM showing motor 0 driven to the last one; 0 before that."""
    on = next((m.device_ms for m in telems if m.drive_20mv[0] > 0), None)
    return 0 if on is None else telems[-1].device_ms - on


def python_step(controller: int, duration_s: float) -> np.ndarray:
    """Measured speed per ms of the fake TCU's motor for the same step (rad/s)."""
    bank = TactorBank(load_tactor_params("set-a"), n=1, controller=controller)
    trace = bank.trace(np.array([2 * np.pi * STEP_HZ]), duration_s)
    return trace.measured_rad_s[:, 0]


@pytest.mark.parametrize("controller", [0, 1, 2, 3])
async def test_step_response_matches_the_python_fake(
    qemu_counted: tuple[object, str], controller: int
) -> None:
    tap = Tap()
    params = dataclasses.replace(PARAMS, controller=controller)
    url = qemu_counted[1]
    link = TcuLink(Endpoint(url, tap.connector(url)), params=params)
    async with running(link, Daemon(TactileFrame.all_off(0.0))) as daemon:
        # Step only once armed with PARAMS applied, so the TELEMs around it are 5 ms apart.
        await until(lambda: armed(link) and len(tap.telems) > 10)
        await until(lambda: tap.telems[-1].device_ms - tap.telems[-2].device_ms == TELEM_MS)
        start = len(tap.telems)
        daemon.frame = STEP
        # 350 ms of the device's time from the step it shows, not from when it was set: a
        # starved host or QEMU may apply it 100 ms of device time later.
        await until(lambda: shown_for_ms(tap.telems[start:]) >= 350)
    # From the last TELEM received before the step was set, to 350 ms after the step: not
    # those close() waits for after its all-off.
    t = tap.telems[start - 1 :]
    on = next(i for i, m in enumerate(t) if m.drive_20mv[0] > 0)
    assert on > 0  # telemetry from before the step
    t = [m for m in t if m.device_ms <= t[on].device_ms + 350]
    # The step began between these two TELEMs: take the middle, +-TELEM_MS/2.
    t0 = (t[on - 1].device_ms + t[on].device_ms) / 2
    ms = np.array([m.device_ms - t0 for m in t], dtype=float)
    fw = np.array([m.speed_drad_s for m in t]) / 10.0  # (samples, 16) rad/s
    ref = python_step(controller, 0.4)  # the fake TCU's speed at each 1 ms tick
    ref_ms = np.arange(len(ref), dtype=float)
    target = 2 * np.pi * STEP_HZ
    # All 16 motors are the same motor: they must agree with each other exactly.
    assert np.all(fw == fw[:, :1])
    # The telemetry leaves the step's start open by +-TELEM_MS/2: fit that offset, then compare
    # the reference sampled where the firmware's telemetry was (a 5 ms grid misses a sharp
    # peak, as eq 9's, by the same amount on both sides).
    transient = ms <= 150
    offsets = np.arange(-TELEM_MS / 2, TELEM_MS / 2 + 0.01, 0.1)
    misfit = [np.sum((fw[transient, 0] - np.interp(ms[transient] + d, ref_ms, ref)) ** 2)
              for d in offsets]  # fmt: skip
    ref_at = np.interp(ms + offsets[int(np.argmin(misfit))], ref_ms, ref)
    steady = (ms >= 200) & (ms <= 300)  # open loop settles (2 %) at 172 ms
    err = fw[:, 0] - ref_at
    rms = float(np.sqrt(np.mean(err[transient] ** 2)))
    peak = fw[transient, 0].max() - ref_at[transient].max()
    mean = fw[steady, 0].mean() - ref_at[steady].mean()
    # Measured: rms 0.4-1.0 rad/s, peak within 1.3, steady mean within 0.15 rad/s, for all
    # four controllers (the firmware's plant integrates 2 substeps per ms where the Python's
    # does 20). In QEMU's default clock about one run in 30 skipped a control update (eq 10:
    # 11 rad/s rms), and 1 case in 80 with both cores hogged (a peak 28 rad/s high); the
    # instruction clock skipped none in 160. Tolerances, of the 700 rad/s target: rms 3 %,
    # peak 3 %, steady mean 0.5 %, steady ripple 5 %.
    assert rms <= 0.03 * target
    assert abs(peak) <= 0.03 * target
    assert abs(mean) <= 0.005 * target
    assert fw[steady, 0].max() - fw[steady, 0].min() <= 0.05 * target


async def test_rhythm_keeps_its_phase_across_repeated_commands(qemu: tuple[object, str]) -> None:
    """50 ms pulses every 200 ms while the link resends the same command every 20 ms: the
    pulses still end (docs/protocol.md §6). Open loop, so drive > 0 is exactly "on"."""
    tap = Tap()
    params = dataclasses.replace(PARAMS, controller=0)
    link = TcuLink(Endpoint(qemu[1], tap.connector(qemu[1])), params=params)
    pulses = TactileFrame(0.0, (TactorCommand(150.0, 50, 150),) * 16, Cue.DISPLAY)
    async with running(link, Daemon(pulses)):
        await until(lambda: armed(link))
        start = len(tap.telems)
        await until(lambda: len(one_arming(tap.telems[start:])) > 900 // TELEM_MS)
    t = one_arming(tap.telems[start:])
    on = np.array([m.drive_20mv[0] > 0 for m in t])
    ms = np.array([m.device_ms for m in t])
    edges = np.flatnonzero(np.diff(on.astype(int)))  # index before each change
    rises = ms[edges[on[edges + 1]] + 1]
    falls = ms[edges[~on[edges + 1]] + 1]
    assert len(rises) >= 3 and len(falls) >= 3
    # Whole cycles of 200 ms, and on-periods of 50 ms, each to one telemetry period.
    assert np.all(np.abs(np.diff(rises) - 200) <= TELEM_MS + 1)
    widths = [f - r for r in rises for f in falls[falls > r][:1]]
    assert widths and all(abs(w - 50) <= TELEM_MS + 1 for w in widths)
    # Open loop drives the model's steady-state voltage of 150 Hz (2.47 V) and nothing else.
    v_ss = load_tactor_params("set-a").v_steady_v(2 * np.pi * 150.0)
    assert {m.drive_20mv[0] for m in t if m.drive_20mv[0] > 0} == {round(v_ss / 0.02)}


def test_xbee_uart_carries_the_same_protocol(elf: Path) -> None:
    """UART1 is the XBee link: a host there is answered there."""
    ports = []
    for _ in range(2):
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            ports.append(s.getsockname()[1])
    xbee = f"tcp:127.0.0.1:{ports[1]},server=on,wait=off"
    proc = subprocess.Popen(
        firmware_qemu_command(elf, ports[0], "-serial", xbee),
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + 5.0
        while True:
            try:
                sock = socket.create_connection(("127.0.0.1", ports[1]), timeout=2.0)
                break
            except OSError:
                assert time.monotonic() < deadline, "QEMU did not listen on UART1"
                time.sleep(0.02)
        with sock:
            dec = p.FrameDecoder()
            sock.sendall(p.encode(p.Arm(0, True, 0)))
            t = read_telems(sock, dec, 0.3)
        # Armed, answered on UART1; with no more frames it then trips there, as on UART0.
        assert t[0].rx_frames == 1 and any(m.state & p.STATE_ARMED for m in t)
    finally:
        proc.kill()
        proc.wait()
