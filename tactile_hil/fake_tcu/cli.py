"""``python -m tactile_hil.fake_tcu`` (and ``tactile-hil fake-tcu``): the fake TCU process.

Prints one line, ``PTY <slave path>`` or ``TCP <host>:<port>``, once it serves, then runs
until SIGTERM/SIGINT (exit 0) or an injected ``--die-after`` (exit 3, abruptly).
"""

from __future__ import annotations

import argparse
import asyncio
import contextlib
import os
import signal
import sys
from pathlib import Path
from typing import TextIO

from tactile_hil.fake_tcu.device import PLANT_SUBSTEPS, TcuDevice
from tactile_hil.fake_tcu.runner import DeviceRunner, Faults
from tactile_hil.fake_tcu.server import PtyWire, TcpWire
from tactile_hil.fake_tcu.wiring import Wiring
from tactile_hil.fake_tcu.xbee_pair import XBeePair
from tactile_hil.private_files import open_private

DIE_EXIT_CODE = 3
STOP_GRACE_S = 0.05


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The fake TCU's options, for ``tactile-hil fake-tcu`` to reuse."""
    wire = p.add_mutually_exclusive_group(required=True)
    wire.add_argument("--pty", action="store_true", help="serve on a new pty pair")
    wire.add_argument("--tcp", metavar="HOST:PORT", help="serve on TCP (port 0: any free port)")
    p.add_argument("--link", metavar="PATH", help="with --pty: keep a symlink to the slave here")
    x = p.add_argument_group("emulated XBee pair (host module in API mode on the wire)")
    x.add_argument("--xbee", action="store_true", help="put an emulated XBee pair in between")
    x.add_argument("--xbee-ap", type=int, choices=(1, 2), default=2, help="host module AP")
    x.add_argument("--xbee-loss", type=float, default=0.0, metavar="P", help="per air attempt")
    x.add_argument("--xbee-delay-ms", type=float, default=10.0, help="one-way air delay")
    x.add_argument("--xbee-packet", type=int, default=100, help="remote RF packet bytes, ≤ 100")
    p.add_argument("--log", metavar="FILE", help="JSON lines: every applied CMD_ALL and event")
    p.add_argument("--tactors", default="set-a", help="tactor parameter set (config/tactors)")
    p.add_argument("--marks-per-rev", type=int, default=None, help="encoder marks (0: ideal)")
    p.add_argument("--controller", type=int, default=3, help="controller id until PARAMS")
    p.add_argument("--substeps", type=int, default=PLANT_SUBSTEPS, help="plant steps per 1 ms tick")
    p.add_argument("--device-id", type=int, default=0, help="identity its IDENT frames carry")
    p.add_argument("--telem-period-ms", type=int, default=20)
    p.add_argument("--lost-warn-ms", type=int, default=100)
    p.add_argument("--seed", type=int, default=None, help="seed of the fault injection")
    f = p.add_argument_group("fault injection (times in s after start)")
    f.add_argument("--drop", type=float, default=0.0, metavar="P", help="lose frames, both ways")
    f.add_argument("--corrupt", type=float, default=0.0, metavar="P", help="flip a TELEM bit")
    f.add_argument("--stall-after", type=float, default=None, metavar="S")
    f.add_argument("--stall-for", type=float, default=0.5, metavar="S")
    f.add_argument("--die-after", type=float, default=None, metavar="S", help="exit abruptly")
    f.add_argument("--disconnect-after", type=float, default=None, metavar="S", help="unplug")
    f.add_argument("--down-for", type=float, default=1.0, metavar="S", help="then replug")


def _make_device(args: argparse.Namespace) -> TcuDevice:
    from tactile_hil.tactor.bank import TactorBank
    from tactile_hil.tactor.params import load_tactor_params

    bank = TactorBank(
        load_tactor_params(args.tactors),
        n=16,
        marks_per_rev=args.marks_per_rev,
        controller=args.controller,
        substeps=args.substeps,
    )
    return TcuDevice(
        bank,
        telem_period_ms=args.telem_period_ms,
        lost_warn_ms=args.lost_warn_ms,
        device_id=args.device_id,
    )


def _announce(line: str) -> None:
    sys.stdout.write(line + "\n")
    sys.stdout.flush()


async def _serve(args: argparse.Namespace, log: TextIO | None) -> int:
    loop = asyncio.get_running_loop()
    faults = Faults(args.drop, args.corrupt, args.stall_after, args.stall_for)
    runner = DeviceRunner(_make_device(args), loop.time, faults=faults, log=log, seed=args.seed)
    stop = asyncio.Event()
    for sig in (signal.SIGTERM, signal.SIGINT):
        loop.add_signal_handler(sig, stop.set)
    if args.die_after is not None:
        loop.call_later(args.die_after, os._exit, DIE_EXIT_CODE)

    wiring = Wiring(runner, _make_pair(args), loop.time)
    wire: PtyWire | TcpWire
    if args.pty:
        wire = PtyWire(wiring.from_host, args.link)
        _announce(f"PTY {wire.open()}")
    else:
        host, _, port = args.tcp.rpartition(":")
        wire = TcpWire(wiring.from_host, host or "127.0.0.1", int(port))
        _announce(f"TCP {await wire.open()}")

    tasks = {asyncio.create_task(runner.run()), *wiring.start(wire.write)}
    if args.disconnect_after is not None:
        tasks.add(asyncio.create_task(_unplug(wire, args.disconnect_after, args.down_for)))
    try:
        await stop.wait()
        # A host that closes and then stops us at once has just written its all-off and
        # disarm: serve a little longer so that they are applied and logged.
        await asyncio.sleep(STOP_GRACE_S)
    finally:
        for task in tasks:
            task.cancel()
        for task in tasks:
            with contextlib.suppress(asyncio.CancelledError):
                await task
        await _close(wire)
    return 0


def _make_pair(args: argparse.Namespace) -> XBeePair | None:
    if not args.xbee:
        return None
    return XBeePair(
        escaped=args.xbee_ap == 2,
        loss=args.xbee_loss,
        delay_s=args.xbee_delay_ms / 1000.0,
        packet_bytes=args.xbee_packet,
        seed=args.seed,
    )


async def _close(wire: PtyWire | TcpWire) -> None:
    if isinstance(wire, PtyWire):
        wire.close()
    else:
        await wire.close()


async def _unplug(wire: PtyWire | TcpWire, after_s: float, down_for_s: float) -> None:
    """Unplug after ``after_s``, replug ``down_for_s`` later (a new pty: follow ``--link``)."""
    await asyncio.sleep(after_s)
    await _close(wire)
    await asyncio.sleep(down_for_s)
    if isinstance(wire, PtyWire):
        wire.open()
    else:
        await wire.open()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="fake-tcu", description=__doc__)
    add_arguments(parser)
    args = parser.parse_args(argv)
    if args.link and not args.pty:
        parser.error("--link needs --pty")
    with contextlib.ExitStack() as stack:
        log = None
        if args.log:  # what the device applied: as private as the daemon's recordings
            fd = open_private(Path(args.log), os.O_WRONLY | os.O_APPEND)
            log = stack.enter_context(open(fd, "a", encoding="utf-8"))
        return asyncio.run(_serve(args, log))
