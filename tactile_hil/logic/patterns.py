"""FLC output and limits -> one TactileFrame (paper sections 2.6 and 4.2). Pure: time is passed in.

What a frame shows, most urgent first:

- envelope limit (load factor): all 16 tactors, 150 ms pulses in the envelope rhythm;
- gamma or pitch limit: the 8 vertical tactors (abdomen, back), 150 ms alert pulses;
- bank limit: the 8 side tactors, 150 ms alert pulses;
- otherwise each axis shows its location with 50 ms display pulses at the FLC's frequency.

An axis alerts once its proximity exceeds ``layout.alert_above_prox``, the start of the
FLC's limit ramp, so a location is only shown while the FLC's rules for it are not
blended with the limit term. Alerts run at the top of the motor band (maximum salience);
the display frequency is the FLC output remapped linearly onto the band.

A location between two tactors is shown on the nearest one (docs/flc.md says why), which
is the FLC output's nearest term centre: slot = floor(position) for centres at 0.5, 1.5, ...
Level flight and zero turn (the middle slot) light row 1 of both columns of their axis.
"""

from __future__ import annotations

import math

from tactile_hil.logic.layout import SLOTS, Layout, load_layout
from tactile_hil.model import (
    NUM_TACTORS,
    OFF,
    Cue,
    EnvelopeStatus,
    FlcOutput,
    TactileFrame,
    TactorCommand,
)

__all__ = [
    "Layout",
    "alerts",
    "axis_proximities",
    "held_slot",
    "load_layout",
    "make_frame",
    "no_data_frame",
    "remap_hz",
    "slot_of",
]

# How far (in slot widths) a location must move past the edge of the slot on show before
# the display moves: a value sitting on a zone edge would otherwise hop between two
# tactors at the tick rate, which the skin feels as noise rather than as a position.
HOLD_MARGIN = 0.2


def slot_of(position: float) -> int:
    """Display slot (0 .. 8) of an FLC location output: its nearest term centre.

    Positions in the limit term's zone (>= 9) show on the outermost slot: the alert
    itself is decided from the limit proximities, not from the location.
    """
    if position >= SLOTS - 1:
        return SLOTS - 1
    return int(position) if position > 0.0 else 0


def held_slot(position: float, previous: int | None, margin: float = HOLD_MARGIN) -> int:
    """:func:`slot_of` with hysteresis: keep ``previous`` while ``position`` stays within
    ``margin`` of its cell [previous, previous + 1) (the outermost cells are open-ended)."""
    if previous is not None and math.isfinite(position):
        low = -math.inf if previous == 0 else previous - margin
        high = math.inf if previous == SLOTS - 1 else previous + 1 + margin
        if low <= position < high:
            return previous
    return slot_of(position)


def remap_hz(f_hz: float, flc_hz: tuple[float, float], band_hz: tuple[float, float]) -> float:
    """``f_hz`` of the FLC's range ``flc_hz`` mapped linearly onto ``band_hz`` (ends clipped)."""
    lo, hi = flc_hz
    u = min(max((f_hz - lo) / (hi - lo), 0.0), 1.0)
    return band_hz[0] + u * (band_hz[1] - band_hz[0])


def axis_proximities(envelope: EnvelopeStatus) -> tuple[float, float, float]:
    """(envelope, vertical, side): the proximity each alert is decided from."""
    vertical = max(envelope.gamma_prox, envelope.pitch_prox)
    return envelope.envelope_prox, vertical, envelope.bank_prox


def alerts(envelope: EnvelopeStatus, threshold: float) -> tuple[bool, bool, bool]:
    """(envelope, vertical, side): which alerts are due; the envelope one hides the others."""
    env, vertical, side = axis_proximities(envelope)
    return env > threshold, vertical > threshold, side > threshold


def make_frame(
    out: FlcOutput,
    envelope: EnvelopeStatus,
    layout: Layout,
    t_s: float,
    freq_band_hz: tuple[float, float],
    slots: tuple[int, int] | None = None,
) -> TactileFrame:
    """The frame for one tick. Never raises for any FlcOutput or proximity values.

    ``freq_band_hz`` is what the motor can deliver (tactor.limits.reachable_band_hz). An
    output with ``fallback`` set or a non-finite value shows no location: the no-data
    pattern unless a limit alert is due, which is shown alone. ``slots`` (vertical, side)
    overrides the nearest-term slots of the outputs (the pipeline's :func:`held_slot`).
    """
    top_hz = freq_band_hz[1]
    envelope_alert, vertical_alert, side_alert = alerts(envelope, layout.alert_above_prox)
    if envelope_alert:
        on_ms, off_ms = layout.envelope
        cmd = TactorCommand(top_hz, on_ms, off_ms)
        return TactileFrame(t_s=t_s, tactors=(cmd,) * NUM_TACTORS, cue=Cue.ALERT_ENVELOPE)
    isfinite = math.isfinite
    trusted = not out.fallback and (
        isfinite(out.vertical) and isfinite(out.side) and isfinite(out.frequency_hz)
    )
    if not trusted and not (vertical_alert or side_alert):
        return no_data_frame(t_s, layout)

    tactors = [OFF] * NUM_TACTORS
    cue = Cue.DISPLAY
    alert = TactorCommand(top_hz, *layout.alert) if vertical_alert or side_alert else OFF
    shown = OFF
    if trusted:
        hz = remap_hz(out.frequency_hz, layout.flc_frequency_hz, freq_band_hz)
        shown = TactorCommand(hz, *layout.display)
    v_slot, s_slot = slots if slots is not None else (slot_of(out.vertical), slot_of(out.side))
    if vertical_alert:
        for i in layout.vertical_tactors:
            tactors[i] = alert
        cue = Cue.ALERT_VERTICAL
    elif trusted:
        for i in layout.vertical_slots[v_slot]:
            tactors[i] = shown
    if side_alert:
        for i in layout.side_tactors:
            tactors[i] = alert
        cue = Cue.ALERT_SIDE  # both alerting: the enum's order ranks the side one higher
    elif trusted:
        for i in layout.side_slots[s_slot]:
            tactors[i] = shown
    return TactileFrame(t_s=t_s, tactors=tuple(tactors), cue=cue)


def no_data_frame(t_s: float, layout: Layout) -> TactileFrame:
    """The "display lost / no data" pattern: distinct from every other frame (layout checks)."""
    cmd = TactorCommand(layout.no_data_hz, *layout.no_data)
    tactors = tuple(cmd if i in layout.no_data_tactors else OFF for i in range(NUM_TACTORS))
    return TactileFrame(t_s=t_s, tactors=tactors, cue=Cue.NO_DATA)
