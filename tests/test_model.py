"""The shared values: field freshness (FIX-Gateway-like quality) and frame invariants."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from tactile_hil.model import NUM_TACTORS, OFF, AircraftState, Quality, TactileFrame

FIELDS = ("pitch_deg", "roll_deg", "ias_kt")


def _state(
    values: dict[str, float], stamps: dict[str, float], bad: frozenset[str]
) -> AircraftState:
    base = {f: 0.0 for f in ("lat_deg", "lon_deg", "alt_msl_m", "alt_agl_m", "v_north_mps",
            "v_east_mps", "v_down_mps", "tas_kt", "heading_true_deg")}  # fmt: skip
    return AircraftState(t_s=0.0, **base, **values, stamp_s=stamps, bad=bad)  # type: ignore[arg-type]


@given(
    st.lists(st.sampled_from([0.0, -1.5, math.nan, math.inf]), min_size=3, max_size=3),
    st.lists(st.one_of(st.none(), st.floats(0.0, 10.0)), min_size=3, max_size=3),
    st.frozensets(st.sampled_from(FIELDS)),
    st.floats(0.0, 12.0),
    st.floats(0.01, 3.0),
)
def test_read_agrees_with_quality_field_by_field(
    values: list[float], stamps: list[float | None], bad: frozenset[str], now: float, ttl: float
) -> None:
    state = _state(
        dict(zip(FIELDS, values, strict=True)),
        {f: s for f, s in zip(FIELDS, stamps, strict=True) if s is not None},
        bad,
    )
    read, old = state.read(FIELDS, now, ttl)
    assert old == {f for f in FIELDS if state.quality(f, now, ttl) is not Quality.FRESH}
    for f in FIELDS:  # a flagged or implausible value reads as NaN, any other as it is
        value = getattr(state, f)
        if f in bad or not math.isfinite(value):
            assert math.isnan(read[f])
        else:
            assert read[f] == value


def test_quality_fresh_old_bad() -> None:
    state = _state({"pitch_deg": 1.0, "roll_deg": math.nan, "ias_kt": 90.0},
                   {"pitch_deg": 1.0, "roll_deg": 1.0}, frozenset())  # fmt: skip
    assert state.quality("pitch_deg", 1.2, 0.3) is Quality.FRESH
    assert state.quality("pitch_deg", 1.5, 0.3) is Quality.OLD
    assert state.quality("roll_deg", 1.0, 0.3) is Quality.BAD  # not finite
    assert state.quality("ias_kt", 1.0, 0.3) is Quality.BAD  # never received


def test_a_frame_has_sixteen_tactors() -> None:
    assert len(TactileFrame.all_off(0.0).tactors) == NUM_TACTORS
    with pytest.raises(ValueError):
        TactileFrame(t_s=0.0, tactors=(OFF,) * 15, cue=TactileFrame.all_off(0.0).cue)


def test_screen_replaces_every_implausible_value_by_nan_and_names_it() -> None:
    from tactile_hil.model import screen

    values = {"pitch_deg": 5.0, "roll_deg": math.inf, "nz_g": math.nan, "lat_deg": 91.0,
              "ias_kt": -0.0, "tas_kt": 5e-324}  # fmt: skip
    clean, bad = screen(values)
    assert bad == {"roll_deg", "nz_g", "lat_deg"}
    assert all(math.isnan(clean[n]) for n in bad)
    assert clean["pitch_deg"] == 5.0 and clean["ias_kt"] == 0.0 and clean["tas_kt"] == 5e-324
