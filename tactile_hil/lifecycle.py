"""One daemon's life: pidfile, control socket, recording, reload on SIGHUP, clean stop.

``run`` in the foreground and ``start`` in the background run the same code; ``start``
only detaches it and waits until its control socket answers.
"""

from __future__ import annotations

import asyncio
import dataclasses
import gc
import os
import signal
import sys
import time
from pathlib import Path
from typing import Any, TextIO

import structlog

from tactile_hil.config.loader import blame
from tactile_hil.daemon import Daemon, Summary
from tactile_hil.logic.pipeline import build_pipeline
from tactile_hil.record.recorder import Recorder, run_path
from tactile_hil.service.control import ControlServer, Handler
from tactile_hil.service.liveview import LIVE_PERIOD_S, draw_forever
from tactile_hil.service.notify import Notifier
from tactile_hil.service.reload import Reloader, SettingsLoader, choose
from tactile_hil.service.runtime import PidFile, RuntimePaths, default_state_dir
from tactile_hil.settings import RunSettings
from tactile_hil.sim.sides import XPlaneSide, build_sim_side
from tactile_hil.tcu.keeper import ChildKeeper
from tactile_hil.tcu.link import TcuLink
from tactile_hil.tcu.specs import TcuProcess, open_tcu
from tactile_hil.web.live import live_web
from tactile_hil.web.server import WebServer

log = structlog.get_logger("tactile_hil.lifecycle")

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def open_recorder(settings: RunSettings) -> Recorder:
    """A new recording file: ``record_dir`` if set, else the state folder's runs/."""
    started = time.time()
    default = run_path(default_state_dir(), started, Path(settings.aircraft).stem)
    path = default if settings.record_dir is None else settings.record_dir / default.name
    meta = {
        "aircraft": settings.aircraft,
        "scenario": "" if settings.source == "xplane" else settings.scenario,
        "source": settings.source,
        "config": settings.model_dump(mode="json"),
        "started_wall_s": started,
    }
    return Recorder.open(path, meta)


async def serve(load: SettingsLoader, live: TextIO | None) -> Summary:
    """Build everything (a config error surfaces before anything starts), then fly.

    Raises ConfigError, AlreadyRunning, TransportUnavailable before the run starts.
    """
    loop = asyncio.get_running_loop()
    early: list[str] = []
    # Until the daemon runs, a SIGINT/SIGTERM is remembered, then honoured at once: a
    # Ctrl-C during start-up still stops the TCU cleanly rather than raising mid-build.
    for sig in STOP_SIGNALS:
        loop.add_signal_handler(sig, early.append, sig.name)
    try:
        return await _serve(load, live, early)
    finally:
        for sig in (*STOP_SIGNALS, signal.SIGHUP):
            loop.remove_signal_handler(sig)


