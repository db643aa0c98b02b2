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
    since hold was first entered (the learned model correction, kept across pulses).
    ``hold``: 1.0 while switch-hold is holding, 0.0 while it is switching.
    ``ref_rad_s``: the target of the previous update (a change restarts the switch).
    """

    integ: FloatArray
    hold: FloatArray
    ref_rad_s: FloatArray

    @classmethod
    def zeros(cls, n: int) -> LawState:
        return cls(np.zeros(n), np.zeros(n), np.zeros(n))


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
    state: LawState,
) -> tuple[FloatArray, LawState]:
    """One control update: drive voltages in [0, v_max] (V) and the next state.

    A target ≤ 0 turns the motor off (0 V); eq 9/10 then clear their integral.
    """
    on = target_rad_s > 0.0
    target = np.where(on, target_rad_s, 0.0)
    err = target - measured_rad_s
    if controller == 0:
        v = target * k.inv_gain_v_s_per_rad + k.v_friction_v
        new = state
    elif controller in (1, 2):
        integ = np.where(on, state.integ + err * k.dt_s, 0.0)
        p_term = kp * err if controller == 1 else -kp * measured_rad_s
        v = _inverse_v(k, measured_rad_s, p_term + ki * integ)
        new = LawState(integ, state.hold, target)
    else:
        v, new = _switch_hold(kp, ki, k, on, target, measured_rad_s, err, state)
    v = np.where(on, np.clip(v, 0.0, k.v_max_v), 0.0)
    return v, new


def _switch_hold(
    kp: float,
    ki: float,
    k: LawConstants,
    on: BoolArray,
    target: FloatArray,
    measured: FloatArray,
    err: FloatArray,
    state: LawState,
) -> tuple[FloatArray, LawState]:
    """Switch + hold: the time-optimal switch, then PI around the model (docs/tactor-control.md).

    Switching: the one-period deadbeat voltage that lands ω on the target at the next update,
    V_db = ((ω_ref − a ω)/(1 − a))/G + V_c + correction, is applied clamped; far from the
    target that is full supply (or 0 V, a short brake) and so the minimum-time transient.
    As soon as V_db is inside the supply range, the law switches to hold: PI on the error
    around the inverse model, with the integral frozen while the output saturates in the
    direction of the error (conditional integration). The integral starts where the previous
    hold left it, so the switch is bumpless and a learned correction survives between pulses.
    """
    correction = k.tau_s * ki * state.integ * k.inv_gain_v_s_per_rad
    v_db = (target - k.decay * measured) / (1.0 - k.decay) * k.inv_gain_v_s_per_rad
    v_db = v_db + k.v_friction_v + correction
    changed = target != state.ref_rad_s
    holding = (state.hold > 0.0) & ~changed
    integ = state.integ + err * k.dt_s
    v_hold = _inverse_v(k, measured, kp * err + ki * integ)
    winding = ((v_hold > k.v_max_v) & (err > 0.0)) | ((v_hold < 0.0) & (err < 0.0))
    integ = np.where(holding & ~winding & on, integ, state.integ)
    v_hold = _inverse_v(k, measured, kp * err + ki * integ)
    reachable = (v_db >= 0.0) & (v_db <= k.v_max_v)
    v = np.where(holding, v_hold, v_db)
    hold = np.where(on & (holding | reachable), 1.0, 0.0)
    return v, LawState(integ, hold, target)
