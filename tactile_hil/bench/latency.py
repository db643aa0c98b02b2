"""Sim-to-skin latency through the real processes (figures ``sim_to_skin_*``).

What is measured: the time from an AircraftState entering the daemon (the sim side's
``publish``, i.e. the put into the daemon's state slot) to the emulated motor of the tactor
that state lights reaching 90 % of its commanded speed.

How:

* This process runs the real :class:`~tactile_hil.daemon.Daemon` (real pipeline, real
  TcuLink at ``command_rate_hz``, the recorder writing to a file) with :class:`StepSide`,
  a synthetic sim side that flies level at 50 Hz and, every ``interval_s``, steps the
  flight-path angle between −4° and +4° at a random instant between its ticks (a real
  source is not in phase with the link). The vertical display then moves from tactor 6
  (VBT6) to tactor 1 (VAT1) or back: the newly lit tactor spins up from rest to
  2π·112 Hz, while the side tactors keep their command.
* A child process (``python -m tactile_hil.bench.probe``, see there) runs the fake TCU's
  own parts (TcuDevice, DeviceRunner, PtyWire, XBeePair, the 16-motor TactorBank) on a pty,
  with a probe around the bank: per motor, the device ms at which its target went from off
  to on, and the device ms at which its true speed first reached 90 % of that target.
* Stamps are time.monotonic() (CLOCK_MONOTONIC is system-wide, and asyncio's loop clock is
  the same clock): the step's publish, the frame's submit to the link, the CMD_ALL write to
  the port, its arrival at the fake TCU, and the device times (runner start + device ms).
  Per step: pipeline = submit − publish, command wait = write − submit, link = arrival −
  write, device = motor on − arrival, spin-up = 90 % − motor on.

The emulated device runs on a 1 ms grid floored to the wall clock, so a command counts as
applied from the start of the millisecond it arrived in (the device stage reads −0.5 ms);
a real TCU applies it at its next 1 kHz tick, 0.5 ms later on average.

A pty has no baud rate: the ``*_115200`` figures add the CMD_ALL's time on a 115200 8N1
wire (10 bits a byte) to every sample, which is what a real UART adds (at these command
rates the line never queues). The XBee figures go through the fake TCU's emulated pair
(10 ms one-way air delay, no loss).
"""

from __future__ import annotations

import argparse
import asyncio
import contextlib
import dataclasses
import json
import math
import os
import random
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tactile_hil.bench.hog import device_priority
from tactile_hil.bench.probe import spawn_probe
from tactile_hil.model import AircraftState, Publish, TactileFrame
from tactile_hil.tcu import protocol as p
from tactile_hil.tcu.address import XBEE_PREFIX
from tactile_hil.tcu.children import fake_tcu_pty, stop_child
from tactile_hil.tcu.link import TcuLink
from tactile_hil.tcu.specs import url_endpoint
from tactile_hil.tcu.transport import Connector, DataCallback, Endpoint, Port

GAMMAS_DEG = (-4.0, 4.0)  # vertical slots lighting tactor 6 (back) and tactor 1 (abdomen)
TICK_S = 0.02  # the synthetic source's rate, as the JSBSim side's default 50 Hz
WARMUP_S = 1.0  # link up and armed, tracker primed, before the first step
UART_BITS_PER_BYTE = 10
UART_BAUD = 115200
PROBE_START_TIMEOUT_S = 20.0


# --- this process: the daemon and its synthetic sim side ------------------------------


def level_state(t_s: float, now_s: float, gamma_deg: float) -> AircraftState:
    """A complete, fresh state at 100 kt, wings level, climbing at ``gamma_deg``."""
    from tactile_hil.record.sample import synthetic_tick
    from tactile_hil.units import KT_TO_MPS

    base = synthetic_tick(0.0, 0.0).state
    v = base.ias_kt * KT_TO_MPS
    g = math.radians(gamma_deg)
    return dataclasses.replace(
        base,
        t_s=t_s,
        v_north_mps=v * math.cos(g),
        v_east_mps=0.0,
        v_down_mps=-v * math.sin(g),
        pitch_deg=gamma_deg + 3.0,
        roll_deg=0.0,
        nx_g=math.sin(g),
        a_north_mps2=0.0,
        a_east_mps2=0.0,
        stamp_s=dict.fromkeys(base.stamp_s, now_s),
    )


