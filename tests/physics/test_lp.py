"""The features' dense simplex against HiGHS (scipy.optimize.linprog) on random balance LPs."""

import numpy as np
import pytest
from scipy.optimize import linprog

from aircraftverse.physics.lp import margin_lp


def _highs(a, r, tol, cap, alpha_max, cost):
    m, n = a.shape
    block = np.hstack([a, -r[:, None]])
    res = linprog(np.r_[cost, -1.0], A_ub=np.vstack([block, -block]), b_ub=np.r_[tol, tol],
                  bounds=[(0.0, c) for c in cap] + [(0.0, alpha_max)], method="highs")
    assert res.status == 0
    return -res.fun, res.x


def _problem(rng, kind):
    n = int(rng.integers(1, 20))
    m = 6
    scale = 10.0 ** rng.uniform(-2, 3, size=(m, 1))
    a = rng.normal(size=(m, n)) * scale
    if kind == "dead":
        a[:, rng.integers(0, n)] = 0.0
    r = rng.normal(size=m) * scale[:, 0]
    if kind == "hover":                       # thrust along -z, small moments
        a[2] = -np.abs(a[2])
        r[:] = 0.0
        r[2] = -abs(r[2]) - 1.0
    tol = np.abs(rng.normal(size=m)) * 0.01 * scale[:, 0]
    if kind == "exact":
        tol[:] = 0.0
    cap = rng.uniform(0.0, 50.0, size=n)
    if kind == "fixed":
        cap[rng.integers(0, n)] = 0.0
    cost = rng.uniform(0.0, 1e-3, size=n) if rng.random() < 0.5 else np.zeros(n)
    return a, r, tol, cap, float(rng.choice([1.0, 2.0, 10.0])), cost


@pytest.mark.parametrize("kind", ["random", "dead", "hover", "exact", "fixed"])
def test_matches_highs(kind):
    rng = np.random.default_rng(hash(kind) % 2**32)
    for _ in range(80):
        a, r, tol, cap, amax, cost = _problem(rng, kind)
        alpha, x = margin_lp(a, r, tol, cap, amax, cost)
        best, _ = _highs(a, r, tol, cap, amax, cost)
        value = alpha - cost @ x
        assert value == pytest.approx(best, rel=1e-6, abs=1e-7 * amax)
        # the returned point is feasible
        assert np.all(x >= 0) and np.all(x <= cap + 1e-9)
        assert np.all(np.abs(a @ x - alpha * r) <= tol + 1e-7 * (np.abs(a).max() * cap.max() + np.abs(r).max() * amax))


def test_no_rotor_no_margin():
    alpha, x = margin_lp(np.zeros((6, 3)), np.r_[0, 0, -10.0, 0, 0, 0], np.zeros(6), np.ones(3))
    assert alpha == 0.0 and not x.any()


def test_batch_matches_single():
    """margin_lps solves a batch in one call with margin_lp's α (per-LP or shared tolerances); empty batch."""
    from aircraftverse.physics.lp import margin_lps

    rng = np.random.default_rng(7)
    m, n, b = 6, 8, 40
    a = rng.normal(size=(b, m, n)) * 10.0
    a[:, 2] = -np.abs(a[:, 2])
    r = rng.normal(size=(b, m))
    r[:, 2] = -np.abs(r[:, 2]) - 1.0
    tol = np.abs(rng.normal(size=(b, m))) * 0.1
    cap = rng.uniform(0.0, 5.0, size=(b, n))
    single = np.array([margin_lp(a[k], r[k], tol[k], cap[k], 2.0)[0] for k in range(b)])
    assert np.any(single > 0)
    np.testing.assert_allclose(margin_lps(a, r, tol, cap, 2.0), single, rtol=1e-12, atol=1e-12)
    shared = np.array([margin_lp(a[k], r[k], tol[0], cap[k], 2.0)[0] for k in range(b)])
    np.testing.assert_allclose(margin_lps(a, r, tol[0], cap, 2.0), shared, rtol=1e-12, atol=1e-12)
    assert margin_lps(np.zeros((0, m, 3)), np.zeros((0, m)), np.zeros(m), np.zeros((0, 3))).shape == (0,)
