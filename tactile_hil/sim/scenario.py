"""Scripted flights: timed phases of closed-loop targets or direct control inputs.

A scenario is aircraft-independent: it asks for flight-path angles, bank angles, headings,
load factors and speeds relative to the aircraft's own trim speed, and the pilot
(tactile_hil.sim.pilot) flies them with each aircraft's gains. Each of the four channels
(pitch, roll, speed, rudder) keeps its last setting until a later phase changes it.
"""

from __future__ import annotations

from typing import Annotated, Literal, Self

from pydantic import Field, model_validator

from tactile_hil.config.loader import StrictModel, config_path, load_model

DEFAULT_SCENARIO = "paper"

_PITCH_KEYS = ("gamma_deg", "height_agl_m", "nz_g", "elevator")
_ROLL_KEYS = ("bank_deg", "heading_deg", "aileron")
_SPEED_KEYS = ("ias_kt", "ias_ratio", "throttle")


class Phase(StrictModel):
    """From ``at_s`` on, what the pilot does. At most one key per channel; unset channels
    carry over from the previous phase (the scenario starts level, wings level, holding
    the initial airspeed, rudder coordinating).

    Pitch: ``gamma_deg`` (flight-path angle, deg), ``height_agl_m`` (track a height above
    terrain with at most ``height_gamma_max_deg`` of climb or descent), ``nz_g`` (normal
    load factor, g) or ``elevator`` (stick, +1 full back). Roll: ``bank_deg`` (+ right),
    ``heading_deg`` (track, true, deg) or ``aileron`` (+1 full right). Speed: ``ias_kt``,
    ``ias_ratio`` (times the aircraft's initial IAS) or ``throttle`` (0..1). ``rudder``:
    pedal (+1 right) or ``auto`` (the pilot coordinates the turn, the default). The easing
    rates are those of the latest phase.
    """

    at_s: float = Field(ge=0.0)
    label: str = ""
    gamma_deg: float | None = Field(default=None, ge=-90.0, le=90.0)
    height_agl_m: float | None = Field(default=None, gt=0.0)
    height_gamma_max_deg: float = Field(default=3.0, gt=0.0, le=30.0)
    nz_g: float | None = Field(default=None, ge=-5.0, le=12.0)
    elevator: float | None = Field(default=None, ge=-1.0, le=1.0)
    bank_deg: float | None = Field(default=None, ge=-180.0, le=180.0)
    heading_deg: float | None = Field(default=None, ge=0.0, lt=360.0)
    aileron: float | None = Field(default=None, ge=-1.0, le=1.0)
    ias_kt: float | None = Field(default=None, gt=0.0)
    ias_ratio: float | None = Field(default=None, gt=0.0)
    throttle: float | None = Field(default=None, ge=0.0, le=1.0)
    rudder: Annotated[float, Field(ge=-1.0, le=1.0)] | Literal["auto"] | None = None
    # How fast the commanded target moves to the new value (the pilot eases in).
    gamma_rate_dps: float = Field(default=4.0, gt=0.0)
    nz_rate_gps: float = Field(default=1.0, gt=0.0)
    bank_rate_dps: float = Field(default=15.0, gt=0.0)

    @model_validator(mode="after")
    def _one_per_channel(self) -> Self:
        for keys in (_PITCH_KEYS, _ROLL_KEYS, _SPEED_KEYS):
            set_keys = [k for k in keys if getattr(self, k) is not None]
            if len(set_keys) > 1:
                raise ValueError(f"only one of {', '.join(keys)} per phase, got {set_keys}")
        return self


class Expectation(StrictModel):
    """What the scenario was written to show: ``limit`` (a LimitStatus name) first reaches
    proximity 1 at ``near_s`` +/- ``tolerance_s`` on the default aircraft."""

    limit: str
    near_s: float = Field(ge=0.0)
    tolerance_s: float = Field(default=5.0, gt=0.0)


class ScenarioStart(StrictModel):
    """Optional overrides of the aircraft's initial conditions."""

    alt_agl_m: float | None = Field(default=None, gt=0.0)
    ias_ratio: float | None = Field(default=None, gt=0.0)  # times the aircraft's initial IAS


class Scenario(StrictModel):
    name: str
    description: str = ""
    duration_s: float = Field(gt=0.0)
    start: ScenarioStart = ScenarioStart()
    # Below this height above terrain the pilot stops any descent and climbs at
    # floor_gamma_deg, whatever the phase asks: a scenario must not fly a fast aircraft
    # into the ground. None: no floor (low-level scenarios).
    floor_agl_m: float | None = Field(default=None, gt=0.0)
    floor_gamma_deg: float = Field(default=5.0, gt=0.0, le=30.0)
    phases: tuple[Phase, ...]
    expect: tuple[Expectation, ...] = ()

    @model_validator(mode="after")
    def _ordered(self) -> Self:
        times = [p.at_s for p in self.phases]
        if times != sorted(times):
            raise ValueError("phases must be in order of at_s")
        if times and times[-1] >= self.duration_s:
            raise ValueError("the last phase starts after the scenario ends")
        return self


def load_scenario(name: str = DEFAULT_SCENARIO) -> Scenario:
    """Load ``config/scenarios/<name>.yaml`` (or a path). Raises ConfigError."""
    return load_model(config_path("scenarios", name), Scenario)
