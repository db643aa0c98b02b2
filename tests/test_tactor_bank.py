"""TactorBank: the API the fake TCU uses, on the real plant, encoder and controllers."""

from __future__ import annotations

import numpy as np
import pytest

from tactile_hil.tactor.bank import TactorBank
from tactile_hil.tactor.control import LawConstants, law_step
from tactile_hil.tactor.params import load_tactor_params

PARAMS = load_tactor_params()


def test_open_loop_settles_at_the_model_speed() -> None:
    bank = TactorBank(PARAMS, n=2, marks_per_rev=0, controller="open-loop")
    bank.advance(np.array([700.0, 0.0]), 0.4)
    assert bank.drive_v[0] == pytest.approx(PARAMS.v_steady_v(700.0))
    assert bank.drive_v[1] == 0.0
    # Gravity ripple is ±5 rad/s around the steady speed.
    assert bank.true_rad_s[0] == pytest.approx(700.0, abs=8.0)
    assert bank.true_rad_s[1] == 0.0


def test_arrays_are_read_only_and_shaped() -> None:
    bank = TactorBank(PARAMS, n=16)
    bank.advance(np.full(16, 500.0), 0.05)
    for arr in (bank.measured_rad_s, bank.true_rad_s, bank.drive_v):
        assert arr.shape == (16,)
        with pytest.raises(ValueError):
            arr[0] = 1.0
    with pytest.raises(ValueError):
        bank.advance(np.zeros(3), 0.01)


def test_short_calls_add_up_to_one_long_call() -> None:
    one = TactorBank(PARAMS, n=1, controller=2)
    many = TactorBank(PARAMS, n=1, controller=2)
    one.advance(np.array([700.0]), 0.05)
    for _ in range(200):
        many.advance(np.array([700.0]), 0.00025)
    assert many.time_s == pytest.approx(one.time_s)
    assert many.true_rad_s[0] == pytest.approx(one.true_rad_s[0])


def test_set_controller_by_name_and_id() -> None:
    bank = TactorBank(PARAMS, n=1)
    bank.set_controller("eq10", 354.0, 31343.0)
    assert bank.controller == 2
    bank.set_controller(1, 100.0, 2500.0)
    assert (bank.controller, bank.kp, bank.ki) == (1, 100.0, 2500.0)
    with pytest.raises(ValueError):
        bank.set_controller("pid", 1.0, 1.0)
    with pytest.raises(ValueError):
        bank.set_controller(7, 1.0, 1.0)


@pytest.mark.parametrize("controller", [0, 1, 2, 3])
def test_every_controller_reaches_the_target_with_an_ideal_sensor(controller: int) -> None:
    bank = TactorBank(PARAMS, n=1, marks_per_rev=0, controller=controller)
    bank.advance(np.array([700.0]), 0.5)
    assert bank.true_rad_s[0] == pytest.approx(700.0, rel=0.015)
    assert 0.0 <= bank.drive_v[0] <= PARAMS.v_supply_v


@pytest.mark.parametrize("marks", [0, 8])
def test_one_call_of_many_ticks_is_many_calls_of_one(marks: int) -> None:
    # advance() runs its ticks in one call of the compiled core, trace() one call a tick.
    # Pulses with long rests in between must agree bit for bit.
    fast = TactorBank(PARAMS, n=4, marks_per_rev=marks, theta0_rad=np.array([0.0, 1.0, 2.0, 4.0]))
    full = TactorBank(PARAMS, n=4, marks_per_rev=marks, theta0_rad=np.array([0.0, 1.0, 2.0, 4.0]))
    pulse = np.array([700.0, 0.0, 1500.0, 300.0])
    for _ in range(3):
        for targets, duration in ((pulse, 0.05), (np.zeros(4), 0.4)):
            for _ in range(round(duration / 0.001)):
                fast.advance(targets, 0.001)
            full.trace(targets, duration)
            for a, b in (
                (fast.true_rad_s, full.true_rad_s),
                (fast.measured_rad_s, full.measured_rad_s),
                (fast.measured_age_s, full.measured_age_s),
                (fast.drive_v, full.drive_v),
            ):
                assert a.tobytes() == b.tobytes()
            assert fast.law_states == full.law_states
    assert fast.time_s == pytest.approx(full.time_s)
    assert fast.law_states[0].integ != 0.0  # the learned correction survived the rests


@pytest.mark.parametrize("marks", [0, 8])
@pytest.mark.parametrize("controller", [0, 2, 3])
def test_every_motor_follows_the_law_tick_by_tick(marks: int, controller: int) -> None:
    # Read at every tick, each motor's law state follows the Python law_step from the
    # previous tick's state (at rest too), and a bank read only now and then ends in
    # exactly the same state.
    theta0 = np.array([0.0, 1.0, 2.0, 4.0])
    every = TactorBank(PARAMS, n=4, marks_per_rev=marks, controller=controller, theta0_rad=theta0)
    seldom = TactorBank(PARAMS, n=4, marks_per_rev=marks, controller=controller, theta0_rad=theta0)
    pulse = np.array([700.0, 0.0, 1500.0, 300.0])
    consts = LawConstants.from_params(PARAMS, 1e-3)
    for _ in range(2):
        for targets, ms in ((pulse, 50), (np.zeros(4), 300), (pulse * 0.5, 30)):
            for _ in range(ms):
                before = every.law_states
                every.advance(targets, 0.001)
                seldom.advance(targets, 0.001)
                after, measured, age = every.law_states, every.measured_rad_s, every.measured_age_s
                for i in range(4):
                    expected = law_step(controller, every.kp, every.ki, consts, targets[i],
                                        measured[i], age[i], before[i])  # fmt: skip
                    assert after[i] == expected
            assert seldom.law_states == every.law_states
            assert seldom.measured_rad_s.tobytes() == every.measured_rad_s.tobytes()
            assert seldom.measured_age_s.tobytes() == every.measured_age_s.tobytes()
    assert every.law_states[1].drive_v == 0.0
