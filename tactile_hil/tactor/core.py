"""The per-tick numerics of a TactorBank, two ways: compiled (what runs) and the reference.

A control tick, for every motor: sense (the encoder's speed, or the exact one), the law
(control.py), the plant's period (plant.py), the encoder's edges (encoder.py).

* :class:`CompiledCore` runs any number of ticks in one call of the C extension
  ``tactile_hil.tactor._core`` (built by ``pip install -e .``). Its constants are built here
  in Python from the same objects the reference uses (TactorPlant's matrices and terms,
  the Encoder's pitch, LawConstants), so the C file holds no model, only the arithmetic of
  a period. Its state lives in numpy arrays allocated here, which the C code writes.
* :class:`ReferenceCore` is the same tick composed of the Python TactorPlant, Encoder and
  law_steps: readable, and what the controller vectors are generated from and the compiled
  core is compared against (tests/test_tactor_core.py).

Why compiled: 16 motors a millisecond are ~16 small numpy calls and ~50 Python float
operations a motor; at 1-2 µs a numpy call and 30-50 ns a float operation, Python cannot
reach the fake TCU's target of 40x real time, and one C call per ``advance`` can. With every
motor ticked that cheaply, the bank needs no idle shortcut either (docs/tactor-control.md).
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from tactile_hil.errors import compiled
from tactile_hil.tactor.control import AGE_MARGIN, ZERO_STATE, LawConstants, LawState, law_steps
from tactile_hil.tactor.encoder import Encoder
from tactile_hil.tactor.plant import STICK_BAND_RAD_S, TWO_PI, FloatArray, TactorPlant

with compiled("tactile_hil.tactor._core"):
    from tactile_hil.tactor import _core


class BankCore(Protocol):
    """What TactorBank drives. The arrays hold the values after the latest tick."""

    @property
    def theta_grid(self) -> FloatArray:
        """Plant grid of the latest period, (substeps+1, n), rad."""

    @property
    def omega_grid(self) -> FloatArray:
        """The same for the speed, rad/s."""

    @property
    def omega(self) -> FloatArray:
        """Plant speed now, (n,), rad/s."""

    @property
    def measured(self) -> FloatArray:
        """Speed each law used at the latest tick, rad/s."""

    @property
    def age(self) -> FloatArray:
        """Its age, s."""

    def run(self, targets: list[float], first_tick: int, count: int) -> None:
        """Run ``count`` control ticks from tick ``first_tick`` (time = tick × period)."""

    def set_law(self, controller: int, kp: float, ki: float, consts: LawConstants) -> None:
        """Select the law of the next ticks; clears every motor's law state."""

    def law_states(self) -> tuple[LawState, ...]: ...

    def drive_v(self) -> FloatArray: ...

    @property
    def edge_stamps(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Per motor: the newest edge's stamp (µs), the period of the two newest (µs), and
        the edges seen (zeros with an ideal sensor)."""


def law_constants(consts: LawConstants) -> tuple[float, float, float, float, float, float]:
    """LawConstants in the order the compiled law takes them."""
    return (
        consts.inv_gain_v_s_per_rad,
        consts.v_friction_v,
        consts.tau_s,
        consts.v_max_v,
        consts.dt_s,
        consts.decay,
    )


class CompiledCore:
    """The bank's ticks in C; ``plant`` and ``encoder`` give the constants and the start."""

    def __init__(self, plant: TactorPlant, encoder: Encoder | None) -> None:
        n, rows = len(plant.omega_rad_s), len(plant.t_grid_s)
        self.theta = np.array(plant.theta_rad, dtype=np.float64)
        self.omega = np.array(plant.omega_rad_s, dtype=np.float64)
        self.theta_grid = np.zeros((rows, n))
        self.omega_grid = np.zeros((rows, n))
        self.measured = np.zeros(n)
        self.age = np.zeros(n)
        self._law = np.zeros((n, len(LawState._fields)))
        if encoder is None:
            edges: tuple[list[float], ...] = ([0.0] * n,) * 3
            sensor = (0, 0.0, 0.0, 0.0)
        else:
            edges = (encoder.last_edge_us, encoder.period_us, encoder.edge_count)
            sensor = (encoder.marks_per_rev, encoder.pitch_rad, encoder.per_rad, encoder.timeout_us)
        self._edges = tuple(np.array(values, dtype=np.float64) for values in edges)
        terms = (
            plant.period_s,
            plant.step_s,
            plant.v_friction_v,
            plant.a_rad_s2_per_v,
            plant.gravity_rad_s2,
            plant.friction_rad_s2,
            STICK_BAND_RAD_S,
            TWO_PI,
        )
        arrays = (self.theta, self.omega, self.theta_grid, self.omega_grid, self.measured)
        state = (*arrays, self.age, self._law, *self._edges)
        lin, gravity, trap = (plant.lin_matrix, plant.gravity_matrix, plant.trap_matrix)
        self._c = _core.Core(n, rows, lin, gravity, trap, terms, sensor, state)

    def run(self, targets: list[float], first_tick: int, count: int) -> None:
        self._c.run(targets, first_tick, count)

    def set_law(self, controller: int, kp: float, ki: float, consts: LawConstants) -> None:
        self._law[:] = 0.0
        self._c.set_law(controller, kp, ki, law_constants(consts), AGE_MARGIN)

    def law_states(self) -> tuple[LawState, ...]:
        return tuple(LawState._make(row) for row in self._law.tolist())

    def drive_v(self) -> FloatArray:
        drive: FloatArray = self._law[:, LawState._fields.index("drive_v")].copy()
        return drive

    @property
    def edge_stamps(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        last, period, count = self._edges
        return last, period, count


class ReferenceCore:
    """The bank's ticks in Python, on TactorPlant, Encoder and law_steps."""

    def __init__(self, plant: TactorPlant, encoder: Encoder | None) -> None:
        self._plant = plant
        self._encoder = encoder
        n = len(plant.omega_rad_s)
        self.measured = np.zeros(n)
        self.age = np.zeros(n)
        self._states = [ZERO_STATE] * n
        self._law: tuple[int, float, float, LawConstants] | None = None

    @property
    def theta_grid(self) -> FloatArray:
        return self._plant.theta_grid

    @property
    def omega_grid(self) -> FloatArray:
        return self._plant.omega_grid

    @property
    def omega(self) -> FloatArray:
        return self._plant.omega_rad_s

    def run(self, targets: list[float], first_tick: int, count: int) -> None:
        assert self._law is not None, "set_law first"
        plant, encoder = self._plant, self._encoder
        for tick in range(first_tick, first_tick + count):
            now_s = tick * plant.period_s
            if encoder is not None:
                measured, ages = encoder.read(now_s)
            else:
                measured, ages = plant.omega_rad_s.tolist(), [0.0] * len(targets)
            self._states = law_steps(*self._law, targets, measured, ages, self._states)
            self.measured, self.age = np.array(measured), np.array(ages)
            plant.run_clamped(self.drive_v())
            if encoder is not None:
                encoder.record(now_s, plant.theta_grid, plant.step_s)

    def set_law(self, controller: int, kp: float, ki: float, consts: LawConstants) -> None:
        self._law = (controller, kp, ki, consts)
        self._states = [ZERO_STATE] * len(self._states)

    def law_states(self) -> tuple[LawState, ...]:
        return tuple(self._states)

    def drive_v(self) -> FloatArray:
        return np.array([state.drive_v for state in self._states])

    @property
    def edge_stamps(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        encoder = self._encoder
        if encoder is None:
            return (np.zeros(len(self._states)),) * 3
        lists = (encoder.last_edge_us, encoder.period_us, encoder.edge_count)
        last, period, count = (np.array(values) for values in lists)
        return last, period, count
