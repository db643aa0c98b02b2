"""Physical parameters of one ERM tactor (eq 3 of the paper) and the quantities derived from them.

The plant is ``J θ̈ = (K_T/R) V − (K_T²/R) ω − c sign ω − b ω − m g r sin θ`` (eq 3 multiplied
by J), so it is first order in ω with

* time constant      τ   = J R / (K_T² + R b)                 (s)
* static gain        G   = K_T / (K_T² + R b)                 (rad/s per V)
* friction voltage   V_c = c R / K_T                          (V)

and the steady-state voltage for a speed ω > 0 is ``V_ss = ω / G + V_c`` (gravity averages out).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from pydantic import NonNegativeFloat, NonNegativeInt, PositiveFloat

from tactile_hil.config.loader import StrictModel, config_path, load_model

G_MPS2 = 9.81  # gravitational acceleration used by the gravity term of eq 3, m/s²


class TactorParamsFile(StrictModel):
    """Schema of ``config/tactors/<name>.yaml`` (every key documented in set-a.yaml)."""

    k_t_nm_per_a: PositiveFloat
    r_ohm: PositiveFloat
    j_kg_m2: PositiveFloat
    b_nm_s: NonNegativeFloat
    c_nm: NonNegativeFloat
    m_kg: NonNegativeFloat
    r_ecc_m: NonNegativeFloat
    v_supply_v: PositiveFloat = 5.0
    marks_per_rev: NonNegativeInt = 8


@dataclass(frozen=True, slots=True)
class TactorParams:
    """Parameters of eq 3, SI units. ``marks_per_rev`` = 0 means an ideal speed sensor."""

    k_t_nm_per_a: float
    r_ohm: float
    j_kg_m2: float
    b_nm_s: float
    c_nm: float
    m_kg: float
    r_ecc_m: float
    v_supply_v: float = 5.0
    marks_per_rev: int = 8

    @property
    def damping_nm_s(self) -> float:
        """Electrical plus viscous damping K_T²/R + b, N m s."""
        return self.k_t_nm_per_a**2 / self.r_ohm + self.b_nm_s

    @property
    def tau_s(self) -> float:
        """Open-loop time constant τ = J R / (K_T² + R b), s (eq 7 corrected, solved for τ)."""
        return self.j_kg_m2 / self.damping_nm_s

    @property
    def gain_rad_s_per_v(self) -> float:
        """Static gain G = K_T / (K_T² + R b), rad/s per V."""
        return self.k_t_nm_per_a / (self.r_ohm * self.damping_nm_s)

    @property
    def v_friction_v(self) -> float:
        """Voltage that balances Coulomb friction, V_c = c R / K_T, V."""
        return self.c_nm * self.r_ohm / self.k_t_nm_per_a

    @property
    def gravity_nm(self) -> float:
        """Peak gravity torque of the eccentric mass m g r, N m."""
        return self.m_kg * G_MPS2 * self.r_ecc_m

    @property
    def omega_max_rad_s(self) -> float:
        """Steady speed at the full supply voltage, rad/s."""
        return self.omega_steady_rad_s(self.v_supply_v)

    def v_steady_v(self, omega_rad_s: float) -> float:
        """Open-loop voltage that holds ``omega_rad_s`` (≥ 0) in steady state, V (not clamped)."""
        if omega_rad_s <= 0.0:
            return 0.0
        return omega_rad_s / self.gain_rad_s_per_v + self.v_friction_v

    def omega_steady_rad_s(self, v: float) -> float:
        """Steady speed for a constant voltage ``v``, rad/s (0 below the friction voltage)."""
        return max(0.0, self.gain_rad_s_per_v * (v - self.v_friction_v))

    def current_a(self, v: float, omega_rad_s: float) -> float:
        """Winding current (V − K_T ω)/R, A: no inductance, as in eq 3."""
        return (v - self.k_t_nm_per_a * omega_rad_s) / self.r_ohm

    def time_to_speed_s(
        self, omega_rad_s: float, v: float | None = None, from_rad_s: float = 0.0
    ) -> float:
        """Time from ``from_rad_s`` (default: rest) to ``omega_rad_s`` at constant ``v``
        (default: supply), s.

        t = τ ln((ω_∞ − ω_0) / (ω_∞ − ω)), the minimum-time spin-up of §5 of the physics
        note; 0 if already there, ``math.inf`` if the speed is not reachable at that voltage.
        """
        omega_inf = self.omega_steady_rad_s(self.v_supply_v if v is None else v)
        if omega_rad_s >= omega_inf:
            return math.inf
        if from_rad_s >= omega_rad_s:
            return 0.0
        return self.tau_s * math.log((omega_inf - from_rad_s) / (omega_inf - omega_rad_s))


def load_tactor_params(name: str = "set-a") -> TactorParams:
    """Load ``config/tactors/<name>.yaml`` (or a path to a YAML file).

    Raises ConfigError naming the file, the key and the reason.
    """
    model = load_model(config_path("tactors", name), TactorParamsFile)
    return TactorParams(**model.model_dump())
