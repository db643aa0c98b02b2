"""Raw SDL axis counts to the pilot's controls, through a controller mapping; sans-IO.

Each stick axis is normalised around its calibrated centre (each half by its own travel,
so an off-centre stick still reaches -1 and +1), then the dead zone is cut out and the
rest stretched back to full travel (no jump at its edge), then the expo curve, then the
inversion. The lever maps min..max onto the throttle range, its dead zone at idle.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from tactile_hil.config.controllers import ControllerMapping, LeverAxis, StickAxis
from tactile_hil.model import PilotInput


def _clip(x: float, lo: float, hi: float) -> float:
    return lo if x < lo else hi if x > hi else x


def _past_dead_zone(magnitude: float, dead_zone: float) -> float:
    """0 within the dead zone, then linear from 0 at its edge to 1 at full travel."""
    return 0.0 if magnitude <= dead_zone else (magnitude - dead_zone) / (1.0 - dead_zone)


def stick_value(raw: int, ax: StickAxis) -> float:
    """One centring axis in [-1, 1]: 0 at the centre and within the dead zone."""
    if raw >= ax.centre:
        x = (raw - ax.centre) / (ax.max - ax.centre)
    else:
        x = (raw - ax.centre) / (ax.centre - ax.min)
    x = _clip(x, -1.0, 1.0)
    m = _past_dead_zone(abs(x), ax.dead_zone)
    m = (1.0 - ax.expo) * m + ax.expo * m * m * m
    y = math.copysign(m, x) if m else 0.0
    return -y if ax.invert else y


def lever_value(raw: int, lever: LeverAxis) -> float:
    """The throttle lever in [idle, full]: idle at the back stop and within the dead zone."""
    t = _clip((raw - lever.min) / (lever.max - lever.min), 0.0, 1.0)
    if lever.invert:
        t = 1.0 - t
    return lever.idle + (lever.full - lever.idle) * _past_dead_zone(t, lever.dead_zone)


def pilot_input(axes: Sequence[int], mapping: ControllerMapping) -> PilotInput:
    """The controls that the raw ``axes`` of a device (index = SDL axis) command.
    The caller checks the device has ``mapping.controls.highest_axis()`` + 1 axes."""
    c = mapping.controls
    return PilotInput(
        elevator=stick_value(axes[c.elevator.axis], c.elevator),
        aileron=stick_value(axes[c.aileron.axis], c.aileron),
        rudder=stick_value(axes[c.rudder.axis], c.rudder),
        throttle=lever_value(axes[c.throttle.axis], c.throttle),
    )