class StepSide:
    """Synthetic SimSide: level flight at 50 Hz, a gamma step every ``interval_s``.

    ``steps`` holds (monotonic time of the publish, gamma after the step) per step.
    """

    def __init__(self, count: int, interval_s: float, seed: int = 1) -> None:
        self.count = count
        self.interval_s = interval_s
        self.steps: list[tuple[float, float]] = []
        self._rng = random.Random(seed)
        self._published = 0

    async def open(self) -> None:
        """Nothing to take: the steps are made here."""

    def rate(self) -> float:
        return 1.0

    def stats(self) -> dict[str, object]:
        return {"published": self._published, "steps": len(self.steps)}

    async def run(self, publish: Publish) -> None:
        loop = asyncio.get_running_loop()
        t0 = loop.time()
        gamma = GAMMAS_DEG[0]
        next_step = t0 + WARMUP_S
        while len(self.steps) < self.count:
            now = loop.time()
            if now >= next_step:
                # Land the step between two ticks, at a random phase of the link's period.
                await asyncio.sleep(self._rng.uniform(0.0, TICK_S))
                gamma = GAMMAS_DEG[1] if gamma == GAMMAS_DEG[0] else GAMMAS_DEG[0]
                now = loop.time()
                self.steps.append((time.monotonic(), gamma))
                next_step += self.interval_s
            publish(level_state(now - t0, now, gamma))
            self._published += 1
            await asyncio.sleep(TICK_S)


class ProbeLink(TcuLink):
    """The real TcuLink, remembering when each frame was submitted (monotonic, frame)."""

    def __init__(self, endpoint: Endpoint, **kwargs: Any) -> None:
        super().__init__(endpoint, **kwargs)
        self.submits: list[tuple[float, TactileFrame]] = []

    def submit(self, frame: TactileFrame) -> None:
        self.submits.append((time.monotonic(), frame))
        super().submit(frame)


@dataclass(slots=True)
class _StampedPort:
    """A Port that remembers when each write was handed to it (monotonic, bytes)."""

    inner: Port
    writes: list[tuple[float, bytes]]

    @property
    def lost(self) -> asyncio.Future[BaseException | None]:
        return self.inner.lost

    def write(self, data: bytes) -> None:
        self.writes.append((time.monotonic(), data))
        self.inner.write(data)

    def pending_bytes(self) -> int:
        return self.inner.pending_bytes()

    def close(self) -> None:
        self.inner.close()


def _stamping(connector: Connector, writes: list[tuple[float, bytes]]) -> Connector:
    async def connect(on_data: DataCallback) -> Port:
        return _StampedPort(await connector(on_data), writes)

    return connect


# --- one run and its analysis ------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Sample:
    """One step, stamps in s (monotonic) from its publish; ``reached_s`` is the latency.

    ``wire_bytes``: the CMD_ALL's length as written (what a UART would clock out)."""

    submit_s: float
    write_s: float
    arrive_s: float
    motor_on_s: float
    reached_s: float
    wire_bytes: int
    target_rad_s: float  # the speed the device was driving the motor to
    from_rad_s: float  # the motor's true speed when switched on (0: at rest)

    def uart_s(self) -> float:
        """Time of the CMD_ALL on a 115200 8N1 line, s."""
        return self.wire_bytes * UART_BITS_PER_BYTE / UART_BAUD


