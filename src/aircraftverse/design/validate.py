"""Design validation: structure, known components, parameter ranges and topology limits.

``validate`` returns every problem found (an empty list for a valid design); each problem names
the JSON path, the bad value and what was expected. The structural part is what the original JSON
schema checks, without its ``ConnectedHub4_1_2_1`` bug (which wrongly requires a ``mainSegment``).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from ..errors import DesignValidationError, GrammarError
from . import nodes as n
from .tree_io import tree_from_dict

NAME_PATTERN = re.compile(r"[A-Za-z0-9_]+")


@dataclass(frozen=True)
class Limits:
    """Topology limits after symmetry expansion (the generator's defaults)."""

    min_props: int = 1
    max_props: int = 16
    min_wings: int = 0
    max_wings: int = 12


@dataclass(frozen=True)
class Range:
    """An allowed closed/open interval for a numeric field."""

    lo: float
    hi: float
    lo_open: bool = False
    hi_open: bool = False
    unit: str = ""

    def contains(self, x: float) -> bool:
        """Whether ``x`` lies in the interval."""
        above = x > self.lo if self.lo_open else x >= self.lo
        below = x < self.hi if self.hi_open else x <= self.hi
        return above and below

    def __str__(self) -> str:
        lo = "(" if self.lo_open else "["
        hi = ")" if self.hi_open else "]"
        unit = f" {self.unit}" if self.unit else ""
        return f"{lo}{_num(self.lo)}, {_num(self.hi)}{hi}{unit}"


def _num(x: float) -> str:
    return "inf" if math.isinf(x) else f"{x:g}"


_INF = math.inf
_LENGTH = Range(0.0, 10_000.0, lo_open=True, unit="mm")
_ANGLE = Range(-360.0, 360.0, unit="deg")
_OFFSET = Range(-10_000.0, 10_000.0, unit="mm")

#: physical validity ranges by (node class name or "*", field name); wider than the generator's
RANGES: dict[tuple[str, str], Range] = {
    ("*", "armLength"): _LENGTH,
    ("*", "arm1Length"): _LENGTH,
    ("*", "arm2Length"): _LENGTH,
    ("*", "rot"): _ANGLE,
    ("BendSegment", "angle"): _ANGLE,
    ("DoubleBendSegment", "angle"): _ANGLE,
    ("SidewaysBendSegment", "angle"): _ANGLE,
    ("SidewaysBendWithTopSegment", "angle"): _ANGLE,
    ("BranchSegment_Sym", "angle"): Range(0.0, 360.0, True, True, "deg"),
    ("BranchSegment_Asym", "angle"): Range(0.0, 360.0, True, True, "deg"),
    ("BranchWithTopSegment_Sym", "angle"): Range(0.0, 360.0, True, True, "deg"),
    ("BranchWithTopSegment_Asym", "angle"): Range(0.0, 360.0, True, True, "deg"),
    ("ConnectedHub3_Sym", "angle"): Range(0.0, 360.0, True, True, "deg"),
    ("ConnectedHub3_2_1", "angle"): Range(0.0, 360.0, True, True, "deg"),
    ("FlangeWithSide", "offset"): _OFFSET,
    ("FlangeWithSide", "angle"): _ANGLE,
    ("Wing", "span"): _LENGTH,
    ("Wing", "chordInner"): _LENGTH,
    ("Wing", "chordOuter"): _LENGTH,
    ("Wing", "aileronBias"): Range(0.0, 1.0),
    ("Wing", "flapBias"): Range(0.0, 1.0),
    ("Wing", "load"): Range(0.0, 1e6, lo_open=True, unit="N"),
    ("Wing", "tubeOffset"): Range(0.0, 10_000.0, unit="mm"),
    ("Wing", "tubeRot"): _ANGLE,
    ("*", "length"): _LENGTH,
    ("*", "vertDiameter"): _LENGTH,
    ("*", "horzDiameter"): _LENGTH,
    ("*", "floorHeight"): Range(0.0, 10_000.0, unit="mm"),
}
_FUSELAGE_OFFSET = _OFFSET


@dataclass(frozen=True)
class Problem:
    """One validation problem: where (JSON path) and what."""

    path: str
    message: str

    def __str__(self) -> str:
        return f"{self.path}: {self.message}" if self.path else self.message


@dataclass(frozen=True)
class PartCounts:
    """Numbers of propellers and wings after symmetry expansion."""

    propellers: int
    wings: int


def _segment_counts(seg: n.MainSegment) -> tuple[int, int]:
    t = seg.node_type
    if t in ("PropArm", "AngledPropArm"):
        return 1, 0
    if t in ("WingArm", "AngledWingArm"):
        return 0, 1
    if t == "CrossSegment":
        uses = (seg.sideSegment, seg.sideSegment, seg.centerSegment)
    elif t in ("BranchSegment_Sym", "BranchWithTopSegment_Sym"):
        uses = (seg.mainSegment, *seg.children())  # main on both prongs (+ top)
    else:
        uses = seg.children()
    props = wings = 0
    for child in uses:
        p, w = _segment_counts(child)
        props, wings = props + p, wings + w
    return props, wings


def count_parts(tree: n.DesignTree) -> PartCounts:
    """Count propellers and wings as the compiled netlist will have them."""
    props = wings = 0
    for child, _cat in tree.hub.connector_children():
        p, w = _segment_counts(child)
        props, wings = props + p, wings + w
    return PartCounts(props, wings)


def _choice_sets(catalog):
    return {
        "motorType": ("motor", catalog.motors),
        "propType": ("propeller", catalog.propellers),
        "batteryType": ("battery", catalog.batteries),
        "servoType": ("servo", catalog.servos),
        "wingType": ("wing type", catalog.wing_types),
        "nacaProfile": ("NACA profile", catalog.airfoils),
    }


def _walk(node: n.Node, path: str, problems: list, choices) -> None:
    cls = type(node).__name__
    for spec in node.FIELDS:
        value = getattr(node, spec.name)
        here = f"{path}.{spec.name}" if path else spec.name
        if spec.kind == "float":
            if not math.isfinite(value):
                problems.append(Problem(here, f"{value!r} is not a finite number"))
                continue
            rng = RANGES.get((cls, spec.name)) or RANGES.get(("*", spec.name))
            if rng is None and spec.name.endswith(("X", "Y")):
                rng = _FUSELAGE_OFFSET
            if rng is not None and not rng.contains(value):
                problems.append(Problem(here, f"{value!r} is out of range, expected a value in {rng}"))
        elif spec.kind == "str" and choices is not None and spec.name in choices:
            what, known = choices[spec.name]
            if value not in known:
                problems.append(Problem(here, f"unknown {what} {value!r}{_suggest(value, known)}"))
        elif spec.kind not in ("str", "bool"):
            _walk(value, here, problems, choices)
    if isinstance(node, n.Wing):
        if not (len(node.nacaProfile) == 4 and node.nacaProfile.isdigit()):
            problems.append(Problem(f"{path}.nacaProfile", f"{node.nacaProfile!r} is not a 4-digit NACA profile"))
        if math.isfinite(node.tubeOffset) and math.isfinite(node.span) and node.tubeOffset > node.span:
            problems.append(Problem(f"{path}.tubeOffset", f"{node.tubeOffset!r} exceeds the span {node.span!r}"))
    if isinstance(node, (n.SingleBatteryFuselage, n.DualBatteryFuselage)):
        if node.floorHeight > node.vertDiameter / 2.0:
            problems.append(Problem(f"{path}.floorHeight",
                                    f"{node.floorHeight!r} exceeds vertDiameter/2 = {node.vertDiameter / 2.0!r} "
                                    f"(floor-height rule)"))


def _suggest(value: str, known) -> str:
    import difflib

    close = difflib.get_close_matches(value, list(known), n=3, cutoff=0.6)
    return f"; did you mean {', '.join(close)}?" if close else ""


def validate(tree, catalog=None, limits: Limits | None = Limits()) -> list[Problem]:
    """Check a design and return all problems (empty when valid).

    Parameters
    ----------
    tree
        A :class:`DesignTree`, or parsed ``design_tree.json`` data (structure is then checked too).
    catalog
        A :class:`aircraftverse.catalog.Catalog` to check component names against; ``None``
        loads the project's catalog. Pass ``False`` to skip the component check.
    limits
        Propeller/wing limits after symmetry expansion; ``None`` skips them.
    """
    if isinstance(tree, dict):
        try:
            tree = tree_from_dict(tree)
        except GrammarError as err:
            return [Problem(err.path or "", err.message)]
    if not isinstance(tree, n.DesignTree):
        return [Problem("", f"expected a design tree, got {type(tree).__name__}")]
    if catalog is None:
        from ..catalog import Catalog

        catalog = Catalog.load()
    problems: list[Problem] = []
    if not NAME_PATTERN.fullmatch(tree.name):
        problems.append(Problem("name", f"{tree.name!r} must match [A-Za-z0-9_]+"))
    _walk(tree, "", problems, _choice_sets(catalog) if catalog else None)
    if limits is not None:
        counts = count_parts(tree)
        if not limits.min_props <= counts.propellers <= limits.max_props:
            problems.append(Problem("hub", f"{counts.propellers} propellers after symmetry expansion, "
                                           f"expected {limits.min_props}–{limits.max_props}"))
        if not limits.min_wings <= counts.wings <= limits.max_wings:
            problems.append(Problem("hub", f"{counts.wings} wings after symmetry expansion, "
                                           f"expected {limits.min_wings}–{limits.max_wings}"))
    return problems


def check(tree, catalog=None, limits: Limits | None = Limits(), file: str | None = None) -> n.DesignTree:
    """Validate and return the tree, or raise :class:`DesignValidationError` listing every problem."""
    problems = validate(tree, catalog, limits)
    if problems:
        raise DesignValidationError([str(p) for p in problems], file=file)
    return tree if isinstance(tree, n.DesignTree) else tree_from_dict(tree)
