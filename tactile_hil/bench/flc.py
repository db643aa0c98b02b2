"""FLC benchmark figures: ``python -m tactile_hil.bench.flc`` prints them as JSON.

Every input is distinct (scikit-fuzzy's result cache would otherwise serve repeats ~50x
faster). Single-evaluation timings of the compiled build and of scikit-fuzzy's stock
``compute()`` are interleaved in rounds, so a noisy machine slows both alike and the ratio
stays meaningful. Agreement is against scikit-fuzzy's array mode on 10,000 inputs, of
which 700 sit on the hard places (limit ramps, breakpoints, universe edges, clamping).
Takes ~20-30 s on 2 cores, most of it scikit-fuzzy (~2 ms per array-mode evaluation,
spread over the cores in worker processes). The compiled ``evaluate`` is also timed against
``evaluate_python`` (the same tables in Python), back to back and each call after the idle
wait of a daemon fed at 100 Hz, alternating.
"""

from __future__ import annotations

import json
import os
import statistics
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np
from numpy.typing import NDArray

from tactile_hil.bench.pipeline import PACED_GAP_S
from tactile_hil.logic.flc.compiled import CompiledFlc
from tactile_hil.logic.flc.definition import FlcDefinition, load_flc
from tactile_hil.model import FlcInputs

GAMMA_MARKS = (-10, -8, -7, -6, -5, -4, -3, -1.85, -0.7, 0, 0.7, 1.85, 3, 4, 5, 6, 7, 8, 10)
TURN_MARKS = (-8, -7, -6, -5, -4, -3, -2, -1.35, -0.7, 0, 0.7, 1.35, 2, 3, 4, 5, 6, 7, 8)
LIMIT_MARKS = (0.0, 0.6, 0.75, 0.9, 1.0)


def agreement_inputs(rng: np.random.Generator, n_random: int) -> NDArray[np.float64]:
    """(700 + n_random, 6) inputs in FlcInputs order: hard places first, then uniform ones.

    400 rows with every limit in or near its 0.6-0.9 ramp, 200 on breakpoints and edges,
    100 outside the universes (clamped), then gamma U[-10, 10], turn U[-8, 8], limits U[0, 1].
    """
    ramps = np.column_stack(
        [rng.uniform(-10, 10, 400), rng.uniform(-8, 8, 400), rng.uniform(0.55, 0.95, (400, 4))]
    )
    marks = np.column_stack(
        [
            rng.choice(GAMMA_MARKS, 200),
            rng.choice(TURN_MARKS, 200),
            rng.choice(LIMIT_MARKS, (200, 4)),
        ]
    )
    outside = np.column_stack(
        [rng.uniform(-40, 40, 100), rng.uniform(-30, 30, 100), rng.uniform(-0.5, 1.5, (100, 4))]
    )
    uniform = np.column_stack(
        [
            rng.uniform(-10, 10, n_random),
            rng.uniform(-8, 8, n_random),
            rng.uniform(0, 1, (n_random, 4)),
        ]
    )
    return np.vstack([ramps, marks, outside, uniform])


def _reference_rows(rows: NDArray[np.float64]) -> NDArray[np.float64]:
    """scikit-fuzzy outputs for ``rows`` (runs in a worker process: one build per chunk)."""
    from tactile_hil.logic.flc.reference import ReferenceFlc

    return ReferenceFlc(load_flc()).evaluate_batch(rows)


def _as_inputs(rows: NDArray[np.float64]) -> list[FlcInputs]:
    return [FlcInputs(*(float(v) for v in row)) for row in rows]