def analyse(
    steps: list[tuple[float, float]],
    submits: list[tuple[float, TactileFrame]],
    writes: list[tuple[float, bytes]],
    events: list[dict[str, Any]],
) -> list[Sample]:
    """Match every step to its frame, write, arrival and motor events (see module doc)."""
    t0 = next(e["t"] for e in events if e["kind"] == "t0")
    sent: list[tuple[float, tuple[p.CmdAll, int]]] = []
    decoder = p.FrameDecoder()
    for t, data in writes:  # the link writes one encoded message at a time
        sent += [(t, (m, len(data))) for m in decoder.feed(data) if isinstance(m, p.CmdAll)]
    arrivals = [(float(e["t"]), e["on"]) for e in events if e["kind"] == "rx"]
    reached = [
        (t0 + e["on_ms"] / 1000.0, (e["motor"], t0 + e["ms"] / 1000.0, e))
        for e in events
        if e["kind"] == "reached"
    ]
    samples = []
    previous: TactileFrame | None = None
    for (t_pub, _), (t_next, _) in zip(steps, [*steps[1:], (math.inf, 0.0)], strict=True):
        frame = next((f for t, f in submits if t >= t_pub), None)
        if frame is None:
            break
        lit = [i for i, c in enumerate(frame.tactors) if c.active]
        new = [i for i in lit if previous is None or not previous.tactors[i].active]
        previous = frame
        if len(new) != 1:
            continue  # the first step (nothing to compare with) or an unexpected frame
        motor = new[0]
        t_sub = next((t for t, f in submits if t >= t_pub and f.tactors[motor].active), math.nan)
        t_wr, size = next(
            ((t, n) for t, (c, n) in sent if t >= t_sub and c.freq_dhz[motor] > 0), (math.nan, 0)
        )
        t_rx = next((t for t, on in arrivals if t >= t_wr and motor in on), math.nan)
        hit = next(((t, x) for t, x in reached if t >= t_rx - 2e-3 and x[0] == motor), None)
        if hit is None or not hit[1][1] < t_next:
            continue
        t_on, (_, t_hit, event) = hit
        stamps = (t_sub - t_pub, t_wr - t_pub, t_rx - t_pub, t_on - t_pub, t_hit - t_pub)
        samples.append(Sample(*stamps, size, event["target_rad_s"], event["from_rad_s"]))
    return samples


async def measure(
    command_rate_hz: float = 50.0, xbee: bool = False, count: int = 40, interval_s: float = 0.3
) -> list[Sample]:
    """Run the daemon against the probe TCU for ``count`` steps; the matched samples."""
    from tactile_hil.daemon import Daemon
    from tactile_hil.lifecycle import open_recorder
    from tactile_hil.logic.pipeline import build_pipeline
    from tactile_hil.settings import RunSettings

    with tempfile.TemporaryDirectory() as tmp:
        settings = RunSettings(command_rate_hz=command_rate_hz, live="off", record_dir=Path(tmp))
        # The daemon records, as `tactile-hil run` does.
        with contextlib.closing(open_recorder(settings)) as recorder:
            events_path = os.path.join(tmp, "events.jsonl")
            proc = spawn_probe(xbee, events_path)
            try:
                device_priority(proc.pid)  # the TCU (and its radio) as hardware: see the method
                path = await asyncio.to_thread(fake_tcu_pty, proc, PROBE_START_TIMEOUT_S)
                sim = StepSide(count, interval_s)
                daemon = Daemon(settings, build_pipeline(settings), sim, recorder)
                writes: list[tuple[float, bytes]] = []
                # As the daemon reaches --tcu fake-xbee (radio pacing), every write stamped.
                reach = url_endpoint((XBEE_PREFIX if xbee else "") + path)
                stamped = Endpoint(reach.url, _stamping(reach.connector, writes), reach.radio)
                link = ProbeLink(stamped, command_rate_hz=command_rate_hz)
                await daemon.run(link)
            finally:
                await asyncio.to_thread(stop_child, proc, 10.0)
        events = [json.loads(line) for line in Path(events_path).read_text().splitlines()]
    return analyse(sim.steps, link.submits, writes, events)


def _pct(values: list[float], q: float) -> float:
    """The q-quantile (0..1) by linear interpolation, in ms rounded to 0.1."""
    ordered = sorted(values)
    pos = q * (len(ordered) - 1)
    lo = math.floor(pos)
    hi = min(lo + 1, len(ordered) - 1)
    return round((ordered[lo] + (ordered[hi] - ordered[lo]) * (pos - lo)) * 1e3, 1)


