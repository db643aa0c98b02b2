"""The logic side: one chain of pure stages per tick (docs/design.md).

AircraftState -> FlightData -> EnvelopeStatus -> FlcInputs -> FlcOutput -> TactileFrame.
Time is an argument. The only memory is the flight-data tracker's previous sample (turn
rate and n_x need a derivative) and the FLC's counters.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from tactile_hil.config.aircraft import AUTO, AircraftConfig, load_aircraft
from tactile_hil.config.loader import blame, config_path
from tactile_hil.config.profiles import GENERIC
from tactile_hil.errors import ConfigError
from tactile_hil.logic.envelope import Envelope, compile_envelope
from tactile_hil.logic.flc.compiled import CompiledFlc
from tactile_hil.logic.flc.definition import load_flc
from tactile_hil.logic.flightdata import FlightDataTracker
from tactile_hil.logic.layout import Layout, load_layout
from tactile_hil.logic.patterns import held_slot, make_frame, no_data_frame
from tactile_hil.model import (
    AircraftState,
    EnvelopeStatus,
    FlcInputs,
    FlcOutput,
    FlightData,
    TactileFrame,
    TickRecord,
)
from tactile_hil.settings import RunSettings
from tactile_hil.tactor.limits import reachable_band_hz
from tactile_hil.tactor.params import load_tactor_params

# What the FLC is given when the flight data cannot be trusted: nothing is shown from it.
NO_FLC_OUTPUT = FlcOutput(vertical=math.nan, side=math.nan, frequency_hz=math.nan, fallback=True)


def flc_inputs(fd: FlightData, env: EnvelopeStatus) -> FlcInputs:
    """The paper's six FLC inputs (section 4.2) from flight data and limit proximities."""
    return FlcInputs(
        gamma_deg=fd.gamma_deg,
        turn_rate_dps=fd.turn_rate_dps,
        envelope_prox=env.envelope_prox,
        pitch_prox=env.pitch_prox,
        bank_prox=env.bank_prox,
        gamma_prox=env.gamma_prox,
    )


Held = tuple[int | None, int | None]  # display slots (vertical, side) on show, or None


@dataclass(frozen=True, slots=True)
class Stages:
    """What every stage after the flight data made of it."""

    envelope: EnvelopeStatus
    flc_in: FlcInputs
    flc_out: FlcOutput
    frame: TactileFrame
    held: Held  # the slots shown, the hysteresis memory of the next tick


@dataclass(slots=True)
class Pipeline:
    aircraft: AircraftConfig
    flc: CompiledFlc
    layout: Layout
    freq_band_hz: tuple[float, float]
    tracker: FlightDataTracker
    held: Held = (None, None)
    envelope: Envelope = field(init=False, repr=False, compare=False)  # of aircraft, compiled

    def __post_init__(self) -> None:
        self.envelope = compile_envelope(self.aircraft)

    def step(self, state: AircraftState, now_s: float, wall_s: float) -> TickRecord:
        """Run every stage on ``state`` as seen at daemon time ``now_s``."""
        fd = self.tracker.update(state, now_s)
        st = self.evaluate(fd, state.t_s, self.held)
        self.held = st.held
        return TickRecord(
            t_s=state.t_s,
            wall_s=wall_s,
            state=state,
            flight=fd,
            envelope=st.envelope,
            flc_in=st.flc_in,
            flc_out=st.flc_out,
            frame=st.frame,
        )

    def evaluate(self, fd: FlightData, t_s: float, held: Held = (None, None)) -> Stages:
        """Every stage after the flight data (``tactile-hil explain`` enters here, with
        nothing ``held`` on show)."""
        env = self.envelope.evaluate(fd)
        inputs = flc_inputs(fd, env)
        if not fd.valid:
            # A stale or bad field: show the "no data" cue, never a frozen flight path.
            return Stages(env, inputs, NO_FLC_OUTPUT, no_data_frame(t_s, self.layout), held)
        out = self.flc.evaluate(inputs)
        if out.fallback:
            frame = make_frame(out, env, self.layout, t_s, self.freq_band_hz)
            return Stages(env, inputs, out, frame, held)
        slots = (held_slot(out.vertical, held[0]), held_slot(out.side, held[1]))
        frame = make_frame(out, env, self.layout, t_s, self.freq_band_hz, slots)
        return Stages(env, inputs, out, frame, slots)

    def take_memory(self, old: Pipeline) -> None:
        """Go on where ``old`` was (a reload is no restart of the stream): its tracker's
        memory, the slots on show and the FLC's counters."""
        self.tracker.memory = old.tracker.memory
        self.held = old.held
        self.flc.stats = old.flc.stats

    def idle_frame(self, t_s: float) -> TactileFrame:
        """The frame to show before the first state arrives."""
        return no_data_frame(t_s, self.layout)


def build_pipeline(settings: RunSettings, aircraft: AircraftConfig | None = None) -> Pipeline:
    """Load and validate every file the logic needs; raises ConfigError before any start.

    ``aircraft``: the profile ``--aircraft auto`` chose; without one, the file the settings
    name (the generic one for ``auto`` until X-Plane has named its aircraft)."""
    if aircraft is None:
        name = GENERIC if settings.aircraft == AUTO else settings.aircraft
        with blame(config_path("aircraft", name)):
            aircraft = load_aircraft(name)
    tactor_file = config_path("tactors", settings.tactor_model)
    with blame(tactor_file):
        tactor = load_tactor_params(settings.tactor_model)
    with blame(config_path("layout", settings.layout)):
        layout = load_layout(settings.layout)
    # Display pulses last 50 ms (paper section 4.2): only what the motor reaches in one.
    try:
        band = reachable_band_hz(tactor, pulse_s=0.05)
    except ValueError as exc:
        raise ConfigError(
            str(tactor_file), "v_supply_v", f"the motor reaches no display frequency: {exc}"
        ) from exc
    if not band[0] <= layout.no_data_hz <= band[1]:
        raise ConfigError(
            str(config_path("layout", settings.layout)),
            "no_data.frequency_hz",
            f"{layout.no_data_hz:g} Hz is outside what tactor model {settings.tactor_model!r} "
            f"reaches in a 50 ms pulse ({band[0]:.0f}-{band[1]:.0f} Hz)",
        )
    with blame(config_path("flc", settings.flc)):
        flc = CompiledFlc(load_flc(settings.flc))
    return Pipeline(
        aircraft=aircraft,
        flc=flc,
        layout=layout,
        freq_band_hz=band,
        tracker=FlightDataTracker(ttl_s=settings.sim_stale_s),
    )
