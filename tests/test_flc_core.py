"""The compiled single evaluation (_core.c) equals the Python one bit for bit, stats included.

Every shipped FLC definition and one that can fire no rule, over a seeded sweep of the
interior, every vertex exactly and its neighbouring floats, the universe edges, values
outside, huge values, -0.0, NaN and +-inf in each input; then arbitrary floats.
"""

from __future__ import annotations

import math
import struct
from collections.abc import Iterator
from dataclasses import MISSING, FrozenInstanceError, astuple, fields

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_flc_bad_input import without_bank_limit_rule

from tactile_hil.config.loader import CONFIG_ROOT
from tactile_hil.logic.flc import FlcDefinition, FlcStats, _core, load_flc
from tactile_hil.logic.flc.compiled import CompiledFlc
from tactile_hil.model import FlcInputs, FlcOutput

SHIPPED = sorted(p.stem for p in (CONFIG_ROOT / "flc").glob("*.yaml"))
NONFINITE = (math.nan, math.inf, -math.inf)


def definitions() -> Iterator[tuple[str, FlcDefinition]]:
    for name in SHIPPED:
        yield name, load_flc(name)
    yield "paper-without-rule-20", without_bank_limit_rule()


def bits(out: FlcOutput) -> bytes:
    return struct.pack("<3d?", out.vertical, out.side, out.frequency_hz, out.fallback)


def counters(stats: FlcStats) -> tuple[int, int, int, int]:
    return (stats.evaluations, stats.nonfinite_inputs, stats.clamped_inputs, stats.no_rule_fired)


def pools(defn: FlcDefinition) -> list[list[float]]:
    """Per FlcInputs field (in its order), the values the sweep picks from."""
    by_source: dict[str, list[float]] = {}
    for var in defn.inputs.values():
        lo, hi = var.universe
        marks = {lo, hi} | {v for shape in var.terms.values() for v in shape}
        near = {math.nextafter(v, d) for v in marks for d in (-math.inf, math.inf)}
        span = hi - lo
        outside = [lo - span, hi + span, lo - 1e-9, hi + 1e-9, -1e300, 1e300]
        by_source[var.source] = sorted(marks | near) + outside + [-0.0]
    return [by_source.get(field, [0.0]) for field in FlcInputs.__dataclass_fields__]


def sweep(defn: FlcDefinition, rng: np.random.Generator, n: int) -> Iterator[FlcInputs]:
    """Rows whose fields are each: uniform inside (1/2), a pool value (2/5), non-finite."""
    universes = {var.source: var.universe for var in defn.inputs.values()}
    fields = list(FlcInputs.__dataclass_fields__)
    marks = pools(defn)
    for _ in range(n):
        row = []
        for k, field in enumerate(fields):
            lo, hi = universes.get(field, (0.0, 1.0))
            u = rng.random()
            if u < 0.5:
                row.append(float(rng.uniform(lo, hi)))
            elif u < 0.97:
                row.append(marks[k][rng.integers(len(marks[k]))])
            else:
                row.append(NONFINITE[rng.integers(3)])
        yield FlcInputs(*row)


def each_bad_input() -> Iterator[FlcInputs]:
    """NaN and +-inf in each field, alone and after a clamped field."""
    fields = list(FlcInputs.__dataclass_fields__)
    for k in range(len(fields)):
        for bad in NONFINITE:
            for before in (0.0, 1e3):
                row = [before if j < k else 0.5 for j in range(len(fields))]
                row[k] = bad
                yield FlcInputs(*row)


def pair(defn: FlcDefinition) -> tuple[CompiledFlc, CompiledFlc]:
    """Two builds of ``defn``: the first evaluated compiled, the second in Python."""
    return CompiledFlc(defn), CompiledFlc(defn)


def assert_same(inputs: list[FlcInputs], flcs: tuple[CompiledFlc, CompiledFlc]) -> FlcStats:
    compiled, python = flcs
    for x in inputs:
        got, want = compiled.evaluate(x), python.evaluate_python(x)
        assert bits(got) == bits(want) and type(got) is FlcOutput, x
        assert counters(compiled.stats) == counters(python.stats), x
    return compiled.stats


