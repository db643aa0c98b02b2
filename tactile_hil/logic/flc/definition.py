"""The Mamdani controller as data: variables, terms, rules (paper section 4.2).

A definition lives in ``config/flc/<name>.yaml`` and is built two ways from the same
object: :class:`~tactile_hil.logic.flc.reference.ReferenceFlc` (scikit-fuzzy) and
:class:`~tactile_hil.logic.flc.compiled.CompiledFlc` (what the daemon runs).

Rules are written as text, ``"gamma is PSG and env is NL"``; ``and`` binds tighter than
``or`` and parentheses group. Terms are trapezoids ``[a, b, c, d]`` or triangles
``[a, b, c]`` (a trapezoid with b = c).
"""

from __future__ import annotations

import dataclasses
import itertools
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from pydantic import ConfigDict, Field, field_validator, model_validator

from tactile_hil.config.loader import StrictModel, config_path, load_model
from tactile_hil.errors import ConfigError
from tactile_hil.model import FlcInputs, FlcOutput

Trapezoid = tuple[float, float, float, float]

#: FlcInputs fields, in the column order of ``CompiledFlc.evaluate_batch``.
INPUT_FIELDS: tuple[str, ...] = tuple(f.name for f in dataclasses.fields(FlcInputs))
#: FlcOutput fields an output variable can fill, in the column order of batch results.
OUTPUT_FIELDS: tuple[str, ...] = ("vertical", "side", "frequency_hz")
assert set(OUTPUT_FIELDS) < {f.name for f in dataclasses.fields(FlcOutput)}

# Grid tolerance: a vertex counts as "on the grid" within this fraction of a step.
_GRID_EPS = 1e-6


def trapezoid_mu(shape: Trapezoid, x: float) -> float:
    """Membership of ``x`` in the trapezoid (a, b, c, d); 1 on a vertical edge (a == b)."""
    a, b, c, d = shape
    if x < a:
        return 0.0
    if x < b:
        return (x - a) / (b - a)
    if x <= c:
        return 1.0
    if x < d:
        return (d - x) / (d - c)
    return 0.0


class Variable(StrictModel):
    """A fuzzy variable: a universe and its terms, in the order written."""

    unit: str
    universe: tuple[float, float]
    # Grid step of the scikit-fuzzy reference (its universes are sampled arrays).
    resolution: float = Field(gt=0)
    terms: dict[str, Trapezoid]

    @field_validator("terms", mode="before")
    @classmethod
    def _expand_triangles(cls, value: object) -> object:
        if not isinstance(value, dict):
            return value
        out: dict[object, object] = {}
        for name, shape in value.items():
            if isinstance(shape, list | tuple) and len(shape) == 3:
                shape = (shape[0], shape[1], shape[1], shape[2])
            out[name] = shape
        return out

    @model_validator(mode="after")
    def _check(self) -> Variable:
        lo, hi = self.universe
        if not lo < hi:
            raise ValueError(f"universe [{lo}, {hi}] must have lo < hi")
        steps = (hi - lo) / self.resolution
        if abs(steps - round(steps)) > _GRID_EPS:
            raise ValueError(f"resolution {self.resolution} does not divide the universe")
        if not self.terms:
            raise ValueError("a variable needs at least one term")
        for name, (a, b, c, d) in self.terms.items():
            if not (a <= b <= c <= d and a < d):
                raise ValueError(f"term {name}: need a <= b <= c <= d and a < d, got {a, b, c, d}")
            # The reference samples terms on its grid: a vertical edge inside the universe
            # would become a one-step slope there, and the two builds would disagree.
            if (a == b and a > lo) or (c == d and d < hi):
                raise ValueError(f"term {name}: vertical edge inside the universe; give it width")
            for v in (a, b, c, d):
                off = (v - lo) / self.resolution
                if lo < v < hi and abs(off - round(off)) > _GRID_EPS:
                    raise ValueError(
                        f"term {name}: vertex {v} is off the {self.resolution} grid, "
                        "so the scikit-fuzzy reference would not represent it exactly"
                    )
            if d <= lo or a >= hi:
                raise ValueError(f"term {name}: its support lies outside the universe")
        gap = self._coverage_gap()
        if gap is not None:
            raise ValueError(f"no term covers {gap:g}: every membership is 0 there")
        return self

    def _coverage_gap(self) -> float | None:
        """A point of the universe where all memberships are 0, or None.

        Memberships are linear between consecutive vertices, so checking every vertex and
        every midpoint between neighbours is exhaustive.
        """
        lo, hi = self.universe
        xs = sorted({lo, hi} | {v for s in self.terms.values() for v in s if lo < v < hi})
        probes = xs + [(p + q) / 2 for p, q in itertools.pairwise(xs)]
        for x in sorted(probes):
            if all(trapezoid_mu(s, x) <= 0.0 for s in self.terms.values()):
                return x
        return None


