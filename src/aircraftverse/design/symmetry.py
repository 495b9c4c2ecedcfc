"""The four symmetry categories (L, R, F, B) and what each does to a compiled segment (spec §2.2)."""

from __future__ import annotations

from .nodes import Category

CATEGORIES: tuple[Category, ...] = ("L", "R", "F", "B")


def adjust_angle(category: Category, angle_deg: float) -> float:
    """Bend, flange-clock, roll and wing-tube angles: mirrored for L, straightened (0) for F and B."""
    if category == "L":
        return 360.0 - angle_deg
    if category == "R":
        return float(angle_deg)
    return 0.0


def adjust_offset(category: Category, offset: float, span: float) -> float:
    """Wing tube offset along the span: mirrored (span − offset) for L and B."""
    return span - offset if category in ("L", "B") else float(offset)


def chord_inner_property(category: Category) -> str:
    """The wing property (``CHORD_1``/``CHORD_2``) that receives ``chordInner``."""
    return "CHORD_1" if category in ("L", "B") else "CHORD_2"


def chord_outer_property(category: Category) -> str:
    """The wing property that receives ``chordOuter``."""
    return "CHORD_2" if category in ("L", "B") else "CHORD_1"


def prop_direction(category: Category) -> tuple[str, int]:
    """(parameter name, value) of the propeller ``Direction``: +1 for L, −1 otherwise."""
    return ("PosPropDir", 1) if category == "L" else ("NegPropDir", -1)


def prop_type(category: Category) -> tuple[str, int]:
    """(parameter name, value) of the propeller ``Prop_type``: +1 for L and B, −1 for R and F."""
    return ("PosPropType", 1) if category in ("L", "B") else ("NegPropType", -1)


def branch_top_rotation(category: Category, angle_deg: float) -> float:
    """Roll of the branch-top adapter arm for fork opening ``angle_deg``."""
    return float(angle_deg) if category in ("L", "B") else 0.0


_LEFT = {"L": "B", "R": "F", "F": "L", "B": "L"}
_RIGHT = {"L": "F", "R": "B", "F": "R", "B": "R"}


def get_left(category: Category) -> Category:
    """Category of the left child of a Cross or Branch."""
    return _LEFT[category]


def get_right(category: Category) -> Category:
    """Category of the right child of a Cross or Branch."""
    return _RIGHT[category]


def get_forward(category: Category) -> Category:
    """Category of the straight-on (centre or top) child: unchanged."""
    return category