async def _serve(load: SettingsLoader, live: TextIO | None, early: list[str]) -> Summary:
    settings = load()
    aircraft = choose(settings, None)
    pipeline = build_pipeline(settings, aircraft.aircraft)
    with blame("run settings"):
        sim = build_sim_side(settings)
    paths = RuntimePaths.resolve().ensure()
    with PidFile(paths.pidfile):
        await sim.open()  # X-Plane's host and socket: refused here, before any child starts
        recorder = open_recorder(settings)
        log.info("recording", path=str(recorder.path))
        flying = False  # until then a failure leaves no recording behind
        try:
            tcu = await open_tcu(settings.tcu)
        except BaseException:
            recorder.discard()
            raise
        try:
            daemon = Daemon(settings, pipeline, sim, recorder, Notifier.from_env(), aircraft)
            link = TcuLink(
                tcu.endpoint,
                command_rate_hz=settings.command_rate_hz,
                on_telemetry=daemon.on_telemetry,
                on_state=daemon.on_link_state,
            )
            keeper = keep_child(tcu, link)
            reloader = Reloader(daemon, load)
            if isinstance(sim, XPlaneSide):  # --aircraft auto: X-Plane names it
                sim.flight.on_aircraft = reloader.aircraft_seen

            loop = asyncio.get_running_loop()
            loop.add_signal_handler(signal.SIGHUP, reloader.request)
            for sig in STOP_SIGNALS:
                loop.add_signal_handler(sig, daemon.request_stop, sig.name)
            if early:
                daemon.request_stop(early[0])
            web_view = live_web(
                settings, daemon, pipeline.layout, lambda: daemon.pipeline.aircraft, sys.stdout
            )
            async with web_view as web:
                handlers = _handlers(daemon, reloader, web, keeper)
                async with ControlServer(paths.control_socket, handlers):
                    flying = True
                    # What start-up built lives for the whole run: out of the collector's
                    # sight, a full collection (~30 ms over it, holding the GIL) no longer
                    # stalls a tick, or the loop while a reload builds in its thread.
                    gc.freeze()
                    summary = await _fly(daemon, link, live, keeper)
        finally:
            await (tcu.stop() if keeper is None else keeper.stop())
            if flying:
                recorder.close()
            else:
                recorder.discard()
        summary.recording = recording_line(recorder)
        return summary


def keep_child(tcu: TcuProcess, link: TcuLink) -> ChildKeeper[TcuProcess] | None:
    """A keeper for the TCU child ``run`` started (None for a TCU at a URL): restarted when
    it exits, the link pointed at the new one's pty or port."""
    if tcu.restart is None:
        return None
    return ChildKeeper(tcu, tcu.restart, lambda child: link.retarget(child.endpoint))


async def _fly(
    daemon: Daemon, link: TcuLink, live: TextIO | None, keeper: ChildKeeper[TcuProcess] | None
) -> Summary:
    views = [] if live is None else [draw_forever(live, daemon, LIVE_PERIOD_S)]
    if keeper is None:
        return await daemon.run(link, views)
    watch = asyncio.create_task(keeper.run(), name="tcu-child")
    try:
        return await daemon.run(link, views)
    finally:
        await keeper.stop()
        await watch


def recording_line(recorder: Recorder) -> str:
    """The summary's last line: where the run is, and what it lacks if anything."""
    lacks = recorder.stats.incomplete
    if lacks is None:
        return f"recording {recorder.path}: complete"
    return f"recording {recorder.path}: INCOMPLETE ({lacks})"


def _handlers(
    daemon: Daemon,
    reloader: Reloader,
    web: WebServer | None,
    keeper: ChildKeeper[TcuProcess] | None = None,
) -> dict[str, Handler]:
    """The control socket's commands."""

    async def status(_: dict[str, Any]) -> dict[str, Any]:
        web_status = None if web is None else web.status()
        child = None if keeper is None else dataclasses.asdict(keeper.stats)
        return {
            **daemon.status(),
            "reload_error": reloader.last_error,
            "web": web_status,
            "tcu_child": child,
        }

    async def stop(_: dict[str, Any]) -> dict[str, Any]:
        daemon.request_stop("stop requested")
        return {"stopping": True, "pid": os.getpid()}

    async def reload(_: dict[str, Any]) -> dict[str, Any]:
        return await reloader.reload()

    return {"status": status, "stop": stop, "reload": reload}


def run_foreground(load: SettingsLoader, *, log_level: str = "info") -> int:
    """``tactile-hil run``: fly until the scenario ends or a signal arrives; exit 0."""
    from tactile_hil.logs import configure_logging

    settings = load()  # validate before touching the terminal
    live_on = settings.live == "on" or (settings.live == "auto" and sys.stdout.isatty())
    # The live view owns the terminal: keep routine log lines out of its way.
    configure_logging(level="warning" if live_on and log_level == "info" else log_level)
    summary = asyncio.run(serve(load, sys.stdout if live_on else None))
    for line in summary.lines():
        print(line)
    return 0
