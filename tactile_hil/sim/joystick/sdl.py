"""SDL2's joystick subsystem, and nothing else of SDL: devices, their axes, plug events.

The SDL2 library comes from the ``pysdl2-dll`` wheel (Linux, macOS, Windows), so no system
package is needed. Only the joystick subsystem is started (it brings the event queue
with it; no video, no window), with background events allowed: the daemon has no window
to hold the focus. Every call here takes microseconds (SDL reads the devices in its own
thread): the pilot polls once per step, on the event loop, and never blocks it.
"""

from __future__ import annotations

import ctypes
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

from tactile_hil.errors import TransportUnavailable

with warnings.catch_warnings():
    # pysdl2 announces that it found the pysdl2-dll binaries, which is what we want.
    warnings.simplefilter("ignore", UserWarning)
    import sdl2 as sdl2  # re-exported: virtual.py uses the module imported quietly here


@dataclass(frozen=True, slots=True)
class DeviceInfo:
    """A controller as SDL lists it (``index`` is its place in SDL's list, now)."""

    index: int
    name: str
    guid: str  # 32 hex digits: the same device model reads the same on every plug
    axes: int
    buttons: int


@contextmanager
def joystick_subsystem() -> Iterator[None]:
    """SDL's joystick subsystem for the duration (reference-counted by SDL: nested uses,
    e.g. a test's virtual device beside the daemon's pilot, share one).

    Raises TransportUnavailable when SDL cannot start it."""
    sdl2.SDL_SetHint(sdl2.SDL_HINT_JOYSTICK_ALLOW_BACKGROUND_EVENTS, b"1")
    if sdl2.SDL_InitSubSystem(sdl2.SDL_INIT_JOYSTICK) != 0:
        raise TransportUnavailable(f"SDL joystick subsystem: {error()}")
    try:
        yield
    finally:
        sdl2.SDL_QuitSubSystem(sdl2.SDL_INIT_JOYSTICK)


def error() -> str:
    return bytes(sdl2.SDL_GetError() or b"").decode(errors="replace")


def version() -> str:
    v = sdl2.SDL_version()
    sdl2.SDL_GetVersion(ctypes.byref(v))
    return f"{v.major}.{v.minor}.{v.patch}"


def _guid_text(guid: sdl2.SDL_JoystickGUID) -> str:
    buf = ctypes.create_string_buffer(33)
    sdl2.SDL_JoystickGetGUIDString(guid, buf, 33)
    return buf.value.decode("ascii")


class Device:
    """One open controller. Raises TransportUnavailable if SDL cannot open ``index``."""

    def __init__(self, index: int) -> None:
        handle = sdl2.SDL_JoystickOpen(index)
        if not handle:
            raise TransportUnavailable(f"SDL cannot open joystick {index}: {error()}")
        self._handle = handle
        self.instance_id = int(sdl2.SDL_JoystickInstanceID(handle))
        self.info = DeviceInfo(
            index=index,
            name=bytes(sdl2.SDL_JoystickName(handle) or b"").decode(errors="replace"),
            guid=_guid_text(sdl2.SDL_JoystickGetGUID(handle)),
            axes=int(sdl2.SDL_JoystickNumAxes(handle)),
            buttons=int(sdl2.SDL_JoystickNumButtons(handle)),
        )

    def axes(self) -> tuple[int, ...]:
        """Every axis's raw count as of the last pump (-32768..32767)."""
        get, handle = sdl2.SDL_JoystickGetAxis, self._handle
        return tuple(int(get(handle, i)) for i in range(self.info.axes))

    def close(self) -> None:
        if self._handle:
            sdl2.SDL_JoystickClose(self._handle)
            self._handle = None


def list_devices() -> list[DeviceInfo]:
    """Every controller SDL sees now (each opened briefly to count its axes and buttons)."""
    out = []
    for index in range(int(sdl2.SDL_NumJoysticks())):
        try:
            device = Device(index)
        except TransportUnavailable:
            continue  # unplugged between the count and the open
        out.append(device.info)
        device.close()
    return out


@dataclass(frozen=True, slots=True)
class PlugEvents:
    added: tuple[int, ...]  # device indices
    removed: tuple[int, ...]  # instance ids


def pump() -> PlugEvents:
    """Bring SDL's state up to date and drain its queue: the devices plugged and unplugged
    since the last call (axis motion is read from the devices, not from the queue)."""
    sdl2.SDL_JoystickUpdate()
    event = sdl2.SDL_Event()
    added: list[int] = []
    removed: list[int] = []
    while sdl2.SDL_PollEvent(ctypes.byref(event)):
        if event.type == sdl2.SDL_JOYDEVICEADDED:
            added.append(int(event.jdevice.which))
        elif event.type == sdl2.SDL_JOYDEVICEREMOVED:
            removed.append(int(event.jdevice.which))
    return PlugEvents(tuple(added), tuple(removed))
