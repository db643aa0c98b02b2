"""The sim side of the daemon: where AircraftState comes from, paced on the event loop.

- ``jsbsim``: JSBSim flies the scripted scenario, ``speed`` simulated seconds per wall
  second, one state published per logic tick (``tick_rate_hz`` of simulated time).
- ``xplane``: X-Plane flies; states arrive over UDP at X-Plane's pace.
- ``jsbsim+xplane``: JSBSim flies with the human's controls read from X-Plane, and X-Plane
  shows the JSBSim aircraft (VEHX), the paper's HIL set-up.

``xplane_host`` ``auto`` (or empty) finds X-Plane on this machine by its beacon; any other
value is used as given. A remote host makes the link bind 0.0.0.0, since the replies
come back over that network (only packets from that host are then accepted).
"""

from __future__ import annotations

import asyncio
import ipaddress
from dataclasses import asdict
from typing import TYPE_CHECKING, Any, Protocol

from tactile_hil.config.aircraft import AUTO
from tactile_hil.errors import ConfigError, TransportUnavailable
from tactile_hil.model import AircraftState, Publish
from tactile_hil.settings import RunSettings
from tactile_hil.sim.xplane.flight import XPlaneFlight
from tactile_hil.sim.xplane.link import XPlaneConfig, XPlaneLink
from tactile_hil.sim.xplane.visual import XPlaneVisual

if TYPE_CHECKING:
    from tactile_hil.sim.joystick.pilot import JoystickPilot

# JSBSim steps are done in bursts between yields to the loop, at most this long (wall), so
# the TCU side keeps its 50 Hz command rate even when the sim runs 20x real time.
MAX_BURST_S = 0.005


class SimSide(Protocol):
    async def open(self) -> None:
        """Take what the run needs from the system (X-Plane's socket, its host's address)
        before anything else starts; raises ConfigError naming the setting."""

    async def run(self, publish: Publish) -> None:
        """Publish states until the flight ends (returns) or is cancelled."""

    def rate(self) -> float:
        """Simulated seconds per wall second achieved so far (1.0 for X-Plane)."""

    def stats(self) -> dict[str, object]:
        """Counters of this side, for ``tactile-hil status``."""


class JsbsimSide:
    """Paces a JsbsimFlight against the loop clock at ``speed`` x real time."""

    def __init__(self, settings: RunSettings) -> None:
        from tactile_hil.config.aircraft import load_aircraft
        from tactile_hil.sim.jsbsim_flight import JsbsimFlight
        from tactile_hil.sim.scenario import load_scenario

        self.pilot: JoystickPilot | None = None
        if settings.pilot == "joystick":
            from tactile_hil.config.controllers import load_controller
            from tactile_hil.sim.joystick.pilot import JoystickPilot

            self.pilot = JoystickPilot(load_controller(settings.joystick_map))
        self.flight = JsbsimFlight(
            load_aircraft(settings.aircraft), load_scenario(settings.scenario)
        )
        self.speed = settings.speed
        self.tick_s = 1.0 / settings.tick_rate_hz
        self._rate = 0.0

    async def open(self) -> None:
        """JSBSim is in this process; a joystick pilot starts SDL's joystick subsystem
        (raises TransportUnavailable if SDL cannot)."""
        if self.pilot is not None:
            self.pilot.start()

    def rate(self) -> float:
        return self._rate

    def stats(self) -> dict[str, object]:
        flight = self.flight
        return {
            "sim_time_s": round(flight.sim_time_s, 2),
            "steps": flight.steps,
            "done": self.pilot is None and flight.done,  # a joystick flies until stopped
            "rejected_values": flight.rejected_values,
            **({} if self.pilot is None else {"joystick": self.pilot.status()}),
        }

    async def run(self, publish: Publish) -> None:
        try:
            await self._fly(publish)
        finally:
            if self.pilot is not None:
                self.pilot.close()

    async def _fly(self, publish: Publish) -> None:
        loop = asyncio.get_running_loop()
        flight, pilot = self.flight, self.pilot
        t0 = loop.time()
        next_tick = 0.0
        # A joystick pilot flies until stopped: the scenario only gives the start.
        while pilot is not None or not flight.done:
            if pilot is not None:  # one poll per burst: microseconds (sim/joystick/pilot.py)
                flight.set_pilot_input(pilot.controls(flight.trim))
            # Simulated time the wall clock allows; never run ahead of it.
            allowed = (loop.time() - t0) * self.speed
            burst_end = loop.time() + MAX_BURST_S
            while flight.sim_time_s < min(allowed, next_tick) and loop.time() < burst_end:
                flight.step()
            if flight.sim_time_s >= next_tick:
                publish(flight.state(loop.time()))
                next_tick += self.tick_s
            wall_of_next = t0 + min(next_tick, flight.sim_time_s + flight.dt_s) / self.speed
            await asyncio.sleep(max(0.0, wall_of_next - loop.time()))
            elapsed = loop.time() - t0
            self._rate = flight.sim_time_s / elapsed if elapsed > 0 else 0.0


