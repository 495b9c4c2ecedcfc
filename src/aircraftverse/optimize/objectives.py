"""Objectives and constraints: parsing the user's text into typed records, and scoring designs with them.

Objective text: ``METRIC[:max|:min]`` or a weighted sum ``W*METRIC + W*METRIC … [:max|:min]``
(weights are plain numbers, in the metrics' own units; a weighted sum is maximised unless ``:min``
is given). Constraint text: ``METRIC OP NUMBER`` with OP one of ``<= >= == != < >``, a range
``LOW <= METRIC <= HIGH``, ``hub in 4_Sym,6_Sym`` (or ``battery in …``, ``not in``, ``==``, ``!=``),
or ``hover`` (the design must hover). Metric names: :data:`~aircraftverse.optimize.metrics.METRICS`.

A design's *constraint violation* is the sum over the constraints of how far it is outside each
one, relative to the bound (``|value - bound| / max(|bound|, 1)``; 1 for a category); 0 means
feasible. A design whose evaluation failed has :data:`FAILED_VIOLATION`.
"""

from __future__ import annotations

import difflib
import math
import re
from dataclasses import dataclass
from typing import Literal

import numpy as np

from ..design.generator import DEFAULT_CONFIG
from ..errors import AircraftVerseError
from .metrics import ALIASES, METRICS, DesignMetrics, Metric, Sense, find_metric

Op = Literal["<=", ">=", "==", "!=", "<", ">", "in", "not in"]

#: the violation of a design whose evaluation failed (worse than any real violation)
FAILED_VIOLATION = 1e9
#: grammar limits on the counts after symmetry expansion (the generator's rejection limits)
GRAMMAR_PROPS = (DEFAULT_CONFIG.min_props, DEFAULT_CONFIG.max_props)
GRAMMAR_WINGS = (DEFAULT_CONFIG.min_wings, DEFAULT_CONFIG.max_wings)
#: most objectives at once
MAX_OBJECTIVES = 3

CONSTRAINT_HELP = ("expected METRIC OP NUMBER (OP one of <= >= == != < >), LOW<=METRIC<=HIGH, "
                   "'hub in 4_Sym,6_Sym' or 'hover', e.g. mass<=8, interferences==0, 4<=props<=8")
OBJECTIVE_HELP = "expected METRIC[:max|:min] or a weighted sum such as 'hover_time+0.01*max_distance:max'"


def _unknown(name: str, option: str, text: str) -> AircraftVerseError:
    names = list(METRICS) + list(ALIASES)
    close = difflib.get_close_matches(name.lower(), names, n=3, cutoff=0.6)
    hint = f"did you mean {', '.join(close)}? " if close else ""
    return AircraftVerseError(f"{option} {text!r}: unknown metric {name!r}; {hint}known metrics: "
                              f"{', '.join(METRICS)} (see aircraftverse optimize --metrics)")


# --------------------------------------------------------------------------- objectives


@dataclass(frozen=True)
class Term:
    """One weighted metric of an objective."""

    weight: float
    metric: Metric


@dataclass(frozen=True)
class Objective:
    """A quantity to maximise or minimise: one metric or a weighted sum of metrics.

    Attributes
    ----------
    terms
        The weighted metrics (one term with weight 1 for a plain metric).
    sense
        ``max`` or ``min``.
    """

    terms: tuple[Term, ...]
    sense: Sense

    @property
    def label(self) -> str:
        """Canonical text, e.g. ``hover_time:max`` or ``hover_time+0.01*max_distance:max``."""
        parts = []
        for i, t in enumerate(self.terms):
            w = t.weight
            sign = "-" if w < 0 else ("+" if i else "")
            mag = abs(w)
            parts.append(f"{sign}{t.metric.name}" if mag == 1 else f"{sign}{mag:g}*{t.metric.name}")
        return "".join(parts) + f":{self.sense}"

    @property
    def unit(self) -> str:
        """The unit of a single-metric objective ('' for a weighted sum of several)."""
        return self.terms[0].metric.unit if len(self.terms) == 1 else ""

    @property
    def name(self) -> str:
        """Short name: the metric's for a single metric, else ``weighted_sum``."""
        return self.terms[0].metric.name if len(self.terms) == 1 and self.terms[0].weight == 1 else "weighted_sum"

    def value(self, m: DesignMetrics) -> float:
        """The objective of a design in the user's sense (NaN when a metric is missing)."""
        total = 0.0
        for t in self.terms:
            total += t.weight * float(t.metric.value(m))
        return total

    def loss(self, m: DesignMetrics) -> float:
        """The value to minimise: ``-value`` for ``max`` (``+inf`` when missing)."""
        v = self.value(m)
        if math.isnan(v):
            return math.inf
        return -v if self.sense == "max" else v

    def is_better(self, a: float, b: float) -> bool:
        """Whether value ``a`` beats value ``b`` (NaN never beats anything)."""
        if math.isnan(a):
            return False
        if math.isnan(b):
            return True
        return a > b if self.sense == "max" else a < b


