"""Figures of the TCU link for the project bench (``bench_figures``, ~10 s in all).

Pty figures measure software only: a pty ignores the baud rate (tcu-link.md, conditions).
"""

from __future__ import annotations

import asyncio
import os
import statistics
import time
import tty
from collections.abc import Callable

from tactile_hil.bench import tcu_calls
from tactile_hil.fake_tcu.device import TcuDevice
from tactile_hil.fake_tcu.inprocess import InProcessTcu
from tactile_hil.model import Cue, TactileFrame, TactorCommand
from tactile_hil.tactor.bank import TactorBank
from tactile_hil.tactor.params import load_tactor_params
from tactile_hil.tcu import protocol as p
from tactile_hil.tcu import xbee
from tactile_hil.tcu.link import TcuLink
from tactile_hil.tcu.supervision import LinkState
from tactile_hil.tcu.transport import Endpoint, serial_connector
from tactile_hil.tcu.values import encode_command

_FRAME = TactileFrame(0.0, (TactorCommand(150.0, 50, 150),) * 16, Cue.DISPLAY)
_ZEROS = (0,) * 16


def codec_figures(n: int = 5000) -> dict[str, object]:
    """Encode and decode rates of CMD_ALL in this process, frames/s."""
    t0 = time.perf_counter()
    wire = b"".join(encode_command(_FRAME, i) for i in range(n))
    t1 = time.perf_counter()
    decoded = p.FrameDecoder().feed(wire)
    t2 = time.perf_counter()
    assert len(decoded) == n
    return {
        "encode_command_per_s": round(n / (t1 - t0)),
        "decode_cmd_all_per_s": round(n / (t2 - t1)),
    }


def xbee_codec_figures(n: int = 5000) -> dict[str, object]:
    """TX16 frames (one CMD_ALL each, AP=2) built and parsed per second, and their size."""
    cmd = encode_command(_FRAME, 0)
    t0 = time.perf_counter()
    wire = b"".join(xbee.encode(xbee.Tx16(i % 255 + 1, 2, cmd)) for i in range(n))
    t1 = time.perf_counter()
    parsed = xbee.ApiParser(escaped=True).feed(wire)
    t2 = time.perf_counter()
    assert len(parsed) == n
    return {
        "xbee_tx16_encode_per_s": round(n / (t1 - t0)),
        "xbee_api_parse_per_s": round(n / (t2 - t1)),
        "xbee_tx16_cmd_all_bytes": len(wire) // n,
    }


async def _pty_round_trips(duration_s: float) -> tuple[int, list[float]]:
    """CMD_ALL out, TELEM back, one at a time, over a pty with pyserial-asyncio-fast on the
    host end and the codec on the device end. Returns (round trips, latencies s)."""
    master, slave = os.openpty()
    tty.setraw(slave)
    os.set_blocking(master, False)
    loop = asyncio.get_running_loop()
    device = p.FrameDecoder()

    def device_readable() -> None:
        for msg in device.feed(os.read(master, 4096)):
            reply = p.Telem(msg.seq, p.PROTO_VERSION, msg.seq, 1, 0, 0, 0, _ZEROS, _ZEROS, 0, 0)
            os.write(master, p.encode(reply))

    loop.add_reader(master, device_readable)
    host = p.FrameDecoder()
    acked: asyncio.Queue[int] = asyncio.Queue()

    def host_data(data: bytes) -> None:
        for msg in host.feed(data):
            if isinstance(msg, p.Telem):
                acked.put_nowait(msg.ack_seq)

    port = await serial_connector(os.ttyname(slave))(host_data)
    latencies: list[float] = []
    try:
        end = loop.time() + duration_s
        seq = 0
        while loop.time() < end:
            t0 = loop.time()
            port.write(encode_command(_FRAME, seq))
            while await asyncio.wait_for(acked.get(), 1.0) != seq:
                pass
            latencies.append(loop.time() - t0)
            seq = (seq + 1) & 0xFF
    finally:
        port.close()
        loop.remove_reader(master)
        os.close(master)
        os.close(slave)
    return len(latencies), latencies


def link_frames_per_s(duration_s: float = 2.0) -> dict[str, object]:
    """Sequential codec + pty round trips per second, and their latency."""
    count, lat = asyncio.run(_pty_round_trips(duration_s))
    lat_ms = sorted(x * 1e3 for x in lat)
    return {
        "link_frames_per_s": round(count / duration_s),
        "link_round_trip_median_ms": round(statistics.median(lat_ms), 3),
        "link_round_trip_p99_ms": round(lat_ms[int(0.99 * (len(lat_ms) - 1))], 3),
    }