def xplane_config(settings: RunSettings) -> XPlaneConfig:
    """The link configuration that ``settings`` ask for. Raises pydantic ValidationError."""
    common: dict[str, Any] = {
        "version": settings.xplane_version,
        "rate_hz": settings.xplane_rate_hz,
        "mode": settings.xplane_mode,
        "bind_port": settings.xplane_bind_port,
        "source_port": settings.xplane_source_port,
    }
    host = settings.xplane_host.strip()
    if host in ("", "auto"):
        return XPlaneConfig.model_validate({"host": None, **common})
    try:
        remote = not ipaddress.ip_address(host).is_loopback
    except ValueError:  # a name: only "localhost" is taken as this machine
        remote = host != "localhost"
    return XPlaneConfig.model_validate(
        {
            "host": host,
            "port": settings.xplane_port,
            "bind_host": "0.0.0.0" if remote else "127.0.0.1",
            **common,
        }
    )


async def open_link(link: XPlaneLink) -> None:
    """Resolve X-Plane's host and bind the socket now; raises ConfigError naming the
    setting (a name that does not resolve, a port in use) in one line."""
    try:
        await link.resolve()
    except TransportUnavailable as exc:
        raise ConfigError("run settings", "xplane_host", str(exc)) from exc
    try:
        link.bind()
    except TransportUnavailable as exc:
        raise ConfigError("run settings", "xplane_bind_port", str(exc)) from exc


class XPlaneSide:
    """Mode ``xplane``: the daemon's clock stamps every field."""

    def __init__(self, settings: RunSettings) -> None:
        auto = settings.aircraft == AUTO  # then X-Plane names the aircraft
        self.flight = XPlaneFlight(xplane_config(settings), identify=auto)

    async def open(self) -> None:
        await open_link(self.flight.link)

    def rate(self) -> float:
        return 1.0  # X-Plane runs at its own pace, in real time

    def stats(self) -> dict[str, object]:
        """Link and codec counters, for ``tactile-hil status``."""
        self.flight.link.kernel_drops()  # the kernel's count as of now
        return asdict(self.flight.stats)

    async def run(self, publish: Publish) -> None:
        await self.flight.run(publish)


class JsbsimXPlaneSide:
    """Mode ``jsbsim+xplane``: JSBSim paced as in mode ``jsbsim``, X-Plane as the view."""

    def __init__(self, settings: RunSettings) -> None:
        self.jsbsim = JsbsimSide(settings)
        self.visual = XPlaneVisual(xplane_config(settings))

    async def open(self) -> None:
        await open_link(self.visual.link)

    def rate(self) -> float:
        return self.jsbsim.rate()

    def stats(self) -> dict[str, object]:
        """VEHX, override, control-input and link counters, for ``tactile-hil status``."""
        self.visual.link.kernel_drops()
        return asdict(self.visual.stats)

    async def run(self, publish: Publish) -> None:
        flight = self.jsbsim.flight

        def tick(state: AircraftState) -> None:
            self.visual.push(state)
            # None while X-Plane's controls are stale: the scripted pilot flies meanwhile.
            flight.set_pilot_input(self.visual.latest_pilot_input)
            publish(state)

        async with asyncio.TaskGroup() as tasks:
            visual = tasks.create_task(self.visual.run())
            await self.jsbsim.run(tick)
            visual.cancel()


def build_sim_side(settings: RunSettings) -> SimSide:
    """The sim side named by ``settings.source``; raises ConfigError for a bad file."""
    if settings.source == "jsbsim":
        return JsbsimSide(settings)
    if settings.source == "xplane":
        return XPlaneSide(settings)
    return JsbsimXPlaneSide(settings)