def _interleaved_times(
    flc: CompiledFlc, defn: FlcDefinition, rng: np.random.Generator, rounds: int, skf_n: int
) -> dict[str, list[float]]:
    """Per-call µs of the compiled FLC and of stock scikit-fuzzy, wall and thread CPU,
    measured in ``rounds`` interleaved rounds on distinct inputs."""
    from skfuzzy import control as ctrl  # ~0.4 s import: only the benchmark pays it

    from tactile_hil.logic.flc.reference import build_system

    per_round = 4000
    pool = _as_inputs(agreement_inputs(rng, rounds * per_round))
    skf_pool = _as_inputs(agreement_inputs(rng, rounds * skf_n)[700:])
    stock = ctrl.ControlSystemSimulation(build_system(defn, frozen_order=False))
    names = [(name, var.source) for name, var in defn.inputs.items()]

    # Wall time (perf_counter) for the latency figures; thread CPU time as well, because
    # on a loaded machine a ~20 ms scikit-fuzzy call is preempted far more often than a
    # ~10 us one, which inflates a wall-clock ratio. The speed-up uses CPU time (its
    # clock costs ~0.8 us per reading, charged to the compiled side: conservative).
    out: dict[str, list[float]] = {"ours": [], "ours_cpu": [], "theirs": [], "theirs_cpu": []}
    wall, cpu = time.perf_counter_ns, time.thread_time_ns
    for r in range(rounds):
        for inputs in pool[r * per_round : (r + 1) * per_round]:
            c0 = cpu()
            t0 = wall()
            flc.evaluate(inputs)
            t1 = wall()
            c1 = cpu()
            out["ours"].append((t1 - t0) / 1e3)
            out["ours_cpu"].append((c1 - c0) / 1e3)
        for inputs in skf_pool[r * skf_n : (r + 1) * skf_n]:
            c0 = cpu()
            t0 = wall()
            for name, source in names:
                stock.input[name] = getattr(inputs, source)
            stock.compute()
            _ = stock.output["vertical"], stock.output["side"], stock.output["freq"]
            t1 = wall()
            c1 = cpu()
            out["theirs"].append((t1 - t0) / 1e3)
            out["theirs_cpu"].append((c1 - c0) / 1e3)
    return out


def _nothing(inputs: FlcInputs) -> None:
    """The floor of a timed call: what the clock and a Python call cost by themselves."""


def _against_python(
    flc: CompiledFlc, rng: np.random.Generator, rounds: int, paced_calls: int
) -> dict[str, list[float]]:
    """Thread CPU µs per call of ``evaluate``, ``evaluate_python`` and a no-op (the floor) on
    the same inputs: back to back in ``rounds`` alternating rounds, then ``paced_calls`` calls
    of each, every one after a PACED_GAP_S sleep (cold caches, as in the daemon), in turn."""
    per_round = 4000
    pool = _as_inputs(agreement_inputs(rng, max(rounds * per_round, paced_calls))[700:])
    calls = (("c", flc.evaluate), ("py", flc.evaluate_python), ("floor", _nothing))
    out: dict[str, list[float]] = {key + kind: [] for key, _ in calls for kind in ("", "_paced")}
    cpu = time.thread_time_ns
    for r in range(rounds):
        for key, evaluate in calls:
            for inputs in pool[r * per_round : (r + 1) * per_round]:
                c0 = cpu()
                evaluate(inputs)
                out[key].append((cpu() - c0) / 1e3)
    for i, inputs in enumerate(pool[:paced_calls]):
        for key, evaluate in calls[i % 3 :] + calls[: i % 3]:
            time.sleep(PACED_GAP_S)
            c0 = cpu()
            evaluate(inputs)
            out[f"{key}_paced"].append((cpu() - c0) / 1e3)
    return out


def _batch_rates(flc: CompiledFlc, rng: np.random.Generator) -> list[float]:
    batch = agreement_inputs(rng, 10_000)[700:]
    rates = []
    for _ in range(5):
        start_s = time.perf_counter()
        flc.evaluate_batch(batch)
        rates.append(len(batch) / (time.perf_counter() - start_s))
    return rates


