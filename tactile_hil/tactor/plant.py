"""Eq 3 for N tactors at once: ω̇ = a V − ω/τ − (c/J) sign ω − (m g r/J) sin θ.

Drive: each motor hangs on one half-bridge of an L293 fed from ``v_supply_v``; the drive
voltage is clamped to [0, v_supply]. The PWM is modelled by its average (duty × supply): the
winding has no inductance in eq 3, so the PWM ripple (tens of kHz) only adds a speed ripple of
about 2 rad/s that the 40 ms mechanical time constant filters out. V = 0 means the low side
conducts: the motor is shorted (dynamic braking), it does not coast.

Integrator (why not RK4): within one control period the voltage is constant, and eq 3 is a
linear first-order system plus two small nonlinear terms. Per period, for all motors in one
pass of numpy calls on a (substeps+1, N) grid (20 kHz by default):

* the linear part with Coulomb friction of fixed sign is solved exactly (exponential);
* gravity is added by variation of constants, δω(t) = −∫ e^{−(t−s)/τ} g sin θ(s) ds, with the
  trapezoid rule on the grid and θ taken from the linear solution (one Picard step: gravity
  moves θ by ≈ 2 mrad per ms, a 5e-3 rad/s error in ω per period);
* θ is the trapezoid integral of ω on the grid.

It matches RK4 at 100 kHz within 0.05 rad/s (tests/test_tactor_plant.py) and costs about 25
numpy calls per millisecond instead of about 60 per RK4 substep, which is what lets 16 motors
run 10x faster than real time.

Friction is Karnopp's model: inside |ω| < ``STICK_BAND_RAD_S`` the motor sticks while the
applied torque (drive minus gravity) is within ±c; it breaks away in the direction of the
applied torque. A motor that decelerates through zero inside a period sticks at zero for the
rest of it (with V ≥ 0 and m g r < c it can never turn backwards).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from tactile_hil.tactor.params import TactorParams

FloatArray = npt.NDArray[np.float64]

# Karnopp stick band, rad/s. Wider than the largest speed change of one 50 µs substep under
# friction alone (c/J · 50 µs ≈ 0.65 rad/s), far below any commanded speed (≥ 150 rad/s).
STICK_BAND_RAD_S = 1.0
TWO_PI = 2.0 * np.pi


class TactorPlant:
    """State (θ rad, ω rad/s) of ``n`` identical motors, advanced one control period at a time."""

    def __init__(
        self,
        params: TactorParams,
        n: int,
        period_s: float,
        substeps: int = 20,
        theta0_rad: float | FloatArray = 0.0,
    ) -> None:
        if n < 1 or substeps < 1 or period_s <= 0.0:
            raise ValueError("need n >= 1, substeps >= 1 and period_s > 0")
        self.params = params
        self.period_s = period_s
        self.step_s = period_s / substeps
        self.v_max = params.v_supply_v
        self._tau = params.tau_s
        self._a_v = params.k_t_nm_per_a / (params.j_kg_m2 * params.r_ohm)  # rad/s² per V
        self._f_c = params.c_nm / params.j_kg_m2  # rad/s²
        self._g_m = params.gravity_nm / params.j_kg_m2  # rad/s²
        t = np.arange(substeps + 1, dtype=np.float64)[:, None] * self.step_s
        self.t_grid_s = t  # offsets of the grid points inside a period, (substeps+1, 1)
        self._decay = np.exp(-t / self._tau)
        self._rise = self._tau * (1.0 - self._decay)
        # Running trapezoid integral along the grid as one matrix product (cheaper than
        # cumsum on small arrays): (trap @ y)[k] = ∫_0^{t_k} y dt.
        trap = np.tril(np.ones((substeps + 1, substeps + 1)))
        trap[:, 0] = 0.5
        trap[np.arange(1, substeps + 1), np.arange(1, substeps + 1)] = 0.5
        trap[0, 0] = 0.0
        self._trap = trap * self.step_s
        # Gravity convolution δω_k = −e^{−t_k/τ} ∫_0^{t_k} e^{s/τ} g_m sin θ(s) ds, folded
        # into one matrix applied to sin θ on the grid.
        self._gravity = self._decay * self._trap * (np.exp(t / self._tau) * self._g_m).T
        self.theta_rad = np.zeros(n) + theta0_rad
        self.omega_rad_s = np.zeros(n)
        self.theta_grid = np.zeros((substeps + 1, n))
        self.omega_grid = np.zeros((substeps + 1, n))
        # With m g r ≤ c a motor at rest under 0 V can never break away (hold_period).
        self.gravity_sticks = self._g_m <= self._f_c

    def run_period(self, volts: FloatArray) -> None:
        """Advance every motor by one period at constant drive ``volts`` (clamped to 0..v_max).

        Afterwards ``theta_grid`` and ``omega_grid`` hold the trajectory on the grid
        (row 0 = start of the period), and ``theta_rad``/``omega_rad_s`` the final state.
        """
        v = np.minimum(np.maximum(volts, 0.0), self.v_max)
        # θ is kept in [0, 2π) at period starts: encoder marks sit at multiples of 2π/n, so
        # this shift changes no edge, and sin θ stays accurate over hours of running.
        theta0 = np.remainder(self.theta_rad, TWO_PI)
        omega0 = self.omega_rad_s
        drive = self._a_v * v
        # Common case first: every motor turning forward outside the stick band, so the
        # friction sign is +1 and the Karnopp branch is skipped (same values, fewer calls).
        forward = not np.count_nonzero(omega0 < STICK_BAND_RAD_S)
        if forward:
            omega_inf = self._tau * (drive - self._f_c)
        else:
            in_band = np.abs(omega0) < STICK_BAND_RAD_S
            direction = np.sign(omega0)
            if np.count_nonzero(in_band):
                applied = drive - self._g_m * np.sin(theta0)
                stuck = in_band & (np.abs(applied) <= self._f_c)
                direction = np.where(in_band, np.sign(applied), direction)
                direction[stuck] = 0.0
                omega0 = np.where(stuck, 0.0, omega0)
            # Linear part, exact: ω_lin = ω_∞ + (ω0 − ω_∞) e^{−t/τ}, θ_lin its integral.
            omega_inf = self._tau * (drive - direction * self._f_c)
        excess = omega0 - omega_inf
        theta = theta0 + omega_inf * self.t_grid_s + excess * self._rise
        # Gravity by variation of constants along θ_lin (one Picard step).
        omega = omega_inf + excess * self._decay - self._gravity @ np.sin(theta)
        # Karnopp: a motor that reaches zero sticks there; a stuck one does not move at all.
        # Row 0 is the start state (0 for a motor breaking away from rest), so test from row 1.
        if forward:
            below = omega[1:] < 0.0
        else:
            omega *= np.abs(direction)
            below = omega[1:] * direction < 0.0
        if np.count_nonzero(below):
            omega[1:][np.maximum.accumulate(below, axis=0)] = 0.0
        self.omega_grid = omega
        self.theta_grid = theta0 + self._trap @ omega
        self.theta_rad = self.theta_grid[-1]
        self.omega_rad_s = omega[-1]

    def hold_period(self) -> None:
        """Advance a bank whose motors are all at rest with 0 V by one period, exactly.

        Only valid when ``at_rest`` holds: each motor sticks (gravity cannot break it away,
        ``gravity_sticks``), so θ and ω stay put; the grids are filled as run_period would.
        """
        theta0 = np.remainder(self.theta_rad, TWO_PI)
        self.theta_grid = np.broadcast_to(theta0, self.theta_grid.shape)
        self.omega_grid = np.zeros_like(self.omega_grid)
        self.theta_rad = theta0
        # The signed zero run_period leaves (0 − gravity, times 0): an ideal sensor passes it
        # on, and the reference vectors record it.
        self.omega_rad_s = np.where(np.sin(theta0) > 0.0, -0.0, 0.0)
