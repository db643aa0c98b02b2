"""Optical encoder (QRE1113 + Schmitt trigger) and the firmware's period-based speed.

``marks_per_rev`` reflective marks sit at θ = 2πk/n on the rotor. Each mark passing the sensor
is an edge, time-stamped by a free-running 1 µs capture timer (stamps are whole µs). The
firmware's speed, read at a control tick at time ``now``:

* P = stamp(last edge) − stamp(edge before), age = now − stamp(last edge), both in µs;
* ω = (2π/n) / max(P, age): if no edge arrived for longer than the last period, the motor is
  slower than the last period says, and ω can be at most (2π/n)/age (the timeout bound);
* ω = 0 with fewer than two edges, or when age > ``timeout_s`` (100 ms: the same silence
  flags the tactor faulty in docs/protocol.md).

Edges are located on the plant's substep grid by linear interpolation of θ (error ≪ 1 µs at
20 kHz). Only forward rotation is modelled: the half-bridge drive never reverses the motor.
The state is kept per motor in Python lists and updated with float arithmetic: a motor has
about one edge per millisecond, and numpy calls on 16-element arrays cost more than the loop.
This is the reference of the compiled bank core (tactile_hil/tactor/_core.c), which mirrors
it; tests/test_tactor_core.py compares their stamps.
"""

from __future__ import annotations

import math
from bisect import bisect_left

from tactile_hil.tactor.plant import TWO_PI, FloatArray

DEFAULT_TIMEOUT_S = 0.1


class Encoder:
    """Edge capture for ``n`` motors with ``marks_per_rev`` (≥ 1) marks each."""

    def __init__(self, n: int, marks_per_rev: int, timeout_s: float = DEFAULT_TIMEOUT_S) -> None:
        if marks_per_rev < 1:
            raise ValueError("an encoder needs at least one mark per revolution")
        self.marks_per_rev = marks_per_rev
        self.pitch_rad = TWO_PI / marks_per_rev
        self.timeout_us = timeout_s * 1e6
        self.last_edge_us = [-math.inf] * n  # stamp of the newest edge
        self.period_us = [math.inf] * n  # stamp difference of the two newest edges
        self.edge_count = [0.0] * n  # edges seen (float: exact to 2^53)
        self.per_rad = 1.0 / self.pitch_rad  # marks per radian

    def record(self, start_s: float, theta_grid: FloatArray, step_s: float) -> None:
        """Capture the edges of one plant period (``theta_grid`` rows ``step_s`` apart).

        A column rises through each mark once (forward rotation), so a bisection finds the
        first row at or past it; the edge lies between that row and the one before (row 1
        at least), by linear interpolation. The stamp is the µs timer value, floored.
        """
        per_rad, pitch = self.per_rad, self.pitch_rad
        last_edge, period, count = self.last_edge_us, self.period_us, self.edge_count
        columns: list[list[float]] | None = None
        start_us = start_s * 1e6
        step_us = step_s * 1e6
        floor = math.floor
        # The marks at the period's ends per motor (two rows to lists, float floors: cheaper
        # than numpy calls on 16 elements); then only the motors that passed one.
        first, final = theta_grid[0].tolist(), theta_grid[-1].tolist()
        for i in range(len(first)):
            k_last = floor(final[i] * per_rad)
            new = k_last - floor(first[i] * per_rad)
            if not new:
                continue
            count[i] += new
            if new < 0:
                continue
            if columns is None:
                columns = theta_grid.T.tolist()
            column = columns[i]
            rows = len(column)
            # The newest mark, then (two or more edges this period) the one before it.
            stamps = []
            for k in (k_last, k_last - 1) if new >= 2 else (k_last,):
                mark = k * pitch
                j = bisect_left(column, mark)
                j = 1 if j >= rows or j < 1 else j
                lo = column[j - 1]
                frac = (mark - lo) / (column[j] - lo + 1e-300)
                stamps.append(float(floor(start_us + (j - 1 + frac) * step_us)))
            previous = stamps[1] if new >= 2 else last_edge[i]
            period[i] = stamps[0] - previous
            last_edge[i] = stamps[0]

    def read(
        self, now_s: float, motors: list[int] | None = None
    ) -> tuple[list[float], list[float]]:
        """Speed (rad/s) as the firmware computes it at ``now_s``, and its age (s), for each
        of ``motors`` (indices, in that order; all by default).

        The age is the time from the middle of the interval the speed averages to ``now_s``:
        (now − last edge) + P/2 for a period measurement, half the silence for the timeout
        bound, 0 when the speed reads 0.
        """
        now_us = float(math.floor(now_s * 1e6))
        speeds: list[float] = []
        ages: list[float] = []
        last_edge, period_us = self.last_edge_us, self.period_us
        for i in range(len(last_edge)) if motors is None else motors:
            last, period = last_edge[i], period_us[i]
            silence = now_us - last
            interval = silence if silence > period else period
            if silence <= self.timeout_us:
                speed = self.pitch_rad / ((interval if interval > 1.0 else 1.0) * 1e-6)
            else:
                speed = 0.0
            speeds.append(speed)
            if speed > 0.0:
                age_us = silence + 0.5 * period if period >= silence else 0.5 * silence
                ages.append(age_us * 1e-6)
            else:
                ages.append(0.0)
        return speeds, ages
