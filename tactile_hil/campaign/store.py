"""Campaign results on disk: one row per flight, in small Parquet parts under ``DIR/flights``.

Each part is written to a temporary name and renamed into place (atomic on POSIX), so a
crash or a Ctrl-C leaves only whole parts; a re-run reads the keys already there and
skips those flights. A key found twice (a flight rerun after ``--retry-failed``, or two
runs racing) counts once: a finished row wins over a failed one, then the first part.
"""

from __future__ import annotations

import os
import uuid
from collections.abc import Iterable, Mapping
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from tactile_hil.campaign.metrics import LIMITS

_PER_LIMIT = (("exceedances", pa.int64()), ("outside_s", pa.float64()),
              ("worst_excess", pa.float64()), ("min_margin", pa.float64()))  # fmt: skip

SCHEMA = pa.schema(
    [
        ("key", pa.string()),
        ("aircraft", pa.string()),
        ("scenario", pa.string()),
        ("pilot", pa.string()),
        ("display", pa.string()),
        ("seed", pa.int64()),
        ("status", pa.string()),  # "ok" or "failed"
        ("error", pa.string()),
        *[(f"{limit}_{name}", kind) for limit in LIMITS for name, kind in _PER_LIMIT],
        ("exceedances", pa.int64()),
        ("outside_s", pa.float64()),
        ("alerts", pa.int64()),
        ("false_alarms", pa.int64()),
        ("unwarned_exceedances", pa.int64()),
        ("lead_to_exceedance_s", pa.list_(pa.float64())),
        ("lead_to_recovery_s", pa.list_(pa.float64())),
        ("alert_duty", pa.float64()),
        ("cue_changes_per_min", pa.float64()),
        ("pattern_changes_per_min", pa.float64()),
        ("ticks", pa.int64()),
        ("reactions", pa.int64()),
        ("first_reaction_s", pa.float64()),
        ("sim_s", pa.float64()),
        ("intent_scale", pa.float64()),
        ("wind_kt", pa.float64()),
        ("wind_from_deg", pa.float64()),
        ("turbulence_fps", pa.float64()),
        ("turbulence_severity", pa.int64()),
        ("payload_scale", pa.float64()),
        ("fuel_fraction", pa.float64()),
    ]
)


class ResultStore:
    def __init__(self, out_dir: str | Path) -> None:
        self.dir = Path(out_dir)
        self.parts = self.dir / "flights"

    def write(self, rows: Iterable[Mapping[str, object]]) -> Path | None:
        """One new part with ``rows`` (none: nothing written); returns its path."""
        rows = list(rows)
        if not rows:
            return None
        self.parts.mkdir(parents=True, exist_ok=True)
        table = pa.Table.from_pylist([dict(r) for r in rows], schema=SCHEMA)
        name = f"part-{uuid.uuid4().hex}.parquet"
        tmp = self.parts / f".{name}.tmp"
        pq.write_table(table, tmp)
        os.replace(tmp, self.parts / name)
        return self.parts / name

    def table(self) -> pa.Table:
        """Every flight once, sorted by key (the same table whatever engine wrote it)."""
        files = sorted(self.parts.glob("part-*.parquet")) if self.parts.is_dir() else []
        if not files:
            return SCHEMA.empty_table()
        table = pa.concat_tables([pq.read_table(f, schema=SCHEMA) for f in files])
        keys = table.column("key").to_pylist()
        ok = table.column("status").to_pylist()
        chosen: dict[str, int] = {}
        for i, (key, status) in enumerate(zip(keys, ok, strict=True)):
            j = chosen.get(key)
            if j is None or (status == "ok" and ok[j] != "ok"):
                chosen[key] = i
        order = [chosen[k] for k in sorted(chosen)]
        return table.take(pa.array(order, type=pa.int64()))

    def finished(self, *, with_failed: bool = True) -> set[str]:
        """Keys of the flights already done (failed ones too unless ``with_failed`` is off)."""
        table = self.table()
        keys = table.column("key").to_pylist()
        status = table.column("status").to_pylist()
        return {k for k, s in zip(keys, status, strict=True) if with_failed or s == "ok"}
