"""A bank of tactors as the TCU sees them: controller at 1 kHz, plant at 20 kHz, encoders.

Each control tick, in this order (as the firmware's 1 kHz interrupt does):

1. the speed is read from the encoder (or exactly, with ``marks_per_rev`` = 0);
2. the controller computes the drive voltage, clamped to [0, v_supply];
3. the plant runs one period at that voltage and the encoder captures its edges.

This module is in-process and deterministic: time advances only through :meth:`advance`.

Speed (the fake TCU runs 16 of these; the bench's ``fake_tcu_realtime_factor``): the ticks
run in the compiled core (tactile_hil.tactor.core), a whole :meth:`TactorBank.advance` in
one call, every motor at every tick. ``reference=True`` runs the same ticks on the Python
plant, encoder and laws instead: the readable reference (8-16x slower with the motors
turning, ~130x at rest).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tactile_hil.tactor.control import PAPER_KI, PAPER_KP, LawConstants, LawState, controller_id
from tactile_hil.tactor.core import BankCore, CompiledCore, ReferenceCore
from tactile_hil.tactor.encoder import Encoder
from tactile_hil.tactor.params import TactorParams
from tactile_hil.tactor.plant import FloatArray, TactorPlant

CONTROL_PERIOD_S = 1e-3  # the firmware's control loop runs at 1 kHz


def _read_only(a: FloatArray) -> FloatArray:
    """A read-only copy: the core writes its arrays in place at the next tick."""
    copy = a.copy()
    copy.flags.writeable = False
    return copy


@dataclass(frozen=True, slots=True)
class BankTrace:
    """What :meth:`TactorBank.trace` recorded: plant grid samples and per-tick values."""

    t_s: FloatArray  # plant grid times, (samples,)
    true_rad_s: FloatArray  # (samples, n)
    tick_s: FloatArray  # control tick times, (ticks,)
    measured_rad_s: FloatArray  # speed the controller used at each tick, (ticks, n)
    drive_v: FloatArray  # voltage applied from each tick on, (ticks, n)


class TactorBank:
    """``n`` tactors, each with its own plant, encoder and controller state.

    ``marks_per_rev`` None takes the parameter file's value; 0 is an ideal speed sensor.
    ``controller`` is a PARAMS id or a name (see tactile_hil.tactor.control.CONTROLLERS).
    ``model`` is the parameter set the controllers believe in (default: ``params``).
    ``reference`` runs the Python reference core instead of the compiled one.
    Targets ≤ 0 turn a motor off. Durations are run in whole control periods; the remainder
    is carried to the next call, so many short calls add up to the same time as one long one.
    """

    def __init__(
        self,
        params: TactorParams,
        n: int = 16,
        marks_per_rev: int | None = None,
        controller: int | str = 3,
        kp: float = PAPER_KP,
        ki: float = PAPER_KI,
        theta0_rad: float | FloatArray = 0.0,
        substeps: int = 20,
        model: TactorParams | None = None,
        reference: bool = False,
    ) -> None:
        self.params = params
        self.n = n
        self.marks_per_rev = params.marks_per_rev if marks_per_rev is None else marks_per_rev
        plant = TactorPlant(params, n, CONTROL_PERIOD_S, substeps, theta0_rad)
        encoder = Encoder(n, self.marks_per_rev) if self.marks_per_rev > 0 else None
        self._core: BankCore = (ReferenceCore if reference else CompiledCore)(plant, encoder)
        self._grid_t = plant.t_grid_s[:-1, 0]
        # The controller's nominal model: the plant's own parameters unless told otherwise
        # (per-unit spread, or a robustness test).
        self.model = params if model is None else model
        self._consts = LawConstants.from_params(self.model, CONTROL_PERIOD_S)
        self._ticks = 0
        self._pending_s = 0.0
        self.set_controller(controller, kp, ki)

    def set_controller(self, controller: int | str, kp: float, ki: float) -> None:
        """Select a controller and its gains (kp 1/s, ki 1/s²); clears the controller memory.

        Raises ValueError for an unknown controller.
        """
        self.controller = controller_id(controller)
        self.kp = float(kp)
        self.ki = float(ki)
        self._core.set_law(self.controller, self.kp, self.ki, self._consts)

    @property
    def time_s(self) -> float:
        """Simulated time, s (whole control periods)."""
        return self._ticks * CONTROL_PERIOD_S

    @property
    def measured_rad_s(self) -> FloatArray:
        """Speed each controller used at the latest tick, rad/s (read-only)."""
        return _read_only(self._core.measured)

    @property
    def measured_age_s(self) -> FloatArray:
        """Age of that speed (s from the middle of the interval it averages; read-only)."""
        return _read_only(self._core.age)

    @property
    def law_states(self) -> tuple[LawState, ...]:
        """Each controller's memory after the latest tick."""
        return self._core.law_states()

    @property
    def true_rad_s(self) -> FloatArray:
        """Plant speed now, rad/s (read-only)."""
        return _read_only(self._core.omega)

    @property
    def drive_v(self) -> FloatArray:
        """Drive voltage of the latest tick, V in [0, v_supply] (read-only)."""
        return _read_only(self._core.drive_v())

    def _periods(self, duration_s: float) -> int:
        self._pending_s += duration_s
        count = int(self._pending_s / CONTROL_PERIOD_S + 1e-9)
        self._pending_s -= count * CONTROL_PERIOD_S
        return count

    def _targets(self, targets_rad_s: FloatArray | list[float]) -> list[float]:
        if isinstance(targets_rad_s, list) and len(targets_rad_s) == self.n:
            return targets_rad_s
        targets = np.asarray(targets_rad_s, dtype=np.float64)
        if targets.shape != (self.n,):
            raise ValueError(f"targets must have shape ({self.n},), not {targets.shape}")
        values: list[float] = targets.tolist()
        return values

    def advance(self, targets_rad_s: FloatArray | list[float], duration_s: float) -> None:
        """Run ``duration_s`` of simulated time with constant targets (rad/s, one per motor).

        Raises ValueError if ``targets_rad_s`` does not have one value per motor.
        """
        targets = self._targets(targets_rad_s)
        count = self._periods(duration_s)
        if count:
            self._core.run(targets, self._ticks, count)
            self._ticks += count

    def trace(self, targets_rad_s: FloatArray, duration_s: float) -> BankTrace:
        """Like :meth:`advance`, recording every plant grid point and every tick."""
        targets = self._targets(targets_rad_s)
        t0 = self.time_s
        times, speeds, ticks, measured, drive = [], [], [], [], []
        for _ in range(self._periods(duration_s)):
            start = self.time_s
            self._core.run(targets, self._ticks, 1)
            self._ticks += 1
            times.append(start + self._grid_t)
            speeds.append(self._core.omega_grid[:-1].copy())
            ticks.append(start)
            measured.append(self.measured_rad_s)
            drive.append(self.drive_v)
        times.append(np.array([self.time_s]))
        speeds.append(self.true_rad_s[None, :])
        return BankTrace(
            t_s=np.concatenate(times) - t0,
            true_rad_s=np.concatenate(speeds),
            tick_s=np.array(ticks) - t0,
            measured_rad_s=np.array(measured),
            drive_v=np.array(drive),
        )
