"""The canonical trim: a member of the trim family that does not depend on the last bits of the inputs."""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pytest

from aircraftverse.physics import _kernels, sweep
from aircraftverse.physics._canonical import box_min_norm
from aircraftverse.physics.trim import TrimProblem

from tooling import load_benchmark

METRICS = ("Hover_Time", "Max_Distance", "Max_Speed")


@lru_cache(maxsize=None)
def _generated_model(k: int):
    """The flight model of generated design k of seed 0, as the pipeline builds it."""
    return load_benchmark("bench_trim_stability").flight_model(0, k)


def _perturbed(model, seed: int):
    """The model with every input number scaled by (1 + 1e-12·u), u ~ U[−1, 1] (the benchmark's perturbation)."""
    return load_benchmark("bench_trim_stability").perturbed(model, np.random.default_rng(seed))


def test_box_min_norm_solves_the_bounded_least_squares_step():
    """The projection's step (min ½dᵀDd + ½ρ|c + Jd|² in a box) agrees with scipy's BVLS, rank-deficient and
    inconsistent rows (a symmetric design's lateral equations) included."""
    from scipy.optimize import lsq_linear

    rng = np.random.default_rng(1)
    for trial in range(300):
        m, n = int(rng.integers(1, 8)), int(rng.integers(2, 16))
        jac, c = rng.normal(size=(m, n)), rng.normal(size=m)
        if trial % 3 == 0:
            jac[0], c[0] = 0.0, 1e-17
        dg, rho = rng.uniform(0.01, 1.0, n), 10.0 ** rng.uniform(0, 6)
        lo = -rng.uniform(0, 0.5, n) * (rng.random(n) > 0.3)
        hi = rng.uniform(0, 0.5, n) * (rng.random(n) > 0.3)
        d = box_min_norm(jac, c, dg, rho, lo, hi)
        a = np.vstack([np.diag(np.sqrt(dg)), np.sqrt(rho) * jac])
        ref = lsq_linear(a, np.r_[np.zeros(n), -np.sqrt(rho) * c], bounds=(lo, hi + 1e-300), method="bvls",
                         tol=1e-15).x

        def objective(x):
            return 0.5 * x @ (dg * x) + 0.5 * rho * np.sum((c + jac @ x) ** 2)

        assert np.all(d >= lo) and np.all(d <= hi), trial
        assert objective(d) <= objective(ref) * (1 + 1e-8) + 1e-300, trial


def test_projection_lands_on_the_trim_manifold():
    """From uc = 0.5 the projection reaches a hover trim of an over-actuated design (14 channels) with the
    accelerations at the convergence threshold, and a perturbed start near it reaches the same trim."""
    if not _kernels.AVAILABLE:
        pytest.skip("numba not installed (or AIRCRAFTVERSE_NO_NUMBA set)")
    problem = TrimProblem(_generated_model(679))
    root = problem.start(1, 0.5, problem.theta_hover_rad)
    res = problem.project(root, np.array([0.0]))
    assert res.converged[0]
    assert np.abs(res.acc).max() <= problem.solver.canonical_residual
    again = problem.project(np.clip(root + 1e-9, problem.lo, problem.hi), np.array([0.0]))
    assert again.y == pytest.approx(res.y, abs=1e-7)


@pytest.mark.parametrize("k", [175, 679])
def test_labels_do_not_depend_on_the_last_bits(k):
    """Issue #25: design 175's hover time moved 5 % with the BLAS kernel and design 679's 2 % under a 1e-12
    perturbation of its inputs (other members of their trim families). With the canonical round the three
    labels move by less than 1e-8 relative under three such perturbations."""
    if not _kernels.AVAILABLE:
        pytest.skip("numba not installed (or AIRCRAFTVERSE_NO_NUMBA set)")
    model = _generated_model(k)
    base = sweep(model, turns=True).output_json()
    assert base["Hover_Time"] > 0
    for seed in range(3):
        moved = sweep(_perturbed(model, seed), turns=True).output_json()
        for key in METRICS:
            assert moved[key] == pytest.approx(base[key], rel=1e-8), (k, seed, key)


def test_hover_is_the_projection_of_the_equal_split():
    """The canonical hover trim is the projection of uc = 0.5 at the pitch with the thrust up, whatever the
    rounds found first."""
    if not _kernels.AVAILABLE:
        pytest.skip("numba not installed (or AIRCRAFTVERSE_NO_NUMBA set)")
    model = _generated_model(679)
    problem = TrimProblem(model)
    expected = problem.project(problem.start(1, 0.5, problem.theta_hover_rad), np.array([0.0])).y[0]
    hover = sweep(model, speeds=[0.0, 1.0]).hover
    assert hover.is_valid
    assert np.r_[hover.controls, np.radians(hover.pitch_deg)] == pytest.approx(expected, abs=1e-12)
