"""Benchmark figures of the tactor area, for `tactile-hil bench`.

* ``tactor_bank_realtime_factor``: simulated seconds per wall-clock second for 16 motors
  (switch-hold, default encoder, the paper's gains) playing 50 ms pulses on/off at 700 rad/s
  on half of the motors and a constant 1000 rad/s on the other half; target ≥ 10.
* ``fake_tcu_realtime_factor``: the same for the fake TCU's device core (rhythm scheduler,
  watchdog, fault tracking, telemetry every 20 ms) with its 16-motor bank, fed a CMD_ALL
  every 20 ms as the daemon's TcuLink does (plant at the fake TCU's 10 kHz): all 16 motors
  in the display rhythm (50 ms on, 200 ms off) at frequencies spread over the motor band;
  target ≥ 40 (so that a machine three times slower still clears 10).
  ``fake_tcu_realtime_factor_all_on``: the worst case, all 16 in the envelope alert rhythm
  (150/50 ms) at the top of the band, so no motor ever comes to rest.
* ``tactor_<figure>`` and ``tactor_<figure>_ideal``: the 0 → 700 rad/s step of switch-hold
  with the default encoder and with an ideal speed sensor (see tactile_hil.tactor.step).
"""

from __future__ import annotations

import time

import numpy as np

from tactile_hil.fake_tcu.device import PLANT_SUBSTEPS, TcuDevice
from tactile_hil.model import Cue, TactileFrame, TactorCommand
from tactile_hil.tactor.bank import TactorBank
from tactile_hil.tactor.limits import reachable_band_hz
from tactile_hil.tactor.params import load_tactor_params
from tactile_hil.tactor.step import run_step
from tactile_hil.tcu import protocol as p
from tactile_hil.tcu.values import encode_command

COMMAND_PERIOD_MS = 20  # the daemon's TcuLink sends the newest frame at 50 Hz

FIGURES = ("t63_ms", "ts2_ms", "overshoot_pct", "v_peak", "steady_error_pct", "ts2_bound_ms")


def realtime_factor(sim_s: float = 2.0) -> float:
    """Simulated time over the CPU time of this process for a 16-motor bank (best of three).

    CPU time rather than wall time: the machine is shared, and what the fake TCU needs is
    its own cost per simulated second.
    """
    params = load_tactor_params()
    pulse = np.array([700.0] * 8 + [1000.0] * 8)
    rest = np.array([0.0] * 8 + [1000.0] * 8)
    best = np.inf
    for _ in range(3):
        bank = TactorBank(params, n=16)
        start = time.process_time()
        for k in range(int(sim_s / 0.05)):
            bank.advance(pulse if k % 2 == 0 else rest, 0.05)
        best = min(best, time.process_time() - start)
    return sim_s / best


def _frames() -> tuple[TactileFrame, TactileFrame]:
    """The display frame (16 motors, 50/200 ms, spread over the band) and the envelope alert."""
    low, high = reachable_band_hz(load_tactor_params(), 0.05)
    display = tuple(TactorCommand(low + (high - low) * i / 15, 50, 200) for i in range(16))
    alert = (TactorCommand(high, 150, 50),) * 16
    return (
        TactileFrame(0.0, display, Cue.DISPLAY),
        TactileFrame(0.0, alert, Cue.ALERT_ENVELOPE),
    )


def device_realtime_factor(frame: TactileFrame, sim_s: float = 2.0) -> float:
    """Simulated time over process CPU time of the fake TCU's device core (best of five),
    armed and fed ``frame`` as a CMD_ALL every COMMAND_PERIOD_MS of device time."""
    params = load_tactor_params()
    wire = [encode_command(frame, seq) for seq in range(256)]  # the host's work: not timed
    best = np.inf
    for _ in range(5):  # best of five: the other jobs on a shared machine only add time
        device = TcuDevice(TactorBank(params, n=16, substeps=PLANT_SUBSTEPS))
        device.feed(p.encode(p.Arm(0, True, 0)))
        start = time.process_time()
        for k in range(round(sim_s * 1000 / COMMAND_PERIOD_MS)):
            device.feed(wire[k & 0xFF])
            device.advance_to((k + 1) * COMMAND_PERIOD_MS)
        best = min(best, time.process_time() - start)
    return sim_s / best


def bench_figures() -> dict[str, object]:
    """All tactor figures as one flat dict (JSON-ready; None for a step that never settled)."""
    params = load_tactor_params()
    display, alert = _frames()
    out: dict[str, object] = {
        "tactor_bank_realtime_factor": round(realtime_factor(), 2),
        "fake_tcu_realtime_factor": round(device_realtime_factor(display), 2),
        "fake_tcu_realtime_factor_all_on": round(device_realtime_factor(alert), 2),
    }
    out["tactor_marks_per_rev"] = params.marks_per_rev
    out["method"] = (
        "realtime factors: simulated seconds over this process's CPU time (time.process_time: "
        "other jobs on a shared machine do not count), best of three (bank) or five (fake "
        "TCU); tactor_bank_realtime_factor: a 16-motor TactorBank (switch-hold, default "
        "encoder) with 50 ms pulses at 700 rad/s on 8 motors, 1000 rad/s on the others; "
        "fake_tcu_realtime_factor: the fake TCU's TcuDevice (rhythm scheduler, watchdog, "
        "faults, telemetry every 20 ms, plant at 10 kHz) armed and fed a CMD_ALL every 20 ms "
        "of device time, 16 motors in the display rhythm (50/200 ms) spread over the band; "
        "_all_on: all 16 in the envelope alert rhythm (150/50 ms) at the band's top; "
        "tactor_*: the 0 -> 700 rad/s step of switch-hold (tactile_hil.tactor.step)"
    )
    for suffix, marks in (("", None), ("_ideal", 0)):
        figures = run_step(params, 700.0, "switch-hold", marks).as_dict()
        for name in FIGURES:
            out[f"tactor_{name}{suffix}"] = figures[name]
    return out


if __name__ == "__main__":
    import json

    print(json.dumps(bench_figures(), indent=1))
