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

Everything but the sine is linear in (θ0, ω0, u) with u = V − sign(ω)·c/K_a the drive net of
friction, so the grids are three matrix products with matrices built once: θ_lin = L·s,
[θ; ω] = M·s − B·sin θ_lin, s = (θ0, ω0, u) per motor. It matches RK4 at 100 kHz within
0.05 rad/s (tests/test_tactor_plant.py) and costs about 12 numpy calls per millisecond for
all motors (an RK4 substep alone is about 60).

This class is the readable reference: TactorBank runs the same arithmetic compiled
(tactile_hil/tactor/_core.c, handed the matrices and terms built here), and
tests/test_tactor_core.py holds the two together.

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
        tau = params.tau_s
        a_v = params.k_t_nm_per_a / (params.j_kg_m2 * params.r_ohm)  # rad/s² per V
        # The terms of eq 3 per unit inertia, and the matrices below: public, because the
        # compiled core (tactile_hil/tactor/core.py) is handed them and does the same sums.
        self.friction_rad_s2 = params.c_nm / params.j_kg_m2  # c/J
        self.gravity_rad_s2 = params.gravity_nm / params.j_kg_m2  # m g r/J
        self.v_friction_v = self.friction_rad_s2 / a_v  # friction as a drive voltage
        self.a_rad_s2_per_v = a_v
        rows = substeps + 1
        t = np.arange(rows, dtype=np.float64)[:, None] * self.step_s
        self.t_grid_s = t  # offsets of the grid points inside a period, (substeps+1, 1)
        decay = np.exp(-t / tau)
        rise = tau * (1.0 - decay)
        # Running trapezoid integral along the grid as one matrix: (trap @ y)[k] = ∫_0^{t_k} y.
        trap = np.tril(np.ones((rows, rows)))
        trap[:, 0] = 0.5
        trap[np.arange(1, rows), np.arange(1, rows)] = 0.5
        trap[0, 0] = 0.0
        trap *= self.step_s
        self.trap_matrix = trap
        # Linear part, exact, with ω_∞ = τ a u: ω_lin = ω0 e^{−t/τ} + τ a u (1 − e^{−t/τ}),
        # θ_lin = θ0 + ω0 τ (1 − e^{−t/τ}) + τ a u (t − τ (1 − e^{−t/τ})).
        omega_lin = np.hstack([np.zeros_like(t), decay, a_v * rise])
        theta_lin = np.hstack([np.ones_like(t), rise, a_v * tau * (t - rise)])
        # Gravity convolution δω_k = −e^{−t_k/τ} ∫_0^{t_k} e^{s/τ} g_m sin θ(s) ds on the grid.
        gravity = decay * trap * (np.exp(t / tau) * self.gravity_rad_s2).T
        # θ itself is θ0 + the trapezoid integral of ω (as before the matrices were folded).
        theta_out = np.hstack([np.ones_like(t), np.zeros_like(t), np.zeros_like(t)])
        theta_out += trap @ omega_lin
        self.lin_matrix = np.vstack([theta_lin, theta_out, omega_lin])  # (3 rows, 3)
        self.gravity_matrix = np.vstack([trap @ gravity, gravity])  # (2 rows, rows)
        self._rows = rows
        self._state = np.zeros((3, n))  # s = (θ0, ω0, u) of the period being run
        self.theta_rad = np.zeros(n) + theta0_rad
        self.omega_rad_s = np.zeros(n)
        self.theta_grid = np.zeros((rows, n))
        self.omega_grid = np.zeros((rows, n))

    def run_period(self, volts: FloatArray) -> None:
        """Advance every motor by one period at constant drive ``volts`` (clamped to 0..v_max).

        Afterwards ``theta_grid`` and ``omega_grid`` hold the trajectory on the grid
        (row 0 = start of the period), and ``theta_rad``/``omega_rad_s`` the final state.
        """
        self.run_clamped(np.minimum(np.maximum(volts, 0.0), self.v_max))

    def run_clamped(self, volts: FloatArray) -> None:
        """:meth:`run_period` for ``volts`` already within [0, v_max] (a controller's output)."""
        s = self._state
        # θ is kept in [0, 2π) at period starts: encoder marks sit at multiples of 2π/n, so
        # this shift changes no edge, and sin θ stays accurate over hours of running.
        theta0 = np.remainder(self.theta_rad, TWO_PI, out=s[0])
        omega0 = self.omega_rad_s
        # Common case first: every motor turning forward outside the stick band, so the
        # friction sign is +1 and the Karnopp branch is skipped.
        forward = not np.count_nonzero(omega0 < STICK_BAND_RAD_S)
        if forward:
            s[1] = omega0
            np.subtract(volts, self.v_friction_v, out=s[2])
        else:
            in_band = np.abs(omega0) < STICK_BAND_RAD_S
            direction = np.sign(omega0)
            if np.count_nonzero(in_band):
                applied = self.a_rad_s2_per_v * volts - self.gravity_rad_s2 * np.sin(theta0)
                stuck = in_band & (np.abs(applied) <= self.friction_rad_s2)
                direction = np.where(in_band, np.sign(applied), direction)
                direction[stuck] = 0.0
                omega0 = np.where(stuck, 0.0, omega0)
            # A stuck motor (direction 0) gets no net drive and no gravity: it stays put.
            moving = np.abs(direction)
            s[1] = omega0
            np.multiply(volts - direction * self.v_friction_v, moving, out=s[2])
        lin = self.lin_matrix @ s
        rows = self._rows
        sin_theta = np.sin(lin[:rows])  # θ_lin: gravity along it (one Picard step)
        if not forward:
            sin_theta *= moving
        grids = lin[rows:] - self.gravity_matrix @ sin_theta
        theta, omega = grids[:rows], grids[rows:]
        # Karnopp: a motor that reaches zero sticks there for the rest of the period.
        # Row 0 is the start state (0 for a motor breaking away from rest), so test from row 1.
        below = omega[1:] < 0.0 if forward else omega[1:] * direction < 0.0
        if np.count_nonzero(below):
            omega[1:][np.maximum.accumulate(below, axis=0)] = 0.0
            theta = theta0 + self.trap_matrix @ omega
        self.omega_grid = omega
        self.theta_grid = theta
        self.theta_rad = theta[-1]
        self.omega_rad_s = omega[-1]
