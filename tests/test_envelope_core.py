"""The compiled envelope (logic/_envelope.c) equals evaluate_envelope bit for bit.

Every float of every LimitStatus (compared as its 8 bytes: -0.0, NaN and the last bit
count), binds, the four proximities and binding, over a seeded sweep and a hypothesis
search of FlightData: NaN and +-inf in each field read, airborne or not, every value at,
next to and around each limit and band edge, the eq 13-14 arcsin arguments below -1,
inside, exactly +-1 and above 1, heights at eq 15's breakpoints; for every shipped
aircraft file and two extreme aircraft. The reference's OverflowError (``** 2`` of an
absurd airspeed) is the compiled one's too.
"""

from __future__ import annotations

import gc
import math
import random
import struct
import sys
from collections.abc import Callable, Iterator
from dataclasses import fields, replace
from operator import attrgetter
from types import SimpleNamespace

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tactile_hil.config.aircraft import AircraftConfig, load_aircraft
from tactile_hil.config.loader import CONFIG_ROOT
from tactile_hil.logic.envelope import (
    LIMITS,
    NUMBERS,
    READ,
    Envelope,
    compile_envelope,
    evaluate_envelope,
    gamma_limit_args,
)
from tactile_hil.model import EnvelopeStatus, FlightData, LimitStatus

SHIPPED = sorted(p.stem for p in (CONFIG_ROOT / "aircraft").glob("*.yaml"))
C172 = load_aircraft("c172p")


def _extreme(**update: object) -> AircraftConfig:
    data = C172.model_dump()
    for key, value in update.items():
        part = data
        *path, last = key.split(".")
        for name in path:
            part = part[name]
        part[last] = value
    return AircraftConfig.model_validate(data)


EXTREME = {
    # Tiny bands and limits at their bounds: every comparison sits near an edge.
    "tiny": _extreme(
        vne_kt=2000.0, vs_kt=1.5, vs_inverted_kt=1.75, n_pos_g=1.0001, n_neg_g=-1e-4,
        k_per_s=50.0, pitch_max_deg=1e-3, pitch_min_deg=-1e-3, bank_max_deg=180.0,
        min_flying_ias_kt=0.01, ground_agl_m=0.0, **{"initial.ias_kt": 100.0},
        **{"bank_height.wings_level_at_or_below_m": 0.0, "bank_height.ramp_height_m": 1e-3,
           "bank_height.ramp_bank_deg": 1e3, "bank_height.wings_level_tolerance_deg": 1e-6,
           "bands.gamma_deg": 1e-9, "bands.pitch_deg": 1e-9, "bands.bank_deg": 1e-9,
           "bands.nz_g": 1e-9},
    ),
    # Huge bands and a tolerance above the overall bank limit.
    "huge": _extreme(
        vne_kt=300.0, vs_kt=299.0, vs_inverted_kt=1.0, n_pos_g=50.0, n_neg_g=-50.0,
        k_per_s=1e-4, pitch_max_deg=90.0, pitch_min_deg=-90.0, bank_max_deg=1.0,
        min_flying_ias_kt=298.0, ground_agl_m=500.0, **{"initial.ias_kt": 299.5},
        **{"bank_height.wings_level_at_or_below_m": 400.0, "bank_height.ramp_height_m": 1e4,
           "bank_height.ramp_bank_deg": 1e-3, "bank_height.wings_level_tolerance_deg": 5.0,
           "bands.gamma_deg": 1e6, "bands.pitch_deg": 1e6, "bands.bank_deg": 1e6,
           "bands.nz_g": 1e6},
    ),
}  # fmt: skip
AIRCRAFT = {**{name: load_aircraft(name) for name in SHIPPED}, **EXTREME}

NONFINITE = (math.nan, math.inf, -math.inf)
ODD = (*NONFINITE, 0.0, -0.0, 5e-324, -5e-324, 1e300, -1e300, 1e200)
# Which FlightData field each limit's value is (bank: either sign).
VALUE_FIELD = {"gamma": "gamma_deg", "bank": "bank_deg", "pitch": "pitch_deg", "nz": "nz_g"}
BASE = FlightData(
    t_s=0.0, gamma_deg=0.0, turn_rate_dps=0.0, track_deg=0.0, nz_g=1.0, nx_g=0.0, ias_kt=100.0,
    tas_kt=100.0, ground_speed_mps=51.4, pitch_deg=0.0, bank_deg=0.0, height_agl_m=300.0,
    lat_deg=47.0, lon_deg=-122.0, alt_msl_m=1000.0, valid=True,
)  # fmt: skip


