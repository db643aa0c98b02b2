"""The compiled flight data (logic/_flightdata.c) equals flight_data bit for bit.

Every float of the FlightData and of the returned memory (compared as its 8 bytes: -0.0,
NaN and the last bit count), the types of what is passed on, stale_fields (names and
order), valid, and the memory's identity (the same object back when it is kept), over a
seeded sweep and a hypothesis search of states and memories: each field NaN, +-inf, at and
beyond its PLAUSIBLE bounds, flagged, never stamped, old, exactly ttl old, stamped NaN;
ground speeds at and next to MIN_GROUND_SPEED_MPS; with and without accelerations and body
load factors; first samples, repeated t_s, dt at and next to TURN_RATE_TAU_S, time going
back, tracks across the 0/360 wrap; streams chained through the memory; JSBSim flights and
the X-Plane captures.
"""

from __future__ import annotations

import math
import random
import struct
import sys
from collections.abc import Iterator
from dataclasses import fields, replace
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import tactile_hil.sim.xplane
from tactile_hil.config.aircraft import load_aircraft
from tactile_hil.logic.flightdata import (
    COMPILED,
    MIN_GROUND_SPEED_MPS,
    TURN_RATE_TAU_S,
    FlightDataTracker,
    TrackerMemory,
    flight_data,
)
from tactile_hil.model import PLAUSIBLE, AircraftState, FlightData
from tactile_hil.sim.jsbsim_flight import STATE_FIELDS, JsbsimFlight
from tactile_hil.sim.scenario import load_scenario
from tactile_hil.sim.xplane.assemble import StateAssembler
from tactile_hil.sim.xplane.codec import DataPacket, DecodeStats, decode_from_xplane
from tactile_hil.sim.xplane.versions import load_version_map

TTL_S = 0.5
NOW_S = 10.0  # 10.0 - 9.5 == 0.5 exactly: a stamp at 9.5 is exactly ttl old
NONFINITE = (math.nan, math.inf, -math.inf)
MIN = MIN_GROUND_SPEED_MPS


def _bits(x: object) -> object:
    return struct.pack("<d", x) if isinstance(x, float) else (type(x), x)


def _same(a: object, b: object, what: str) -> None:
    assert type(a) is type(b), what
    for f in fields(a):  # type: ignore[arg-type]
        x, y = getattr(a, f.name), getattr(b, f.name)
        assert _bits(x) == _bits(y), f"{what}.{f.name}: {x!r} != {y!r}"


def check(state: AircraftState, memory: TrackerMemory, now_s: float = NOW_S) -> TrackerMemory:
    """Both on the same input; the memory they return (equal) to chain a stream."""
    fd_py, m_py = flight_data(state, now_s, TTL_S, memory)
    fd_c, m_c = COMPILED.flight_data(state, now_s, TTL_S, memory)
    _same(fd_py, fd_c, "FlightData")
    _same(m_py, m_c, "TrackerMemory")
    assert (m_py is memory) == (m_c is memory), "the memory kept or not"
    return m_py


def level(**kw: object) -> AircraftState:
    values: dict[str, object] = dict(
        lat_deg=47.0, lon_deg=-122.0, alt_msl_m=1500.0, alt_agl_m=1500.0,
        v_north_mps=50.0, v_east_mps=3.0, v_down_mps=-1.0, ias_kt=97.0, tas_kt=99.0,
        pitch_deg=2.0, roll_deg=5.0, heading_true_deg=3.0, alpha_deg=2.0, beta_deg=0.5,
        nx_g=0.03, ny_g=0.01, nz_g=1.01, a_north_mps2=0.2, a_east_mps2=1.5, a_down_mps2=0.1,
    )  # fmt: skip
    values.update(kw)
    stamp = {k: NOW_S - 0.1 for k in STATE_FIELDS}
    return AircraftState(t_s=5.0, stamp_s=stamp, **values)  # type: ignore[arg-type]


def _odd_value(rng: random.Random, name: str) -> float:
    lo, hi = PLAUSIBLE[name]
    return rng.choice(
        [*NONFINITE, lo, hi, math.nextafter(lo, -math.inf), math.nextafter(hi, math.inf),
         hi * 2.0, -0.0, 0.0, rng.uniform(lo, hi)]
    )  # fmt: skip


def _odd_stamp(rng: random.Random) -> float | None:
    return rng.choice(
        [None, math.nan, NOW_S - TTL_S, math.nextafter(NOW_S - TTL_S, 0.0), NOW_S - 5.0,
         NOW_S, NOW_S + 1.0, NOW_S - rng.uniform(0.0, 1.0)]
    )  # fmt: skip