class InputVariable(Variable):
    source: str  # the FlcInputs field this variable reads

    @field_validator("source")
    @classmethod
    def _known_source(cls, value: str) -> str:
        if value not in INPUT_FIELDS:
            raise ValueError(f"must be one of the FlcInputs fields {list(INPUT_FIELDS)}")
        return value


class OutputVariable(Variable):
    target: Literal["vertical", "side", "frequency_hz"]  # the FlcOutput field it fills
    fallback: float  # shown when no rule fires for this output (FlcOutput.fallback)

    @model_validator(mode="after")
    def _fallback_inside(self) -> OutputVariable:
        lo, hi = self.universe
        if not lo <= self.fallback <= hi:
            raise ValueError(f"fallback {self.fallback} lies outside the universe [{lo}, {hi}]")
        return self


class Inference(StrictModel):
    """The Mamdani operators. Only the paper's set is implemented by both builds."""

    and_: Literal["min"] = Field("min", alias="and")
    or_: Literal["max"] = Field("max", alias="or")
    implication: Literal["min"] = "min"
    aggregation: Literal["max"] = "max"
    defuzzification: Literal["centroid"] = "centroid"

    model_config = ConfigDict(populate_by_name=True)


# --- rule text -------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Is:
    var: str
    term: str


@dataclass(frozen=True, slots=True)
class And:
    items: tuple[Expr, ...]


@dataclass(frozen=True, slots=True)
class Or:
    items: tuple[Expr, ...]


Expr = Is | And | Or

_TOKEN = re.compile(r"\s*(\(|\)|[A-Za-z_][A-Za-z0-9_]*)")


def _tokens(text: str) -> list[str]:
    out: list[str] = []
    pos = 0
    text = text.rstrip()
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None:
            raise ValueError(f"unexpected character {text[pos:].lstrip()[:1]!r} at {pos}")
        out.append(m.group(1))
        pos = m.end()
    return out


def parse_condition(text: str) -> Expr:
    """Parse ``"x is A and (y is B or y is C)"``; raises ValueError with the reason."""
    toks = _tokens(text)
    pos = 0

    def peek() -> str | None:
        return toks[pos] if pos < len(toks) else None

    def take() -> str:
        nonlocal pos
        if pos >= len(toks):
            raise ValueError("condition ends too early")
        pos += 1
        return toks[pos - 1]

    def atom() -> Expr:
        tok = take()
        if tok == "(":
            inner = disjunction()
            if take() != ")":
                raise ValueError("missing ')'")
            return inner
        if tok in ("and", "or", "is", ")"):
            raise ValueError(f"expected a variable name, got {tok!r}")
        if take() != "is":
            raise ValueError(f"expected 'is' after {tok!r}")
        term = take()
        if term in ("and", "or", "is", "(", ")"):
            raise ValueError(f"expected a term name after '{tok} is', got {term!r}")
        return Is(tok, term)

    def conjunction() -> Expr:
        items = [atom()]
        while peek() == "and":
            take()
            items.append(atom())
        return items[0] if len(items) == 1 else And(tuple(items))

    def disjunction() -> Expr:
        items = [conjunction()]
        while peek() == "or":
            take()
            items.append(conjunction())
        return items[0] if len(items) == 1 else Or(tuple(items))

    expr = disjunction()
    if pos != len(toks):
        raise ValueError(f"unexpected {toks[pos]!r} after a complete condition")
    return expr


