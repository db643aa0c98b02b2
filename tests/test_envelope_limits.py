"""Envelope limits of paper section 4.1: eq 11-15 and the V-n diagram, hand-computed."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from tactile_hil.config.aircraft import AircraftConfig, load_aircraft
from tactile_hil.logic.envelope import (
    bank_height_limit_deg,
    evaluate_envelope,
    load_factor_limits_g,
    proximity,
)
from tactile_hil.model import FlightData

# A round-number aircraft for hand computation: V_NE 150 kt, V_s 50 kt, k 0.1 /s.
# 1 kt = 0.514444 m/s, g = 9.80665 m/s^2.
BASE = load_aircraft("c172p")
AC = BASE.model_copy(
    update={
        "vne_kt": 150.0,
        "vs_kt": 50.0,
        "vs_inverted_kt": 60.0,
        "n_pos_g": 3.8,
        "n_neg_g": -1.52,
        "k_per_s": 0.1,
        "min_flying_ias_kt": 25.0,
        "ground_agl_m": 2.0,
    }
)


def fd(**kw: float) -> FlightData:
    base = dict(
        t_s=0.0, gamma_deg=0.0, turn_rate_dps=0.0, track_deg=0.0, nz_g=1.0, nx_g=0.0,
        ias_kt=100.0, tas_kt=100.0, ground_speed_mps=51.4, pitch_deg=0.0, bank_deg=0.0,
        height_agl_m=1000.0, lat_deg=47.0, lon_deg=-122.0, alt_msl_m=1000.0,
    )  # fmt: skip
    base.update(kw)
    return FlightData(valid=True, **base)  # type: ignore[arg-type]


def with_k(k: float) -> AircraftConfig:
    return AC.model_copy(update={"k_per_s": k})


# eq 13 (V_NE -> lower bound on gamma) and eq 14 (V_stall -> upper bound), by hand:
#   lower = asin(n_x - k (V_NE - V) / g), upper = asin(n_x - k (V_s - V) / g)
# e.g. n_x 0.1, V 100 kt: k (V_NE - V) / g = 0.1 * 25.722 / 9.80665 = 0.26229,
#   lower = asin(0.1 - 0.26229) = asin(-0.16229) = -9.340 deg,
#   upper = asin(0.1 + 0.26229) = asin(0.36229) = 21.241 deg.
GAMMA_TABLE = [
    # nx_g, ias_kt, k, expected lower (deg or None), expected upper (deg or None)
    (0.1, 100.0, 0.1, -9.340, 21.241),
    (0.0, 100.0, 0.1, -15.206, 15.206),
    (0.0, 145.0, 0.1, -1.503, 29.891),  # near V_NE: only a shallow descent allowed
    (0.2, 60.0, 0.1, -15.791, 14.623),
    (-0.1, 55.0, 0.1, -36.752, -4.231),  # slow at idle: level flight is above the limit
    # k 0.3, V 40 kt: lower arg = -0.3 * 110 * 0.51444 / 9.80665 = -1.731 < -1: unbound;
    #   upper = asin(-0.3 * 10 * 0.51444 / 9.80665) = asin(-0.15737) = -9.055 deg
    (0.0, 40.0, 0.3, None, -9.055),
    # k 0.3, V 150 kt: upper arg = 0.3 * 100 * 0.51444 / 9.80665 = 1.574 > 1: unbound
    (0.0, 150.0, 0.3, 0.0, None),
]


@pytest.mark.parametrize(("nx", "ias", "k", "lower", "upper"), GAMMA_TABLE)
def test_gamma_limits_eq13_eq14(
    nx: float, ias: float, k: float, lower: float | None, upper: float | None
) -> None:
    env = evaluate_envelope(fd(nx_g=nx, ias_kt=ias), with_k(k))
    lo, up = env.limit("gamma_lower"), env.limit("gamma_upper")
    if lower is None:
        assert not lo.binds and lo.margin == math.inf and lo.proximity == 0.0
    else:
        assert lo.binds and lo.limit == pytest.approx(lower, abs=2e-3)
    if upper is None:
        assert not up.binds and up.margin == math.inf and up.proximity == 0.0
    else:
        assert up.binds and up.limit == pytest.approx(upper, abs=2e-3)


def test_gamma_lower_beyond_reach_is_reached() -> None:
    # Far beyond V_NE: lower arg = -0.5 * (150 - 200) * 0.51444 / 9.80665 = 1.311 > 1: no
    # flight path keeps the speed in, so the limit is +90 deg and it is reached.
    env = evaluate_envelope(fd(ias_kt=200.0, gamma_deg=10.0), with_k(0.5))
    lo = env.limit("gamma_lower")
    assert lo.limit == 90.0 and lo.reached and env.gamma_prox == 1.0


def test_eq11_consistency_gamma_at_upper_limit_decelerates_at_the_eq12_rate() -> None:
    # At gamma = upper limit, eq 11 gives dV/dt = g n_x - g sin(gamma) = k (V_s - V) (eq 12).
    nx, ias = 0.1, 100.0
    up = evaluate_envelope(fd(nx_g=nx, ias_kt=ias), AC).limit("gamma_upper")
    v_dot = 9.80665 * nx - 9.80665 * math.sin(math.radians(up.limit))
    assert v_dot == pytest.approx(0.1 * (50.0 - 100.0) * 0.514444, rel=1e-4)


def test_gamma_margin_and_proximity_through_the_band() -> None:
    # upper = 15.206 deg (n_x 0, 100 kt); band 6 deg: at gamma 12.206 proximity is 0.5.
    env = evaluate_envelope(fd(gamma_deg=15.206 - 3.0), AC)
    up = env.limit("gamma_upper")
    assert up.margin == pytest.approx(3.0, abs=2e-3)
    assert up.proximity == pytest.approx(0.5, abs=1e-3)
    assert env.gamma_prox == pytest.approx(0.5, abs=1e-3) and env.binding == "gamma_upper"


# Eq 15: 0 at or below 2 m, 20 deg * (h - 2) / 13 above; capped by the overall 60 deg.
@pytest.mark.parametrize(
    ("h", "expected"),
    [(0.0, 0.0), (2.0, 0.0), (8.5, 10.0), (15.0, 20.0), (28.0, 40.0), (41.0, 60.0)],
)
def test_bank_height_eq15(h: float, expected: float) -> None:
    assert bank_height_limit_deg(h, AC) == pytest.approx(expected)


def test_bank_limits_combined() -> None:
    # 8.5 m: eq 15 allows 10 deg; band min(10, 10): 5 deg of bank is proximity 0.5.
    env = evaluate_envelope(fd(height_agl_m=8.5, bank_deg=-5.0), AC)
    bh = env.limit("bank_height")
    assert bh.limit == pytest.approx(10.0) and bh.margin == pytest.approx(5.0)
    assert env.bank_prox == pytest.approx(0.5)
    # At 1000 m eq 15 allows more than 60 deg: only the overall limit binds.
    env = evaluate_envelope(fd(bank_deg=62.0), AC)
    assert not env.limit("bank_height").binds
    assert env.limit("bank").reached and env.bank_prox == 1.0
    # 55 deg with a 10 deg band: proximity 0.5.
    assert evaluate_envelope(fd(bank_deg=55.0), AC).bank_prox == pytest.approx(0.5)


def test_wings_level_reads_as_within_tolerance() -> None:
    # Just above 2 m eq 15 gives ~0 deg: the limit is the 2 deg wings-level tolerance, so
    # wings level is proximity 0 and 2 deg of bank reaches it.
    level = evaluate_envelope(fd(height_agl_m=2.1, bank_deg=0.0), AC)
    assert level.limit("bank_height").limit == pytest.approx(2.0)
    assert level.bank_prox == 0.0
    assert evaluate_envelope(fd(height_agl_m=2.1, bank_deg=2.0), AC).bank_prox == 1.0


@pytest.mark.parametrize(
    ("pitch", "up_margin", "lo_margin", "prox"),
    [
        (0.0, 20.0, 10.0, 0.0),
        (17.5, 2.5, 27.5, 0.5),
        (-10.0, 30.0, 0.0, 1.0),
        (21.0, -1.0, 31.0, 1.0),
    ],
)
def test_pitch_limits(pitch: float, up_margin: float, lo_margin: float, prox: float) -> None:
    env = evaluate_envelope(fd(pitch_deg=pitch), AC)
    assert env.limit("pitch_upper").margin == pytest.approx(up_margin)
    assert env.limit("pitch_lower").margin == pytest.approx(lo_margin)
    assert env.pitch_prox == pytest.approx(prox)


# V-n: n_max = min(3.8, (V/50)^2), n_min = max(-1.52, -(V/60)^2).
@pytest.mark.parametrize(
    ("ias", "n_min", "n_max"),
    [(50.0, -((50 / 60) ** 2), 1.0), (75.0, -1.52, 2.25), (100.0, -1.52, 3.8), (30.0, -0.25, 0.36)],
)
def test_vn_diagram(ias: float, n_min: float, n_max: float) -> None:
    lo, hi = load_factor_limits_g(ias, AC)
    assert lo == pytest.approx(n_min) and hi == pytest.approx(n_max)


def test_nz_limits_and_stall_curve() -> None:
    # 75 kt: n_max 2.25; at 2.0 g margin 0.25, band 0.5 -> proximity 0.5.
    env = evaluate_envelope(fd(ias_kt=75.0, nz_g=2.0), AC)
    assert env.limit("nz_upper").margin == pytest.approx(0.25)
    assert env.envelope_prox == pytest.approx(0.5)
    # In flight below V_s, 1 g is beyond the stall curve: reached.
    assert evaluate_envelope(fd(ias_kt=45.0, nz_g=1.0), AC).limit("nz_upper").reached
    # Pushing to -1.6 g at 120 kt passes n_neg.
    assert evaluate_envelope(fd(ias_kt=120.0, nz_g=-1.6), AC).limit("nz_lower").reached


def test_ground_guard() -> None:
    # Standing on the ground: airspeed 0, height 1.3 m. No gamma, V-n or eq 15 alert.
    env = evaluate_envelope(fd(ias_kt=0.0, height_agl_m=1.3, nx_g=0.0, gamma_deg=0.0), AC)
    for name in ("gamma_upper", "gamma_lower", "nz_upper", "nz_lower"):
        assert not env.limit(name).binds, name
    # Eq 15 binds (wings level imposed) but wings level on the gear is inside it.
    assert env.limit("bank_height").binds and env.limit("bank_height").limit == 2.0
    assert env.gamma_prox == env.envelope_prox == env.bank_prox == 0.0
    assert env.binding == "none"
    # Take-off roll at 40 kt (below V_s) on the ground: still no stall-curve alert.
    assert evaluate_envelope(fd(ias_kt=40.0, height_agl_m=1.3), AC).envelope_prox == 0.0


def test_non_finite_inputs_do_not_bind() -> None:
    env = evaluate_envelope(fd(nx_g=math.nan, pitch_deg=math.nan, nz_g=math.nan), AC)
    for name in ("gamma_upper", "gamma_lower", "pitch_upper", "pitch_lower", "nz_upper"):
        assert not env.limit(name).binds, name


def test_proximity_shape() -> None:
    assert proximity(3.0, 3.0) == 0.0
    assert proximity(1.5, 3.0) == 0.5
    assert proximity(0.0, 3.0) == 1.0
    assert proximity(-4.0, 3.0) == 1.0
    assert proximity(10.0, 3.0) == 0.0


@given(
    h1=st.floats(0.0, 5000.0),
    h2=st.floats(0.0, 5000.0),
    bank=st.floats(-90.0, 90.0),
)
def test_property_bank_limit_never_decreases_with_height(h1: float, h2: float, bank: float) -> None:
    lo_h, hi_h = sorted((h1, h2))
    assert bank_height_limit_deg(lo_h, AC) <= bank_height_limit_deg(hi_h, AC)

    def allowed(h: float) -> float:
        env = evaluate_envelope(fd(height_agl_m=h, bank_deg=bank), AC)
        limits = [s.limit for s in (env.limit("bank_height"), env.limit("bank")) if s.binds]
        return min(limits)

    assert allowed(lo_h) <= allowed(hi_h)


@given(
    nx=st.floats(-1.0, 1.0),
    ias=st.floats(0.0, 400.0),
    k=st.floats(0.01, 2.0),
    vs=st.floats(20.0, 150.0),
    spread=st.floats(1.0, 700.0),
)
def test_property_gamma_lower_never_above_upper(
    nx: float, ias: float, k: float, vs: float, spread: float
) -> None:
    ac = AC.model_copy(update={"k_per_s": k, "vs_kt": vs, "vne_kt": vs + spread})
    env = evaluate_envelope(fd(nx_g=nx, ias_kt=ias), ac)
    lo, up = env.limit("gamma_lower"), env.limit("gamma_upper")
    if lo.binds and up.binds:
        assert lo.limit <= up.limit
    for item in env.limits:
        assert 0.0 <= item.proximity <= 1.0
