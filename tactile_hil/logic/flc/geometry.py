"""Exact centroid geometry for Mamdani outputs, prepared once per definition.

The aggregated output of a Mamdani controller (clip implication, max aggregation) is

    mu(x) = max_t min(h_t, P_t(x))

with P_t the term's membership function and h_t its cut (firing degree). Its centroid
needs A = integral of mu and M = integral of x*mu. Two exact facts make both cheap:

1. max/min inclusion-exclusion: max(f_1..f_n) = sum over non-empty subsets S of
   (-1)^(|S|+1) min_{t in S} f_t, pointwise. And min_{t in S} min(h_t, P_t) is
   min(h_S, P_S) with h_S = min h_t and P_S = min P_t. Only subsets whose terms overlap
   on a stretch of positive length contribute (for the paper's outputs: single terms and
   neighbouring pairs).
2. P_S is a concave polyline (a minimum of trapezoids is concave), so the superlevel set
   {P_S >= s} is one interval [L(s), R(s)] whose ends are piecewise linear in s. Then
   A(h) = int_0^h (R - L) ds and M(h) = int_0^h (R^2 - L^2)/2 ds are piecewise
   polynomials in h (quadratic and cubic) whose coefficients are computed here.

The result is the continuous centroid. scikit-fuzzy samples on a grid plus each term's
cut crossings but not the crossings between terms, so it differs by a fraction of one grid
cell (<= ~1e-4 on [0, 10] at step 0.01); see docs/flc.md.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

from tactile_hil.logic.flc.definition import Trapezoid, trapezoid_mu

Polyline = tuple[tuple[float, float], ...]  # (x, y) vertices, x increasing, y in [0, 1]

# One piece of A(h), M(h) for s_lo < h <= s_hi, in t = h - s_lo:
# (s_hi, s_lo, a0, a1, a2, m0, m1, m2, m3), A = a0 + t(a1 + t a2), M = m0 + t(m1 + t(m2 + t m3))
Piece = tuple[float, float, float, float, float, float, float, float, float]


def term_polyline(shape: Trapezoid, lo: float, hi: float) -> Polyline | None:
    """The term's membership on [lo, hi] as a polyline trimmed to its support (None if 0)."""
    xs = sorted({lo, hi} | {v for v in shape if lo < v < hi})
    return _trim(tuple((x, trapezoid_mu(shape, x)) for x in xs))


def _trim(poly: Polyline) -> Polyline | None:
    """Drop zero stretches at both ends; None when nothing positive is left."""
    pts = list(poly)
    while len(pts) >= 2 and pts[0][1] <= 0.0 and pts[1][1] <= 0.0:
        pts.pop(0)
    while len(pts) >= 2 and pts[-1][1] <= 0.0 and pts[-2][1] <= 0.0:
        pts.pop()
    if len(pts) < 2 or pts[-1][0] - pts[0][0] <= 0.0 or max(y for _, y in pts) <= 0.0:
        return None
    return tuple(pts)


def poly_value(poly: Polyline, x: float) -> float:
    """Linear interpolation of ``poly`` at x (0 outside it)."""
    if x < poly[0][0] or x > poly[-1][0]:
        return 0.0
    for (x0, y0), (x1, y1) in itertools.pairwise(poly):
        if x <= x1:
            return y0 if x1 == x0 else y0 + (y1 - y0) * (x - x0) / (x1 - x0)
    return poly[-1][1]


def min_polyline(polys: list[Polyline]) -> Polyline | None:
    """Pointwise minimum of polylines on their common support (None if it has no area)."""
    lo = max(p[0][0] for p in polys)
    hi = min(p[-1][0] for p in polys)
    if hi - lo <= 0.0:
        return None
    xs = sorted({lo, hi} | {x for p in polys for x, _ in p if lo < x < hi})
    # Between consecutive xs every polyline is linear, so the minimum changes slope only
    # where two of them cross: add those points.
    cuts = set(xs)
    for x0, x1 in itertools.pairwise(xs):
        ends = [(poly_value(p, x0), poly_value(p, x1)) for p in polys]
        for i in range(len(ends)):
            for j in range(i + 1, len(ends)):
                d0 = ends[i][0] - ends[j][0]
                d1 = ends[i][1] - ends[j][1]
                if d0 * d1 < 0.0:
                    cuts.add(x0 + (x1 - x0) * d0 / (d0 - d1))
    pts = tuple((x, min(poly_value(p, x) for p in polys)) for x in sorted(cuts))
    return _trim(pts)


