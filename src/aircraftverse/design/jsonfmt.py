"""Number and JSON text formats of the original files (Scala/json4s for trees and netlists).

The original generator is Scala: doubles are written with Java's ``Double.toString`` and JSON
with json4s' pretty printer (two-space indent, no space after the colon, empty objects as a
brace pair around an indented blank line). These functions reproduce that text exactly so that
``design_tree.json`` and ``design_low_level.json`` files round-trip byte for byte.
"""

from __future__ import annotations

import json
import math
from decimal import Decimal


def java_double(x: float) -> str:
    """Format a float as Java's ``Double.toString`` does (``45.0``, ``1.0E-4``, ``1.2345E7``)."""
    x = float(x)
    ax = abs(x)
    if 1e-3 <= ax < 1e7:  # the common case: Python's shortest repr is Java's text
        s = repr(x)
        return s if "." in s else s + ".0"
    if math.isnan(x):
        return "NaN"
    if math.isinf(x):
        return "Infinity" if x > 0 else "-Infinity"
    if x == 0.0:
        return "-0.0" if math.copysign(1.0, x) < 0 else "0.0"
    # scientific notation with the shortest round-trip digits, as Java writes it
    sign_, digits, exp = Decimal(repr(ax)).as_tuple()
    digits = list(digits)
    while len(digits) > 1 and digits[-1] == 0:
        digits.pop()
        exp += 1
    e10 = exp + len(digits) - 1
    mantissa = f"{digits[0]}." + ("".join(map(str, digits[1:])) or "0")
    return f"{'-' if x < 0 else ''}{mantissa}E{e10}"


def scala_value(value) -> str:
    """Scala ``toString`` of a parameter value: doubles as Java, ints plain, strings verbatim."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return java_double(value)
    return str(value)


def _json4s_scalar(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "null"
    if isinstance(value, float):
        return java_double(value)
    if isinstance(value, int):
        return str(value)
    return json.dumps(value, ensure_ascii=False)


def json4s_pretty(value, indent: int = 0) -> str:
    """Serialise plain JSON data (dicts keep their order) as json4s' ``pretty(render(...))``."""
    pad = "  " * (indent + 1)
    end = "  " * indent
    if isinstance(value, dict):
        if not value:
            return "{\n" + pad + "\n" + end + "}"
        items = [f"{pad}{json.dumps(k, ensure_ascii=False)}:{json4s_pretty(v, indent + 1)}" for k, v in value.items()]
        return "{\n" + ",\n".join(items) + "\n" + end + "}"
    if isinstance(value, (list, tuple)):
        if not value:
            return "[\n" + pad + "\n" + end + "]"
        items = [pad + json4s_pretty(v, indent + 1) for v in value]
        return "[\n" + ",\n".join(items) + "\n" + end + "]"
    return _json4s_scalar(value)


def python_json(value) -> str:
    """Serialise as the Python-written sequence files are (``json.dumps(indent=4)``)."""
    return json.dumps(value, indent=4, ensure_ascii=False)
