"""Benchmark of the logic pipeline per tick, on recorded flight data."""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from tactile_hil.model import AircraftState
from tactile_hil.settings import RunSettings

METHOD = """JSBSim flies the paper's manoeuvre on the c172p and the states are sampled at
100 Hz of simulated time (stamped so every field is fresh); the whole pipeline (flight
data, envelope, compiled FLC, patterns) then runs once per state, each call timed with
perf_counter_ns. Figures are the median and p99 over all ticks after a warm-up pass.
tick_paced_cpu_us_median: the same pipeline, each of PACED_TICKS ticks after a sleep of
PACED_GAP_S as in a daemon fed at 100 Hz, timed in CPU time of the thread
(thread_time_ns); tick_paced_ratio is that over the back-to-back median: what a wake-up
from idle costs the same work on this machine (cold caches after the idle CPU; on the
2-core VMs measured here about 5x), the reason a daemon's CPU share is several times its
work at full speed."""

TICKS = 10_000
RATE_HZ = 100.0
PACED_TICKS = 300
PACED_GAP_S = 0.01


def recorded_states(n: int = TICKS, rate_hz: float = RATE_HZ) -> list[AircraftState]:
    """``n`` states of the paper's manoeuvre at ``rate_hz`` (repeating the flight if needed)."""
    from tactile_hil.config.aircraft import load_aircraft
    from tactile_hil.sim.jsbsim_flight import JsbsimFlight
    from tactile_hil.sim.scenario import load_scenario

    aircraft, scenario = load_aircraft("c172p"), load_scenario("paper")
    states: list[AircraftState] = []
    while len(states) < n:
        flight = JsbsimFlight(aircraft, scenario)
        next_t = 0.0
        while not flight.done and len(states) < n:
            flight.step()
            if flight.sim_time_s >= next_t:
                # Stamped with a continuous clock so a repeated flight stays fresh.
                states.append(flight.state(len(states) / rate_hz))
                next_t += 1.0 / rate_hz
    return states


def bench_figures() -> dict[str, Any]:
    from tactile_hil.logic.pipeline import build_pipeline

    states = recorded_states()
    pipeline = build_pipeline(RunSettings())
    for i, s in enumerate(states[:500]):  # warm-up: caches, branch history
        pipeline.step(s, i / RATE_HZ, 0.0)
    pipeline = build_pipeline(RunSettings())
    times = np.empty(len(states), dtype=np.int64)
    clock = time.perf_counter_ns
    for i, s in enumerate(states):
        t0 = clock()
        pipeline.step(s, i / RATE_HZ, 0.0)
        times[i] = clock() - t0
    us = times / 1000.0
    paced = np.empty(PACED_TICKS, dtype=np.int64)
    cpu = time.thread_time_ns
    pipeline = build_pipeline(RunSettings())  # the flight from its start again
    for i, s in enumerate(states[:PACED_TICKS]):
        time.sleep(PACED_GAP_S)
        t0 = cpu()
        pipeline.step(s, i / RATE_HZ, 0.0)
        paced[i] = cpu() - t0
    paced_us = float(np.median(paced)) / 1000.0
    return {
        "tick_median_us": round(float(np.median(us)), 1),
        "tick_paced_cpu_us_median": round(paced_us, 1),
        "tick_paced_ratio": round(paced_us / float(np.median(us)), 2),
        "tick_p99_us": round(float(np.percentile(us, 99)), 1),
        "tick_count": len(states),
        "method": " ".join(METHOD.split()),
    }
