"""The FLC the daemon runs: a definition compiled into flat tables, evaluated exactly.

Per single evaluation (``evaluate_python``: plain Python floats, as numpy costs ~1 us per
call on 6-element vectors, more than the arithmetic; ``evaluate``: the same operations in
the C extension ``_core``, on these tables flattened into arrays):

1. Fuzzify: each input's universe is cut at every term vertex; in each interval only a
   few terms are non-zero and each is linear there, so one bisect gives the non-zero
   memberships as ``slope * x + intercept``.
2. Rules: every condition is rewritten once into OR-of-ANDs (min/max distribute), and
   each AND is filed under its most selective literal (a gamma or turn term: at most two
   of nine are non-zero). Only the ANDs of non-zero literals are evaluated.
3. Centroid: exact, from the piecewise-polynomial areas and moments of
   :mod:`tactile_hil.logic.flc.geometry`, over the active terms and their overlaps.

Bad input never raises: a NaN or infinite input gives the definition's fallback output
with ``fallback=True``; an input outside its universe is clamped to it; an output for which
no rule fires gets its fallback value with ``fallback=True``. Each case is counted in
:class:`FlcStats`.

Why compiled: a logic tick comes after an idle wait, when the caches are cold and the Python
path costs ~7x what it costs back to back; the C path reads ~11 kB of arrays instead of
touching hundreds of objects. ``evaluate`` equals ``evaluate_python`` bit for bit, stats
included (tests/test_flc_core.py; docs/flc.md section 2.1).
"""

from __future__ import annotations

import itertools
import math
import operator
from bisect import bisect_right
from collections.abc import Sequence
from dataclasses import asdict, dataclass, fields
from typing import TypeVar

import numpy as np
from numpy.typing import NDArray

from tactile_hil.errors import compiled
from tactile_hil.logic.flc.definition import (
    INPUT_FIELDS,
    OUTPUT_FIELDS,
    And,
    Expr,
    FlcDefinition,
    Is,
    Or,
    check_definition,
    trapezoid_mu,
)
from tactile_hil.logic.flc.geometry import Piece, overlap_subsets, term_polyline
from tactile_hil.model import FlcInputs, FlcOutput

with compiled("tactile_hil.logic.flc._core"):
    from tactile_hil.logic.flc import _core

T = TypeVar("T")


@dataclass(slots=True)
class FlcStats:
    """Counters of the evaluator's defined-but-unusual paths (what ``status`` shows)."""

    evaluations: int = 0
    nonfinite_inputs: int = 0  # evaluations with a NaN/inf input: fallback output
    clamped_inputs: int = 0  # evaluations with an input outside its universe: clamped
    no_rule_fired: int = 0  # evaluations where some output had no rule firing: fallback

    def as_dict(self) -> dict[str, int]:
        return asdict(self)


def dnf(expr: Expr) -> list[frozenset[Is]]:
    """``expr`` as an OR of ANDs of literals (exact for min/max: they distribute)."""
    if isinstance(expr, Is):
        return [frozenset((expr,))]
    parts = [dnf(item) for item in expr.items]
    if isinstance(expr, Or):
        terms = [conj for part in parts for conj in part]
    else:
        assert isinstance(expr, And)
        terms = [frozenset().union(*combo) for combo in itertools.product(*parts)]
    # Absorption: an AND that contains another adds nothing under max.
    return [t for t in terms if not any(o < t for o in terms)]


@dataclass(frozen=True, slots=True)
class _Input:
    lo: float
    hi: float
    column: int  # index in INPUT_FIELDS
    breaks: tuple[float, ...]  # interval starts (all vertices inside the universe, and lo)
    # Per interval: (literal index, slope, intercept) of every term non-zero inside it.
    lines: tuple[tuple[tuple[int, float, float], ...], ...]


