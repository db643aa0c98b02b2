"""Speed controllers of the TCU, one 1 kHz update as a small pure function over N motors.

Controller ids are those of the PARAMS message (docs/protocol.md):

* 0 ``open-loop``: the model's steady-state voltage V = ω_ref/G + V_c.
* 1 ``eq9``: inverse dynamics (eq 8 corrected) + PI on the error, eq 9, as published.
* 2 ``eq10``: inverse dynamics + the modified PI of eq 10, as published.
* 3 ``switch-hold``: the project's controller (docs/tactor-control.md).

The corrected eq 8 inverse law, with the θ term omitted as in the paper's experiments
(the gravity torque depends on how the tactor is worn, which the TCU does not know):

    V = [(K_T² + R b) ω + R c sign ω + J R u] / K_T = (ω + τ u)/G + V_c sign ω

so that ω̇ = u. ``sign ω`` is taken as 1 whenever the motor is commanded to turn: a half-bridge
only drives forward, and at rest the friction must be overcome before ω becomes positive.

Controllers 1 and 2 keep the published laws without anti-windup, so that the issue's
figures (eq 9 overshoot and saturation, eq 10 wind-up in parameter set B) reproduce.
Every function here works on numpy arrays (one element per motor) and on 1-element arrays
for the reference vectors; the exact arithmetic is documented in docs/tactor-control.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from tactile_hil.tactor.params import TactorParams
from tactile_hil.tactor.plant import FloatArray

BoolArray = npt.NDArray[np.bool_]

CONTROLLERS: dict[str, int] = {"open-loop": 0, "eq9": 1, "eq10": 2, "switch-hold": 3}
PAPER_KP = 354.0  # 1/s, section 3.2 of the paper
PAPER_KI = 31343.0  # 1/s², section 3.2 of the paper
# Switch-hold's bound on k_p × measurement age (rad): a loop delay d costs about k_p d rad
# of the 76° phase margin at crossover (≈ k_p); 0.35 rad (20°) keeps about 56°. With the
# integral gain scaled by scale^1.5, this pair was the best of the sweep in
# docs/tactor-control.md (marks 1/4/8, seven parameter-error cases).
AGE_MARGIN = 0.35
KI_SCALE_POWER = 1.5  # documents scale * sqrt(scale) in _switch_hold


def controller_id(controller: int | str) -> int:
    """Map a PARAMS id or a name of :data:`CONTROLLERS` to the id; ValueError if unknown."""
    if isinstance(controller, str):
        if controller in CONTROLLERS:
            return CONTROLLERS[controller]
        if controller.isdigit():
            controller = int(controller)
        else:
            raise ValueError(f"unknown controller {controller!r}: one of {sorted(CONTROLLERS)}")
    if controller not in CONTROLLERS.values():
        raise ValueError(f"unknown controller id {controller}: 0..{len(CONTROLLERS) - 1}")
    return controller


@dataclass(frozen=True, slots=True)
class LawConstants:
    """Model constants a controller needs, from the nominal parameters, SI units."""

    inv_gain_v_s_per_rad: float  # 1/G
    v_friction_v: float  # V_c
    tau_s: float  # τ
    v_max_v: float  # supply
    dt_s: float  # control period
    decay: float  # e^{−dt/τ}: one-period decay of the plant

    @classmethod
    def from_params(cls, params: TactorParams, dt_s: float) -> LawConstants:
        return cls(
            inv_gain_v_s_per_rad=1.0 / params.gain_rad_s_per_v,
            v_friction_v=params.v_friction_v,
            tau_s=params.tau_s,
            v_max_v=params.v_supply_v,
            dt_s=dt_s,
            decay=math.exp(-dt_s / params.tau_s),
        )


@dataclass(frozen=True, slots=True)
class LawState:
    """Per-motor controller memory (arrays of one element per motor).

    ``integ``: the integral of eq 9/10 (rad), or for switch-hold the integral of the error
    while holding (the learned model correction, kept across pulses).
    ``hold``: 1.0 while switch-hold is holding, 0.0 while it is switching.
    ``ref_rad_s``: the target of the previous update (a change restarts the switch).
    ``drive_v``: the voltage of the previous update; ``omega_hat_rad_s``: switch-hold's speed
    estimate at the previous update.
    """

    integ: FloatArray
    hold: FloatArray
    ref_rad_s: FloatArray
    drive_v: FloatArray
    omega_hat_rad_s: FloatArray

    @classmethod
    def zeros(cls, n: int) -> LawState:
        return cls(*(np.zeros(n) for _ in range(5)))


def _inverse_v(k: LawConstants, omega: FloatArray, u: FloatArray) -> FloatArray:
    """Corrected eq 8 without the θ term: V = (ω + τ u)/G + V_c (motor commanded on)."""
    result: FloatArray = (omega + k.tau_s * u) * k.inv_gain_v_s_per_rad + k.v_friction_v
    return result


def law_step(
    controller: int,
    kp: float,
    ki: float,
    k: LawConstants,
    target_rad_s: FloatArray,
    measured_rad_s: FloatArray,
    age_s: FloatArray,
    state: LawState,
) -> tuple[FloatArray, LawState]:
    """One control update: drive voltages in [0, v_max] (V) and the next state.

    ``measured_rad_s`` is the sensor's speed and ``age_s`` how old it is (the time since the
    middle of the interval it averages; 0 for an ideal sensor). Only switch-hold uses the age.
    A target ≤ 0 turns the motor off (0 V); eq 9/10 then clear their integral.
    """
    on = target_rad_s > 0.0
    target = np.where(on, target_rad_s, 0.0)
    if controller == 0:
        v = target * k.inv_gain_v_s_per_rad + k.v_friction_v
        integ, hold, omega_hat = state.integ, state.hold, state.omega_hat_rad_s
    elif controller in (1, 2):
        err = target - measured_rad_s
        integ = np.where(on, state.integ + err * k.dt_s, 0.0)
        p_term = kp * err if controller == 1 else -kp * measured_rad_s
        v = _inverse_v(k, measured_rad_s, p_term + ki * integ)
        hold, omega_hat = state.hold, state.omega_hat_rad_s
    else:
        v, integ, hold, omega_hat = _switch_hold(
            kp, ki, k, on, target, measured_rad_s, age_s, state
        )
    v = np.where(on, np.minimum(np.maximum(v, 0.0), k.v_max_v), 0.0)
    return v, LawState(integ, hold, target, v, omega_hat)


def _switch_hold(
    kp: float,
    ki: float,
    k: LawConstants,
    on: BoolArray,
    target: FloatArray,
    measured: FloatArray,
    age_s: FloatArray,
    state: LawState,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Switch + hold: the time-optimal switch, then PI around the model (docs/tactor-control.md).

    Estimate ω̂: the model speed of the previous voltage is ω_∞ = G (V − V_c); a measurement
    y that is ``age`` old is carried to now as y + (age/τ)(ω_∞ − y) (first order in age/τ);
    without one (fewer than two edges yet, or none for 100 ms) the model alone predicts one
    period ahead, max(a ω̂ + (1 − a) ω_∞, 0).

    Switching: the one-period deadbeat voltage that lands ω̂ on the target at the next update,
    V_db = ((ω_ref − a ω̂)/(1 − a))/G + V_c + V_i, applied clamped; far from the target that
    is full supply (or 0 V, a short brake): the minimum-time transient. As soon as V_db is
    inside the supply range, the law holds:

        V = V_ss(ω_ref) + V_i + K_v e,   V_i += K_i,v e dt  (not while V is saturated:
        conditional integration), e = ω_ref − y (ω̂ while there is no measurement),

    with K_v = (τ k_p − 1)/G and K_i,v = τ k_i/G, which is eq 10 with its integral started
    bumplessly. V_i (volts) is the learned model correction, kept across pulses. The gains
    shrink with the age of the measurement (k_p·age ≤ AGE_MARGIN, k_i by scale^1.5), so a
    sparse encoder slows the trimming loop instead of making it oscillate.
    Returns the voltage (unclamped), V_i, the hold flag and the estimate ω̂.
    """
    valid = measured > 0.0
    inv_g = k.inv_gain_v_s_per_rad
    omega_inf = (state.drive_v - k.v_friction_v) * (1.0 / inv_g)
    carried = measured + age_s * (1.0 / k.tau_s) * (omega_inf - measured)
    predicted = np.maximum(k.decay * state.omega_hat_rad_s + (1.0 - k.decay) * omega_inf, 0.0)
    omega_hat = np.where(valid, carried, predicted)
    err = target - np.where(valid, measured, omega_hat)
    scale = np.minimum(AGE_MARGIN / np.maximum(kp * age_s, 1e-9), 1.0)
    k_v = np.maximum(k.tau_s * kp * scale - 1.0, 0.0) * inv_g
    k_iv_dt = (k.tau_s * ki * inv_g * k.dt_s) * (scale * np.sqrt(scale))
    v_hold = target * inv_g + (k.v_friction_v + state.integ) + k_v * err
    holding = (state.hold > 0.0) & (target == state.ref_rad_s)
    integrate = holding & (v_hold > 0.0) & (v_hold < k.v_max_v)
    step = k_iv_dt * err * integrate
    v_db = (target - k.decay * omega_hat) * (inv_g / (1.0 - k.decay))
    v_db += k.v_friction_v + state.integ
    reachable = (v_db >= 0.0) & (v_db <= k.v_max_v)
    v = np.where(holding, v_hold + step, v_db)
    hold = (on & (holding | reachable)) * 1.0
    return v, state.integ + step, hold, omega_hat
