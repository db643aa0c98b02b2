"""SDL's own virtual joystick, for the tests and the benchmark: no hardware, no window.

Only SDL's joystick subsystem is started (sdl.py), so it runs headless; the device is as
real to SDL as a USB one (its axes are read, and attaching or detaching it sends
SDL_JOYDEVICEADDED / SDL_JOYDEVICEREMOVED), but only the process that made it sees it, so
a test that flies the daemon with it runs the daemon in-process.
"""

from __future__ import annotations

import ctypes
from contextlib import ExitStack
from types import TracebackType
from typing import Any

from tactile_hil.errors import TransportUnavailable
from tactile_hil.sim.joystick.sdl import error, joystick_subsystem, sdl2

NAME = b"tactile-hil test stick"


class VirtualStick:
    """A flight stick with ``axes`` axes; ``plug()`` attaches it, ``unplug()`` detaches it."""

    def __init__(self, axes: int = 4, name: bytes = NAME) -> None:
        self.axes = axes
        self.name = name
        self._handle: Any = None
        self._sdl = ExitStack()

    def __enter__(self) -> VirtualStick:
        self._sdl.enter_context(joystick_subsystem())
        self.plug()
        return self

    def __exit__(self, *exc: type[BaseException] | BaseException | TracebackType | None) -> None:
        self.unplug()
        self._sdl.close()

    def plug(self) -> None:
        desc = sdl2.SDL_VirtualJoystickDesc()
        desc.version = sdl2.SDL_VIRTUAL_JOYSTICK_DESC_VERSION
        desc.type = sdl2.SDL_JOYSTICK_TYPE_FLIGHT_STICK
        desc.naxes, desc.nbuttons, desc.nhats = self.axes, 2, 0
        desc.vendor_id, desc.product_id = 0x1209, 0x0001
        desc.name = self.name
        index = sdl2.SDL_JoystickAttachVirtualEx(ctypes.byref(desc))
        self._handle = sdl2.SDL_JoystickOpen(index) if index >= 0 else None
        if not self._handle:
            raise TransportUnavailable(f"SDL virtual joystick: {error()}")

    def unplug(self) -> None:
        if self._handle is None:
            return
        instance = sdl2.SDL_JoystickInstanceID(self._handle)
        sdl2.SDL_JoystickClose(self._handle)
        self._handle = None
        index = next(
            i for i in range(sdl2.SDL_NumJoysticks())
            if sdl2.SDL_JoystickGetDeviceInstanceID(i) == instance
        )  # fmt: skip
        if sdl2.SDL_JoystickDetachVirtual(index) != 0:
            raise TransportUnavailable(f"SDL virtual joystick: {error()}")

    def set(self, **counts: int) -> None:
        """Move axes: ``set(a0=12000, a3=-32768)`` (raw SDL counts)."""
        for key, value in counts.items():
            if sdl2.SDL_JoystickSetVirtualAxis(self._handle, int(key[1:]), value) != 0:
                raise TransportUnavailable(f"SDL virtual joystick: {error()}")
