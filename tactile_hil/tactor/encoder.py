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
"""

from __future__ import annotations

import numpy as np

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
        self.last_edge_us = np.full(n, -np.inf)  # stamp of the newest edge
        self.period_us = np.full(n, np.inf)  # stamp difference of the two newest edges
        self.edge_count = np.zeros(n)  # edges seen (float: exact to 2^53)
        self._per_rad = 1.0 / self.pitch_rad
        self._columns = np.arange(n)
        self._back = np.array([[0.0], [1.0]])  # offsets of the two newest marks, in marks

    def record(self, start_s: float, theta_grid: FloatArray, step_s: float) -> None:
        """Capture the edges of one plant period (``theta_grid`` rows ``step_s`` apart)."""
        k_first = np.floor(theta_grid[0] * self._per_rad)
        k_last = np.floor(theta_grid[-1] * self._per_rad)
        new = k_last - k_first
        if not np.count_nonzero(new):
            return
        n = theta_grid.shape[1]
        # The newest mark passed and the one before it, located in one pass: row j of the
        # grid is the first at or past the mark, the edge lies between rows j-1 and j.
        marks = (k_last - self._back) * self.pitch_rad
        j = np.maximum((theta_grid[:, None, :] >= marks).argmax(axis=0), 1)
        flat = theta_grid.ravel()
        idx = j * n + self._columns
        hi = flat[idx]
        lo = flat[idx - n]
        # Columns without an edge have hi = lo: the tiny term keeps the division finite and
        # their (meaningless) stamps are masked below.
        frac = (marks - lo) / (hi - lo + 1e-300)
        stamp_us = np.floor(start_s * 1e6 + (j - 1 + frac) * (step_s * 1e6))
        moved = new >= 1
        prev = np.where(new >= 2, stamp_us[1], self.last_edge_us)
        self.period_us = np.where(moved, stamp_us[0] - prev, self.period_us)
        self.last_edge_us = np.where(moved, stamp_us[0], self.last_edge_us)
        self.edge_count += new

    def read(self, now_s: float) -> tuple[FloatArray, FloatArray]:
        """Speed (rad/s) as the firmware computes it at ``now_s``, and its age (s).

        The age is the time from the middle of the interval the speed averages to ``now_s``:
        (now − last edge) + P/2 for a period measurement, half the silence for the timeout
        bound, 0 when the speed reads 0.
        """
        silence_us = np.floor(now_s * 1e6) - self.last_edge_us
        interval_us = np.maximum(np.maximum(self.period_us, silence_us), 1.0)
        valid = silence_us <= self.timeout_us
        speed: FloatArray = np.where(valid, self.pitch_rad / (interval_us * 1e-6), 0.0)
        age_us = np.where(
            self.period_us >= silence_us, silence_us + 0.5 * self.period_us, 0.5 * silence_us
        )
        age_s: FloatArray = np.where(valid & (speed > 0.0), age_us * 1e-6, 0.0)
        return speed, age_s
