"""Benchmark figures of the tactor area, for `tactile-hil bench` (DESIGN.md §7).

* ``tactor_bank_realtime_factor``: simulated seconds per wall-clock second for 16 motors
  (switch-hold, default encoder, the paper's gains) playing 50 ms pulses on/off at 700 rad/s
  on half of the motors and a constant 1000 rad/s on the other half; target ≥ 10.
* ``tactor_<figure>`` and ``tactor_<figure>_ideal``: the 0 → 700 rad/s step of switch-hold
  with the default encoder and with an ideal speed sensor (see tactile_hil.tactor.step).
"""

from __future__ import annotations

import time

import numpy as np

from tactile_hil.tactor.bank import TactorBank
from tactile_hil.tactor.params import load_tactor_params
from tactile_hil.tactor.step import run_step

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


def bench_figures() -> dict[str, object]:
    """All tactor figures as one flat dict (JSON-ready; None for a step that never settled)."""
    params = load_tactor_params()
    out: dict[str, object] = {"tactor_bank_realtime_factor": round(realtime_factor(), 2)}
    out["tactor_marks_per_rev"] = params.marks_per_rev
    for suffix, marks in (("", None), ("_ideal", 0)):
        figures = run_step(params, 700.0, "switch-hold", marks).as_dict()
        for name in FIGURES:
            out[f"tactor_{name}{suffix}"] = figures[name]
    return out


if __name__ == "__main__":
    import json

    print(json.dumps(bench_figures(), indent=1))
