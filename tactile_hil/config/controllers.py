"""Game-controller mappings: which SDL axis flies which control, and how (``--pilot joystick``).

One YAML file per controller under ``config/controllers/`` (``generic.yaml`` is the
default; ``tactile-hil joystick calibrate`` writes one for the device at hand). Raw axis
values are SDL's signed 16-bit counts; ``min``/``centre``/``max`` are what calibration
measured on the device. docs/joystick.md explains every key.
"""

from __future__ import annotations

from typing import Self

from pydantic import Field, model_validator

from tactile_hil.config.loader import StrictModel, config_path, load_model

DEFAULT_CONTROLLER = "generic"
RAW_MIN = -32768  # SDL_JoystickGetAxis's range
RAW_MAX = 32767
MAX_AXES = 64  # more than any game controller SDL knows has


class StickAxis(StrictModel):
    """A centring control (stick or pedals): raw counts to [-1, 1] around ``centre``."""

    axis: int = Field(ge=0, lt=MAX_AXES)
    invert: bool = False  # True when the device's positive counts are left/forward
    # Around the centre, this fraction of the travel reads 0; the rest is stretched to 1.
    dead_zone: float = Field(default=0.05, ge=0.0, lt=0.5)
    # 0 linear; 1 cubic: y = (1 - expo) x + expo x^3, fine control near the centre.
    expo: float = Field(default=0.0, ge=0.0, le=1.0)
    min: int = Field(default=RAW_MIN, ge=RAW_MIN, le=RAW_MAX)
    centre: int = Field(default=0, ge=RAW_MIN, le=RAW_MAX)
    max: int = Field(default=RAW_MAX, ge=RAW_MIN, le=RAW_MAX)

    @model_validator(mode="after")
    def _ordered(self) -> Self:
        if not self.min < self.centre < self.max:
            raise ValueError(f"need min < centre < max, got {self.min}, {self.centre}, {self.max}")
        return self


class LeverAxis(StrictModel):
    """The throttle lever: raw counts from ``min`` to ``max`` onto ``idle`` .. ``full``."""

    axis: int = Field(ge=0, lt=MAX_AXES)
    invert: bool = True  # most joysticks count down as the lever moves forward
    dead_zone: float = Field(default=0.02, ge=0.0, lt=0.5)  # at the idle end
    min: int = Field(default=RAW_MIN, ge=RAW_MIN, le=RAW_MAX)
    max: int = Field(default=RAW_MAX, ge=RAW_MIN, le=RAW_MAX)
    # The throttle range the lever spans (JSBSim's throttle-cmd-norm, 0 idle .. 1 full).
    idle: float = Field(default=0.0, ge=0.0, le=1.0)
    full: float = Field(default=1.0, ge=0.0, le=1.0)

    @model_validator(mode="after")
    def _ordered(self) -> Self:
        if not self.min < self.max:
            raise ValueError(f"need min < max, got {self.min}, {self.max}")
        if not self.idle < self.full:
            raise ValueError(f"need idle < full, got {self.idle}, {self.full}")
        return self


class Controls(StrictModel):
    """One axis per control, in the pilot's convention: aileron +1 right, elevator +1
    back (nose up), rudder +1 right pedal, throttle full at the lever's forward stop."""

    aileron: StickAxis
    elevator: StickAxis
    rudder: StickAxis
    throttle: LeverAxis

    @model_validator(mode="after")
    def _distinct(self) -> Self:
        axes = [self.aileron.axis, self.elevator.axis, self.rudder.axis, self.throttle.axis]
        if len(set(axes)) != len(axes):
            raise ValueError(f"two controls share an axis: {axes}")
        return self

    def highest_axis(self) -> int:
        return max(self.aileron.axis, self.elevator.axis, self.rudder.axis, self.throttle.axis)


class DeviceMatch(StrictModel):
    """Which controller to fly with: by SDL GUID, else by a part of its name (case
    ignored), else the first one SDL lists. Also how a replugged device is found again."""

    guid: str | None = Field(default=None, pattern=r"^[0-9a-f]{32}$")
    name: str | None = Field(default=None, min_length=1)


class ControllerMapping(StrictModel):
    name: str
    description: str = ""
    device: DeviceMatch = DeviceMatch()
    controls: Controls


def load_controller(name: str = DEFAULT_CONTROLLER) -> ControllerMapping:
    """Load ``config/controllers/<name>.yaml`` (or a path to a YAML file).

    Raises ConfigError naming the file, key and reason.
    """
    return load_model(config_path("controllers", name), ControllerMapping)
