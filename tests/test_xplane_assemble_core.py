"""The compiled assembler storage (_assemble.c) equals ReferenceCore after any packets.

Two StateAssemblers of one version map, one per core, get the same RREF replies, DATA
packets and DREF+ rows: random indices (the map's, the version's, unknown ones, repeated
in one reply), values inside, on and beyond the PLAUSIBLE bounds, NaN, +-inf, -0.0, -999
DATA slots, unknown DATA groups and DREF names. After every packet both say the same:
what was taken, every AircraftState field (float bytes), stamp_s in order, bad, rejected.
The same holds for RREF replies read from their bytes (``read_rref``): any float32 bits,
any subscribed set, wrong prologues, cut pairs, bytes past the size, too many pairs.
"""

from __future__ import annotations

import math
import struct
import sys
from dataclasses import fields
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import tactile_hil.sim.xplane
from tactile_hil.model import PLAUSIBLE, AircraftState
from tactile_hil.sim.xplane import _assemble
from tactile_hil.sim.xplane.assemble import ReferenceCore, StateAssembler, compiled_core
from tactile_hil.sim.xplane.codec import (
    DREF_LEN,
    PROLOGUE_LEN,
    RREF_MAX_PAIRS,
    DataPacket,
    DataRow,
    DecodeStats,
    DrefValue,
    RrefReply,
    decode_from_xplane,
    encode_rref_reply,
)
from tactile_hil.sim.xplane.versions import STATE_FIELDS, VersionMap, load_version_map

MAPS = {name: load_version_map(name) for name in ("xp11", "xp12")}
CAPTURES = Path(tactile_hil.sim.xplane.__file__).parent / "captures"
EDGES = sorted({v for lo, hi in PLAUSIBLE.values() for v in (lo, hi)})


def values() -> st.SearchStrategy[float]:
    """Floats near and on the bounds, beyond them, non-finite, and arbitrary."""
    on_edge = st.sampled_from(EDGES)
    near = on_edge.map(lambda v: math.nextafter(v, math.inf))
    special = st.sampled_from([math.nan, math.inf, -math.inf, -0.0, 0.0, -999.0, 1e300])
    return st.one_of(on_edge, near, special, st.floats(-200.0, 200.0), st.floats())


def rref(vmap: VersionMap, first: int) -> st.SearchStrategy[RrefReply]:
    index = st.integers(first - 2, first + len(vmap.fields) + 2) | st.sampled_from([1000, -7])
    return st.lists(st.tuples(index, values()), max_size=30).map(
        lambda pairs: RrefReply(tuple(pairs))
    )


def data(vmap: VersionMap) -> st.SearchStrategy[DataPacket]:
    group = st.sampled_from([g.index for g in vmap.data_groups] + [0, 199])
    row = st.builds(DataRow, group, st.tuples(*[values() | st.just(-999.0)] * 8))
    return st.lists(row, max_size=6).map(lambda rows: DataPacket(tuple(rows)))


def dref(vmap: VersionMap) -> st.SearchStrategy[DrefValue]:
    names = [f"{src.rref.dataref}[0]" for src in vmap.fields.values()]
    name = st.sampled_from([*names, "sim/unknown[0]", names[0][:-3]])
    return st.builds(DrefValue, name, values())


def float_bits(value: float) -> bytes:
    return struct.pack("<d", value)


def fingerprint(state: AircraftState) -> tuple[object, ...]:
    """Every field: floats by their bytes, stamp_s with its order, bad as a set."""
    out: list[object] = []
    for f in fields(AircraftState):
        value = getattr(state, f.name)
        if f.name == "stamp_s":
            out.append([(name, float_bits(s)) for name, s in value.items()])
        elif f.name == "bad":
            out.append(value)
        else:
            out.append(float_bits(value))
    return tuple(out)


def pair(name: str, first: int) -> tuple[StateAssembler, StateAssembler]:
    vmap = MAPS[name]
    return StateAssembler(vmap, first, compiled_core), StateAssembler(vmap, first, ReferenceCore)


def apply(asm: StateAssembler, pkt: object, now_s: float) -> object:
    if isinstance(pkt, RrefReply):
        return asm.apply_rref(pkt, now_s)
    if isinstance(pkt, DataPacket):
        return asm.apply_data(pkt, now_s)
    assert isinstance(pkt, DrefValue)
    return asm.apply_dref(pkt, now_s)


@st.composite
def runs(draw: st.DrawFn) -> tuple[str, int, list[tuple[object, float]]]:
    name = draw(st.sampled_from(sorted(MAPS)))
    first = draw(st.sampled_from([0, 1, 5]))
    vmap = MAPS[name]
    packet = rref(vmap, first) | data(vmap) | dref(vmap)
    steps = st.floats(0.0, 0.05) | st.just(0.0)
    seq = draw(st.lists(st.tuples(packet, steps), min_size=1, max_size=12))
    now, out = 100.0, []
    for pkt, step in seq:
        now += step
        out.append((pkt, now))
    return name, first, out


