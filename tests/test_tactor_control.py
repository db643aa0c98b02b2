"""Controllers: the corrected eq 8, anti-windup, and the reference vectors for the C port."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from tactile_hil.tactor import vectors
from tactile_hil.tactor.control import LawConstants, LawState, controller_id, law_step
from tactile_hil.tactor.params import load_tactor_params
from tactile_hil.tactor.plant import TactorPlant

PARAMS = load_tactor_params()
K = LawConstants.from_params(PARAMS, 1e-3)


def _one(x: float) -> np.ndarray:
    return np.array([x])


def test_corrected_eq8_gives_the_commanded_acceleration() -> None:
    # Without gravity, V from the inverse law must make ω̇ = u on eq 3 (erm-tactor-physics §3).
    flat = dataclasses.replace(PARAMS, m_kg=0.0)
    plant = TactorPlant(flat, 1, 1e-4, substeps=10)
    plant.omega_rad_s = _one(700.0)
    u = 2.0e4
    volts = (700.0 + flat.tau_s * u) / flat.gain_rad_s_per_v + flat.v_friction_v
    plant.run_period(_one(volts))
    assert (plant.omega_rad_s[0] - 700.0) / 1e-4 == pytest.approx(u, rel=0.01)


def test_printed_eq8_is_wrong_by_the_note_amount() -> None:
    # The printed eq 8 at 700 rad/s and u = 0 gives 0.876 V instead of 2.059 V.
    p = PARAMS
    printed = (p.k_t_nm_per_a**2 + p.r_ohm * p.b_nm_s) * 700.0 + p.c_nm * p.r_ohm / p.k_t_nm_per_a
    assert printed == pytest.approx(0.876, abs=0.002)
    assert p.v_steady_v(700.0) == pytest.approx(2.059, abs=0.002)


def test_open_loop_is_the_steady_state_voltage() -> None:
    out = law_step(0, 0.0, 0.0, K, 700.0, 0.0, 0.0, LawState())
    assert out.drive_v == pytest.approx(2.0589, abs=1e-3)


def test_target_zero_turns_off_and_clears_the_integral() -> None:
    new = law_step(2, 354.0, 31343.0, K, 0.0, 300.0, 0.0, LawState(integ=5.0))
    assert new.drive_v == 0.0
    assert new.integ == 0.0


def test_switch_hold_does_not_integrate_while_saturated() -> None:
    state = LawState()
    for _ in range(50):  # a motor that cannot reach the target: stalled at 0 rad/s
        state = law_step(3, 354.0, 31343.0, K, 2000.0, 0.0, 0.0, state)
        assert state.drive_v == 5.0
    assert state.integ == 0.0


def test_switch_hold_integrates_a_steady_error_while_holding() -> None:
    state = LawState()
    for _ in range(20):  # the sensor says 10 rad/s short of the target: the integral grows
        state = law_step(3, 354.0, 31343.0, K, 700.0, 690.0, 0.0, state)
    assert state.hold == 1.0
    assert state.integ > 0.0


def test_controller_names() -> None:
    assert [controller_id(n) for n in ("open-loop", "eq9", "eq10", "switch-hold", "3")] == [
        0,
        1,
        2,
        3,
        3,
    ]


def test_vector_file_is_current() -> None:
    text = vectors.VECTORS_PATH.read_text(encoding="utf-8")
    assert text == vectors.render(vectors.generate())


def test_vectors_replay_from_inputs_alone() -> None:
    doc = json.loads(vectors.VECTORS_PATH.read_text(encoding="utf-8"))
    k = LawConstants(**{f: doc["constants"][f] for f in LawConstants.__slots__})
    assert {c["controller"] for c in doc["cases"]} == {0, 1, 2, 3}
    for case in doc["cases"]:
        state = LawState()
        for row in case["steps"]:
            target, measured, age, _dt, drive, integ, hold, omega_hat = row
            state = law_step(
                case["controller"], case["kp"], case["ki"], k, target, measured, age, state
            )
            assert state.drive_v == pytest.approx(drive, abs=doc["tolerance_v"])
            assert state.integ == pytest.approx(integ, rel=1e-6, abs=1e-9)
            assert state.hold == hold
            assert state.omega_hat_rad_s == pytest.approx(omega_hat, rel=1e-6, abs=1e-9)