def literals(expr: Expr) -> list[Is]:
    """Every ``var is term`` in ``expr``, in reading order."""
    if isinstance(expr, Is):
        return [expr]
    return [lit for item in expr.items for lit in literals(item)]


class Rule(StrictModel):
    """``if <condition> then <output> is <term>``."""

    if_: str = Field(alias="if")
    then: str

    model_config = ConfigDict(populate_by_name=True)

    @field_validator("if_")
    @classmethod
    def _parses(cls, value: str) -> str:
        parse_condition(value)
        return value

    @field_validator("then")
    @classmethod
    def _single(cls, value: str) -> str:
        if not isinstance(parse_condition(value), Is):
            raise ValueError("a consequent is one 'output is term'")
        return value

    def condition(self) -> Expr:
        return parse_condition(self.if_)

    def consequent(self) -> Is:
        result = parse_condition(self.then)
        assert isinstance(result, Is)  # checked by the validator
        return result


class FlcDefinition(StrictModel):
    """A whole controller. Load with :func:`load_flc`, which also checks cross-references."""

    name: str
    description: str = ""
    inference: Inference = Field(default_factory=lambda: Inference.model_validate({}))
    inputs: dict[str, InputVariable]
    outputs: dict[str, OutputVariable]
    rules: list[Rule] = Field(min_length=1)


def definition_problems(defn: FlcDefinition) -> list[tuple[str, str]]:
    """Cross-reference problems as (key path, reason); empty when the definition is sound."""
    problems: list[tuple[str, str]] = []
    sources = [v.source for v in defn.inputs.values()]
    for name, var in defn.inputs.items():
        if sources.count(var.source) > 1:
            problems.append((f"inputs.{name}.source", f"{var.source} is read by two inputs"))
    targets: list[str] = [v.target for v in defn.outputs.values()]
    for field in OUTPUT_FIELDS:
        if targets.count(field) != 1:
            problems.append(("outputs", f"FlcOutput.{field} must be filled by exactly one output"))
    clash = set(defn.inputs) & set(defn.outputs)
    if clash:
        problems.append(("outputs", f"names used by both an input and an output: {sorted(clash)}"))
    used: set[str] = set()
    for i, rule in enumerate(defn.rules):
        for lit in literals(rule.condition()):
            where = f"rules[{i}].if"
            if lit.var not in defn.inputs:
                problems.append((where, f"unknown input {lit.var!r}"))
            elif lit.term not in defn.inputs[lit.var].terms:
                problems.append((where, f"input {lit.var!r} has no term {lit.term!r}"))
        then = rule.consequent()
        if then.var not in defn.outputs:
            problems.append((f"rules[{i}].then", f"unknown output {then.var!r}"))
        elif then.term not in defn.outputs[then.var].terms:
            problems.append((f"rules[{i}].then", f"output {then.var!r} has no term {then.term!r}"))
        used.add(then.var)
    for name in defn.outputs:
        if name not in used:
            problems.append((f"outputs.{name}", "no rule has this output as its consequent"))
    return problems


def check_definition(defn: FlcDefinition, origin: str) -> None:
    """Raise ConfigError (file or origin, key path, reason) on the first cross-reference problem."""
    problems = definition_problems(defn)
    if problems:
        key, reason = problems[0]
        raise ConfigError(origin, key, reason)


def load_flc(name: str = "paper") -> FlcDefinition:
    """Load ``config/flc/<name>.yaml`` (or a path); raises ConfigError naming file, key, reason."""
    path: Path = config_path("flc", name)
    defn = load_model(path, FlcDefinition)
    check_definition(defn, str(path))
    return defn
