"""The exact centroid geometry against dense numerical integration, and the evaluator's
never-raise contract under arbitrary floats."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from tactile_hil.logic.flc import load_flc
from tactile_hil.logic.flc.compiled import CompiledFlc
from tactile_hil.logic.flc.geometry import (
    Polyline,
    clip_pieces,
    eval_pieces,
    min_polyline,
    overlap_subsets,
    term_polyline,
)
from tactile_hil.model import FlcInputs

FLC = CompiledFlc(load_flc())


def dense(poly: Polyline, h: float) -> tuple[float, float]:
    x = np.linspace(poly[0][0], poly[-1][0], 400_001)
    y = np.minimum(h, np.interp(x, [p[0] for p in poly], [p[1] for p in poly]))
    return float(np.trapezoid(y, x)), float(np.trapezoid(x * y, x))


def test_clip_integrals_of_truncated_and_overlapping_terms() -> None:
    shoulder = term_polyline((0.0, 10.0, 25.0, 75.0), 25.0, 320.0)  # F0: 1 at the edge
    tri = term_polyline((25.0, 75.0, 75.0, 125.0), 25.0, 320.0)
    cut_tri = term_polyline((-0.5, 0.5, 0.5, 1.5), 0.0, 10.0)  # VBT8, cut by the universe
    assert shoulder is not None and tri is not None and cut_tri is not None
    assert shoulder[0] == (25.0, 1.0)
    both = min_polyline([shoulder, tri])
    assert both is not None and max(y for _, y in both) == 0.5  # the crossing at 50 Hz
    for poly in (shoulder, tri, cut_tri, both):
        pieces = clip_pieces(poly)
        for h in (0.0, 0.1, 0.37, 0.5, 0.8, 1.0):
            area, moment = eval_pieces(pieces, h)
            want_a, want_m = dense(poly, h)
            assert math.isclose(area, want_a, rel_tol=1e-6, abs_tol=1e-9)
            assert math.isclose(moment, want_m, rel_tol=1e-6, abs_tol=1e-9)


def test_disjoint_terms_have_no_overlap_subset() -> None:
    a = term_polyline((0.0, 1.0, 1.0, 2.0), 0.0, 10.0)
    b = term_polyline((2.0, 3.0, 3.0, 4.0), 0.0, 10.0)  # touches a at one point only
    assert a is not None and b is not None and min_polyline([a, b]) is None
    assert [s.members for s in overlap_subsets([a, b])] == [(0,), (1,)]


def test_paper_outputs_overlap_only_in_neighbouring_pairs() -> None:
    d = load_flc()
    for var in d.outputs.values():
        lo, hi = var.universe
        subsets = overlap_subsets([term_polyline(s, lo, hi) for s in var.terms.values()])
        pairs = [s.members for s in subsets if len(s.members) > 1]
        assert pairs == [(i, i + 1) for i in range(len(var.terms) - 1)]
        assert all(s.sign == -1.0 for s in subsets if len(s.members) == 2)


finite_or_not = st.floats(allow_nan=True, allow_infinity=True, width=64)


@settings(max_examples=400, deadline=None)
@given(st.tuples(*(finite_or_not for _ in range(6))))
def test_evaluate_never_raises_and_stays_in_its_universes(values: tuple[float, ...]) -> None:
    out = FLC.evaluate(FlcInputs(*values))
    assert 0.0 <= out.vertical <= 10.0 and 0.0 <= out.side <= 10.0
    assert 25.0 <= out.frequency_hz <= 320.0
    assert out.fallback == (not all(math.isfinite(v) for v in values))
