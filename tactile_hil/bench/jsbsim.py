"""Benchmark figures of the JSBSim side, and a recorder of state samples for other benches.

Timed here, never in tests: ``tactile-hil bench`` collects :func:`bench_figures`.
"""

from __future__ import annotations

import time

from tactile_hil.config.aircraft import AircraftConfig, load_aircraft
from tactile_hil.model import AircraftState
from tactile_hil.sim.jsbsim_flight import JsbsimFlight
from tactile_hil.sim.scenario import Scenario, load_scenario


def record_states(
    aircraft: AircraftConfig, scenario: Scenario, rate_hz: float, *, dt_s: float = 1.0 / 120.0
) -> list[AircraftState]:
    """Fly ``scenario`` to its end as fast as JSBSim goes and sample the state at ``rate_hz``.

    Each sample is stamped with its sim time (as if the daemon's clock ran with the sim).
    """
    flight = JsbsimFlight(aircraft, scenario, dt_s=dt_s)
    period_s = 1.0 / rate_hz
    samples = [flight.state(flight.sim_time_s)]
    next_s = period_s
    while not flight.done:
        flight.step()
        if flight.sim_time_s + 1e-9 >= next_s:
            samples.append(flight.state(flight.sim_time_s))
            next_s += period_s
    return samples


def realtime_factor(aircraft: AircraftConfig, scenario: Scenario) -> tuple[float, float]:
    """Fly ``scenario`` to its end: (simulated seconds per wall second, wall seconds)."""
    flight = JsbsimFlight(aircraft, scenario)
    start = time.perf_counter()
    while not flight.done:
        flight.step()
        flight.state(flight.sim_time_s)  # the daemon samples every step in jsbsim mode
    wall_s = time.perf_counter() - start
    return flight.sim_time_s / wall_s, wall_s


def bench_figures() -> dict[str, object]:
    """JSBSim real-time factor with the scripted pilot (c172p and f16, paper scenario)."""
    scenario = load_scenario("paper")
    figures: dict[str, object] = {}
    for name in ("c172p", "f16"):
        factor, wall_s = realtime_factor(load_aircraft(name), scenario)
        key = "jsbsim_realtime_factor" if name == "c172p" else f"jsbsim_realtime_factor_{name}"
        figures[key] = round(factor, 1)
        figures[f"jsbsim_wall_s_{name}"] = round(wall_s, 3)
    figures["jsbsim_scenario"] = scenario.name
    figures["jsbsim_sim_s"] = scenario.duration_s
    figures["jsbsim_dt_s"] = round(1.0 / 120.0, 6)
    figures["method"] = (
        "JsbsimFlight stepped at 120 Hz to the end of the paper scenario as fast as it goes, "
        "in this process; simulated seconds over wall seconds (perf_counter), per aircraft"
    )
    return figures