@settings(max_examples=600, deadline=None)
@given(runs())
def test_compiled_equals_reference_after_any_packets(
    run: tuple[str, int, list[tuple[object, float]]],
) -> None:
    name, first, seq = run
    compiled, reference = pair(name, first)
    assert fingerprint(compiled.state(0.0)) == fingerprint(reference.state(0.0))
    for pkt, now in seq:
        assert apply(compiled, pkt, now) == apply(reference, pkt, now)
        assert compiled.rejected == reference.rejected
        assert fingerprint(compiled.state(now)) == fingerprint(reference.state(now))


@st.composite
def datagrams(draw: st.DrawFn, first: int, n_fields: int) -> tuple[bytes, int, frozenset[int]]:
    """(datagram, size, subscribed): an RREF reply's bytes, often whole and often not."""
    index = st.integers(first - 1, first + n_fields + 1) | st.sampled_from([1000, -7])
    pairs = draw(st.lists(st.tuples(index, st.binary(min_size=4, max_size=4)), max_size=20))
    prologue = draw(st.sampled_from([b"RREF,", b"RREF\0", b"RREFO", b"RREX,", b"DATA*"]))
    body = b"".join(struct.pack("<i", i) + bits for i, bits in pairs)
    datagram = prologue + body + draw(st.binary(max_size=9))  # bytes past the size
    size = len(prologue) + len(body) - draw(st.sampled_from([0, 0, 0, 1, 4, 7]))
    owned = range(first - 1, first + n_fields + 1)
    subscribed = draw(st.frozensets(st.sampled_from(owned)) | st.just(frozenset(owned)))
    return datagram, max(size, 0), subscribed


@settings(max_examples=600, deadline=None)
@given(st.data())
def test_a_reply_read_from_its_bytes_is_taken_as_the_reference_takes_it(
    data: st.DataObject,
) -> None:
    name, first = data.draw(st.sampled_from(sorted(MAPS))), data.draw(st.sampled_from([0, 1]))
    compiled, reference = pair(name, first)
    reads = data.draw(st.lists(datagrams(first, len(MAPS[name].fields)), max_size=8))
    for at, (datagram, size, subscribed) in enumerate(reads):
        now = 10.0 + at
        took = compiled.read_rref(memoryview(datagram), size, subscribed, now)
        assert took == reference.read_rref(datagram, size, subscribed, now)
        assert took == -1 or took == (size - PROLOGUE_LEN) // 8
        assert compiled.rejected == reference.rejected
        assert fingerprint(compiled.state(now)) == fingerprint(reference.state(now))


def test_a_reply_of_the_most_pairs_is_read_and_one_more_is_not() -> None:
    compiled, _ = pair("xp12", 1)
    subscribed = frozenset(range(1, 18))
    most = encode_rref_reply([(1, 2.0)] * RREF_MAX_PAIRS)
    assert compiled.read_rref(most, len(most), subscribed, 1.0) == RREF_MAX_PAIRS
    more = encode_rref_reply([(1, 3.0)] * (RREF_MAX_PAIRS + 1))
    assert compiled.read_rref(more, len(more), subscribed, 2.0) == -1
    assert compiled.state(2.0).lat_deg == 2.0  # nothing of the long one was taken
    with pytest.raises(ValueError, match="size 1470 outside the datagram's 1469 bytes"):
        compiled.read_rref(most, 1 + len(most), subscribed, 3.0)
    with pytest.raises(TypeError, match="subscribed set"):
        compiled.read_rref(most, len(most), list(subscribed), 3.0)  # type: ignore[arg-type]


def test_the_compiled_reader_knows_the_codec_s_layout() -> None:
    assert _assemble.PROLOGUE_LEN == PROLOGUE_LEN and _assemble.MAX_PAIRS == RREF_MAX_PAIRS
    assert len(encode_rref_reply([(1, 1.0)])) == PROLOGUE_LEN + _assemble.PAIR_LEN


def test_recorded_packets_assemble_the_same() -> None:
    """Real X-Plane 11 DATA and DREF+ datagrams (the shipped captures) through both cores."""
    compiled, reference = pair("xp11", 0)
    seen = 0
    for path in sorted(CAPTURES.glob("*.bin")):
        blob = path.read_bytes()
        size = DREF_LEN if "dref" in path.name else len(blob)
        for at in range(0, len(blob), size):
            pkt = decode_from_xplane(blob[at : at + size], DecodeStats())
            assert isinstance(pkt, DataPacket | DrefValue)
            seen += 1
            assert apply(compiled, pkt, 1.0 + seen) == apply(reference, pkt, 1.0 + seen)
            assert fingerprint(compiled.state(2.0)) == fingerprint(reference.state(2.0))
    assert seen == 24 and compiled.state(0.0).stamp_s