def bits(x: object) -> object:
    """A float as its 8 bytes (NaN equal to NaN, -0.0 not to 0.0); anything else as is."""
    return (float, struct.pack("<d", x)) if type(x) is float else (type(x), x)


def fingerprint(env: EnvelopeStatus) -> tuple[object, ...]:
    assert type(env) is EnvelopeStatus
    out: list[object] = []
    for f in fields(EnvelopeStatus):
        value = getattr(env, f.name)
        if f.name == "limits":
            assert all(type(item) is LimitStatus for item in value)
            value = tuple(
                tuple(bits(getattr(i, g.name)) for g in fields(LimitStatus)) for i in value
            )
        out.append(bits(value))
    return tuple(out)


def outcome(run: Callable[[], EnvelopeStatus]) -> tuple[object, ...]:
    try:
        return fingerprint(run())
    except OverflowError as exc:
        return ("OverflowError", str(exc))


def check(fd: FlightData, aircraft: AircraftConfig) -> tuple[object, ...]:
    """Both evaluations of ``fd``; the reference's outcome, after asserting they are equal."""
    want = outcome(lambda: evaluate_envelope(fd, aircraft))
    assert outcome(lambda: compile_envelope(aircraft).evaluate(fd)) == want, fd
    return want


def around(x: float) -> list[float]:
    """``x``, its neighbours, and a little either side."""
    up, down = math.nextafter(x, math.inf), math.nextafter(x, -math.inf)
    return [x, up, down, x + 1e-9 * max(1.0, abs(x)), x - 1e-9 * max(1.0, abs(x))]


def nx_for(target: float, ias_kt: float, aircraft: AircraftConfig, side: int) -> float:
    """An n_x that puts arcsin argument ``side`` (0: eq 13, 1: eq 14) at ``target``, exactly
    where some float does."""
    shift = target - gamma_limit_args(0.0, ias_kt, aircraft)[side]
    nx = shift
    for _ in range(8):
        got = gamma_limit_args(nx, ias_kt, aircraft)[side]
        if got == target or not math.isfinite(got):
            break
        nx = math.nextafter(nx, math.inf if got < target else -math.inf)
    return nx


def edges(aircraft: AircraftConfig) -> dict[str, list[float]]:
    """Every field's breakpoints: the ground guard, band edges and eq 15's corners."""
    bh, a = aircraft.bank_height, aircraft
    wl, per_deg = bh.wings_level_at_or_below_m, bh.ramp_height_m / bh.ramp_bank_deg
    heights = [
        a.ground_agl_m, wl, wl + per_deg * bh.wings_level_tolerance_deg,
        wl + per_deg * a.bank_max_deg, wl + bh.ramp_height_m * a.bank_max_deg / bh.ramp_bank_deg,
    ]  # fmt: skip
    speeds = [
        a.min_flying_ias_kt, a.vs_kt, a.vs_inverted_kt, a.vne_kt,
        a.vs_kt * math.sqrt(a.n_pos_g), a.vs_inverted_kt * math.sqrt(-a.n_neg_g), 1e200,
    ]  # fmt: skip
    return {"height_agl_m": heights, "ias_kt": speeds}


def retarget(fd: FlightData, aircraft: AircraftConfig, pick: int, offset: float) -> FlightData:
    """``fd`` with one binding limit's value moved to ``offset`` from that limit (in units
    of its band when |offset| < 3, else absolute), keeping the limit where it is."""
    try:
        env = evaluate_envelope(fd, aircraft)
    except OverflowError:
        return fd
    bound = [item for item in env.limits if item.binds]
    if not bound:
        return fd
    item = bound[pick % len(bound)]
    axis = item.name.split("_")[0]
    band = getattr(aircraft.bands, VALUE_FIELD[axis])
    value = item.limit + (offset * band if abs(offset) < 3 else offset)
    if axis == "bank" and pick % 2:
        value = -value
    return replace(fd, **{VALUE_FIELD[axis]: value})


