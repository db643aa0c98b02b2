"""A recording as the web view shows it: columns read once, any tick's view on demand.

Read with tactile_hil.record.reader (the same columns ``plot`` and ``export`` use). Each
tick's telemetry is the newest sample that had arrived by then (telemetry is stamped on the
tick clock); its link state the newest ``link_*`` event before it. Frame counters are not
recorded, so they show as null.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from tactile_hil.model import NUM_TACTORS
from tactile_hil.record.reader import EventRow, RunInfo, RunReader
from tactile_hil.web.messages import CHART_LIMITS, HISTORY_S, ChartRow, TickView

FloatArray = npt.NDArray[np.float64]
TICK_COLUMNS = (
    "t_s", "wall_s", "flight_gamma_deg", "flight_turn_rate_dps", "flight_bank_deg",
    "flight_nz_g", "flight_ias_kt", "flight_valid", "flight_stale_fields", "env_binding",
)  # fmt: skip
ALERTS = ("alert_vertical", "alert_side", "alert_envelope")
MAX_MARKS = 500  # timeline marks; a run with more shows the first ones
HISTORY_ROWS = 1200  # a seek sends the last 60 s thinned to this many rows
RATE_WINDOW_S = 1.0  # the sim rate is measured over this much recorded wall time


@dataclass(frozen=True, slots=True)
class Recording:
    path: Path
    info: RunInfo
    t_s: FloatArray
    wall_s: FloatArray
    cue: npt.NDArray[np.object_]
    hz: npt.NDArray[np.float32]  # (ticks, 16)
    on_ms: npt.NDArray[np.int32]
    off_ms: npt.NDArray[np.int32]
    chart: FloatArray  # (ticks, len(CHART_FIELDS))
    valid: npt.NDArray[np.bool_]
    stale: npt.NDArray[np.object_]
    binding: npt.NDArray[np.object_]
    margin: FloatArray
    unit: npt.NDArray[np.object_]
    telemetry: dict[str, npt.NDArray[Any]]  # telemetry columns, arrival order
    events: list[EventRow]

    @property
    def ticks(self) -> int:
        return len(self.t_s)

    def index_at(self, t_s: float) -> int:
        """The tick shown at sim time ``t_s``: the last one at or before it."""
        i = int(np.searchsorted(self.t_s, t_s, side="right")) - 1
        return min(max(i, 0), self.ticks - 1)

    def _telemetry_index(self, i: int) -> int | None:
        tel_t = self.telemetry["t_s"]
        j = int(np.searchsorted(tel_t, self.t_s[i], side="right")) - 1
        return None if j < 0 else j

    def view(self, i: int) -> TickView:
        j = self._telemetry_index(i)
        tel = self.telemetry
        speeds = None
        if j is not None:
            speeds = [float(tel[f"speed{k}_rad_s"][j]) for k in range(1, NUM_TACTORS + 1)]
        return TickView(
            version=i + 1,
            t_s=float(self.t_s[i]),
            wall_s=float(self.wall_s[i]),
            cue=str(self.cue[i]),
            hz=self.hz[i].tolist(),
            on_ms=self.on_ms[i].tolist(),
            off_ms=self.off_ms[i].tolist(),
            speeds_rad_s=speeds,
            armed=None if j is None else bool(tel["armed"][j]),
            tripped=None if j is None else bool(tel["watchdog_tripped"][j]),
            chart=tuple(self.chart[i].tolist()),
            valid=bool(self.valid[i]),
            stale_fields=[s for s in str(self.stale[i]).split(",") if s],
            binding=str(self.binding[i]),
            margin=float(self.margin[i]),
            unit=str(self.unit[i]),
        )

    def history(self, i: int) -> list[ChartRow]:
        """The chart rows of the 60 s up to tick ``i``, thinned to HISTORY_ROWS."""
        lo = int(np.searchsorted(self.t_s, self.t_s[i] - HISTORY_S, side="left"))
        step = max(1, math.ceil((i + 1 - lo) / HISTORY_ROWS))
        rows = self.chart[np.arange(i, lo - 1, -step)[::-1]]  # always ends at tick i
        return [tuple(r) for r in rows.tolist()]

    def health(self, i: int) -> dict[str, Any]:
        t = float(self.t_s[i])
        k = int(np.searchsorted(self.wall_s, self.wall_s[i] - RATE_WINDOW_S, side="left"))
        wall = float(self.wall_s[i] - self.wall_s[k])
        j = self._telemetry_index(i)
        tel = self.telemetry
        links = [e for e in self.events if e.kind.startswith("link_") and e.t_s <= t]
        flown = [e.detail for e in self.events if e.kind == "aircraft_changed" and e.t_s <= t]
        config = self.info.config if isinstance(self.info.config, dict) else {}
        return {
            "sim": {
                "source": self.info.source,
                "fresh": bool(self.valid[i]),
                "stale": [s for s in str(self.stale[i]).split(",") if s],
                "rate_x": round((t - float(self.t_s[k])) / wall, 2) if wall > 0 else None,
                "states_hz": None,
                "ages_ms": None,
            },
            "link": {
                "state": links[-1].kind.removeprefix("link_") if links else None,
                "url": config.get("tcu"),
                "sent": None,
                "acked": None,
            },
            "tcu": {
                "armed": None if j is None else bool(tel["armed"][j]),
                "tripped": None if j is None else bool(tel["watchdog_tripped"][j]),
                "trips": None if j is None else int(tel["trip_count"][j]),
                "rx_errors": None if j is None else int(tel["rx_errors"][j]),
                "faults": None if j is None else int(tel["fault_mask"][j]),
            },
            "rec": {"path": str(self.path), "state": "recorded", "rows": self.ticks},
            "logic": {"ticks": i + 1, "no_data_ticks": None, "alerts": None},
            "aircraft": flown[-1] if flown else None,
        }

    def timeline(self) -> dict[str, Any]:
        """Start, end and the marks: alerts raised (cue changes), link and TCU events."""
        cue = self.cue
        raised = [
            i for i in range(self.ticks) if cue[i] in ALERTS and (i == 0 or cue[i - 1] != cue[i])
        ]
        marks = [(float(self.t_s[i]), str(cue[i])) for i in raised]
        marks += [(e.t_s, e.kind) for e in self.events if e.kind != "config_reloaded"]
        marks.sort()
        return {
            "t0": float(self.t_s[0]),
            "t1": float(self.t_s[-1]),
            "ticks": self.ticks,
            "marks": [[round(t, 3), kind] for t, kind in marks[:MAX_MARKS]],
        }


def load_recording(path: Path) -> Recording:
    """Read ``path``. Raises FileNotFoundError, or ValueError for a foreign or empty file."""
    with RunReader.open(path) as run:
        info = run.run
        tick = run.columns("tick", TICK_COLUMNS)
        tactor = run.columns("tactor")
        limits = {name: run.limit(name) for name in run.limits()}
        speeds = [f"speed{k}_rad_s" for k in range(1, NUM_TACTORS + 1)]
        tel_names = ["t_s", "armed", "watchdog_tripped", "trip_count", "rx_errors", "fault_mask"]
        telemetry = run.columns("telemetry", [*tel_names, *speeds])
        events = run.events()
    n = min(len(tick["t_s"]), len(tactor["cue"]))
    if n == 0:
        raise ValueError(f"{path}: no ticks recorded")
    nan = np.full(n, np.nan)
    chart = [tick[f"flight_{name}"][:n] for name in ("gamma_deg", "turn_rate_dps", "bank_deg")]
    chart += [tick["flight_nz_g"][:n], tick["flight_ias_kt"][:n]]
    for name in CHART_LIMITS:
        series = limits.get(name)
        chart.append(nan if series is None else np.where(series.binds, series.limit, np.nan)[:n])
    binding = tick["env_binding"][:n]
    margin, unit = nan.copy(), np.full(n, "", dtype=object)
    for name, series in limits.items():
        mask = binding == name
        margin[mask] = series.margin[:n][mask]
        unit[mask] = series.unit

    def table(kind: str, dtype: type) -> npt.NDArray[Any]:
        cols = [tactor[f"t{k}_{kind}"][:n] for k in range(1, NUM_TACTORS + 1)]
        return np.stack(cols, axis=1).astype(dtype)

    return Recording(
        path=path,
        info=info,
        t_s=tick["t_s"][:n].astype(np.float64),
        wall_s=tick["wall_s"][:n].astype(np.float64),
        cue=tactor["cue"][:n],
        hz=table("hz", np.float32),
        on_ms=table("on_ms", np.int32),
        off_ms=table("off_ms", np.int32),
        chart=np.stack([tick["t_s"][:n], *chart], axis=1).astype(np.float64),
        valid=tick["flight_valid"][:n].astype(bool),
        stale=tick["flight_stale_fields"][:n],
        binding=binding,
        margin=margin,
        unit=unit,
        telemetry=telemetry,
        events=events,
    )
