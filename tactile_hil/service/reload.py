"""SIGHUP or ``tactile-hil reload``: re-read every file off the loop, swap at once.

Reading, validating and building (YAML, pydantic, the FLC's tables, the motor band) take
~100 ms; done on the event loop they stopped the ticks long enough for the device to
play "display lost". They run in a worker thread instead (``asyncio.to_thread``); the
loop keeps ticking meanwhile and only the swap happens on it, between two ticks, so no
tick ever sees half a configuration. The new pipeline takes the old one's memory (the
flight-data tracker, the slots on show, the FLC's counters): a reload is not a restart
of the stream, so no sim_stale/sim_fresh pair is recorded for it.

Whatever goes wrong while building, the old configuration stays and the reason is kept
in one line for ``status`` (``reload_error``).

``--aircraft auto``: when X-Plane names another aircraft, the same path builds the
pipeline for its profile (the settings stay as they are) and swaps it in; a reload
chooses again for the aircraft X-Plane last named, so edited ``match:`` lists count.
"""

from __future__ import annotations

import asyncio
import dataclasses
from collections.abc import Callable, Coroutine
from typing import TYPE_CHECKING, Any

import structlog

from tactile_hil.config.aircraft import AUTO, load_aircraft
from tactile_hil.config.loader import blame, config_path
from tactile_hil.config.profiles import GENERIC, AircraftChoice, choose_aircraft, load_fleet
from tactile_hil.errors import ConfigError
from tactile_hil.logic.pipeline import Pipeline, build_pipeline
from tactile_hil.settings import RunSettings
from tactile_hil.sim.xplane.identity import Identity

if TYPE_CHECKING:  # the daemon is above the service modules: a type only
    from tactile_hil.daemon import Daemon

log = structlog.get_logger("tactile_hil.reload")

SettingsLoader = Callable[[], RunSettings]


WAITING = "waiting for X-Plane to name its aircraft: generic profile meanwhile"


def choose(settings: RunSettings, identity: Identity | None) -> AircraftChoice:
    """The profile to fly: the named file, else (auto) the one X-Plane's aircraft
    matches, or the fallback. Raises ConfigError for a broken aircraft file."""
    if settings.aircraft != AUTO:
        with blame(config_path("aircraft", settings.aircraft)):
            return AircraftChoice(load_aircraft(settings.aircraft), "configured")
    generic = load_aircraft(GENERIC)
    if identity is None:
        return AircraftChoice(generic, "identifying", warnings=(WAITING,))
    fleet = load_fleet()
    return choose_aircraft(fleet, generic, identity.icao, identity.acf_path, identity.limits)


Built = tuple[RunSettings, Pipeline, AircraftChoice]


def _build(load: SettingsLoader, identity: Identity | None) -> Built:
    settings = load()
    choice = choose(settings, identity)
    return settings, build_pipeline(settings, choice.aircraft), choice


def _rechoose(settings: RunSettings, pipeline: Pipeline, identity: Identity | None) -> Built:
    """Only the aircraft changes: the FLC, the layout and the motor band stay (no rebuild
    of the FLC's tables, the bulk of a reload's ~100 ms)."""
    choice = choose(settings, identity)
    return settings, dataclasses.replace(pipeline, aircraft=choice.aircraft), choice


def one_line(exc: BaseException) -> str:
    """``exc`` as the single line ``status`` shows."""
    if isinstance(exc, ConfigError):
        return str(exc)
    return " ".join(f"{type(exc).__name__}: {exc}".split())


class Reloader:
    """Re-reads every file on request; keeps the old configuration on any error."""

    def __init__(self, daemon: Daemon, load: SettingsLoader) -> None:
        self.daemon = daemon
        self.load = load
        self.last_error: str | None = None
        self._lock = asyncio.Lock()  # one reload at a time, in the order asked
        self._tasks: set[asyncio.Task[dict[str, Any]]] = set()
        self.identity: Identity | None = None  # the aircraft X-Plane named last

    def aircraft_seen(self, identity: Identity) -> None:
        """X-Plane names another aircraft (called on the loop): switch profile."""
        self.identity = identity
        self._spawn(self.switch(), "aircraft")

    async def switch(self) -> dict[str, Any]:
        """Choose the profile for the aircraft X-Plane named last, with the settings and
        the pipeline in use."""
        daemon = self.daemon
        return await self._swap(
            lambda: _rechoose(daemon.settings, daemon.pipeline, self.identity), reload=False
        )

    def request(self) -> None:
        """Start a reload from a signal handler (which cannot await it)."""
        self._spawn(self.reload(), "reload")

    def _spawn(self, job: Coroutine[Any, Any, dict[str, Any]], name: str) -> None:
        task = asyncio.get_running_loop().create_task(job, name=name)
        self._tasks.add(task)
        task.add_done_callback(self._tasks.discard)

    async def reload(self) -> dict[str, Any]:
        """Re-read every file; keep the old configuration on any error."""
        return await self._swap(lambda: _build(self.load, self.identity), reload=True)

    async def _swap(self, build: Callable[[], Built], reload: bool) -> dict[str, Any]:
        async with self._lock:  # one at a time: the pipeline read in build stays current
            self.daemon.notifier.reloading()
            try:
                built = await asyncio.to_thread(build)
            except Exception as exc:  # the designed path for any mistake: keep the old
                self.last_error = one_line(exc)
                if isinstance(exc, ConfigError):
                    log.error("reload_refused", error=self.last_error)
                else:
                    log.exception("reload_refused", error=self.last_error)
                return {"reloaded": False, "error": self.last_error}
            finally:
                self.daemon.notifier.ready()
            self.last_error = None
            settings, pipeline, choice = built
            if not reload:
                self.daemon.switch_aircraft(pipeline, choice)
                return {"reloaded": False, "aircraft": choice.summary()}
            pending = self.daemon.reload(settings, pipeline, choice)
            log.info("reloaded", needs_restart=pending)
            return {"reloaded": True, "needs_restart": pending}