def summarise(samples: list[Sample], prefix: str, uart: bool = False) -> dict[str, object]:
    """p50/p95 of the total and of every stage, in ms; ``uart`` adds each CMD_ALL's time
    on a 115200 wire to the link stage (and so to the total)."""
    if not samples:
        return {f"{prefix}_p95_ms": None, f"{prefix}_samples": 0}
    wire = [s.uart_s() if uart else 0.0 for s in samples]
    total = [s.reached_s + w for s, w in zip(samples, wire, strict=True)]
    stages = {
        "pipeline": [s.submit_s for s in samples],
        "command_wait": [s.write_s - s.submit_s for s in samples],
        "link": [s.arrive_s - s.write_s + w for s, w in zip(samples, wire, strict=True)],
        "device": [s.motor_on_s - s.arrive_s for s in samples],
        "spin_up": [s.reached_s - s.motor_on_s for s in samples],
    }
    out: dict[str, object] = {
        f"{prefix}_p50_ms": _pct(total, 0.5),
        f"{prefix}_p95_ms": _pct(total, 0.95),
        f"{prefix}_max_ms": round(max(total) * 1e3, 1),
        f"{prefix}_samples": len(samples),
    }
    for name, values in stages.items():
        out[f"{prefix}_{name}_p50_ms"] = _pct(values, 0.5)
        out[f"{prefix}_{name}_p95_ms"] = _pct(values, 0.95)
    return out


def bench_figures(count: int = 40) -> dict[str, object]:
    """Sim-to-skin figures: serial (pty, and with 115200 baud added) at 50 and 100 Hz
    commands, and over the emulated XBee pair at 50 Hz (about 45 s of wall time)."""
    serial50 = asyncio.run(measure(50.0, count=count))
    serial100 = asyncio.run(measure(100.0, count=count))
    xbee50 = asyncio.run(measure(50.0, xbee=True, count=count))
    out: dict[str, object] = {"sim_to_skin_command_rate_hz": 50.0}
    if serial50:
        out["sim_to_skin_wire_ms_at_115200"] = round(serial50[0].uart_s() * 1e3, 2)
    out.update(summarise(serial50, "sim_to_skin"))
    out.update(summarise(serial50, "sim_to_skin_115200", uart=True))
    out.update(summarise(serial100, "sim_to_skin_100hz_115200", uart=True))
    out.update(summarise(xbee50, "sim_to_skin_xbee"))
    out["method"] = (
        "real Daemon (pipeline, TcuLink) in the bench process with a synthetic 50 Hz source "
        "stepping gamma -4/+4 deg at a random phase every 0.3 s (the display moves between "
        "tactors 6 and 1); fake TCU parts in a child process on a pty with a probe on the "
        "16-motor bank; CLOCK_MONOTONIC stamps from the state's publish to the newly lit "
        "motor's true speed reaching 90% of its target (2*pi*112 Hz, from rest); the "
        "_115200 figures add the CMD_ALL's 115200 8N1 wire time a pty does not have; "
        "device time is whole ms floored, so the device stage reads about -0.5 ms where a "
        "real TCU's next-tick wait adds +0.5 ms; the probe process (the TCU, and the XBee "
        "pair's radios) runs SCHED_FIFO 1 where the system allows it, as hardware that the "
        "host's load does not hold back (the daemon keeps the normal policy)"
    )
    return out


def main(argv: list[str] | None = None) -> int:
    """Print the figures as JSON."""
    parser = argparse.ArgumentParser(prog="latency-bench", description=__doc__)
    parser.add_argument("--count", type=int, default=40, help="steps per configuration")
    args = parser.parse_args(argv)
    from tactile_hil.logs import configure_logging

    configure_logging(level="warning")  # the daemon's link events would mix with the JSON
    print(json.dumps(bench_figures(args.count), indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
