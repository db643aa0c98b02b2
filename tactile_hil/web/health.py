"""The health panel's content, from the daemon's status (live) or a recording; pure.

Time is passed in. One shape for both (docs/web.md): ``sim``, ``link``, ``tcu``, ``rec``,
``logic``, ``aircraft``; a value a recording does not hold is ``null``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from tactile_hil.model import AircraftState, Telemetry

# The recording counts as failing this long after its last write error.
REC_FAILING_S = 3.0


def field_ages_ms(state: AircraftState | None, now_s: float) -> dict[str, float | None]:
    """Age of each field of ``state`` at daemon time ``now_s`` (null: never received)."""
    if state is None:
        return {}
    out: dict[str, float | None] = {}
    for name, stamp in sorted(state.stamp_s.items()):
        age = (now_s - stamp) * 1000.0
        out[name] = round(age) if math.isfinite(age) else None
    return out


def tcu_health(tel: Telemetry | None) -> dict[str, Any]:
    if tel is None:
        return {"armed": None, "tripped": None, "trips": None, "rx_errors": None, "faults": None}
    return {
        "armed": tel.armed,
        "tripped": tel.watchdog_tripped,
        "trips": tel.trip_count,
        "rx_errors": tel.rx_errors,
        "faults": tel.fault_mask,
    }


@dataclass(slots=True)
class LiveHealth:
    """Turns consecutive status samples into rates and states (the only memory here)."""

    _last: tuple[float, int] | None = None  # (now_s, states received)
    _states_hz: float = 0.0
    _rec_errors: int = 0
    _rec_error_s: float = -math.inf

    def build(
        self,
        status: Mapping[str, Any],
        state: AircraftState | None,
        tel: Telemetry | None,
        now_s: float,
    ) -> dict[str, Any]:
        sim = status.get("sim", {})
        states = int(sim.get("states", 0))
        if self._last is not None and now_s > self._last[0]:
            self._states_hz = (states - self._last[1]) / (now_s - self._last[0])
        self._last = (now_s, states)
        return {
            "sim": {
                "source": sim.get("source"),
                "fresh": sim.get("fresh"),
                "stale": sim.get("stale_fields", []),
                "rate_x": sim.get("rate"),
                "states_hz": round(self._states_hz, 1),
                "ages_ms": field_ages_ms(state, now_s),
                "joystick": _joystick(sim.get("stats", {}).get("joystick")),
            },
            "link": _link(status.get("link")),
            "tcu": tcu_health(tel),
            "rec": self._recording(status.get("recording"), now_s),
            "logic": _logic(status.get("logic", {})),
            "aircraft": status.get("aircraft"),  # the profile flown and why
        }

    def _recording(self, rec: Mapping[str, Any] | None, now_s: float) -> dict[str, Any]:
        if rec is None:
            return {"path": None, "state": "off"}
        stats = rec.get("stats", {})
        errors = int(stats.get("errors", 0))
        if errors > self._rec_errors:
            self._rec_errors, self._rec_error_s = errors, now_s
        failing = now_s - self._rec_error_s < REC_FAILING_S
        return {
            "path": rec.get("path"),
            "state": f"failing: {stats.get('last_error')}" if failing else "writing",
            "rows": stats.get("rows_written"),
            "dropped": stats.get("rows_dropped"),
            "buffered": stats.get("buffered"),
        }


def _link(link: Mapping[str, Any] | None) -> dict[str, Any]:
    if link is None:
        return {"state": None}
    stats = link.get("stats", {})
    decoder = stats.get("decoder", {})
    return {
        "state": link.get("state"),
        "url": link.get("url"),
        "sent": stats.get("frames_sent"),
        "acked": stats.get("frames_acked"),
        "reconnects": stats.get("reconnects"),
        "skipped": stats.get("skipped_periods"),
        "rx_dropped": sum(v for k, v in decoder.items() if k not in ("frames", "seq_gaps")),
    }


def _joystick(stick: Mapping[str, Any] | None) -> dict[str, Any] | None:
    """The joystick pilot's state (None when the scenario's pilot flies): the page shows
    ``warning`` in its header while the controls hold at neutral trim."""
    if stick is None:
        return None
    return {
        "connected": stick.get("connected"),
        "device": stick.get("device"),
        "unplugs": stick.get("unplugs"),
        "warning": stick.get("warning"),
    }


def _logic(logic: Mapping[str, Any]) -> dict[str, Any]:
    return {
        "ticks": logic.get("ticks"),
        "no_data_ticks": logic.get("no_data_ticks"),
        "alerts": logic.get("alerts"),
    }