@pytest.mark.parametrize(("name", "defn"), list(definitions()))
def test_compiled_equals_python_bit_for_bit(name: str, defn: FlcDefinition) -> None:
    rng = np.random.default_rng(20261218)
    inputs = [*each_bad_input(), *sweep(defn, rng, 20_000)]
    stats = assert_same(inputs, pair(defn))
    # The sweep reached every path: non-finite, clamped and, where it can, no rule fired.
    assert stats.nonfinite_inputs > 3000 and stats.clamped_inputs > 3000
    if name == "paper-without-rule-20":
        assert stats.no_rule_fired > 100


ARBITRARY = pair(without_bank_limit_rule())


@settings(max_examples=500, deadline=None)
@given(st.lists(st.floats(), min_size=6, max_size=6))
def test_compiled_equals_python_on_arbitrary_floats(row: list[float]) -> None:
    assert_same([FlcInputs(*row)], ARBITRARY)


def test_the_output_needs_no_init_of_its_own() -> None:
    """_core.c sets FlcOutput's fields as the dataclass __init__ does, without calling it."""
    assert not hasattr(FlcOutput, "__post_init__")
    assert all(f.init and f.default_factory is MISSING for f in fields(FlcOutput))
    out = CompiledFlc(load_flc()).evaluate(FlcInputs(1.0, 2.0, 0.0, 0.0, 0.0, 0.0))
    assert type(out) is FlcOutput and out == FlcOutput(*astuple(out))
    with pytest.raises(FrozenInstanceError):
        out.side = 0.0


def test_the_output_type_must_have_slots() -> None:
    """The output is built at its slots' offsets: a type without such slots is refused."""
    flc = CompiledFlc(load_flc())
    names = (("gamma_deg",) * 6, tuple(FlcStats.__dataclass_fields__))
    with pytest.raises(TypeError, match=r"complex\.real is not a slot"):
        _core.Flc(*names, complex, ("real",) * 4, flc._safe, flc._tables())  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="need 4 field names, got 3"):
        _core.Flc(*names, FlcOutput, ("vertical", "side", "fallback"), flc._safe, flc._tables())


def test_counts_go_to_the_stats_it_is_given() -> None:
    """The pipeline hands a reloaded FLC the old counters (take_memory): nothing is cached."""
    flc = CompiledFlc(load_flc())
    kept = FlcStats(evaluations=7)
    flc.stats = kept
    flc.evaluate(FlcInputs(math.nan, 0.0, 0.0, 0.0, 0.0, 0.0))
    assert counters(kept) == (8, 1, 0, 0)


def test_malformed_tables_are_refused_not_read() -> None:
    flc = CompiledFlc(load_flc())
    tables = list(flc._tables())
    names = (("gamma_deg",) * 6, tuple(FlcStats.__dataclass_fields__))
    args = (*names, FlcOutput, tuple(FlcOutput.__dataclass_fields__), flc._safe)
    _core.Flc(*args, tuple(tables))  # the good ones are taken
    breaks, line_start, line_lit = 3, 4, 5  # their places in _core.c's T_ enum
    bad_index = tables[line_lit].copy()
    bad_index[0] = len(flc._literal)
    late_start = tables[breaks].copy()  # the first interval starts above the universe's lo
    late_start[0] += 1e-9
    short = tables[line_start][:-1]
    cases = [
        (line_lit, bad_index, "table 5"),
        (line_lit, tables[line_lit].astype(np.float64), "table 5"),
        (line_start, short, "table 4"),
        (breaks, late_start, "input 0"),
    ]
    for k, bad, reason in cases:
        with pytest.raises(ValueError, match=reason):
            _core.Flc(*args, tuple(bad if j == k else t for j, t in enumerate(tables)))
    # An object whose init failed evaluates nothing and takes no second init.
    failed = _core.Flc.__new__(_core.Flc)
    with pytest.raises(ValueError, match="table 4"):
        failed.__init__(*args, tuple(short if j == line_start else t for j, t in enumerate(tables)))
    with pytest.raises(RuntimeError, match="not initialised"):
        failed.evaluate(FlcInputs(0.0, 0.0, 0.0, 0.0, 0.0, 0.0), FlcStats())
    with pytest.raises(RuntimeError, match="already initialised"):
        failed.__init__(*args, tuple(tables))
