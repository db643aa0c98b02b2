"""The two X-Plane modes as sim sides of the daemon (tactile_hil.sources.SimSide).

* ``xplane``: :class:`XPlaneSide` publishes what X-Plane flies.
* ``jsbsim+xplane``: :class:`JsbsimXPlaneSide` flies JSBSim with the controls read from
  X-Plane and shows the result in X-Plane.

``xplane_host`` ``auto`` (or empty) finds X-Plane on this machine by its beacon; any other
value is used as given. A remote host makes the link bind 0.0.0.0, since the replies
come back over that network (only packets from that host are then accepted).
"""

from __future__ import annotations

import asyncio
import ipaddress
from dataclasses import asdict
from typing import Any

from tactile_hil.model import AircraftState
from tactile_hil.settings import RunSettings
from tactile_hil.sim.xplane.link import XPlaneConfig
from tactile_hil.sim.xplane.source import Publish, XPlaneSource
from tactile_hil.sim.xplane.visual import XPlaneVisual


def xplane_config(settings: RunSettings) -> XPlaneConfig:
    """The link configuration that ``settings`` ask for. Raises pydantic ValidationError."""
    common: dict[str, Any] = {
        "version": settings.xplane_version,
        "rate_hz": settings.xplane_rate_hz,
        "mode": settings.xplane_mode,
        "bind_port": settings.xplane_bind_port,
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


class XPlaneSide:
    """Mode ``xplane``: the daemon's clock stamps every field."""

    def __init__(self, settings: RunSettings) -> None:
        self.source = XPlaneSource(xplane_config(settings))

    def rate(self) -> float:
        return 1.0  # X-Plane runs at its own pace, in real time

    def stats(self) -> dict[str, object]:
        """Link and codec counters, for ``tactile-hil status``."""
        return asdict(self.source.stats)

    async def run(self, publish: Publish) -> None:
        await self.source.run(publish)


class JsbsimXPlaneSide:
    """Mode ``jsbsim+xplane``: JSBSim paced as in mode ``jsbsim``, X-Plane as the view."""

    def __init__(self, settings: RunSettings) -> None:
        from tactile_hil.sources import JsbsimSide  # the daemon's pacing, shared

        self.jsbsim = JsbsimSide(settings)
        self.visual = XPlaneVisual(xplane_config(settings))

    def rate(self) -> float:
        return self.jsbsim.rate()

    def stats(self) -> dict[str, object]:
        """VEHX, override, control-input and link counters, for ``tactile-hil status``."""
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


def build_xplane_side(settings: RunSettings) -> XPlaneSide | JsbsimXPlaneSide:
    """The side for ``settings.source`` ``xplane`` or ``jsbsim+xplane``."""
    if settings.source == "xplane":
        return XPlaneSide(settings)
    return JsbsimXPlaneSide(settings)