_UNSIGNED = r"(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?"
_NUMBER = rf"[+-]?{_UNSIGNED}"
_TERM = re.compile(rf"\s*([+-])?\s*(?:({_UNSIGNED})\s*\*\s*)?([A-Za-z_][A-Za-z0-9_]*)(?:\s*\*\s*({_UNSIGNED}))?\s*")


def parse_objective(text: str) -> Objective:
    """Parse ``METRIC[:max|:min]`` or a weighted sum into an :class:`Objective`.

    Raises
    ------
    AircraftVerseError
        For an unknown metric, a category metric, or malformed text (one line naming the fix).

    Examples
    --------
    >>> parse_objective("mass:min").label
    'mass:min'
    >>> parse_objective("Hover_Time").sense
    'max'
    >>> parse_objective("hover_time - 10*mass").label
    'hover_time-10*mass:max'
    """
    if not isinstance(text, str) or not text.strip():
        raise AircraftVerseError(f"--objective {text!r}: empty objective; {OBJECTIVE_HELP}")
    body, sense = text.strip(), None
    if ":" in body:
        body, _, tail = body.rpartition(":")
        sense = tail.strip().lower()
        if sense in ("maximise", "maximize"):
            sense = "max"
        elif sense in ("minimise", "minimize"):
            sense = "min"
        if sense not in ("max", "min"):
            raise AircraftVerseError(f"--objective {text!r}: the sense after ':' must be max or min, got {tail!r}")
    terms, pos = [], 0
    while pos < len(body):
        m = _TERM.match(body, pos)
        if m is None or m.end() == pos or (terms and not m.group(1)) or (not terms and m.group(1) == "+"):
            raise AircraftVerseError(f"--objective {text!r}: malformed expression at {body[pos:]!r}; {OBJECTIVE_HELP}")
        sign, w1, name, w2 = m.groups()
        metric = find_metric(name)
        if metric is None:
            raise _unknown(name, "--objective", text)
        if metric.kind == "category":
            raise AircraftVerseError(f"--objective {text!r}: {metric.name} is a category, not a number; "
                                     f"use it in a --constraint such as '{metric.name} in ...'")
        weight = (float(w1) if w1 else 1.0) * (float(w2) if w2 else 1.0) * (-1.0 if sign == "-" else 1.0)
        if not math.isfinite(weight):
            raise AircraftVerseError(f"--objective {text!r}: weights must be finite numbers")
        terms.append(Term(weight, metric))
        pos = m.end()
    if not terms:
        raise AircraftVerseError(f"--objective {text!r}: no metric named; {OBJECTIVE_HELP}")
    if sense is None:
        sense = terms[0].metric.sense if len(terms) == 1 and terms[0].weight > 0 else "max"
    return Objective(tuple(terms), sense)


# --------------------------------------------------------------------------- constraints


