"""Flatten a recording to CSV: one row per tick with every recorded column.

Columns, in order: the tick table (``tick`` is its id), the FLC table, the tactor table,
then per limit ``lim_<name>_limit``, ``_value``, ``_margin``, ``_proximity``, ``_binds``,
then the newest telemetry sample received at or before the tick (an as-of join on the
tick clock ``t_s``), as ``tel_<column>`` with ``tel_age_s``, empty before the first sample.
NaN and NULL are written as empty fields; infinities as ``inf`` / ``-inf``; floats in
Python's shortest round-trip form.
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from tactile_hil.record.reader import RunReader


def export_csv(path: Path, out: Path | None = None) -> Path:
    """Write recording ``path`` as CSV to ``out`` (default: beside it, suffix .csv).

    Raises FileNotFoundError or ValueError (from RunReader.open) for a missing or foreign
    file; OSError if ``out`` cannot be written.
    """
    target = out if out is not None else path.with_suffix(".csv")
    columns: dict[str, list[Any]] = {}
    with RunReader.open(path) as run:
        tick = run.columns("tick")
        tick_t_s = tick["t_s"]
        columns["tick"] = _cells(tick.pop("id"))
        flc, tactor = run.columns("flc"), run.columns("tactor")
        del flc["tick_id"], tactor["tick_id"]  # the same as the tick's id
        for table in (tick, flc, tactor):
            columns.update((name, _cells(values)) for name, values in table.items())
        for name in run.limits():
            series = run.limit(name)
            columns[f"lim_{name}_limit"] = _cells(series.limit)
            columns[f"lim_{name}_value"] = _cells(series.value)
            columns[f"lim_{name}_margin"] = _cells(series.margin)
            columns[f"lim_{name}_proximity"] = _cells(series.proximity)
            columns[f"lim_{name}_binds"] = series.binds.astype(np.int64).tolist()
        columns.update(_telemetry_as_of(run.columns("telemetry"), tick_t_s))
    target.parent.mkdir(parents=True, exist_ok=True)
    with open(target, "w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(columns)
        writer.writerows(zip(*columns.values(), strict=True))
    return target


def _telemetry_as_of(
    tel: dict[str, npt.NDArray[Any]], tick_t_s: npt.NDArray[Any]
) -> dict[str, list[Any]]:
    """For each tick, the newest telemetry with ``t_s <= tick_t_s`` (empty before the first)."""
    tel_t = tel["t_s"].astype(np.float64)
    order = np.argsort(tel_t, kind="stable")  # arrival order is nearly, not surely, time order
    idx = np.searchsorted(tel_t[order], tick_t_s.astype(np.float64), side="right") - 1
    missing = np.flatnonzero(idx < 0).tolist()
    pick = order[np.maximum(idx, 0)] if len(tel_t) else np.zeros(len(tick_t_s), np.int64)
    out: dict[str, list[Any]] = {}
    for name, values in tel.items():
        if name == "id":
            continue
        picked = values[pick] if len(tel_t) else np.full(len(tick_t_s), np.nan)
        out["tel_t_s" if name == "t_s" else f"tel_{name}"] = _cells(picked, missing)
    age = tick_t_s.astype(np.float64) - (tel_t[pick] if len(tel_t) else np.nan)
    out["tel_age_s"] = _cells(age, missing)
    return out


def _cells(values: npt.NDArray[Any], blank: list[int] | None = None) -> list[Any]:
    """Python values for csv (which formats floats with repr, fast); NaN and ``blank`` empty."""
    cells: list[Any] = values.tolist()
    if values.dtype.kind == "f":
        for i in np.flatnonzero(np.isnan(values)).tolist():
            cells[i] = ""
    for i in blank or ():
        cells[i] = ""
    return cells