def _worst_diff(flc: CompiledFlc, check: NDArray[np.float64]) -> NDArray[np.float64]:
    """Largest |compiled - scikit-fuzzy| per output over ``check``."""
    # The reference is ~2 ms per row: spread it over the cores.
    workers = max(1, min(4, os.cpu_count() or 1))
    with ProcessPoolExecutor(max_workers=workers) as pool_exec:
        ref = np.vstack(list(pool_exec.map(_reference_rows, np.array_split(check, workers))))
    worst: NDArray[np.float64] = np.abs(flc.evaluate_batch(check) - ref).max(axis=0)
    return worst


def bench_figures(
    rounds: int = 5, skfuzzy_per_round: int = 30, agreement_random: int = 9_300
) -> dict[str, object]:
    """Latency, throughput, speed-up over scikit-fuzzy and agreement of the compiled FLC
    (on the fixed ramps and marks plus ``agreement_random`` random inputs)."""
    defn: FlcDefinition = load_flc()
    flc = CompiledFlc(defn)
    rng = np.random.default_rng(20261213)
    t = _interleaved_times(flc, defn, rng, rounds, skfuzzy_per_round)
    rates = _batch_rates(flc, rng)
    check = agreement_inputs(rng, agreement_random)
    worst = _worst_diff(flc, check)
    vs = _against_python(flc, rng, rounds, paced_calls=60 * rounds)  # after: same checks
    med = statistics.median
    return {
        "flc_single_median_us": round(med(t["ours"]), 2),
        "flc_single_p99_us": round(float(np.percentile(t["ours"], 99)), 2),
        "flc_single_cpu_median_us": round(med(t["ours_cpu"]), 2),
        "flc_python_cpu_median_us": round(med(vs["py"]), 2),
        "flc_speedup_vs_python": round(med(vs["py"]) / med(vs["c"]), 2),
        "flc_paced_cpu_median_us": round(med(vs["c_paced"]), 2),
        "flc_python_paced_cpu_median_us": round(med(vs["py_paced"]), 2),
        "flc_paced_speedup_vs_python": round(med(vs["py_paced"]) / med(vs["c_paced"]), 2),
        "flc_floor_cpu_median_us": round(med(vs["floor"]), 2),
        "flc_paced_floor_cpu_median_us": round(med(vs["floor_paced"]), 2),
        "flc_batch_per_s": round(med(rates)),
        "flc_skfuzzy_median_us": round(med(t["theirs"])),
        "flc_skfuzzy_cpu_median_us": round(med(t["theirs_cpu"])),
        "flc_speedup_vs_skfuzzy": round(med(t["theirs_cpu"]) / med(t["ours_cpu"])),
        "flc_speedup_vs_skfuzzy_wall": round(med(t["theirs"]) / med(t["ours"])),
        "flc_max_abs_diff": float(max(worst[0], worst[1])),
        "flc_max_abs_diff_freq_hz": float(worst[2]),
        "flc_agreement_n": len(check),
        "method": (
            "compiled: single path in C (_core.c) on flat tables built in Python (bisect "
            "fuzzification over precomputed linear pieces, rules as OR-of-ANDs filed under "
            "their most selective literal, exact continuous centroid from per-term and "
            "overlap piecewise-polynomial area/moment tables via max-min inclusion-exclusion); "
            "numpy batch path on the same tables. Speed-up is against stock scikit-fuzzy 0.5 "
            "(set inputs, compute(), read outputs) on distinct inputs, interleaved in "
            f"{rounds} rounds, as a ratio of median thread CPU times (the _wall figure: of "
            "wall-clock medians); agreement against scikit-fuzzy array mode (frozen rule "
            "order, identical outputs). flc_python_*: evaluate_python, the same arithmetic in "
            "Python, per call in thread CPU time against evaluate on the same inputs, back to "
            f"back in {rounds} alternating rounds of 4000, and flc_*paced*: {60 * rounds} "
            f"calls of each, every call after a {PACED_GAP_S * 1e3:g} ms sleep as in a daemon "
            "fed at 100 Hz (cold caches), in turn; flc_*floor*: a no-op function timed the "
            "same way beside them (the clock and a Python call)."
        ),
    }


if __name__ == "__main__":
    print(json.dumps(bench_figures(), indent=2))
