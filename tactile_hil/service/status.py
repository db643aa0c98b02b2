"""What ``tactile-hil status`` shows: each side of a running daemon, as one JSON object."""

from __future__ import annotations

import dataclasses
import os
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from tactile_hil.daemon import Daemon


def daemon_status(daemon: Daemon, now_s: float) -> dict[str, object]:
    """The sim side, the logic side, the link and the recording at ``now_s`` (loop clock)."""
    rec = daemon.ticks.value
    settings = daemon.settings
    out: dict[str, object] = {
        "pid": os.getpid(),
        "uptime_s": round(now_s - daemon.started_s, 1),
        "settings": settings.model_dump(mode="json"),
        "aircraft": daemon.aircraft.summary(),
        "sim": {
            "source": settings.source,
            "rate": round(daemon.sim.rate(), 2),
            "t_s": None if rec is None else round(rec.t_s, 2),
            "states": daemon.states.version,
            "fresh": rec is not None and rec.flight.valid,
            "stale_fields": [] if rec is None else list(rec.flight.stale_fields),
            "stats": daemon.sim.stats(),
        },
        "logic": {
            "ticks": daemon.summary.ticks,
            "coalesced": daemon.gate.coalesced,
            "cue": None if rec is None else rec.frame.cue.value,
            "binding_limit": None if rec is None else rec.envelope.binding,
            "alerts": daemon.summary.alerts,
            "no_data_ticks": daemon.summary.no_data_ticks,
            "flc": dataclasses.asdict(daemon.pipeline.flc.stats),
        },
    }
    link = daemon.link
    if link is not None:
        out["link"] = {
            "url": link.url,
            "state": link.state.value,
            "stats": dataclasses.asdict(link.stats),
        }
    if daemon.recorder is not None:
        stats = daemon.recorder.stats
        out["recording"] = {
            "path": str(daemon.recorder.path),
            "stats": dataclasses.asdict(stats),
            "incomplete": stats.incomplete,
        }
    return out
