"""Argument types of the CLI: numbers checked for range when parsed, with one-line messages."""

from __future__ import annotations

import argparse
import math

#: largest point cloud a command samples (10,000 in AircraftVerse)
MAX_POINTS = 10_000_000


def positive_int(maximum: int, minimum: int = 1):
    """An argparse type: an integer in ``minimum..maximum`` (``1e3`` style is refused: counts are integers)."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer in {minimum}..{maximum:,}, got {text!r}") from None
        if not minimum <= value <= maximum:
            raise argparse.ArgumentTypeError(f"expected an integer in {minimum}..{maximum:,}, got {value:,}")
        return value

    parse.__name__ = "integer"
    return parse


#: an argparse type for a seed (any non-negative 64-bit integer)
SEED = positive_int(2**63 - 1, minimum=0)


def finite_float(minimum: float = -math.inf, maximum: float = math.inf, *, nonzero_below: float = 0.0):
    """An argparse type: a finite number in ``minimum..maximum`` whose magnitude is at least ``nonzero_below``."""

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
        if not math.isfinite(value) or not minimum <= value <= maximum:
            raise argparse.ArgumentTypeError(f"expected a finite number in {minimum:g}..{maximum:g}, got {text}")
        if abs(value) < nonzero_below:
            raise argparse.ArgumentTypeError(f"expected a magnitude of at least {nonzero_below:g}, got {text}")
        return value + 0.0  # -0 → 0

    parse.__name__ = "number"
    return parse


_SIZE_UNITS = {"b": 1, "kb": 10**3, "mb": 10**6, "gb": 10**9, "kib": 2**10, "mib": 2**20, "gib": 2**30}


def byte_size(text: str) -> int:
    """An argparse type: a size in bytes such as ``256MB``, ``1GiB`` or ``500000`` (at least 1 KB)."""
    import re

    m = re.fullmatch(r"\s*(\d+(?:\.\d+)?)\s*([A-Za-z]*)\s*", text)
    unit = (m.group(2) or "b").lower() if m else ""
    if not m or unit not in _SIZE_UNITS:
        raise argparse.ArgumentTypeError(f"expected a size such as 256MB, 1GB or 64MiB, got {text!r}")
    value = int(float(m.group(1)) * _SIZE_UNITS[unit])
    if value < 1000:
        raise argparse.ArgumentTypeError(f"expected a size of at least 1KB, got {text!r}")
    return value
