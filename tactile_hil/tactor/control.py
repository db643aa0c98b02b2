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
Every function here updates one motor with Python floats; the exact arithmetic is
documented in docs/tactor-control.md (the reference vectors replay it). The bank runs a
compiled copy (tactile_hil/tactor/_core.c) that mirrors it operation for operation: a
change here is a change there, and tests/test_tactor_core.py fails until both agree.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

from tactile_hil.tactor.params import TactorParams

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


class LawState(NamedTuple):
    """One motor's controller memory after an update (a NamedTuple: built 16 000 times a
    simulated second, where a frozen dataclass costs three times as much).

    ``integ``: the integral of eq 9/10 (rad), or for switch-hold the integral of the error
    while holding (the learned model correction, kept across pulses).
    ``hold``: 1.0 while switch-hold is holding, 0.0 while it is switching.
    ``ref_rad_s``: the target of the update (a change restarts the switch).
    ``drive_v``: the voltage of the update, the controller's output; ``omega_hat_rad_s``:
    switch-hold's speed estimate at the update.
    """

    integ: float = 0.0
    hold: float = 0.0
    ref_rad_s: float = 0.0
    drive_v: float = 0.0
    omega_hat_rad_s: float = 0.0


ZERO_STATE = LawState()
_new = tuple.__new__  # LawState(...) through NamedTuple's __new__ costs twice as much


def law_step(
    controller: int,
    kp: float,
    ki: float,
    k: LawConstants,
    target_rad_s: float,
    measured_rad_s: float,
    age_s: float,
    state: LawState,
) -> LawState:
    """One control update of one motor (see :func:`law_steps`)."""
    return law_steps(controller, kp, ki, k, [target_rad_s], [measured_rad_s], [age_s], [state])[0]


def law_steps(
    controller: int,
    kp: float,
    ki: float,
    k: LawConstants,
    targets_rad_s: list[float],
    measured_rad_s: list[float],
    ages_s: list[float],
    states: list[LawState],
) -> list[LawState]:
    """One control update of each motor: the next states, whose ``drive_v`` (V, in
    [0, v_max]) is the output.

    ``measured_rad_s`` is the sensor's speed and ``ages_s`` how old it is (the time since the
    middle of the interval it averages; 0 for an ideal sensor). Only switch-hold uses the age.
    A target ≤ 0 turns the motor off (0 V); eq 9/10 then clear their integral.
    Python floats in a loop over the motors: for 16 motors that costs a third of the same
    arithmetic as numpy calls on 16-element arrays (call overhead dominates there). Clamps
    are written ``a if a > b else b``, numpy's maximum (the second operand wins a tie), so
    signed zeros come out as they did with numpy and the reference vectors stay identical.
    """
    if controller == 3:
        return _switch_hold(kp, ki, k, targets_rad_s, measured_rad_s, ages_s, states)
    inv_g, v_c, v_max, dt, tau = k.inv_gain_v_s_per_rad, k.v_friction_v, k.v_max_v, k.dt_s, k.tau_s
    out: list[LawState] = []
    for target, measured, state in zip(targets_rad_s, measured_rad_s, states, strict=True):
        integ, hold, _, _, omega_hat = state  # unpacking beats attribute lookups
        on = target > 0.0
        if not on:
            target = 0.0
        if controller == 0:
            v = target * inv_g + v_c
        else:
            err = target - measured
            integ = integ + err * dt if on else 0.0
            p_term = kp * err if controller == 1 else -kp * measured
            u = p_term + ki * integ
            v = (measured + tau * u) * inv_g + v_c  # corrected eq 8: ω̇ = u
        if on:
            v = v if v > 0.0 else 0.0
            v = v if v < v_max else v_max
        else:
            v = 0.0
        out.append(_new(LawState, (integ, hold, target, v, omega_hat)))
    return out


def _switch_hold(
    kp: float,
    ki: float,
    k: LawConstants,
    targets: list[float],
    measured_rad_s: list[float],
    ages_s: list[float],
    states: list[LawState],
) -> list[LawState]:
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
    A motor that is off only updates ω̂ (V = 0, V_i kept, hold cleared): holding needs an
    unchanged positive target, so the full law would give the same values.
    """
    # hot path: 16 motors at 1 kHz in the fake TCU; one flat loop with locals, no calls.
    inv_g, v_c, v_max, tau, decay = (
        k.inv_gain_v_s_per_rad,
        k.v_friction_v,
        k.v_max_v,
        k.tau_s,
        k.decay,
    )
    g, inv_tau, rest = 1.0 / inv_g, 1.0 / tau, 1.0 - decay
    db_gain = inv_g / (1.0 - decay)
    tau_kp = tau * kp
    kiv_dt = tau * ki * inv_g * k.dt_s
    out: list[LawState] = []
    for target, measured, age_s, state in zip(targets, measured_rad_s, ages_s, states, strict=True):
        integ, hold, ref, drive, omega_hat = state
        omega_inf = (drive - v_c) * g
        if measured > 0.0:
            omega_hat = measured + age_s * inv_tau * (omega_inf - measured)
            feedback = measured
        else:
            omega_hat = decay * omega_hat + rest * omega_inf
            omega_hat = omega_hat if omega_hat > 0.0 else 0.0
            feedback = omega_hat
        if not target > 0.0:
            out.append(_new(LawState, (integ, 0.0, 0.0, 0.0, omega_hat)))
            continue
        err = target - feedback
        scale = kp * age_s
        scale = AGE_MARGIN / (scale if scale > 1e-9 else 1e-9)
        scale = scale if scale < 1.0 else 1.0
        base = v_c + integ
        if hold > 0.0 and target == ref:
            k_v = tau_kp * scale - 1.0
            k_v = (k_v if k_v > 0.0 else 0.0) * inv_g
            v = target * inv_g + base + k_v * err
            if 0.0 < v < v_max:  # conditional integration
                step = kiv_dt * (scale * math.sqrt(scale)) * err
                v = v + step
                integ = integ + step
            hold = 1.0
        else:
            v = (target - decay * omega_hat) * db_gain
            v += base
            hold = 1.0 if 0.0 <= v <= v_max else 0.0
        v = v if v > 0.0 else 0.0
        v = v if v < v_max else v_max
        out.append(_new(LawState, (integ, hold, target, v, omega_hat)))
    return out
