"""Same design, same bytes on any CPU (issue #25): the chain run under other CPU kernel choices.

``tools/portable_outputs.py`` evaluates a fixed set of designs (generated designs of seed 0 with all eight
files, over-actuated flying ones among them, and with ``../shared`` two reference designs and the ``fly``
path) in fresh processes, each with one library told to take other code paths than it picks for this CPU.
No hashes recorded on another machine are needed: every variant is compared with this machine's default run.

* OpenBLAS kernels (``OPENBLAS_CORETYPE``: Prescott, Sandybridge, Haswell, and SkylakeX where the CPU has
  AVX-512) and numpy's baseline SIMD loops (``NPY_DISABLE_CPU_FEATURES``): every file byte-identical, and so
  are the tabular features of 300 generated designs and the shipped predictors' values.
* glibc's libm without its FMA routines (as on a CPU without FMA): the last bit of a sine or an exponential
  differs, so ``Geom.stp`` and ``output.json`` may differ in their last digits; every number in every file must
  agree to 1e-9 relative (absolute below 1; ``Geom.stp``'s B-spline control points to 1e-7), and every file must
  have the same numbers in the same places.
"""

from __future__ import annotations

import base64
from concurrent.futures import ThreadPoolExecutor

import pytest
from tooling import load_tool

pytestmark = pytest.mark.slow  # evaluates designs in six processes (left out by make test-fast)

pytest.importorskip("build123d")
pytest.importorskip("numba")
pytest.importorskip("threadpoolctl")

po = load_tool("portable_outputs")

BLAS = ("blas:Prescott", "blas:Sandybridge", "blas:Haswell", "blas:SkylakeX", "numpy:baseline")
#: the numbers of every file but the STEP assembly; OpenCascade's B-spline fits of the curved parts amplify a
#: last-bit change of their inputs to ~6e-9 of a control point, so Geom.stp's numbers get OpenCascade's own
#: confusion tolerance (Precision::Confusion, 1e-7 mm)
LIBM_TOLERANCE = 1e-9
STEP_TOLERANCE = 1e-7


@pytest.fixture(scope="module")
def runs():
    table = po.variants()
    names = [n for n in BLAS + ("libm:nofma",) if n in table]
    with ThreadPoolExecutor(2) as pool:
        base = pool.submit(po.run_variant, {}, True)
        futures = {n: pool.submit(po.run_variant, table[n], True) for n in names}
        return base.result(), {n: f.result() for n, f in futures.items()}


@pytest.mark.parametrize("variant", BLAS)
def test_other_blas_kernels_give_the_same_bytes(runs, variant):
    base, results = runs
    if variant not in results:
        pytest.skip(f"this CPU cannot run {variant}")
    assert len(base["cases"]) >= 19 and all(len(c) >= 2 for name, c in base["cases"].items()
                                            if not name.startswith(("features", "predictions")))
    assert "features" in base["cases"]
    diff = po.differences(base, results[variant])
    assert not diff, f"{variant} (BLAS {results[variant]['blas']}): {len(diff)} file(s) differ: {diff[:10]}"


def test_libm_without_fma_changes_numbers_only_in_their_last_bits(runs):
    base, results = runs
    if "libm:nofma" not in results:
        pytest.skip("this CPU has no FMA: glibc runs its non-FMA routines already")
    other = results["libm:nofma"]
    bad = []
    for case, name in po.differences(base, other):
        assert name != "status", f"{case}: the status changed"
        worst = po.decoded_difference(name, base64.b64decode(base["cases"][case][name]),
                                      base64.b64decode(other["cases"][case][name]))
        if not worst <= (STEP_TOLERANCE if name == "Geom.stp" else LIBM_TOLERANCE):
            bad.append(f"{case}/{name}: {worst:.3g}")
    assert not bad, f"values moved by more than the tolerance: {bad}"


def test_the_comparison_catches_a_changed_value():
    import json

    import numpy as np

    from aircraftverse._io import npy_bytes

    a = {"cases": {"x": {"output.json": "A", "trims.npy": "B"}}}
    b = {"cases": {"x": {"output.json": "A", "trims.npy": "C"}}}
    assert po.differences(a, b) == [("x", "trims.npy")]
    t = np.arange(12.0).reshape(3, 4)
    t2 = t.copy()
    t2[1, 2] *= 1 + 1e-6
    assert po.decoded_difference("trims.npy", npy_bytes(t), npy_bytes(t2)) == pytest.approx(1e-6, rel=1e-3)
    j1, j2 = json.dumps({"Mass": 6.5, "n": [1, 2]}).encode(), json.dumps({"Mass": 6.5, "n": [1, 2, 3]}).encode()
    assert po.decoded_difference("output.json", j1, j2) == float("inf")
    s1, s2 = b"#1=DIRECTION('',(0.5,-0.25,0.));", b"#1=DIRECTION('',(0.5,-0.2500001,0.));"
    assert po.decoded_difference("Geom.stp", s1, s2) == pytest.approx(1e-7, rel=1e-3)
