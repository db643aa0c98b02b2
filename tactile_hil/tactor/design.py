"""Gains of the inverse-dynamics PI from a settling time (paper §3.2, eq 10).

With the corrected eq 8 the loop is ω̇ = u; eq 10 closes it as s² + k_p s + k_i. Critically
damped (ζ = 1): k_p = 2 ω_n, k_i = ω_n². The paper's "t_s = 4.7 ω_n" means t_s = 4.7/ω_n, and
that is a **5 %** settling time (ω_n t = 4.744 for a critically damped pair); the 2 % one is
5.834/ω_n. The paper's 26.44 ms gives ω_n = 177.8; its gains 354 / 31343 are ω_n = 177.04,
t_s = 26.55 ms.

Voltage check: under eq 10 the step response is ω = ω_r (1 − (1 + ω_n t) e^{−ω_n t}), and
the inverse law demands V = (ω + τ ω̇)/G + V_c; its peak must stay within the supply.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tactile_hil.tactor.params import TactorParams

TS5_FACTOR = 4.7  # the paper's t_s ω_n (exactly 4.744 for 5 %)
TS2_FACTOR = 5.834  # ω_n t at which a critically damped step stays within 2 %


@dataclass(frozen=True, slots=True)
class GainDesign:
    """Gains for a settling time and the eq 10 voltage demand at each target speed."""

    ts5_ms: float
    omega_n_rad_s: float
    kp: float  # 1/s
    ki: float  # 1/s²
    ts2_ms: float
    v_peak_by_target: dict[float, float]  # rad/s -> V (unclamped demand)
    feasible: bool  # every demand within [0, v_supply]


def eq10_peak_v(params: TactorParams, omega_n_rad_s: float, target_rad_s: float) -> float:
    """Peak of the eq 10 voltage demand for a step from rest to ``target_rad_s``, V."""
    t = np.linspace(0.0, 10.0 / omega_n_rad_s, 4001)
    x = omega_n_rad_s * t
    omega = target_rad_s * (1.0 - (1.0 + x) * np.exp(-x))
    omega_dot = target_rad_s * omega_n_rad_s * x * np.exp(-x)
    demand = (omega + params.tau_s * omega_dot) / params.gain_rad_s_per_v + params.v_friction_v
    return float(demand.max())


def design_gains(
    params: TactorParams, ts5_s: float, targets_rad_s: tuple[float, ...] = (700.0,)
) -> GainDesign:
    """Critically damped k_p, k_i for the 5 % settling time ``ts5_s`` (s, > 0)."""
    if ts5_s <= 0.0:
        raise ValueError("the settling time must be positive")
    omega_n = TS5_FACTOR / ts5_s
    peaks = {target: eq10_peak_v(params, omega_n, target) for target in targets_rad_s}
    return GainDesign(
        ts5_ms=ts5_s * 1e3,
        omega_n_rad_s=omega_n,
        kp=2.0 * omega_n,
        ki=omega_n**2,
        ts2_ms=TS2_FACTOR / omega_n * 1e3,
        v_peak_by_target=peaks,
        feasible=all(0.0 <= v <= params.v_supply_v for v in peaks.values()),
    )


def fastest_feasible(params: TactorParams, target_rad_s: float) -> GainDesign:
    """The shortest 5 % settling time whose eq 10 demand stays within the supply.

    Bisects on ω_n (the demand grows with it); raises ValueError if even a slow design
    needs more than the supply (the target is above the full-supply speed).
    """
    low, high = 1.0, 1e5
    if eq10_peak_v(params, low, target_rad_s) > params.v_supply_v:
        raise ValueError(f"{target_rad_s} rad/s is beyond the supply voltage")
    for _ in range(60):
        mid = math.sqrt(low * high)
        fits = eq10_peak_v(params, mid, target_rad_s) <= params.v_supply_v
        low, high = (mid, high) if fits else (low, mid)
    return design_gains(params, TS5_FACTOR / low, (target_rad_s,))
