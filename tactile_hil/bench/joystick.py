"""Benchmark of the joystick pilot's poll, on SDL's virtual joystick (no hardware)."""

from __future__ import annotations

import time
from typing import Any

import numpy as np

METHOD = """SDL's virtual joystick (4 axes) is attached in this process and the pilot of
--pilot joystick takes it with config/controllers/generic.yaml; each JoystickPilot.controls
call (SDL's update, its event queue drained, the axes read and mapped) is timed with
perf_counter_ns, the stick moved between calls so every poll drains an axis event. The
floor, timed the same way in the same run between the same moves: SDL_JoystickUpdate
alone. Figures: medians and p99 over POLLS calls each, after a warm-up; the share of a
50 Hz logic tick (20 ms) the median poll takes."""

POLLS = 20_000


def _time(call: Any, move: Any, n: int) -> np.ndarray[Any, np.dtype[np.float64]]:
    clock = time.perf_counter_ns
    out = np.empty(n, dtype=np.float64)
    for i in range(n):
        move(i)
        t0 = clock()
        call()
        out[i] = (clock() - t0) / 1000.0
    return out


def bench_figures(polls: int = POLLS) -> dict[str, Any]:
    from tactile_hil.config.controllers import load_controller
    from tactile_hil.model import PilotInput
    from tactile_hil.sim.joystick.pilot import JoystickPilot
    from tactile_hil.sim.joystick.sdl import sdl2
    from tactile_hil.sim.joystick.virtual import VirtualStick

    neutral = PilotInput(0.0, 0.0, 0.0, 0.5)
    with VirtualStick() as stick:
        pilot = JoystickPilot(load_controller())
        pilot.start()
        try:

            def move(i: int) -> None:
                stick.set(a0=(i * 97) % 65535 - 32768)

            _time(lambda: pilot.controls(neutral), move, 1000)  # warm-up
            poll = _time(lambda: pilot.controls(neutral), move, polls)
            floor = _time(sdl2.SDL_JoystickUpdate, move, polls)
            connected = pilot.stats.connected
        finally:
            pilot.close()
    median = float(np.median(poll))
    return {
        "joystick_poll_us": round(median, 1),
        "joystick_poll_p99_us": round(float(np.percentile(poll, 99)), 1),
        "joystick_floor_us": round(float(np.median(floor)), 1),
        "joystick_poll_ratio": round(median / max(float(np.median(floor)), 1e-3), 1),
        "joystick_poll_tick_pct": round(median / 20_000.0 * 100.0, 3),
        "joystick_polls": polls,
        "failed": [] if connected else ["the virtual joystick was not taken"],
        "method": METHOD.replace("POLLS", str(polls)),
    }