ARGS = (-1.0, 1.0, -1.5, 1.5, 0.0, -0.999, 0.999)
OFFSETS = (0.0, 1.0, -1.0, 0.5, 1e-17, -1e-17, 5.0, -5.0)


def seeded(aircraft: AircraftConfig, seed: int, n: int) -> Iterator[FlightData]:
    """``n`` samples from a seeded mixture of odd, edge and plain values per field."""
    rnd, edge = random.Random(seed), edges(aircraft)
    spans = {"gamma_deg": 60.0, "nx_g": 2.0, "ias_kt": 2.0 * aircraft.vne_kt,
             "bank_deg": 200.0, "height_agl_m": 80.0, "pitch_deg": 100.0, "nz_g": 12.0}  # fmt: skip

    def value(name: str) -> float:
        roll = rnd.random()
        if roll < 0.08:
            return rnd.choice(ODD)
        if roll < 0.4 and name in edge:
            return rnd.choice(around(rnd.choice(edge[name])))
        return rnd.uniform(-spans[name], spans[name])

    for _ in range(n):
        fd = replace(BASE, **{name: value(name) for name in spans})
        if rnd.random() < 0.3 and math.isfinite(fd.ias_kt):
            nx = nx_for(rnd.choice(ARGS), fd.ias_kt, aircraft, rnd.randrange(2))
            fd = replace(fd, nx_g=nx)
        if rnd.random() < 0.5:
            fd = retarget(fd, aircraft, rnd.randrange(8), rnd.choice(OFFSETS))
        yield fd


def features(want: tuple[object, ...]) -> set[str]:
    """What a result shows: which limits bind, at which proximity, and the binding one."""
    if want[0] == "OverflowError":
        return {"overflow"}
    limits, *_, binding = want
    out = {f"binding {binding[1]}"}
    for name, _, _, _, _, prox, binds in limits[1]:  # type: ignore[index]
        p = struct.unpack("<d", prox[1])[0]
        level = "0" if p == 0.0 else "1" if p == 1.0 else "mid"
        out.add(f"{name[1]} {binds[1]} {level}")
    return out


@pytest.mark.parametrize("name", sorted(AIRCRAFT))
def test_seeded_sweep_is_bit_for_bit(name: str) -> None:
    aircraft = AIRCRAFT[name]
    seen: set[str] = set()
    for fd in seeded(aircraft, seed=14, n=6000):
        seen |= features(check(fd, aircraft))
    # The sweep reaches every branch: each limit binding or not, at 0, between and at 1.
    names = [n for n, _ in LIMITS]
    wanted = {f"{n} False 0" for n in names} | {f"{n} True {p}" for n in names for p in "01"}
    wanted |= {"overflow", "binding none"} | {f"binding {n}" for n in names}
    if name != "huge":  # its bands are wider than any reachable margin
        wanted |= {f"{n} True mid" for n in names}
    assert wanted <= seen, sorted(wanted - seen)


def _field(edge: list[float], span: float) -> st.SearchStrategy[float]:
    return st.one_of(
        st.sampled_from(ODD),
        st.floats(allow_nan=True, allow_infinity=True),
        st.floats(-span, span),
        st.sampled_from(edge).flatmap(lambda x: st.sampled_from(around(x))),
    )


@st.composite
def flights(draw: st.DrawFn, aircraft: AircraftConfig) -> FlightData:
    edge, wide = edges(aircraft), _field([0.0], 1e3)
    fd = replace(
        BASE,
        gamma_deg=draw(_field([0.0, 90.0, -90.0], 90.0)),
        nx_g=draw(_field([0.0], 2.0)),
        ias_kt=draw(_field(edge["ias_kt"], 2.0 * aircraft.vne_kt)),
        bank_deg=draw(_field([aircraft.bank_max_deg, -aircraft.bank_max_deg], 200.0)),
        height_agl_m=draw(_field(edge["height_agl_m"], 100.0)),
        pitch_deg=draw(_field([aircraft.pitch_max_deg, aircraft.pitch_min_deg], 100.0)),
        nz_g=draw(wide),
    )
    if draw(st.booleans()) and math.isfinite(fd.ias_kt):
        target = draw(st.one_of(st.sampled_from(ARGS), st.floats(-2.0, 2.0)))
        fd = replace(fd, nx_g=nx_for(target, fd.ias_kt, aircraft, draw(st.integers(0, 1))))
    if draw(st.booleans()):
        offset = draw(st.one_of(st.sampled_from(OFFSETS), st.floats(-10.0, 10.0)))
        fd = retarget(fd, aircraft, draw(st.integers(0, 7)), offset)
    return fd


