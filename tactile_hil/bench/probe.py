"""The latency bench's probe TCU: the fake TCU's own parts, with a probe on the motors.

Run as a child process by tactile_hil.bench.latency (``python -m tactile_hil.bench.probe
--events FILE [--xbee]``): it serves TcuDevice and DeviceRunner on a pty (``PTY <path>`` on
stdout), wired as the fake TCU wires them (fake_tcu.wiring, with the emulated XBee pair
for ``--xbee``), and logs to FILE at SIGTERM, as JSON lines: ``t0`` (the runner's start,
monotonic s), ``rx`` per CMD_ALL (arrival, device ms, motors on), and ``reached`` per motor
that went from off to on (device ms of the switch-on and of REACHED of its target; the
target and the motor's speed at the switch-on).
"""

from __future__ import annotations

import argparse
import asyncio
import json
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from tactile_hil.fake_tcu.device import PLANT_SUBSTEPS, TcuDevice
from tactile_hil.fake_tcu.runner import DeviceRunner
from tactile_hil.fake_tcu.server import PtyWire
from tactile_hil.fake_tcu.wiring import Wiring
from tactile_hil.fake_tcu.xbee_pair import XBeePair
from tactile_hil.tactor.bank import TactorBank
from tactile_hil.tactor.params import load_tactor_params
from tactile_hil.tcu import protocol as p
from tactile_hil.tcu.children import die_with_parent

REACHED = 0.9  # fraction of the commanded change of speed
XBEE_DELAY_S = 0.01  # one-way air delay of the emulated pair


class ProbeBank:
    """A MotorBank around a TactorBank: logs, per motor, when its target went from off to
    on and when its true speed first reached REACHED of that target (device ms)."""

    def __init__(self, bank: Any, emit: Callable[[dict[str, object]], None]) -> None:
        self.bank = bank
        self._emit = emit
        self._ms = 0
        self._on = np.zeros(bank.n, dtype=bool)
        # motor -> (on ms, target, its speed then: a motor still spinning down reaches sooner)
        self._tracking: dict[int, tuple[int, float, float]] = {}

    def advance(self, targets_rad_s: Any, duration_s: float) -> None:
        on = np.asarray(targets_rad_s) > 0.0
        switched_on = np.flatnonzero(on & ~self._on).tolist()
        if switched_on:  # the speeds only then: this runs at every 1 ms step of the device
            speeds = self.bank.true_rad_s.tolist()
            for i in switched_on:
                self._tracking[i] = (self._ms, float(targets_rad_s[i]), speeds[i])
        self._on = on
        self._ms += round(duration_s * 1000)
        self.bank.advance(targets_rad_s, duration_s)
        if not self._tracking:
            return
        speeds = self.bank.true_rad_s
        for i, (on_ms, target, from_rad_s) in list(self._tracking.items()):
            if targets_rad_s[i] != target:
                del self._tracking[i]  # switched off or retargeted before it got there
            elif speeds[i] >= REACHED * target:
                del self._tracking[i]
                self._emit({"kind": "reached", "motor": i, "on_ms": on_ms, "ms": self._ms,
                            "target_rad_s": target, "from_rad_s": from_rad_s})  # fmt: skip

    def set_controller(self, controller: int, kp: float, ki: float) -> None:
        self.bank.set_controller(controller, kp, ki)

    @property
    def measured_rad_s(self) -> Any:
        return self.bank.measured_rad_s

    @property
    def drive_v(self) -> Any:
        return self.bank.drive_v


async def serve(xbee: bool, events_path: str) -> int:
    """Serve the probe TCU on a pty until SIGTERM, then write the events."""
    loop = asyncio.get_running_loop()
    events: list[dict[str, object]] = []
    bank = ProbeBank(TactorBank(load_tactor_params(), n=16, substeps=PLANT_SUBSTEPS), events.append)
    device = TcuDevice(bank)
    runner = DeviceRunner(device, loop.time)
    events.append({"kind": "t0", "t": loop.time() - runner.elapsed_s})
    decoder = p.FrameDecoder()

    def to_device(data: bytes) -> None:
        now = time.monotonic()
        runner.receive(data)
        for msg in decoder.feed(data):
            if isinstance(msg, p.CmdAll):
                on = [i for i, f in enumerate(msg.freq_dhz) if f > 0]
                events.append({"kind": "rx", "t": now, "ms": device.device_ms, "on": on})

    stop = asyncio.Event()
    for sig in (signal.SIGTERM, signal.SIGINT):
        loop.add_signal_handler(sig, stop.set)
    pair = XBeePair(delay_s=XBEE_DELAY_S) if xbee else None
    wiring = Wiring(runner, pair, loop.time, to_device)
    wire = PtyWire(wiring.from_host)
    sys.stdout.write(f"PTY {wire.open()}\n")
    sys.stdout.flush()
    tasks = [asyncio.create_task(runner.run()), *wiring.start(wire.write)]
    await stop.wait()
    for task in tasks:
        task.cancel()
    wire.close()
    Path(events_path).write_text("".join(json.dumps(e) + "\n" for e in events))
    return 0


def spawn_probe(xbee: bool, events_path: str) -> subprocess.Popen[str]:
    """Start the probe TCU; read its pty with tactile_hil.tcu.children.fake_tcu_pty."""
    args = [sys.executable, "-m", "tactile_hil.bench.probe", "--events", events_path]
    args += ["--xbee"] if xbee else []
    return subprocess.Popen(args, stdout=subprocess.PIPE, text=True, preexec_fn=die_with_parent)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="probe-tcu", description=__doc__)
    parser.add_argument("--events", required=True, help="JSON-lines file written at SIGTERM")
    parser.add_argument("--xbee", action="store_true", help="behind the emulated XBee pair")
    args = parser.parse_args(argv)
    return asyncio.run(serve(args.xbee, args.events))


if __name__ == "__main__":
    raise SystemExit(main())
