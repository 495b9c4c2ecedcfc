"""The chain's transcendental functions give the C library's results whatever SIMD numpy picks (AVX-512 or not),
and no module of the chain calls numpy's own versions (``aircraftverse._libm``)."""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from aircraftverse import _libm

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "aircraftverse"
#: the modules whose numbers go into a dataset's files and the surrogates' features
CHAIN = ("catalog", "design", "geometry", "physics", "pipeline", "learn/features.py", "learn/feature_columns.py")
#: numpy's float64 functions whose results depend on the CPU's SIMD (measured on an AVX-512 CPU against numpy's
#: baseline loops); sin, cos, sqrt, hypot and the arithmetic do not
DISPATCHED = {"exp", "exp2", "expm1", "log", "log2", "log10", "log1p", "power", "float_power", "cbrt", "tan",
              "tanh", "sinh", "cosh", "arcsin", "arccos", "arctan", "arctan2", "arcsinh", "arccosh", "arctanh"}
BASELINE = {"NPY_DISABLE_CPU_FEATURES": "X86_V3 X86_V4 AVX512_ICL AVX512_SPR"}

_PROBE = """
import json, sys, numpy as np
rng = np.random.default_rng(7)
x = np.concatenate([rng.uniform(-20, 20, 4000), [0.0, -0.0, 1.0, -1.0, 1e-300, 1e300, np.inf, -np.inf, np.nan]])
p = np.abs(x) + 1e-3
u = np.clip(x / 20, -1, 1)
out = {"arctan": np.arctan(x), "arctan2": np.arctan2(x, x[::-1]), "arcsin": np.arcsin(u), "arccos": np.arccos(u),
       "exp": np.exp(x), "log": np.log(p), "log10": np.log10(p), "tanh": np.tanh(x),
       "power3": np.power(x, 3), "power1.5": np.power(p, 1.5), "power0.4": np.power(p, 0.4), "powerxy": np.power(p, u)}
with np.errstate(all="ignore"):
    json.dump({k: v.tolist() for k, v in out.items()}, sys.stdout)
"""


def _numpy_baseline() -> dict:
    import os

    proc = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True, check=True,
                          env={**os.environ, **BASELINE})
    return {k: np.array(v, dtype=float) for k, v in json.loads(proc.stdout).items()}


def test_the_functions_equal_numpys_baseline_loops_bit_for_bit():
    want = _numpy_baseline()
    rng = np.random.default_rng(7)
    x = np.concatenate([rng.uniform(-20, 20, 4000), [0.0, -0.0, 1.0, -1.0, 1e-300, 1e300, np.inf, -np.inf, np.nan]])
    p = np.abs(x) + 1e-3
    u = np.clip(x / 20, -1, 1)
    got = {"arctan": _libm.arctan(x), "arctan2": _libm.arctan2(x, x[::-1]), "arcsin": _libm.arcsin(u),
           "arccos": _libm.arccos(u), "exp": _libm.exp(x), "log": _libm.log(p), "log10": _libm.log10(p),
           "tanh": _libm.tanh(x), "power3": _libm.power(x, 3), "power1.5": _libm.power(p, 1.5),
           "power0.4": _libm.power(p, 0.4), "powerxy": _libm.power(p, u)}
    for name, values in got.items():
        assert values.dtype == np.float64 and values.shape == want[name].shape, name
        assert np.array_equal(values.view(np.int64), want[name].view(np.int64)) or \
            np.array_equal(values, want[name], equal_nan=True), name


def test_scalars_broadcasting_and_errors_behave_as_numpy():
    assert isinstance(_libm.arctan2(1.0, 2.0), float) and _libm.arctan2(1.0, 2.0) == np.arctan2(1.0, 2.0)
    assert isinstance(_libm.arctan(np.float64(0.5)), float)
    assert _libm.power(np.arange(3.0)[:, None], np.arange(2.0)).shape == (3, 2)
    assert isinstance(_libm.arcsin(np.array(0.5)), np.float64)
    with np.errstate(all="ignore"):
        assert np.isnan(_libm.arcsin(np.array([2.0]))[0]) and np.isnan(_libm.power(-8.0, 1 / 3))
        assert _libm.exp(np.array([1e4]))[0] == np.inf and _libm.log(np.array([0.0]))[0] == -np.inf


def _chain_files():
    for entry in CHAIN:
        path = PACKAGE / entry
        yield from (sorted(path.rglob("*.py")) if path.is_dir() else [path])


def _problems(source: str, where: str) -> list[str]:
    tree = ast.parse(source)
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr in DISPATCHED \
                and isinstance(node.func.value, ast.Name) and node.func.value.id in ("np", "numpy"):
            out.append(f"{where}:{node.lineno}: np.{node.func.attr}")
        if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Pow):
            exponent, base = node.right, node.left
            constant_base = isinstance(base, ast.Constant) or (isinstance(base, ast.UnaryOp)
                                                              and isinstance(base.operand, ast.Constant))
            square = isinstance(exponent, ast.Constant) and exponent.value in (2, 2.0)
            if not constant_base and not square:
                out.append(f"{where}:{node.lineno}: ** {ast.unparse(exponent)}")
    return out


def test_no_chain_module_calls_numpys_simd_dependent_functions():
    """numpy's exp, log, power, arctan2 … (and ``**`` but squares, which numpy turns into x*x) pick other
    routines on AVX-512 CPUs; the chain calls aircraftverse._libm instead (the C library's results)."""
    problems = [p for path in _chain_files()
                for p in _problems(path.read_text(encoding="utf-8"), str(path.relative_to(PACKAGE)))]
    assert not problems, "use aircraftverse._libm:\n" + "\n".join(problems)


def test_the_scan_would_catch_a_call():
    found = _problems("import numpy as np\nx = np.arctan2(1.0, y) + y ** 3 + z ** 2 + 10.0 ** k + y ** n\n", "bad.py")
    assert found == ["bad.py:2: np.arctan2", "bad.py:2: ** 3", "bad.py:2: ** n"] or \
        sorted(found) == sorted(["bad.py:2: np.arctan2", "bad.py:2: ** 3", "bad.py:2: ** n"]), found


@pytest.mark.parametrize("name", sorted(DISPATCHED & set(_libm.__all__)))
def test_every_wrapped_function_is_exported(name):
    assert callable(getattr(_libm, name))