@pytest.mark.parametrize("name", sorted(AIRCRAFT))
@settings(max_examples=400, deadline=None)
@given(data=st.data())
def test_hypothesis_search_is_bit_for_bit(name: str, data: st.DataObject) -> None:
    aircraft = AIRCRAFT[name]
    check(data.draw(flights(aircraft)), aircraft)


def test_the_compiled_one_reads_the_aircraft_it_was_built_from() -> None:
    """One source of truth: a changed number in the config changes the compiled result."""
    fd = replace(BASE, bank_deg=50.0)
    wider = C172.model_copy(update={"bank_max_deg": 70.0})
    assert compile_envelope(C172).evaluate(fd).limit("bank").limit == 60.0
    assert compile_envelope(wider).evaluate(fd).limit("bank").limit == 70.0
    check(fd, wider)


def test_bad_input_is_a_clear_error() -> None:
    """What a FlightData cannot be: the compiled one raises as the Python one does."""
    core = compile_envelope(C172)
    with pytest.raises(AttributeError):
        core.evaluate(object())  # type: ignore[arg-type]
    with pytest.raises(TypeError):
        core.evaluate(replace(BASE, nz_g="1.0"))  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="numbers"):
        type(core)((), (), (), "none", FlightData, (), LimitStatus, (), EnvelopeStatus, ())


def test_any_object_with_the_fields_reads_as_a_flight_data() -> None:
    """A FlightData's slots are read directly; anything else through its attributes."""
    fd = replace(BASE, bank_deg=50.0, height_agl_m=20.0, ias_kt=45.0)
    like = SimpleNamespace(**{f.name: getattr(fd, f.name) for f in fields(FlightData)})
    core = compile_envelope(C172)
    assert fingerprint(core.evaluate(like)) == fingerprint(core.evaluate(fd))  # type: ignore[arg-type]
    with pytest.raises(AttributeError, match="gamma_deg"):
        core.evaluate(object.__new__(FlightData))  # its slots never set


def test_the_result_types_must_have_slots() -> None:
    """Fields are written at their slots' offsets: a type without such slots is refused."""
    names = tuple(n for n, _ in LIMITS)
    status_fields = tuple(f.name for f in fields(EnvelopeStatus))
    with pytest.raises(TypeError, match=r"complex\.real is not a slot"):
        Envelope((1.0,) * 22, names, names, "none", FlightData, READ, complex, ("real",) * 7,
                 EnvelopeStatus, status_fields)  # type: ignore[arg-type]  # fmt: skip


def test_no_reference_is_lost_or_kept() -> None:
    """What evaluate reads, returns and raises leaves every count as it was."""
    unique = [f"{name}!" for name, _ in LIMITS]  # strings and floats no other object holds
    core = Envelope(
        (*(float(attrgetter(n)(C172)) for n in NUMBERS), 1.0, 9.8, 57.3),
        tuple(unique), tuple(unique), "none!", FlightData, READ, LimitStatus,
        tuple(f.name for f in fields(LimitStatus)), EnvelopeStatus,
        tuple(f.name for f in fields(EnvelopeStatus)),
    )  # fmt: skip
    fd = replace(BASE, ias_kt=float("87.25"), gamma_deg=float("1.5"), nz_g=float("7.5"))
    overflow = replace(BASE, ias_kt=float("1e200"))
    watched = [fd.ias_kt, fd.gamma_deg, fd.nz_g, overflow.ias_kt, *unique, "none!"]
    gc.collect()
    before = [sys.getrefcount(x) for x in watched]
    for _ in range(1000):
        core.evaluate(fd)
        with pytest.raises(OverflowError):
            core.evaluate(overflow)
    gc.collect()
    assert [sys.getrefcount(x) for x in watched] == before