def _velocity(rng: random.Random) -> dict[str, float]:
    """A ground speed at, next to, below or well above MIN_GROUND_SPEED_MPS, any track."""
    speed = rng.choice(
        [MIN, math.nextafter(MIN, 0.0), math.nextafter(MIN, 2.0), 0.0, 0.5 * MIN,
         rng.uniform(0.0, 2.0 * MIN), rng.uniform(0.0, 300.0)]
    )  # fmt: skip
    chi = rng.choice([0.0, math.pi, -math.pi, math.pi / 2, rng.uniform(-4.0, 4.0)])
    return {
        "v_north_mps": speed * math.cos(chi),
        "v_east_mps": speed * math.sin(chi),
        "v_down_mps": rng.choice([0.0, -0.0, rng.uniform(-2.0, 2.0), rng.uniform(-100, 100)]),
    }


def random_state(rng: random.Random, t_s: float) -> AircraftState:
    s = replace(level(), t_s=t_s, **_velocity(rng))
    values: dict[str, float] = {}
    stamps = dict(s.stamp_s)
    bad: set[str] = set()
    for name in STATE_FIELDS:
        roll = rng.random()
        if roll < 0.06:
            values[name] = _odd_value(rng, name)
        elif roll < 0.09:
            bad.add(name)
        elif roll < 0.16:
            stamp = _odd_stamp(rng)
            if stamp is None:
                del stamps[name]
            else:
                stamps[name] = stamp
    if rng.random() < 0.2:  # a source without NED accelerations (X-Plane)
        values.update(dict.fromkeys(("a_north_mps2", "a_east_mps2", "a_down_mps2"), math.nan))
    if rng.random() < 0.2:  # ... or without body load factors
        values.update(dict.fromkeys(("nx_g", "ny_g", "nz_g", "alpha_deg", "beta_deg"), math.nan))
    return replace(s, stamp_s=stamps, bad=frozenset(bad), **values)


def random_memory(rng: random.Random, t_s: float) -> TrackerMemory:
    if rng.random() < 0.25:
        return TrackerMemory()
    dt = rng.choice(
        [0.0, TURN_RATE_TAU_S, math.nextafter(TURN_RATE_TAU_S, 0.0),
         math.nextafter(TURN_RATE_TAU_S, 1.0), 1e-9, -0.1, rng.uniform(0.0, 1.0)]
    )  # fmt: skip
    track = rng.choice([0.0, 359.999, 360.0 - 1e-12, 180.0, rng.uniform(0.0, 360.0)])
    rate = rng.choice([0.0, -0.0, rng.uniform(-30.0, 30.0)])
    return TrackerMemory(t_s=t_s - dt, track_deg=track, turn_rate_dps=rate)


def test_seeded_sweep_of_single_samples() -> None:
    rng = random.Random(14)
    for _ in range(20_000):
        t_s = rng.choice([5.0, 5.0, math.nan, math.inf, rng.uniform(0.0, 100.0)])
        check(random_state(rng, t_s), random_memory(rng, 5.0 if math.isnan(t_s) else t_s))


def test_seeded_streams_chained_through_the_memory() -> None:
    rng = random.Random(15)
    for _ in range(300):
        memory, t_s = TrackerMemory(), 0.0
        for _ in range(40):
            t_s += rng.choice([0.0, 0.01, 0.05, TURN_RATE_TAU_S, 0.3, -0.02])
            memory = check(random_state(rng, t_s), memory)


def test_every_field_in_every_odd_way_one_at_a_time() -> None:
    rng = random.Random(16)
    for name in STATE_FIELDS:
        for memory in (TrackerMemory(), TrackerMemory(t_s=4.9, track_deg=350.0)):
            for value in (*NONFINITE, *PLAUSIBLE[name], PLAUSIBLE[name][1] * 2.0):
                check(replace(level(), **{name: value}), memory)
            check(replace(level(), bad=frozenset({name})), memory)
            for _ in range(8):
                stamps = dict(level().stamp_s)
                stamp = _odd_stamp(rng)
                if stamp is None:
                    del stamps[name]
                else:
                    stamps[name] = stamp
                check(replace(level(), stamp_s=stamps), memory)


FINITE = st.floats(allow_nan=False, allow_infinity=False, width=64)
ANY = st.floats(width=64)


