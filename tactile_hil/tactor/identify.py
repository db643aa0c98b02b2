"""Identification of eq 3's constants from two open-loop logs (paper eqs 4-7, eq 7 corrected).

Logs (the bench's measurements; here produced by the emulated plant, :func:`record_logs`):

* a **step log**: a constant voltage V_s applied from rest, speed and current recorded;
* a **start log**: a slow voltage ramp from 0, the current at which the motor starts turning.

From them:

* R = V_s / i(0+) (at rest there is no back-EMF and eq 3 has no inductance);
* ω_ss, i_ss: means over the last ``STEADY_FRACTION`` of the step log;
* K_T = (V_s − R i_ss)/ω_ss                          (eq 4)
* c = i_s K_T, i_s the current at break-away          (eq 5)
* b = (i_ss K_T − c sign ω_ss)/ω_ss                   (eq 6)
* τ from a least-squares fit of ln(1 − ω/ω_ss) = −t/τ between 10 % and 80 % of ω_ss;
* J = τ (K_T² + R b)/R                                (eq 7 as corrected: the printed
  (τ K_T² + R b)/R is not in kg m²).

Gravity (m g r sin θ) is not identifiable from these logs; it makes the start current depend
on the rest angle by ± m g r / K_T, so start at θ = 0 (mass at the bottom) or average angles.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tactile_hil.tactor.params import TactorParams
from tactile_hil.tactor.plant import FloatArray, TactorPlant

STEADY_FRACTION = 0.25
START_THRESHOLD_RAD_S = 0.0  # any motion counts as "started" (a bench log: the first edge)


@dataclass(frozen=True, slots=True)
class MotorLog:
    """One open-loop recording: time (s), applied voltage (V), speed (rad/s), current (A)."""

    t_s: FloatArray
    v: FloatArray
    omega_rad_s: FloatArray
    current_a: FloatArray


@dataclass(frozen=True, slots=True)
class Identified:
    """Identified constants of eq 3, SI units (see the module docstring)."""

    r_ohm: float
    k_t_nm_per_a: float
    c_nm: float
    b_nm_s: float
    tau_s: float
    j_kg_m2: float
    omega_ss_rad_s: float
    i_ss_a: float
    i_start_a: float


def _record(params: TactorParams, volts: FloatArray, period_s: float) -> MotorLog:
    plant = TactorPlant(params, 1, period_s, substeps=10)
    t, v, w = [0.0], [float(volts[0])], [0.0]
    for k, volt in enumerate(volts):
        plant.run_period(np.array([volt]))
        t.append((k + 1) * period_s)
        v.append(float(volts[min(k + 1, volts.size - 1)]))
        w.append(float(plant.omega_rad_s[0]))
    v_arr, w_arr = np.array(v), np.array(w)
    current = (v_arr - params.k_t_nm_per_a * w_arr) / params.r_ohm
    return MotorLog(np.array(t), v_arr, w_arr, current)


def record_logs(
    params: TactorParams,
    v_step: float = 3.0,
    step_s: float = 0.4,
    ramp_v_per_s: float = 2.0,
) -> tuple[MotorLog, MotorLog]:
    """Step log and start log of the emulated motor ``params`` (sampled at 10 kHz)."""
    period = 1e-4
    step = _record(params, np.full(int(step_s / period), v_step), period)
    samples = int(params.v_supply_v / ramp_v_per_s / period)
    ramp = np.arange(samples, dtype=np.float64) * (ramp_v_per_s * period)
    return step, _record(params, ramp, period)


def identify(step: MotorLog, start: MotorLog) -> Identified:
    """Apply eqs 4-7 to a step log and a start log. Raises ValueError if a log is unusable."""
    v_s = float(step.v[0])
    if step.current_a[0] <= 0.0:
        raise ValueError("the step log must start at rest with a positive current")
    r = v_s / float(step.current_a[0])
    tail = slice(int(step.t_s.size * (1.0 - STEADY_FRACTION)), None)
    omega_ss = float(step.omega_rad_s[tail].mean())
    i_ss = float(step.current_a[tail].mean())
    if omega_ss <= 0.0:
        raise ValueError("the motor did not turn in the step log")
    k_t = (v_s - r * i_ss) / omega_ss
    moving = np.nonzero(start.omega_rad_s > START_THRESHOLD_RAD_S)[0]
    if moving.size == 0:
        raise ValueError("the motor never started in the start log")
    # The current just before the first moving sample: the break-away current.
    i_start = float(start.current_a[max(moving[0] - 1, 0)])
    c = i_start * k_t
    b = (i_ss * k_t - c) / omega_ss
    frac = step.omega_rad_s / omega_ss
    fit = (frac > 0.1) & (frac < 0.8)
    slope = np.polyfit(step.t_s[fit], np.log(1.0 - frac[fit]), 1)[0]
    tau = -1.0 / float(slope)
    j = tau * (k_t**2 + r * b) / r
    return Identified(r, k_t, c, b, tau, j, omega_ss, i_ss, i_start)