@dataclass(frozen=True)
class Constraint:
    """A condition every reported design must meet.

    Attributes
    ----------
    metric
        The constrained metric.
    op
        The comparison.
    bound
        The number compared with (numeric metrics) or the allowed / refused names (categories).
    """

    metric: Metric
    op: Op
    bound: float | tuple[str, ...]

    @property
    def label(self) -> str:
        """Canonical text, e.g. ``mass<=8`` or ``hub in 4_Sym,6_Sym``."""
        if isinstance(self.bound, tuple):
            return f"{self.metric.name} {self.op} {','.join(self.bound)}"
        return f"{self.metric.name}{self.op}{self.bound:g}"

    def violation(self, m: DesignMetrics) -> float:
        """How far the design is outside the constraint (0 inside) [-]."""
        value = self.metric.value(m)
        if isinstance(self.bound, tuple):
            inside = (value in self.bound) == (self.op in ("in", "=="))
            return 0.0 if inside else 1.0
        x, c = float(value), float(self.bound)
        if math.isnan(x):
            return FAILED_VIOLATION
        scale = max(abs(c), 1.0)
        gap = {"<=": x - c, "<": x - c, ">=": c - x, ">": c - x, "==": abs(x - c)}.get(self.op)
        if self.op == "!=":
            return 0.0 if x != c else 1.0 / scale
        if self.op in ("<", ">") and gap == 0.0:
            return 1e-9
        return max(gap, 0.0) / scale

    def is_met(self, m: DesignMetrics) -> bool:
        """Whether the design meets the constraint."""
        return self.violation(m) == 0.0


_CMP = re.compile(rf"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*(<=|>=|==|!=|=|<|>)\s*({_NUMBER})\s*$")
_RANGE = re.compile(rf"^\s*({_NUMBER})\s*(<=|<)\s*([A-Za-z_][A-Za-z0-9_]*)\s*(<=|<)\s*({_NUMBER})\s*$")
_SET = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*(not\s+in|in|==|!=|=)\s*([A-Za-z0-9_.,\s|]+?)\s*$")
_FLIP = {"<=": ">=", "<": ">"}


