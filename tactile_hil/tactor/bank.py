"""A bank of tactors as the TCU sees them: controller at 1 kHz, plant at 20 kHz, encoders.

Each control tick, in this order (as the firmware's 1 kHz interrupt does):

1. the speed is read from the encoder (or exactly, with ``marks_per_rev`` = 0);
2. the controller computes the drive voltage, clamped to [0, v_supply];
3. the plant runs one period at that voltage and the encoder captures its edges.

This module is in-process and deterministic: time advances only through :meth:`advance`.

Speed (the fake TCU runs 16 of these ≥ 10x faster than real time): the plant is one pass of
numpy calls for all motors; encoder and controllers are Python float loops over the motors
(cheaper than numpy on 16-element arrays). Two exact shortcuts: a bank whose motors all rest
at 0 V skips the plant (:meth:`TactorPlant.hold_period`), and a bank that is fully quiet
(all off, at rest, sensors reading 0, controller state at its fixed point) skips whole ticks
in :meth:`advance` while the targets stay off: such a tick changes nothing but the time.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tactile_hil.tactor.control import (
    PAPER_KI,
    PAPER_KP,
    ZERO_STATE,
    LawConstants,
    LawState,
    controller_id,
    law_steps,
)
from tactile_hil.tactor.encoder import Encoder
from tactile_hil.tactor.params import TactorParams
from tactile_hil.tactor.plant import FloatArray, TactorPlant

CONTROL_PERIOD_S = 1e-3  # the firmware's control loop runs at 1 kHz


def _read_only(a: FloatArray | list[float]) -> FloatArray:
    view = np.array(a) if isinstance(a, list) else a.view()
    view.flags.writeable = False
    return view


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
    ) -> None:
        self.params = params
        self.n = n
        self.marks_per_rev = params.marks_per_rev if marks_per_rev is None else marks_per_rev
        self._plant = TactorPlant(params, n, CONTROL_PERIOD_S, substeps, theta0_rad)
        self._encoder = Encoder(n, self.marks_per_rev) if self.marks_per_rev > 0 else None
        # The controller's nominal model: the plant's own parameters unless told otherwise
        # (per-unit spread, or a robustness test).
        self.model = params if model is None else model
        self._consts = LawConstants.from_params(self.model, CONTROL_PERIOD_S)
        self._ticks = 0
        self._pending_s = 0.0
        self._zero_ages = [0.0] * n
        self._measured = [0.0] * n
        self._age = self._zero_ages
        self._quiet = False  # the last tick left the bank at its all-off fixed point
        self.set_controller(controller, kp, ki)

    def set_controller(self, controller: int | str, kp: float, ki: float) -> None:
        """Select a controller and its gains (kp 1/s, ki 1/s²); clears the controller memory.

        Raises ValueError for an unknown controller.
        """
        self.controller = controller_id(controller)
        self.kp = float(kp)
        self.ki = float(ki)
        self._states = [ZERO_STATE] * self.n
        self._quiet = False

    @property
    def time_s(self) -> float:
        """Simulated time, s (whole control periods)."""
        return self._ticks * CONTROL_PERIOD_S

    @property
    def measured_rad_s(self) -> FloatArray:
        """Speed each controller used at the latest tick, rad/s (read-only)."""
        return _read_only(self._measured)

    @property
    def measured_age_s(self) -> FloatArray:
        """Age of that speed (s from the middle of the interval it averages; read-only)."""
        return _read_only(self._age)

    @property
    def law_states(self) -> tuple[LawState, ...]:
        """Each controller's memory after the latest tick."""
        return tuple(self._states)

    @property
    def true_rad_s(self) -> FloatArray:
        """Plant speed now, rad/s (read-only)."""
        return _read_only(self._plant.omega_rad_s)

    @property
    def drive_v(self) -> FloatArray:
        """Drive voltage of the latest tick, V in [0, v_supply] (read-only)."""
        return _read_only([state.drive_v for state in self._states])

    def _tick(self, targets: list[float]) -> None:
        now_s = self._ticks * CONTROL_PERIOD_S
        plant = self._plant
        if self._encoder is None:
            measured = plant.omega_rad_s.tolist()
            ages = self._zero_ages
        else:
            measured, ages = self._encoder.read(now_s)
        old = self._states
        states = law_steps(
            self.controller, self.kp, self.ki, self._consts, targets, measured, ages, old
        )
        drive = [state.drive_v for state in states]
        resting = (
            plant.gravity_sticks and not any(drive) and not np.count_nonzero(plant.omega_rad_s)
        )
        if resting:
            plant.hold_period()  # exact: nothing moves, so there are no edges either
        else:
            plant.run_clamped(np.array(drive))
            if self._encoder is not None:
                self._encoder.record(now_s, plant.theta_grid, plant.step_s)
        self._quiet = (
            resting and states == old and not any(measured) and not any(targets_on(targets))
        )
        self._measured, self._age, self._states = measured, ages, states
        self._ticks += 1

    def _periods(self, duration_s: float) -> int:
        self._pending_s += duration_s
        count = int(self._pending_s / CONTROL_PERIOD_S + 1e-9)
        self._pending_s -= count * CONTROL_PERIOD_S
        return count

    def _targets(self, targets_rad_s: FloatArray) -> list[float]:
        targets = np.asarray(targets_rad_s, dtype=np.float64)
        if targets.shape != (self.n,):
            raise ValueError(f"targets must have shape ({self.n},), not {targets.shape}")
        values: list[float] = targets.tolist()
        return values

    def advance(self, targets_rad_s: FloatArray, duration_s: float) -> None:
        """Run ``duration_s`` of simulated time with constant targets (rad/s, one per motor).

        Raises ValueError if ``targets_rad_s`` does not have one value per motor.
        """
        targets = self._targets(targets_rad_s)
        count = self._periods(duration_s)
        if self._quiet and not any(targets_on(targets)):
            # A quiet bank kept off stays exactly as it is; an ideal sensor would still pass
            # on the plant's speed (a signed zero) at each tick.
            if count and self._encoder is None:
                self._measured = self._plant.omega_rad_s.tolist()
            self._ticks += count
            return
        for _ in range(count):
            self._tick(targets)

    def trace(self, targets_rad_s: FloatArray, duration_s: float) -> BankTrace:
        """Like :meth:`advance`, recording every plant grid point and every tick."""
        targets = self._targets(targets_rad_s)
        t0 = self.time_s
        grid_t = self._plant.t_grid_s[:-1, 0]
        times, speeds, ticks, measured, drive = [], [], [], [], []
        for _ in range(self._periods(duration_s)):
            start = self.time_s
            self._tick(targets)
            times.append(start + grid_t)
            speeds.append(self._plant.omega_grid[:-1])
            ticks.append(start)
            measured.append(self._measured)
            drive.append([state.drive_v for state in self._states])
        times.append(np.array([self.time_s]))
        speeds.append(self._plant.omega_rad_s[None, :])
        return BankTrace(
            t_s=np.concatenate(times) - t0,
            true_rad_s=np.concatenate(speeds),
            tick_s=np.array(ticks) - t0,
            measured_rad_s=np.array(measured),
            drive_v=np.array(drive),
        )


def targets_on(targets: list[float]) -> list[bool]:
    """Which motors a target list turns on (target > 0, as the controllers decide)."""
    return [target > 0.0 for target in targets]
