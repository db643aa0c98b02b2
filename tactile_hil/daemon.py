"""The asyncio daemon: sim side, logic side and TCU side, one synchronous pass per state.

A state published by the sim side (an X-Plane datagram's callback, a JSBSim tick) is taken
through the logic in the same call, and its frame handed to the TCU link, which writes it
in that pass too when its pacing allows: no task wakes another on the way from sim to
skin. The tick-rate cap holds a pass back (the newest state is then taken when the cap
allows: those in between coalesce in the latest-value slot), and a silent stream still
ticks (idle passes, ``Daemon.idle_wait_s``), so that it turns into the "no data" cue.

Only this module reads clocks (``loop.time()`` for freshness and pacing, ``time.time()``
for the recording's wall stamps); everything it calls gets time as an argument.
"""

from __future__ import annotations

import asyncio
import time
from collections.abc import Coroutine, Sequence
from dataclasses import dataclass, field
from typing import Any

import structlog

from tactile_hil.config.profiles import AircraftChoice
from tactile_hil.logic.gate import TickGate
from tactile_hil.logic.pipeline import Pipeline
from tactile_hil.model import AircraftState, Cue, Telemetry, TickRecord
from tactile_hil.record.recorder import Recorder, flush_forever
from tactile_hil.service.notify import Notifier, watchdog_forever
from tactile_hil.settings import RunSettings
from tactile_hil.sim.sides import SimSide
from tactile_hil.slot import LatestSlot
from tactile_hil.tcu.link import TcuLink
from tactile_hil.tcu.supervision import LinkState

log = structlog.get_logger("tactile_hil.daemon")

# How often a silent stream's last state is re-evaluated, so that it turns into the "no
# data" cue within sim_stale_s + this (< 0.5 s).
LOGIC_IDLE_S = 0.05
# systemd's watchdog is fed only while the logic side has ticked this recently.
HEALTHY_TICK_AGE_S = 2.0
ALERT_CUES = (Cue.ALERT_VERTICAL, Cue.ALERT_SIDE, Cue.ALERT_ENVELOPE)


def idle_wait_s(after_idle_pass: bool, stale_s: float) -> float:
    """How long after the last pass the next idle pass is due.

    After a pass on a new state, its newest fields go stale only ``stale_s`` (their
    time-to-live) later, so the first idle pass comes one LOGIC_IDLE_S short of that: a
    stream of states wakes nobody, and a stopped stream still shows the no-data cue within
    stale_s + LOGIC_IDLE_S (a field that had stopped before goes stale sooner; it shows at
    that first idle pass at the latest). Capped so that the watchdog stays fed."""
    if after_idle_pass:
        return LOGIC_IDLE_S
    return min(max(LOGIC_IDLE_S, stale_s - LOGIC_IDLE_S), HEALTHY_TICK_AGE_S / 2)


def tick_gate(settings: RunSettings, speedup: float, like: TickGate | None = None) -> TickGate:
    """The cap of ``tick_cap_hz`` per second of flight, on the loop clock: ``speedup`` is
    JSBSim's simulated seconds per wall second (1 for X-Plane, which flies in real time)."""
    return TickGate.at_most(settings.tick_cap_hz * speedup, like=like)


@dataclass(slots=True)
class Summary:
    """What a run did; printed at the end of ``tactile-hil run``."""

    wall_s: float = 0.0
    first_t_s: float | None = None
    last_t_s: float = 0.0
    ticks: int = 0
    frames_sent: int = 0
    frames_acked: int = 0
    no_data_ticks: int = 0
    alerts: dict[str, int] = field(default_factory=lambda: {c.value: 0 for c in ALERT_CUES})
    exit_reason: str = ""
    recording: str = ""  # where the run was recorded, and whether the file holds it all

    @property
    def sim_s(self) -> float:
        """Seconds of flight shown (sim time for JSBSim, receive time span for X-Plane)."""
        return 0.0 if self.first_t_s is None else self.last_t_s - self.first_t_s

    def lines(self) -> list[str]:
        alerts = ", ".join(f"{k}={v}" for k, v in self.alerts.items())
        return [
            f"run ended ({self.exit_reason}): {self.wall_s:.1f} s wall, {self.sim_s:.1f} s "
            f"of flight, {self.ticks} ticks",
            f"TCU frames sent {self.frames_sent}, acknowledged {self.frames_acked}",
            f"limit alerts raised: {alerts}; ticks without data: {self.no_data_ticks}",
            *([self.recording] if self.recording else []),
        ]


