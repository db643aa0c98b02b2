"""The joystick pilot: the mapped controller's axes each step, neutral trim without one.

Polled per step on the event loop rather than read in a thread of its own: a poll (SDL's
update, its event queue drained, four axis reads) takes microseconds, the flight needs
the controls at its own steps anyway, and SDL is then only ever called from one thread.

Unplugged (SDL_JOYDEVICEREMOVED for the open device): the controls hold at the trimmed
start's (the aircraft flies on as it was trimmed, rather than on a frozen deflection),
with a warning in the log and in ``status``. Plugged back (SDL_JOYDEVICEADDED): the
device that matches the mapping again (by GUID, else by name) is taken and flies at once.
"""

from __future__ import annotations

from collections.abc import Sequence
from contextlib import ExitStack
from dataclasses import asdict, dataclass

import structlog

from tactile_hil.config.controllers import ControllerMapping
from tactile_hil.errors import TransportUnavailable
from tactile_hil.model import PilotInput
from tactile_hil.sim.joystick import sdl
from tactile_hil.sim.joystick.mapping import pilot_input

log = structlog.get_logger("tactile_hil.sim.joystick")

HOLDING = "controls held at neutral trim"


def choose_device(
    devices: Sequence[sdl.DeviceInfo], mapping: ControllerMapping
) -> tuple[sdl.DeviceInfo | None, str]:
    """The first device the mapping accepts, or None and why none was (one line)."""
    match = mapping.device
    need = mapping.controls.highest_axis() + 1
    wanted = f"GUID {match.guid}" if match.guid else f"name {match.name!r}" if match.name else "any"
    short = None
    for info in devices:
        if match.guid is not None and info.guid != match.guid:
            continue
        if match.guid is None and match.name and match.name.lower() not in info.name.lower():
            continue
        if info.axes < need:
            short = short or f"{info.name!r} has {info.axes} axes, the mapping needs {need}"
            continue
        return info, ""
    return None, short or f"no joystick matching {wanted}"


@dataclass(slots=True)
class JoystickStats:
    """What ``status`` shows of the joystick (``warning`` is None while one flies)."""

    connected: bool = False
    device: str | None = None
    guid: str | None = None
    plugs: int = 0  # devices taken, the first one included
    unplugs: int = 0
    warning: str | None = "not started"


class JoystickPilot:
    """Flies with the controller ``mapping`` names; ``start`` before the first poll."""

    def __init__(self, mapping: ControllerMapping) -> None:
        self.mapping = mapping
        self.stats = JoystickStats()
        self._device: sdl.Device | None = None
        self._resources = ExitStack()

    def start(self) -> None:
        """Start SDL's joystick subsystem and take the device if one is plugged.
        Raises TransportUnavailable when SDL cannot start."""
        self._resources.enter_context(sdl.joystick_subsystem())
        sdl.pump()  # the devices present now come as "added" events: taken just below
        self._find()

    def close(self) -> None:
        self._drop()
        self._resources.close()

    def controls(self, neutral: PilotInput) -> PilotInput:
        """The controls now: the device's, or ``neutral`` while none is plugged."""
        events = sdl.pump()
        device = self._device
        if device is not None and device.instance_id in events.removed:
            self._drop()
            self.stats.unplugs += 1
            self._warn(f"joystick {device.info.name!r} unplugged")
        if self._device is None and events.added:
            self._find()
        if self._device is None:
            return neutral
        return pilot_input(self._device.axes(), self.mapping)

    def status(self) -> dict[str, object]:
        return asdict(self.stats)

    def _find(self) -> None:
        info, why = choose_device(sdl.list_devices(), self.mapping)
        if info is None:
            self._warn(why)
            return
        try:
            device = sdl.Device(info.index)
        except TransportUnavailable as exc:  # gone again between the list and the open
            self._warn(str(exc))
            return
        self._device = device
        s = self.stats
        s.connected, s.device, s.guid, s.warning = True, info.name, info.guid, None
        s.plugs += 1
        log.info("joystick_connected", device=info.name, guid=info.guid, plugs=s.plugs)

    def _drop(self) -> None:
        if self._device is not None:
            self._device.close()
            self._device = None
        self.stats.connected = False

    def _warn(self, why: str) -> None:
        warning = f"{why}: {HOLDING}"
        if warning != self.stats.warning:
            log.warning("joystick_missing", reason=why, holding="neutral trim")
        self.stats.warning = warning
