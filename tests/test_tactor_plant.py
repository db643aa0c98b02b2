"""Plant and encoder against independent references (RK4 at 100 kHz, exact edge times)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from tactile_hil.tactor.encoder import Encoder
from tactile_hil.tactor.params import load_tactor_params
from tactile_hil.tactor.plant import TactorPlant

PARAMS = load_tactor_params()


def _rk4(volts: list[float], theta0: float, dt: float = 1e-5) -> tuple[float, float]:
    """Eq 3 by classical RK4 (motor always turning forward: no sticking)."""
    p = PARAMS
    a_v = p.k_t_nm_per_a / (p.j_kg_m2 * p.r_ohm)
    f_c, g_m, tau = p.c_nm / p.j_kg_m2, p.gravity_nm / p.j_kg_m2, p.tau_s
    theta, omega = theta0, 0.0
    for v in volts:
        for _ in range(round(1e-3 / dt)):

            def f(th: float, w: float, v: float = v) -> tuple[float, float]:
                return w, a_v * v - w / tau - f_c - g_m * math.sin(th)

            k1 = f(theta, omega)
            k2 = f(theta + dt / 2 * k1[0], omega + dt / 2 * k1[1])
            k3 = f(theta + dt / 2 * k2[0], omega + dt / 2 * k2[1])
            k4 = f(theta + dt * k3[0], omega + dt * k3[1])
            theta += dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            omega += dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
    return theta, omega


@pytest.mark.parametrize("substeps", [20, 10])  # the library's default, the fake TCU's
@pytest.mark.parametrize("theta0", [0.0, 2.0])
def test_plant_matches_rk4(theta0: float, substeps: int) -> None:
    volts = [5.0] * 10 + [2.06] * 20  # full drive, then hold near 700 rad/s, gravity present
    plant = TactorPlant(PARAMS, 1, 1e-3, substeps=substeps, theta0_rad=theta0)
    for v in volts:
        plant.run_period(np.array([v]))
    ref_theta, ref_omega = _rk4(volts, theta0)
    assert plant.omega_rad_s[0] == pytest.approx(ref_omega, abs=0.05)
    # θ is wrapped to [0, 2π) at period starts: compare modulo one turn. 5e-4 rad is 0.7 µs
    # of edge time at 700 rad/s, below the encoder's 1 µs timer.
    assert math.remainder(plant.theta_rad[0] - ref_theta, 2 * math.pi) == pytest.approx(
        0.0, abs=5e-4
    )


def test_motor_sticks_below_friction_and_brakes_to_rest() -> None:
    plant = TactorPlant(PARAMS, 2, 1e-3)
    plant.run_period(np.array([0.8 * PARAMS.v_friction_v, 0.0]))  # below V_c: no motion
    assert list(plant.omega_rad_s) == [0.0, 0.0]
    spin = TactorPlant(PARAMS, 1, 1e-3)
    for _ in range(100):
        spin.run_period(np.array([3.0]))
    for _ in range(60):  # shorted (0 V): stops in about 34 ms from 1000+ rad/s and stays
        spin.run_period(np.array([0.0]))
    assert spin.omega_rad_s[0] == 0.0


def test_voltage_is_clamped_to_the_supply() -> None:
    a = TactorPlant(PARAMS, 1, 1e-3)
    b = TactorPlant(PARAMS, 1, 1e-3)
    a.run_period(np.array([9.0]))
    b.run_period(np.array([PARAMS.v_supply_v]))
    assert a.omega_rad_s[0] == b.omega_rad_s[0]


def test_encoder_measures_a_constant_speed_to_the_timer_resolution() -> None:
    flat = dataclasses.replace(PARAMS, m_kg=0.0)  # no gravity ripple: ω exactly constant
    omega = 700.0
    plant = TactorPlant(flat, 1, 1e-3)
    plant.omega_rad_s = np.array([omega])
    volts = np.array([flat.v_steady_v(omega)])
    enc = Encoder(1, 8)
    for tick in range(30):
        plant.run_period(volts)
        enc.record(tick * 1e-3, plant.theta_grid, plant.step_s)
    speed, age = enc.read(30e-3)
    period_us = 2 * math.pi / 8 / omega * 1e6  # 1122 µs
    assert speed[0] == pytest.approx(omega, rel=1.5 / period_us)
    assert 0.5 * period_us * 1e-6 <= age[0] <= 1.5 * period_us * 1e-6


def test_encoder_timeout_bound_and_silence() -> None:
    enc = Encoder(1, 1)
    assert enc.read(0.0)[0][0] == 0.0  # no edge yet
    enc.last_edge_us = np.array([0.0])
    enc.period_us = np.array([5000.0])
    assert enc.read(0.003)[0][0] == pytest.approx(2 * math.pi / 5e-3)
    assert enc.read(0.010)[0][0] == pytest.approx(2 * math.pi / 10e-3)  # bounded by silence
    assert enc.read(0.2)[0][0] == 0.0  # 100 ms without an edge


def test_a_motor_stuck_at_rest_stays_put_exactly() -> None:
    # The compiled core fills a stuck motor's period without the matrix products
    # (tactile_hil/tactor/_core.c): the reference must leave exactly that state.
    theta0 = np.array([0.0, 1.0, 2.5, 4.0, 7.0])
    plant = TactorPlant(PARAMS, 5, 1e-3, theta0_rad=theta0)
    wrapped = np.remainder(theta0, 2.0 * math.pi)
    for _ in range(3):
        plant.run_period(np.zeros(5))
        assert plant.theta_rad.tobytes() == wrapped.tobytes()
        assert plant.omega_rad_s.tobytes() == np.zeros(5).tobytes()
        assert np.array_equal(plant.theta_grid, np.broadcast_to(wrapped, plant.theta_grid.shape))
        assert not np.count_nonzero(plant.omega_grid)
