"""SDL's own virtual joystick, in the test's process: no hardware, no window.

Only SDL's joystick subsystem is started (tactile_hil.sim.joystick.sdl), so it runs
headless; the device is as real to SDL as a USB one (its axes are read, and attaching or
detaching it sends SDL_JOYDEVICEADDED / SDL_JOYDEVICEREMOVED), but only this process
sees it, so a test flies the daemon in-process to use it.
"""

from __future__ import annotations

import ctypes
from contextlib import ExitStack
from types import TracebackType

from tactile_hil.sim.joystick import sdl as project_sdl
from tactile_hil.sim.joystick.sdl import sdl2

NAME = b"tactile-hil test stick"


class VirtualStick:
    """A flight stick with ``axes`` axes; ``plug()`` attaches it, ``unplug()`` detaches it."""

    def __init__(self, axes: int = 4, name: bytes = NAME) -> None:
        self.axes = axes
        self.name = name
        self._handle = None
        self._index = -1
        self._sdl = ExitStack()

    def __enter__(self) -> VirtualStick:
        self._sdl.enter_context(project_sdl.joystick_subsystem())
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
        self._index = sdl2.SDL_JoystickAttachVirtualEx(ctypes.byref(desc))
        assert self._index >= 0, project_sdl.error()
        self._handle = sdl2.SDL_JoystickOpen(self._index)
        assert self._handle, project_sdl.error()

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
        assert sdl2.SDL_JoystickDetachVirtual(index) == 0, project_sdl.error()

    def set(self, **counts: int) -> None:
        """Move axes: ``set(a0=12000, a3=-32768)`` (raw SDL counts)."""
        assert self._handle is not None, "unplugged"
        for key, value in counts.items():
            ok = sdl2.SDL_JoystickSetVirtualAxis(self._handle, int(key[1:]), value)
            assert ok == 0, project_sdl.error()