class CompiledFlc:
    """Evaluate a :class:`FlcDefinition`; construction raises ConfigError if it is unsound."""

    def __init__(self, defn: FlcDefinition) -> None:
        check_definition(defn, f"<flc definition {defn.name!r}>")
        self.definition = defn
        self.stats = FlcStats()
        self._compile_inputs(defn)
        self._compile_outputs(defn)
        self._compile_rules(defn)
        names = tuple(INPUT_FIELDS[spec.column] for spec in self._inputs)
        counters = tuple(f.name for f in fields(FlcStats))  # the order of _core.c's C_ enum
        out_fields = tuple(f.name for f in fields(FlcOutput))
        self._core = _core.Flc(names, counters, FlcOutput, out_fields, self._safe, self._tables())

    # --- compilation ------------------------------------------------------------------

    def _compile_inputs(self, defn: FlcDefinition) -> None:
        self._literal: dict[tuple[str, str], int] = {}
        self._literal_var: list[int] = []  # literal -> input position
        inputs: list[_Input] = []
        # Per literal, for the batch path: the term's polyline over its universe.
        self._literal_poly: list[tuple[int, NDArray[np.float64], NDArray[np.float64]]] = []
        for pos, (name, var) in enumerate(defn.inputs.items()):
            lo, hi = var.universe
            base = len(self._literal)
            for term in var.terms:
                self._literal[(name, term)] = len(self._literal)
                self._literal_var.append(pos)
            xs = sorted({lo, hi} | {v for s in var.terms.values() for v in s if lo < v < hi})
            lines = []
            for x0, x1 in itertools.pairwise(xs):
                row = []
                for k, shape in enumerate(var.terms.values()):
                    y0, y1 = trapezoid_mu(shape, x0), trapezoid_mu(shape, x1)
                    if y0 > 0.0 or y1 > 0.0:
                        slope = (y1 - y0) / (x1 - x0)
                        row.append((base + k, slope, y0 - slope * x0))
                lines.append(tuple(row))
            column = INPUT_FIELDS.index(var.source)
            inputs.append(_Input(lo, hi, column, tuple(xs[:-1]), tuple(lines)))
            for shape in var.terms.values():
                poly = term_polyline(shape, lo, hi)
                assert poly is not None  # a term with no support inside fails coverage
                px = np.array([p[0] for p in poly])
                py = np.array([p[1] for p in poly])
                self._literal_poly.append((column, px, py))
        self._inputs = tuple(inputs)
        self._getter = operator.attrgetter(*(INPUT_FIELDS[i.column] for i in inputs))
        self._mu_zero = [0.0] * len(self._literal)

    def _compile_outputs(self, defn: FlcDefinition) -> None:
        self._slot: dict[tuple[str, str], int] = {}
        self._slot_output: list[int] = []
        self._fallback = [0.0] * len(OUTPUT_FIELDS)
        # Per output (in OUTPUT_FIELDS order): per slot, the subsets led by that slot as
        # (other member slots, sign, pieces).
        self._subsets: list[dict[int, list[tuple[tuple[int, ...], float, tuple[Piece, ...]]]]]
        self._subsets = [{} for _ in OUTPUT_FIELDS]
        for name, var in defn.outputs.items():
            out = OUTPUT_FIELDS.index(var.target)
            self._fallback[out] = var.fallback
            base = len(self._slot)
            for term in var.terms:
                self._slot[(name, term)] = len(self._slot)
                self._slot_output.append(out)
            lo, hi = var.universe
            polys = [term_polyline(s, lo, hi) for s in var.terms.values()]
            for sub in overlap_subsets(polys):
                slots = [base + m for m in sub.members]
                entry = (tuple(slots[1:]), sub.sign, sub.pieces)
                self._subsets[out].setdefault(slots[0], []).append(entry)
        self._cut_zero = [0.0] * len(self._slot)
        fb = self._fallback
        self._safe = FlcOutput(fb[0], fb[1], fb[2], fallback=True)

    def _compile_rules(self, defn: FlcDefinition) -> None:
        nterms = [len(v.terms) for v in defn.inputs.values()]
        self._conjunctions: list[tuple[int, tuple[int, ...]]] = []
        for rule in defn.rules:
            then = rule.consequent()
            slot = self._slot[(then.var, then.term)]
            for conj in dnf(rule.condition()):
                ordered = sorted(self._literal[(lit.var, lit.term)] for lit in conj)
                self._conjunctions.append((slot, tuple(ordered)))
        # File each AND under its most selective literal (the variable with most terms).
        guarded: list[list[tuple[int, tuple[int, ...]]]] = [[] for _ in self._literal]
        for slot, lits in self._conjunctions:
            guard = max(lits, key=lambda li: nterms[self._literal_var[li]])
            others = tuple(li for li in lits if li != guard)
            guarded[guard].append((slot, others))
        self._guarded = tuple(tuple(g) for g in guarded)

    def _tables(self) -> tuple[NDArray[np.float64] | NDArray[np.int32], ...]:
        """The tables as the flat arrays ``_core.Flc`` takes, in the order of its T_ enum."""
        ins = self._inputs
        break_start, breaks = _csr([spec.breaks for spec in ins])
        line_start, lines = _csr([row for spec in ins for row in spec.lines])
        guard_start, ands = _csr(self._guarded)
        other_start, others = _csr([o for _, o in ands])
        leads = [self._subsets[out].get(slot, []) for slot, out in enumerate(self._slot_output)]
        sub_start, subsets = _csr(leads)
        member_start, members = _csr([m for m, _, _ in subsets])
        piece_start, pieces = _csr([p for _, _, p in subsets])
        return (
            _floats([spec.lo for spec in ins]),
            _floats([spec.hi for spec in ins]),
            break_start,
            _floats(breaks),
            line_start,
            _ints([li for li, _, _ in lines]),
            _floats([slope for _, slope, _ in lines]),
            _floats([icpt for _, _, icpt in lines]),
            guard_start,
            _ints([slot for slot, _ in ands]),
            other_start,
            _ints(others),
            _ints(self._slot_output),
            _floats(self._fallback),
            sub_start,
            _floats([sign for _, sign, _ in subsets]),
            member_start,
            _ints(members),
            piece_start,
            _floats([v for piece in pieces for v in piece]),
        )

    # --- single evaluation ------------------------------------------------------------

    def evaluate(self, inputs: FlcInputs) -> FlcOutput:
        """Defuzzified outputs for one input; never raises (see the module docstring)."""
        return self._core.evaluate(inputs, self.stats)

    def evaluate_python(self, inputs: FlcInputs) -> FlcOutput:
        """``evaluate`` in Python: the readable reference that ``_core.c`` mirrors."""
        # hot path: it was the daemon's per-tick code, and _core.c follows it statement by
        # statement (the same order and comparisons), so its three stages stay inline.
        stats = self.stats
        stats.evaluations += 1
        mu = self._mu_zero.copy()
        nonzero: list[int] = []
        clamped = False
        for x, spec in zip(self._getter(inputs), self._inputs, strict=True):
            if not spec.lo <= x <= spec.hi:
                if x != x or x in (math.inf, -math.inf):
                    stats.nonfinite_inputs += 1
                    return self._safe
                x = spec.lo if x < spec.lo else spec.hi
                clamped = True
            k = bisect_right(spec.breaks, x) - 1
            for li, slope, icpt in spec.lines[k]:
                v = slope * x + icpt
                if v > 0.0:
                    mu[li] = v
                    nonzero.append(li)
        if clamped:
            stats.clamped_inputs += 1

        cut = self._cut_zero.copy()
        active: list[list[int]] = [[] for _ in OUTPUT_FIELDS]
        slot_output = self._slot_output
        guarded = self._guarded
        for li in nonzero:
            for slot, others in guarded[li]:
                v = mu[li]
                for o in others:
                    w = mu[o]
                    if w < v:
                        v = w
                if v > cut[slot]:
                    if cut[slot] == 0.0:
                        active[slot_output[slot]].append(slot)
                    cut[slot] = v

        values = self._fallback.copy()
        fell_back = False
        for out, slots in enumerate(active):
            area = moment = 0.0
            subsets = self._subsets[out]
            for lead in slots:
                for others, sign, pieces in subsets[lead]:
                    h = cut[lead]
                    for o in others:
                        w = cut[o]
                        if w < h:
                            h = w
                    if h == 0.0:
                        continue
                    for s_hi, s_lo, a0, a1, a2, m0, m1, m2, m3 in pieces:
                        if h <= s_hi:
                            t = h - s_lo
                            area += sign * (a0 + t * (a1 + t * a2))
                            moment += sign * (m0 + t * (m1 + t * (m2 + t * m3)))
                            break
            if area > 0.0:
                values[out] = moment / area
            else:
                fell_back = True
        if fell_back:
            stats.no_rule_fired += 1
        return FlcOutput(values[0], values[1], values[2], fell_back)

    # --- batch evaluation -------------------------------------------------------------

    def evaluate_batch(self, rows: NDArray[np.float64]) -> NDArray[np.float64]:
        """Outputs (N, 3) = vertical, side, frequency_hz for inputs (N, 6).

        Columns follow the FlcInputs field order. Rows with a non-finite input, and
        outputs with no rule firing, get the fallback values (counted in ``stats``; the
        batch has no per-row flag). Raises ValueError only for a wrongly shaped array.
        """
        x = np.asarray(rows, dtype=np.float64)
        if x.ndim != 2 or x.shape[1] != len(INPUT_FIELDS):
            raise ValueError(f"expected an (N, {len(INPUT_FIELDS)}) array, got {x.shape}")
        n = x.shape[0]
        self.stats.evaluations += n
        cols = [spec.column for spec in self._inputs]
        finite = np.isfinite(x[:, cols]).all(axis=1)
        self.stats.nonfinite_inputs += int(n - finite.sum())
        x = x.copy()
        x[~finite] = 0.0
        outside = np.zeros(n, dtype=bool)
        for spec in self._inputs:
            col = x[:, spec.column]
            outside |= (col < spec.lo) | (col > spec.hi)
            np.clip(col, spec.lo, spec.hi, out=col)
        self.stats.clamped_inputs += int((outside & finite).sum())

        mu = np.empty((n, len(self._literal_poly)))
        for li, (column, px, py) in enumerate(self._literal_poly):
            mu[:, li] = np.interp(x[:, column], px, py, left=0.0, right=0.0)
        cut = np.zeros((n, len(self._slot)))
        for slot, lits in self._conjunctions:
            np.maximum(cut[:, slot], mu[:, lits].min(axis=1), out=cut[:, slot])

        result = np.empty((n, len(OUTPUT_FIELDS)))
        no_rule = np.zeros(n, dtype=bool)
        for out, subsets in enumerate(self._subsets):
            area = np.zeros(n)
            moment = np.zeros(n)
            for lead, entries in subsets.items():
                for others, sign, pieces in entries:
                    h = cut[:, [lead, *others]].min(axis=1)
                    a, m = _eval_pieces_array(pieces, h)
                    area += sign * a
                    moment += sign * m
            ok = area > 0.0
            no_rule |= ~ok & finite
            result[:, out] = np.where(ok, moment / np.where(ok, area, 1.0), self._fallback[out])
        result[~finite] = self._fallback
        self.stats.no_rule_fired += int(no_rule.sum())
        return result


def _csr(rows: Sequence[Sequence[T]]) -> tuple[NDArray[np.int32], list[T]]:
    """Rows of items as ``(start, flat)``: row k is ``flat[start[k]:start[k + 1]]``."""
    start = [0]
    for row in rows:
        start.append(start[-1] + len(row))
    return _ints(start), [item for row in rows for item in row]


def _ints(values: Sequence[int]) -> NDArray[np.int32]:
    return np.array(values, dtype=np.int32)


def _floats(values: Sequence[float]) -> NDArray[np.float64]:
    return np.array(values, dtype=np.float64)


def _eval_pieces_array(
    pieces: tuple[Piece, ...], h: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Vectorised :func:`tactile_hil.logic.flc.geometry.eval_pieces` (A(0) = M(0) = 0)."""
    table = np.array(pieces)
    j = np.searchsorted(table[:, 0], h, side="left")
    c = table[j]
    t = h - c[:, 1]
    area = c[:, 2] + t * (c[:, 3] + t * c[:, 4])
    moment = c[:, 5] + t * (c[:, 6] + t * (c[:, 7] + t * c[:, 8]))
    return area, moment