class Daemon:
    """One run: owns the three sides and the stop signal."""

    def __init__(
        self,
        settings: RunSettings,
        pipeline: Pipeline,
        sim: SimSide,
        recorder: Recorder | None = None,
        notifier: Notifier | None = None,
        aircraft: AircraftChoice | None = None,
    ) -> None:
        self.settings = settings
        self.pipeline = pipeline
        # The profile flown and why (``--aircraft auto`` changes it as X-Plane's does).
        self.aircraft = aircraft or AircraftChoice(pipeline.aircraft, "configured")
        self.sim = sim
        self.recorder = recorder
        self.notifier = notifier or Notifier(None, None)
        self.started_s = 0.0
        self._last_tick_s = 0.0
        self.states: LatestSlot[AircraftState] = LatestSlot()
        self.ticks: LatestSlot[TickRecord] = LatestSlot()
        self.summary = Summary()
        self._stop = asyncio.Event()
        self._last_cue = Cue.OFF
        self._last_tel: Telemetry | None = None
        self._sim_fresh = False
        self.link: TcuLink | None = None
        self._capped: asyncio.TimerHandle | None = None  # a pass the tick cap held back
        # Fixed for the run, as the speed is (a reload does not change it).
        self._speedup = 1.0 if settings.source == "xplane" else settings.speed
        self.gate = tick_gate(settings, self._speedup)

    def reload(
        self, settings: RunSettings, pipeline: Pipeline, aircraft: AircraftChoice | None = None
    ) -> list[str]:
        """Swap in a new configuration without touching the TCU link.

        Returns the settings that changed but only take effect at the next start (the
        source, the TCU, the speed: they are fixed for a run).
        """
        fixed = ("source", "tcu", "speed", "xplane_host", "xplane_port", "scenario", "web",
                 "web_rate_hz", "web_token", "xplane_mode", "xplane_bind_port",
                 "xplane_source_port", "xplane_version", "xplane_rate_hz", "tick_rate_hz",
                 "command_rate_hz", "pilot", "joystick_map")  # fmt: skip
        pending = [k for k in fixed if getattr(settings, k) != getattr(self.settings, k)]
        self.settings = settings
        self.switch_aircraft(pipeline, aircraft or AircraftChoice(pipeline.aircraft, "configured"))
        self.gate = tick_gate(settings, self._speedup, like=self.gate)
        if self.recorder is not None:
            self.recorder.record_event(self._sim_time(), "config_reloaded", {"pending": pending})
        return pending

    def switch_aircraft(self, pipeline: Pipeline, aircraft: AircraftChoice) -> None:
        """Fly ``pipeline`` (built for ``aircraft``) from the next tick on; a change of
        profile is logged and recorded, with its warnings and alerts."""
        pipeline.take_memory(self.pipeline)
        self.pipeline = pipeline
        was, self.aircraft = self.aircraft, aircraft
        if aircraft.summary() == was.summary():
            return
        info = {**aircraft.summary(), "was": was.aircraft.name}
        log.info("aircraft_changed", **info)
        for warning in aircraft.warnings:
            log.warning("aircraft_warning", warning=warning)
        for alert in aircraft.alerts:
            log.error("aircraft_alert", alert=alert)
        if self.recorder is not None:
            t = self._sim_time()
            self.recorder.record_event(t, "aircraft_changed", info)
            if aircraft.alerts:
                self.recorder.record_event(t, "aircraft_alert", {"alerts": list(aircraft.alerts)})

    def status(self) -> dict[str, object]:
        """What ``tactile-hil status`` shows (built by tactile_hil.service.status)."""
        from tactile_hil.service.status import daemon_status

        return daemon_status(self, asyncio.get_running_loop().time())

    @property
    def stopping(self) -> bool:
        """A stop was requested: the tasks end their loops."""
        return self._stop.is_set()

    def newest(self) -> tuple[int, TickRecord | None, Telemetry | None]:
        """(tick version, newest tick, newest telemetry): what the web view samples."""
        return self.ticks.version, self.ticks.value, self._last_tel

    def request_stop(self, reason: str) -> None:
        if not self._stop.is_set():
            self.summary.exit_reason = reason
            self._stop.set()

    async def _sim_side(self) -> None:
        await self.sim.run(self.on_state)
        self.request_stop("scenario finished")

    def on_state(self, state: AircraftState) -> None:
        """The sim side's publish: one pass through the logic to the link, now, unless
        the tick cap holds it back (then one pass when the cap allows, with the newest)."""
        self.states.put(state)
        if self._capped is not None or self._stop.is_set():
            return  # a held-back pass is scheduled: it will take the newest state
        loop = asyncio.get_running_loop()
        wait_s = self.gate.wait_s(loop.time())
        if wait_s > 0.0:
            self._capped = loop.call_later(wait_s, self._capped_pass)
        else:
            self._pass()

    def _capped_pass(self) -> None:
        self._capped = None
        if not self._stop.is_set():
            self._pass()

    def _pass(self) -> None:
        """One logic tick on the newest state; its frame to the link."""
        link = self.link
        assert link is not None
        now = self._last_tick_s = asyncio.get_running_loop().time()
        self.gate.tick(now, self.states.version)
        state = self.states.value
        if state is None:
            link.submit(self.pipeline.idle_frame(0.0))
            return
        rec = self.pipeline.step(state, now, time.time())
        link.submit(rec.frame)
        if rec.flight.valid != self._sim_fresh:
            self._sim_fresh = rec.flight.valid
            self._sim_event(rec)
        self._count(rec)
        self.ticks.put(rec)
        if self.recorder is not None:
            self.recorder.record_tick(rec)

    async def _idle_passes(self) -> None:
        """A pass whenever idle_wait_s went by without one: a silent stream goes stale."""
        loop = asyncio.get_running_loop()
        idle_pass_s = self._last_tick_s  # the start counts as one: no state to wait for
        # Not `while True`: the loop also ends on the stop flag, not only on cancellation
        # (Python 3.11's asyncio.wait_for can swallow a cancel; this stays safe whatever).
        while not self._stop.is_set():
            wait_s = idle_wait_s(self._last_tick_s == idle_pass_s, self.settings.sim_stale_s)
            await asyncio.sleep(max(0.0, self._last_tick_s + wait_s - loop.time()))
            idle = loop.time() - self._last_tick_s >= wait_s
            if idle and self._capped is None and not self._stop.is_set():
                self._pass()
                idle_pass_s = self._last_tick_s

    def on_telemetry(self, tel: Telemetry) -> None:
        """The TCU link's callback for every valid telemetry frame: recorded, and its
        arming and watchdog edges recorded as events."""
        last, self._last_tel = self._last_tel, tel
        if self.recorder is None:
            return
        t = self._sim_time()
        self.recorder.record_telemetry(t, tel)
        if tel.watchdog_tripped and (last is None or not last.watchdog_tripped):
            self.recorder.record_event(t, "tcu_tripped", {"trip_count": tel.trip_count})
        if last is not None and tel.armed != last.armed:
            kind = "tcu_armed" if tel.armed else "tcu_disarmed"
            self.recorder.record_event(t, kind, {"trip_count": tel.trip_count})

    def on_link_state(self, new: LinkState, old: LinkState) -> None:
        """The TCU link's callback at every change of its state: logged and recorded."""
        log.info("tcu_link", state=new.value, was=old.value)
        if self.recorder is not None:
            self.recorder.record_event(self._sim_time(), f"link_{new.value}", {"was": old.value})

    def _sim_event(self, rec: TickRecord) -> None:
        kind = "sim_fresh" if rec.flight.valid else "sim_stale"
        log.info(kind, stale_fields=list(rec.flight.stale_fields))
        if self.recorder is not None:
            self.recorder.record_event(
                rec.t_s, kind, {"stale_fields": list(rec.flight.stale_fields)}
            )

    def _sim_time(self) -> float:
        rec = self.ticks.value
        return rec.t_s if rec is not None else 0.0

    def healthy(self) -> bool:
        """The logic loop is turning (what systemd's watchdog keep-alive vouches for)."""
        loop = asyncio.get_running_loop()
        return loop.time() - self._last_tick_s < HEALTHY_TICK_AGE_S

    def _count(self, rec: TickRecord) -> None:
        s = self.summary
        s.ticks += 1
        if s.first_t_s is None:
            s.first_t_s = rec.t_s
        s.last_t_s = rec.t_s
        cue = rec.frame.cue
        if cue is Cue.NO_DATA:
            s.no_data_ticks += 1
        if cue in ALERT_CUES and cue is not self._last_cue:
            s.alerts[cue.value] += 1
        self._last_cue = cue

    async def run(self, link: TcuLink, views: Sequence[Coroutine[Any, Any, None]] = ()) -> Summary:
        """Run the three sides until the flight ends or a stop is requested; ``views``
        (e.g. the terminal view) run beside them and are cancelled with them."""
        loop = asyncio.get_running_loop()
        started = self.started_s = self._last_tick_s = loop.time()
        self.link = link
        async with asyncio.TaskGroup() as tg:
            link_task = tg.create_task(link.run(), name="tcu-side")
            workers = [
                tg.create_task(self._sim_side(), name="sim-side"),
                tg.create_task(self._idle_passes(), name="logic-idle"),
            ]
            workers.append(tg.create_task(watchdog_forever(self.notifier, self.healthy)))
            if self.recorder is not None:
                workers.append(tg.create_task(flush_forever(self.recorder), name="flush"))
            workers += [tg.create_task(view, name="view") for view in views]
            self.notifier.ready(f"flying {self.settings.aircraft}")
            stop = tg.create_task(self._stop.wait(), name="stop")
            await asyncio.wait([stop, link_task], return_when=asyncio.FIRST_COMPLETED)
            for task in workers:
                task.cancel()
            if self._capped is not None:
                self._capped.cancel()
            self.notifier.stopping()
            # Motors off before anything closes: a stop by SIGINT or SIGTERM leaves them all off.
            await link.close()
            link_task.cancel()
        self.summary.wall_s = loop.time() - started
        self.summary.frames_sent = link.stats.frames_sent
        self.summary.frames_acked = link.stats.frames_acked
        return self.summary