def _level_ends(poly: Polyline, s: float) -> tuple[float, float]:
    """[L(s), R(s)]: the superlevel set {poly >= s} of a concave polyline, 0 <= s <= max."""
    peak = max(range(len(poly)), key=lambda k: poly[k][1])

    def walk(order: list[int]) -> float:
        prev = order[0]
        if poly[prev][1] >= s:
            return poly[prev][0]
        for k in order[1:]:
            (x0, y0), (x1, y1) = poly[prev], poly[k]
            if y1 >= s:
                return x0 + (x1 - x0) * (s - y0) / (y1 - y0)
            prev = k
        return poly[order[-1]][0]

    return walk(list(range(peak + 1))), walk(list(range(len(poly) - 1, peak - 1, -1)))


def clip_pieces(poly: Polyline) -> tuple[Piece, ...]:
    """Pieces of A(h) = int min(h, poly) dx and M(h) = int x min(h, poly) dx for h in (0, 1].

    The last piece is constant (h above the peak): it carries the full area and moment.
    """
    top = max(y for _, y in poly)
    levels = sorted({0.0, top} | {y for _, y in poly if 0.0 < y < top})
    pieces: list[Piece] = []
    area = moment = 0.0
    for s0, s1 in itertools.pairwise(levels):
        l0, r0 = _level_ends(poly, s0)
        l1, r1 = _level_ends(poly, s1)
        dt = s1 - s0
        lk, rk = (l1 - l0) / dt, (r1 - r0) / dt
        a1, a2 = r0 - l0, (rk - lk) / 2.0
        m1, m2, m3 = (r0 * r0 - l0 * l0) / 2.0, (r0 * rk - l0 * lk) / 2.0, (rk * rk - lk * lk) / 6.0
        pieces.append((s1, s0, area, a1, a2, moment, m1, m2, m3))
        area += dt * (a1 + dt * a2)
        moment += dt * (m1 + dt * (m2 + dt * m3))
    pieces.append((float("inf"), top, area, 0.0, 0.0, moment, 0.0, 0.0, 0.0))
    return tuple(pieces)


def eval_pieces(pieces: tuple[Piece, ...], h: float) -> tuple[float, float]:
    """(A(h), M(h)) from :func:`clip_pieces`."""
    for s_hi, s_lo, a0, a1, a2, m0, m1, m2, m3 in pieces:
        if h <= s_hi:
            t = h - s_lo
            return a0 + t * (a1 + t * a2), m0 + t * (m1 + t * (m2 + t * m3))
    raise AssertionError("the last piece is unbounded")


@dataclass(frozen=True, slots=True)
class Subset:
    """One inclusion-exclusion term: the cut is the smallest of the members' cuts."""

    members: tuple[int, ...]  # term indices within the output, ascending
    sign: float  # +1 for odd sizes, -1 for even
    pieces: tuple[Piece, ...]


def overlap_subsets(polys: list[Polyline | None]) -> list[Subset]:
    """Every subset of terms whose minimum has positive area, smallest first."""
    out: list[Subset] = []

    def grow(members: tuple[int, ...], poly: Polyline) -> None:
        out.append(Subset(members, 1.0 if len(members) % 2 else -1.0, clip_pieces(poly)))
        for j in range(members[-1] + 1, len(polys)):
            other = polys[j]
            if other is None:
                continue
            both = min_polyline([poly, other])
            if both is not None:
                grow((*members, j), both)

    for i, poly in enumerate(polys):
        if poly is not None:
            grow((i,), poly)
    out.sort(key=lambda s: (len(s.members), s.members))
    return out