def test_a_reply_longer_than_the_stack_buffer() -> None:
    """_assemble.c reads up to 256 pairs on the stack and allocates for more."""
    compiled, reference = pair("xp12", 1)
    pairs = tuple((i % 25, 0.5 * i - 60.0) for i in range(600))
    assert apply(compiled, RrefReply(pairs), 3.0) == apply(reference, RrefReply(pairs), 3.0)
    assert fingerprint(compiled.state(3.0)) == fingerprint(reference.state(3.0))
    assert compiled.rejected == reference.rejected > 0


def test_a_state_is_fully_built_and_holds_what_was_taken() -> None:
    compiled, _ = pair("xp12", 1)
    now = 12.5
    compiled.apply_rref(RrefReply(((1, 45.0), (2, math.inf))), now)
    state = compiled.state(now)
    assert type(state) is AircraftState and state == AircraftState(**{
        f.name: getattr(state, f.name) for f in fields(AircraftState)
    })  # fmt: skip
    assert state.t_s is now and state.lat_deg == 45.0 and math.isnan(state.lon_deg)
    assert state.stamp_s == {"lat_deg": now, "lon_deg": now} and state.bad == {"lon_deg"}
    assert all(math.isnan(getattr(state, n)) for n in STATE_FIELDS[2:])


def test_no_reference_is_lost_or_kept() -> None:
    """Stamps are held while a field has them and let go when replaced; states own theirs."""
    compiled, _ = pair("xp12", 1)
    every = tuple((1 + i, 1.0) for i in range(len(MAPS["xp12"].fields)))
    old, new = float("1.25"), float("2.5")
    before = sys.getrefcount(old), sys.getrefcount(new)
    compiled.apply_rref(RrefReply(every), old)
    assert sys.getrefcount(old) == before[0] + len(every)
    for _ in range(100):
        compiled.state(old)
    compiled.apply_rref(RrefReply(every), new)
    assert (sys.getrefcount(old), sys.getrefcount(new)) == (before[0], before[1] + len(every))
    names = [sys.getrefcount(n) for n in STATE_FIELDS]
    for _ in range(100):
        compiled.state(new)
    assert [sys.getrefcount(n) for n in STATE_FIELDS] == names


def test_a_malformed_packet_is_refused_before_anything_is_stored() -> None:
    compiled, _ = pair("xp12", 1)
    compiled.apply_rref(RrefReply(((1, 10.0),)), 1.0)
    kept = fingerprint(compiled.state(1.0))
    for pairs in [((1, 20.0), (2,)), ((1, 20.0), ("x", 1.0)), ((1, 20.0), (2, "x")), 5]:
        with pytest.raises(TypeError):
            compiled.apply_rref(RrefReply(pairs), 2.0)  # type: ignore[arg-type]
    with pytest.raises(IndexError, match="field 20"):
        compiled._core.take([(0, 1.0), (len(STATE_FIELDS), 1.0)], 2.0)
    assert fingerprint(compiled.state(1.0)) == kept and compiled.rejected == 0


def test_construction_checks_what_it_is_handed() -> None:
    names, bounds = STATE_FIELDS, tuple(PLAUSIBLE[n] for n in STATE_FIELDS)
    state_fields = ("t_s", *STATE_FIELDS, "stamp_s", "bad")
    args = (names, bounds, 1, ((0, 1.0),), AircraftState, state_fields)
    _assemble.Assembler(*args)
    cases = [
        (ValueError, "bounds", (names, bounds[1:], *args[2:])),
        (ValueError, "not finite", (names, ((-math.inf, 0.0), *bounds[1:]), *args[2:])),
        (ValueError, "no field 20", (*args[:3], ((20, 1.0),), *args[4:])),
        (ValueError, "need 23 field names", (*args[:5], state_fields[:-1])),
        (TypeError, r"complex\.real is not a slot", (*args[:4], complex, ("real",) * 23)),
    ]
    for error, reason, bad in cases:
        with pytest.raises(error, match=reason):
            _assemble.Assembler(*bad)  # type: ignore[arg-type]
    failed = _assemble.Assembler.__new__(_assemble.Assembler)
    with pytest.raises(RuntimeError, match="not initialised"):
        failed.state(1.0)
    with pytest.raises(RuntimeError, match="already initialised"):
        _assemble.Assembler(*args).__init__(*args)
