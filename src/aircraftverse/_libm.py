"""Transcendental functions with the C library's results on every x86-64 CPU, for arrays and scalars.

On a CPU with AVX-512, numpy computes float64 ``exp``, ``log``, ``power``, ``arctan``, ``arctan2``, ``arcsin``,
``arccos``, ``tan``, ``tanh``, ``cbrt`` and their kin with other routines (SVML) than on an AVX2 CPU (the C
library's), for arrays and numpy scalars alike, and about one result in a few hands back another last bit —
enough to change ``Geom.stp`` and ``output.json`` bytes and, through a trim family, a label (issue #25's kind of
drift; found on an AMD Zen 4 machine). ``sin``, ``cos`` and ``sqrt`` are the same everywhere. The chain calls the
functions here instead: each applies Python's :mod:`math` (the C library, as numpy does without AVX-512) element
by element, keeping numpy's answers where ``math`` raises (nan for a domain error, inf for an overflow).
``tests/test_libm.py`` checks them against numpy with its SIMD loops switched off.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["arcsin", "arccos", "arctan", "arctan2", "exp", "log", "log10", "power", "tanh"]


def _safe(fn, nan_or_inf):
    def call(*args):
        try:
            return fn(*args)
        except (ValueError, OverflowError):
            return nan_or_inf(*args)

    return call


def _elementwise(fn, nin: int, fallback):
    """A numpy-like function applying the scalar ``fn`` (from :mod:`math`) to each element (with broadcasting):
    ``map`` over Python floats, about as fast as numpy's own loop for the chain's array sizes."""
    safe = _safe(fn, fallback)

    def apply(*args):
        if all(isinstance(a, (float, int)) and not isinstance(a, bool) for a in args):
            return safe(*map(float, args))
        arrays = np.broadcast_arrays(*[np.asarray(a, dtype=np.float64) for a in args])
        shape = arrays[0].shape
        columns = [a.ravel().tolist() for a in arrays]
        try:
            flat = np.fromiter(map(fn, *columns), np.float64, count=len(columns[0]))
        except (ValueError, OverflowError):  # a domain error or an overflow somewhere: numpy's nan / inf there
            flat = np.fromiter(map(safe, *columns), np.float64, count=len(columns[0]))
        return flat.reshape(shape) if shape else np.float64(flat[0])

    apply.__name__ = fn.__name__
    apply.__doc__ = f"numpy's {fn.__name__} with the C library's result for every element."
    return apply


def _numpy_answer(name: str):
    """What numpy returns where math raises (nan for a domain error, inf for an overflow)."""
    def answer(*args):
        with np.errstate(all="ignore"):
            return float(getattr(np, name)(*args))

    return answer


arcsin = _elementwise(math.asin, 1, _numpy_answer("arcsin"))
arccos = _elementwise(math.acos, 1, _numpy_answer("arccos"))
arctan = _elementwise(math.atan, 1, _numpy_answer("arctan"))
arctan2 = _elementwise(math.atan2, 2, _numpy_answer("arctan2"))
exp = _elementwise(math.exp, 1, _numpy_answer("exp"))
log = _elementwise(math.log, 1, _numpy_answer("log"))
log10 = _elementwise(math.log10, 1, _numpy_answer("log10"))
power = _elementwise(math.pow, 2, _numpy_answer("power"))
tanh = _elementwise(math.tanh, 1, _numpy_answer("tanh"))