def bench_figures(calls_window_s: float = tcu_calls.WINDOW_S) -> dict[str, object]:
    """All TCU-link figures; pty numbers are software overhead, not link limits."""
    figures: dict[str, object] = {}
    figures.update(codec_figures())
    figures.update(xbee_codec_figures())
    figures.update(link_frames_per_s())
    figures.update(fake_tcu_step_cost())
    figures.update(asyncio.run(_link_with_fake()))
    figures.update(_wire_limits())
    figures.update(tcu_calls.call_figures(calls_window_s))
    figures["method"] = (
        "codec rates: 5,000 CMD_ALL (and XBee TX16) frames encoded, then decoded, in this "
        "process (perf_counter); link_frames_per_s: CMD_ALL out and TELEM back one at a time "
        "over a pty for 2 s (software only: a pty ignores the baud rate); fake_tcu_step_us: "
        "one 1 ms TcuDevice step with the 16-motor bank, mean over 1,000; link_ack_latency: "
        "TcuLink against the in-process fake at 50 Hz; reconnect: the fake killed and "
        "restarted 3 times; uart_115200_max_cmd_all_per_s: computed (10 bits a byte); "
        + " ".join((tcu_calls.__doc__ or "").split())
    )
    return figures


def _wire_limits() -> dict[str, object]:
    """Computed, not measured: CMD_ALL rate a 115200 8N1 UART can carry (10 bits a byte)."""
    cmd_bytes = len(encode_command(_FRAME, 0))
    return {
        "cmd_all_wire_bytes": cmd_bytes,
        "uart_115200_max_cmd_all_per_s": round(115200 / 10 / cmd_bytes),
    }


def fake_tcu_step_cost(steps: int = 1000) -> dict[str, object]:
    """CPU time of one 1 ms device step with the real 16-motor bank (20 plant substeps)."""
    device = TcuDevice(TactorBank(load_tactor_params("set-a")))
    device.feed(p.encode(p.Arm(0, True, 0)))
    device.feed(encode_command(_FRAME, 1))
    t0 = time.perf_counter()
    device.advance_to(steps)
    per_step_s = (time.perf_counter() - t0) / steps
    return {
        "fake_tcu_step_us": round(per_step_s * 1e6, 1),
        "fake_tcu_cpu_fraction": round(per_step_s / 1e-3, 3),
    }


async def _wait(cond: Callable[[], bool], timeout_s: float) -> None:
    async with asyncio.timeout(timeout_s):
        while not cond():
            await asyncio.sleep(0.002)


async def _link_with_fake(duration_s: float = 1.5, restarts: int = 3) -> dict[str, object]:
    """TcuLink against the in-process fake at 50 Hz: command->ack latency (bounded below by
    the 20 ms telemetry period), and time from a device's return to the link being up."""
    params = load_tactor_params("set-a")
    tcu = InProcessTcu(lambda: TactorBank(params, substeps=5))
    await tcu.start()
    link = TcuLink(Endpoint("in-process", tcu.connect))
    loop = asyncio.get_running_loop()
    latencies: list[float] = []
    reconnects: list[float] = []

    async def feed() -> None:
        while True:
            link.submit(_FRAME)
            await asyncio.sleep(0.02)

    async with asyncio.TaskGroup() as tg:
        runner = tg.create_task(link.run())
        feeder = tg.create_task(feed())
        await _wait(lambda: link.state is LinkState.UP, 2.0)
        end = loop.time() + duration_s
        last = None
        while loop.time() < end:
            await asyncio.sleep(0.02)
            lat = link.stats.ack_latency_s
            if lat is not None and lat != last:
                latencies.append(lat)
                last = lat
        for _ in range(restarts):
            await tcu.kill()
            await _wait(lambda: link.state is not LinkState.UP, 2.0)
            await asyncio.sleep(0.3)
            await tcu.start()
            t0 = loop.time()
            await _wait(lambda: link.state is LinkState.UP, 2.0)
            reconnects.append(loop.time() - t0)
        feeder.cancel()
        await link.close()
        await runner
    await tcu.kill()
    return {
        "link_ack_latency_median_ms": round(statistics.median(latencies) * 1e3, 1),
        "link_reconnect_after_return_max_s": round(max(reconnects), 3),
    }