@st.composite
def states(draw: st.DrawFn) -> tuple[AircraftState, TrackerMemory]:
    s = replace(level(), t_s=draw(st.one_of(ANY, st.just(5.0))))
    names = draw(st.lists(st.sampled_from(STATE_FIELDS), max_size=6))
    values = {n: draw(st.one_of(ANY, st.floats(*PLAUSIBLE[n]))) for n in names}
    speed = draw(st.one_of(st.floats(0.0, 3.0), st.sampled_from([MIN, math.nextafter(MIN, 0)])))
    chi = draw(st.floats(-7.0, 7.0))
    values.setdefault("v_north_mps", speed * math.cos(chi))
    values.setdefault("v_east_mps", speed * math.sin(chi))
    stamped = draw(st.lists(st.sampled_from(STATE_FIELDS), max_size=4))
    stamps = dict(s.stamp_s) | {
        n: NOW_S - draw(st.one_of(ANY, st.floats(0.0, 1.0))) for n in stamped
    }
    bad = frozenset(draw(st.lists(st.sampled_from(STATE_FIELDS), max_size=2)))
    state = replace(s, stamp_s=stamps, bad=bad, **values)
    mem_t = draw(st.one_of(st.none(), st.floats(4.0, 5.0), st.just(5.0)))
    memory = TrackerMemory(mem_t, draw(st.floats(0.0, 360.0)), draw(FINITE))
    return state, memory


@settings(max_examples=3000, deadline=None)
@given(states())
def test_hypothesis(case: tuple[AircraftState, TrackerMemory]) -> None:
    check(*case)


def jsbsim_states() -> Iterator[AircraftState]:
    flight = JsbsimFlight(load_aircraft("c172p"), load_scenario("paper"), dt_s=1.0 / 60.0)
    for _ in range(600):
        flight.step()
        yield flight.state(flight.sim_time_s)


def test_jsbsim_flight() -> None:
    memory = TrackerMemory()
    for s in jsbsim_states():
        memory = check(s, memory, now_s=s.t_s)
        no_acc = replace(s, a_north_mps2=math.nan, a_east_mps2=math.nan, a_down_mps2=math.nan)
        check(no_acc, memory, now_s=s.t_s)


CAPTURES = Path(tactile_hil.sim.xplane.__file__).parent / "captures"


@pytest.mark.parametrize("capture", sorted(p.name for p in CAPTURES.glob("xp11-data*.bin")))
def test_xplane_captures(capture: str) -> None:
    pkt = decode_from_xplane((CAPTURES / capture).read_bytes(), DecodeStats())
    assert isinstance(pkt, DataPacket)
    asm = StateAssembler(load_version_map("xp11"))
    asm.apply_data(pkt, now_s=100.0)
    memory = TrackerMemory()
    for now_s in (100.0, 100.0, 100.02, 100.3, 100.5, 100.6):
        memory = check(asm.state(now_s), memory, now_s=now_s)


def test_the_tracker_runs_the_compiled_one() -> None:
    tracker = FlightDataTracker(ttl_s=TTL_S)
    memory = tracker.memory
    s = level()
    fd_py, m_py = flight_data(s, NOW_S, TTL_S, memory)
    _same(fd_py, tracker.update(s, NOW_S), "FlightData")
    _same(m_py, tracker.memory, "TrackerMemory")


def test_the_core_covers_every_flightdata_field() -> None:
    from tactile_hil.logic import flightdata

    assert sorted(flightdata._FD_FIELDS) == sorted(f.name for f in fields(FlightData))
    assert tuple(f.name for f in fields(TrackerMemory)) == flightdata._MEMORY_FIELDS


def test_no_reference_is_lost_or_kept() -> None:
    # A missing INCREF frees an object still in use, a missing DECREF leaks every tick.
    s = replace(level(), a_north_mps2=math.nan, nx_g=math.nan, t_s=5.0)
    held = (s.t_s, s.nz_g, s.lat_deg, math.nan, s.stamp_s, s.bad)
    memory = TrackerMemory(t_s=5.0, track_deg=12.5, turn_rate_dps=0.75)
    before = [sys.getrefcount(o) for o in (*held, memory, memory.track_deg)]
    for _ in range(1000):
        COMPILED.flight_data(s, NOW_S, TTL_S, memory)
        COMPILED.flight_data(replace(s, v_north_mps=0.0, v_east_mps=0.0), NOW_S, TTL_S, memory)
    after = [sys.getrefcount(o) for o in (*held, memory, memory.track_deg)]
    assert after == before