def _number(text: str, where: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise AircraftVerseError(f"--constraint {where!r}: the bound must be a finite number")
    return value


def _category_names(metric: Metric, names: list[str], text: str) -> tuple[str, ...]:
    if metric.name == "hub":
        from ..design.nodes import HUB_TYPES

        known = [h.removeprefix("ConnectedHub") for h in HUB_TYPES]
        out = []
        for name in names:
            short = name.removeprefix("ConnectedHub")
            if short not in known:
                raise AircraftVerseError(f"--constraint {text!r}: unknown hub type {name!r}; expected some of: "
                                         + ", ".join(known))
            out.append(short)
        return tuple(out)
    from ..catalog import Catalog

    known = Catalog.load().batteries
    for name in names:
        if name not in known:
            close = difflib.get_close_matches(name, list(known), n=3, cutoff=0.6)
            raise AircraftVerseError(f"--constraint {text!r}: unknown battery {name!r}"
                                     + (f"; did you mean {', '.join(close)}?" if close else ""))
    return tuple(names)


def parse_constraint(text: str) -> tuple[Constraint, ...]:
    """Parse one constraint text into one or two :class:`Constraint` records (two for a range).

    Raises
    ------
    AircraftVerseError
        For an unknown metric or malformed text.

    Examples
    --------
    >>> [c.label for c in parse_constraint("4<=props<=8")]
    ['n_propellers>=4', 'n_propellers<=8']
    >>> parse_constraint("hover")[0].label
    'hover_time>0'
    """
    if not isinstance(text, str) or not text.strip():
        raise AircraftVerseError(f"--constraint {text!r}: empty constraint; {CONSTRAINT_HELP}")
    s = text.strip()
    if s.lower() in ("hover", "hovers", "must_hover", "must hover"):
        return (Constraint(METRICS["hover_time"], ">", 0.0),)
    m = _RANGE.match(s)
    if m:
        lo, op1, name, op2, hi = m.groups()
        metric = _numeric_metric(name, text)
        return (Constraint(metric, _FLIP[op1], _number(lo, text)), Constraint(metric, op2, _number(hi, text)))
    m = _CMP.match(s)
    if m:
        name, op, bound = m.groups()
        metric = find_metric(name)
        if metric is not None and metric.kind != "category":
            return (Constraint(metric, "==" if op == "=" else op, _number(bound, text)),)
    m = _SET.match(s)
    if m:
        name, op, rest = m.groups()
        metric = find_metric(name)
        if metric is None:
            raise _unknown(name, "--constraint", text)
        if metric.kind == "category":
            op = " ".join(op.split())
            op = {"=": "==", "==": "==", "!=": "!=", "in": "in", "not in": "not in"}[op]
            names = [p for p in re.split(r"[\s,|]+", rest) if p]
            if not names:
                raise AircraftVerseError(f"--constraint {text!r}: no names after {op!r}; {CONSTRAINT_HELP}")
            return (Constraint(metric, op, _category_names(metric, names, text)),)
    head = re.match(r"\s*([A-Za-z_][A-Za-z0-9_]*)", s)
    if head and find_metric(head.group(1)) is None and not re.match(rf"\s*{_NUMBER}", s):
        raise _unknown(head.group(1), "--constraint", text)
    raise AircraftVerseError(f"--constraint {text!r}: malformed expression; {CONSTRAINT_HELP}")


def _numeric_metric(name: str, text: str) -> Metric:
    metric = find_metric(name)
    if metric is None:
        raise _unknown(name, "--constraint", text)
    if metric.kind == "category":
        raise AircraftVerseError(f"--constraint {text!r}: {metric.name} is a category; use '{metric.name} in A,B'")
    return metric


# --------------------------------------------------------------------------- the problem


@dataclass(frozen=True)
class StructuralLimits:
    """What the constraints say about a tree before evaluation: count ranges and allowed hub types.

    ``hubs`` are full node type names (``ConnectedHub4_Sym``); empty means every generated hub.
    """

    min_props: int = GRAMMAR_PROPS[0]
    max_props: int = GRAMMAR_PROPS[1]
    min_wings: int = GRAMMAR_WINGS[0]
    max_wings: int = GRAMMAR_WINGS[1]
    hubs: tuple[str, ...] = ()


def _int_range(constraints, metric_name: str, lo: int, hi: int, what: str) -> tuple[int, int]:
    for c in constraints:
        if c.metric.name != metric_name:
            continue
        b = float(c.bound)
        if c.op == "<=":
            hi = min(hi, math.floor(b))
        elif c.op == "<":
            hi = min(hi, math.ceil(b) - 1)
        elif c.op == ">=":
            lo = max(lo, math.ceil(b))
        elif c.op == ">":
            lo = max(lo, math.floor(b) + 1)
        elif c.op == "==":
            if b != int(b):
                raise AircraftVerseError(f"--constraint {c.label}: the number of {what} is an integer")
            lo, hi = max(lo, int(b)), min(hi, int(b))
    return lo, hi


def _check_satisfiable(constraints) -> None:
    """Refuse constraints no design can meet, before any work: an empty range of a numeric metric (every
    metric here is ≥ 0), or no whole number in the range of an integer one."""
    by_metric: dict[str, list[Constraint]] = {}
    for c in constraints:
        if c.metric.kind != "category":
            by_metric.setdefault(c.metric.name, []).append(c)
    for name, group in by_metric.items():
        lo, lo_open, hi, hi_open = 0.0, False, math.inf, False
        for c in group:
            b = float(c.bound)
            if c.op in (">=", ">", "==") and (b > lo or (b == lo and c.op == ">")):
                lo, lo_open = b, c.op == ">"
            if c.op in ("<=", "<", "==") and (b < hi or (b == hi and c.op == "<")):
                hi, hi_open = b, c.op == "<"
        empty = lo > hi or (lo == hi and (lo_open or hi_open))
        if not empty and group[0].metric.kind == "integer":
            first = math.floor(lo) + 1 if lo_open or lo != math.floor(lo) else lo
            empty = first > hi or (first == hi and hi_open)
        if empty:
            kind = "a whole number " if group[0].metric.kind == "integer" else ""
            raise AircraftVerseError(f"--constraint: no design can meet {', '.join(c.label for c in group)}: "
                                     f"the range they leave for {name} ({kind}≥ 0) is empty; nothing was searched")


@dataclass(frozen=True)
class SearchProblem:
    """The objectives and constraints of one search, scoring evaluated designs.

    Attributes
    ----------
    objectives
        One to :data:`MAX_OBJECTIVES` objectives (two or more: a Pareto search).
    constraints
        Every constraint (ranges already split in two).
    """

    objectives: tuple[Objective, ...]
    constraints: tuple[Constraint, ...] = ()

    @classmethod
    def parse(cls, objectives, constraints=()) -> "SearchProblem":
        """Parse objective and constraint texts (see the module docstring)."""
        if isinstance(objectives, str):
            objectives = [objectives]
        objs = tuple(parse_objective(t) for t in objectives)
        if not objs:
            raise AircraftVerseError("give at least one --objective, e.g. --objective hover_time")
        if len(objs) > MAX_OBJECTIVES:
            raise AircraftVerseError(f"at most {MAX_OBJECTIVES} objectives at once, got {len(objs)}")
        labels = [o.label for o in objs]
        if len(set(labels)) != len(labels):
            raise AircraftVerseError(f"--objective given twice: {', '.join(labels)}")
        cons = tuple(c for t in constraints for c in parse_constraint(t))
        problem = cls(objs, cons)
        problem.limits()  # an impossible set of structural constraints fails here
        _check_satisfiable(cons)  # and any other that no design can meet
        return problem

    @property
    def is_multi(self) -> bool:
        """Two or more objectives (a Pareto front)."""
        return len(self.objectives) > 1

    def values(self, m: DesignMetrics) -> tuple[float, ...]:
        """The objective values of a design, in the user's sense."""
        return tuple(o.value(m) for o in self.objectives)

    def losses(self, m: DesignMetrics) -> np.ndarray:
        """The values to minimise (``+inf`` for a failed design), shape (n_objectives,)."""
        if not m.is_ok:
            return np.full(len(self.objectives), np.inf)
        return np.array([o.loss(m) for o in self.objectives], dtype=float)

    def violation(self, m: DesignMetrics) -> float:
        """Total constraint violation (0: feasible; :data:`FAILED_VIOLATION` or more: failed)."""
        if not m.is_ok:
            return FAILED_VIOLATION
        total = sum(c.violation(m) for c in self.constraints)
        if any(math.isinf(x) for x in self.losses(m)):
            total += FAILED_VIOLATION
        return float(total)

    def limits(self) -> StructuralLimits:
        """The structural part of the constraints; raises when no tree can meet it."""
        from ..design.nodes import GENERATED_HUB_TYPES, HUB_TYPES

        cons = self.constraints
        pmin, pmax = _int_range(cons, "n_propellers", *GRAMMAR_PROPS, "propellers")
        wmin, wmax = _int_range(cons, "n_wings", *GRAMMAR_WINGS, "wings")
        if pmin > pmax:
            raise AircraftVerseError(f"the constraints leave no number of propellers (the grammar allows "
                                     f"{GRAMMAR_PROPS[0]}-{GRAMMAR_PROPS[1]}); nothing was evaluated")
        if wmin > wmax:
            raise AircraftVerseError(f"the constraints leave no number of wings (the grammar allows "
                                     f"{GRAMMAR_WINGS[0]}-{GRAMMAR_WINGS[1]}); nothing was evaluated")
        allowed: set[str] | None = None  # None: the generated hub types
        excluded: set[str] = set()
        for c in cons:
            if c.metric.name != "hub":
                continue
            if c.op in ("in", "=="):
                allowed = set(c.bound) if allowed is None else allowed & set(c.bound)
            else:
                excluded |= set(c.bound)
        pool = GENERATED_HUB_TYPES if allowed is None else tuple(HUB_TYPES)
        hubs = [h for h in pool if (allowed is None or h.removeprefix("ConnectedHub") in allowed)
                and h.removeprefix("ConnectedHub") not in excluded]
        if not hubs:
            raise AircraftVerseError("the hub constraints leave no hub type; nothing was evaluated")
        return StructuralLimits(pmin, pmax, wmin, wmax, () if set(hubs) == set(GENERATED_HUB_TYPES) else tuple(hubs))
