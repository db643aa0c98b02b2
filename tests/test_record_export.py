"""CSV export: one row per tick, every column, telemetry joined as of each tick."""

from __future__ import annotations

import csv
import math
from dataclasses import replace
from pathlib import Path

from tactile_hil.record import schema
from tactile_hil.record.export import export_csv
from tactile_hil.record.recorder import Recorder
from tactile_hil.record.sample import synthetic_run, synthetic_telemetry

# Wall time far from sim time: the join must use the tick clock (t_s), not wall_s.
TICKS = list(synthetic_run(duration_s=60.0, rate_hz=2.0, wall0_s=1_700_000_000.0))
TICKS[95] = replace(TICKS[95], state=replace(TICKS[95].state, beta_deg=math.nan))


def _record(path: Path) -> None:
    rec = Recorder.open(path, {"aircraft": "c172p"})
    for tick in TICKS:
        rec.record_tick(tick)
        if tick.t_s >= 5.0:  # telemetry starts late: the first ticks have none
            tel = synthetic_telemetry(int(tick.t_s * 1000), tick.frame)
            rec.record_telemetry(tick.t_s + 0.1, tel)
    rec.close()


def test_one_row_per_tick_with_every_column(tmp_path: Path) -> None:
    path = tmp_path / "run.sqlite"
    _record(path)
    out = export_csv(path)
    assert out == tmp_path / "run.csv"
    with open(out, newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == len(TICKS)
    header = list(rows[0])
    every = [
        c
        for cols in (schema.TICK_COLUMNS, schema.FLC_COLUMNS, schema.TACTOR_COLUMNS)
        for c, _ in cols
    ]
    assert header[0] == "tick" and set(every) <= set(header)
    assert {f"lim_{item.name}_proximity" for item in TICKS[0].envelope.limits} <= set(header)
    assert {f"tel_speed{i}_rad_s" for i in range(1, 17)} <= set(header)

    row, tick = rows[95], TICKS[95]
    assert float(row["flight_gamma_deg"]) == tick.flight.gamma_deg  # exact round trip
    assert float(row["lim_gamma_upper_margin"]) == tick.envelope.limit("gamma_upper").margin
    assert row["cue"] == tick.frame.cue.value
    assert row["state_beta_deg"] == ""  # NaN is an empty field
    assert float(row["t3_hz"]) == tick.frame.tactors[2].frequency_hz


def test_telemetry_is_the_newest_at_or_before_the_tick(tmp_path: Path) -> None:
    path = tmp_path / "run.sqlite"
    _record(path)
    with open(export_csv(path, tmp_path / "out" / "x.csv"), newline="") as handle:
        rows = list(csv.DictReader(handle))
    # Telemetry of tick k arrives 0.1 s after it, so tick k sees that of tick k-1.
    assert rows[10]["tel_device_ms"] == ""  # t = 5.0 s: its own sample is not there yet
    assert rows[11]["tel_device_ms"] == "5000"
    assert math.isclose(float(rows[11]["tel_age_s"]), 0.4)
    assert rows[40]["tel_armed"] == "1"
