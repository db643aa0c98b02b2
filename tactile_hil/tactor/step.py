"""Step response of one tactor and its figures (what `tactile-hil tactor step` prints).

Figures, for a step from rest to ``target_rad_s`` on the true (plant) speed sampled at 20 kHz:

* ``t63_ms``: first time at 63.2 % of the target;
* ``ts2_ms``: 2 % settling time (after it, the speed stays within ±2 % of the target);
* ``overshoot_pct``: (peak − target)/target; at 700 rad/s the gravity ripple of eq 3 alone
  gives about 0.7 % (``ripple_pct`` is half the steady peak-to-peak, for comparison);
* ``v_peak``: highest drive voltage; ``steady_error_pct``: mean of the last 50 ms vs target;
* ``ts2_bound_ms``/``t63_bound_ms``: the time-optimal bound under the supply voltage,
  t = τ ln(ω_max/(ω_max − ω)) for ω = 0.98 and 0.632 of the target (§5 of the physics note).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from tactile_hil.tactor.bank import BankTrace, TactorBank
from tactile_hil.tactor.control import PAPER_KI, PAPER_KP
from tactile_hil.tactor.params import TactorParams

STEADY_WINDOW_S = 0.05


@dataclass(frozen=True, slots=True)
class StepFigures:
    """Figures of one step response (see the module docstring); times in ms."""

    target_rad_s: float
    t63_ms: float
    ts2_ms: float
    overshoot_pct: float
    ripple_pct: float
    v_peak: float
    steady_error_pct: float
    ts2_bound_ms: float
    t63_bound_ms: float

    def as_dict(self) -> dict[str, float | None]:
        """Rounded figures; a time that never happened (no settling) is None (JSON null)."""
        return {
            key: round(value, 3) if math.isfinite(value) else None
            for key, value in asdict(self).items()
        }


def step_response(
    params: TactorParams,
    target_rad_s: float = 700.0,
    controller: int | str = 3,
    marks_per_rev: int | None = None,
    kp: float = PAPER_KP,
    ki: float = PAPER_KI,
    duration_s: float = 0.3,
    model: TactorParams | None = None,
    theta0_rad: float = 0.0,
) -> BankTrace:
    """Run one motor from rest with a constant target on the in-process TactorBank."""
    bank = TactorBank(
        params,
        n=1,
        marks_per_rev=marks_per_rev,
        controller=controller,
        kp=kp,
        ki=ki,
        model=model,
        theta0_rad=theta0_rad,
    )
    return bank.trace(np.array([target_rad_s]), duration_s)


def step_figures(params: TactorParams, trace: BankTrace, target_rad_s: float) -> StepFigures:
    """Figures of motor 0 of ``trace`` for a step to ``target_rad_s`` (rad/s, > 0)."""
    t = trace.t_s
    w = trace.true_rad_s[:, 0]
    reached = np.nonzero(w >= 0.632 * target_rad_s)[0]
    t63 = t[reached[0]] if reached.size else np.inf
    outside = np.nonzero(np.abs(w - target_rad_s) > 0.02 * target_rad_s)[0]
    if outside.size == 0:
        ts2 = 0.0
    elif outside[-1] + 1 < t.size:
        ts2 = float(t[outside[-1] + 1])
    else:
        ts2 = np.inf
    tail = w[t >= t[-1] - STEADY_WINDOW_S]
    return StepFigures(
        target_rad_s=target_rad_s,
        t63_ms=float(t63) * 1e3,
        ts2_ms=ts2 * 1e3,
        overshoot_pct=float(w.max() - target_rad_s) / target_rad_s * 100.0,
        ripple_pct=float(tail.max() - tail.min()) / 2.0 / target_rad_s * 100.0,
        v_peak=float(trace.drive_v.max()),
        steady_error_pct=float(tail.mean() - target_rad_s) / target_rad_s * 100.0,
        ts2_bound_ms=params.time_to_speed_s(0.98 * target_rad_s) * 1e3,
        t63_bound_ms=params.time_to_speed_s(0.632 * target_rad_s) * 1e3,
    )


def run_step(
    params: TactorParams,
    target_rad_s: float = 700.0,
    controller: int | str = 3,
    marks_per_rev: int | None = None,
    kp: float = PAPER_KP,
    ki: float = PAPER_KI,
    duration_s: float = 0.3,
) -> StepFigures:
    """:func:`step_response` and :func:`step_figures` in one call."""
    trace = step_response(params, target_rad_s, controller, marks_per_rev, kp, ki, duration_s)
    return step_figures(params, trace, target_rad_s)
