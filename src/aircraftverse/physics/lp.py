"""A small dense simplex for the screen's force/moment balance LPs (hover and trim margins, :mod:`.screen`).

The features solve ≈ 150 LPs per design with a handful of variables each; scipy's ``linprog``
spends ≈1.5 ms per call on input checks and HiGHS set-up, the compiled tableau below ≈10-30 µs
(the predictor's budget is 10 ms per design). Every LP has the form

    max  α − Σ cost_i x_i   s.t.  |A x − α r| ≤ tol (row-wise),  0 ≤ x ≤ cap,  0 ≤ α ≤ α_max

so x = 0, α = 0 is a feasible vertex and no phase 1 is needed. ``tests/learn/test_lp.py`` checks it
against HiGHS on random problems. The pivoting is the flight-dynamics kernels' Bland simplex
(:func:`._kernels.bland_simplex`). Without numba (or with
``AIRCRAFTVERSE_NO_NUMBA``) the same functions run as plain Python.
"""

from __future__ import annotations

import math

import numpy as np


from ._kernels import AVAILABLE, bland_simplex

__all__ = ["AVAILABLE", "margin_lp", "margin_lps"]

if AVAILABLE:  # pragma: no cover - depends on the environment
    import numba as _nb


def _margin_lp(a, r, tol, cap, alpha_max, cost, x_out):
    """The LP of the module docstring; returns α at the optimum (NaN when it does not terminate)."""
    m, n = a.shape
    nv = n + 1                  # x (scaled to [0, 1] by cap), α (scaled by α_max)
    rows = 2 * m + nv
    w = nv + rows
    tab = np.zeros((rows + 1, w + 1))
    for k in range(m):
        s = abs(r[k]) * alpha_max
        for i in range(n):
            v = abs(a[k, i]) * cap[i]
            if v > s:
                s = v
        if s == 0.0:
            s = 1.0
        for i in range(n):
            tab[k, i] = a[k, i] * cap[i] / s
            tab[m + k, i] = -a[k, i] * cap[i] / s
        tab[k, n] = -r[k] * alpha_max / s
        tab[m + k, n] = r[k] * alpha_max / s
        tab[k, w] = tol[k] / s
        tab[m + k, w] = tol[k] / s
    for i in range(nv):
        tab[2 * m + i, i] = 1.0
        tab[2 * m + i, w] = 1.0
    basis = np.empty(rows, dtype=np.int64)
    for k in range(rows):
        tab[k, nv + k] = 1.0
        basis[k] = nv + k
    for i in range(n):          # objective row: reduced costs of max (−cost·x + α)
        tab[rows, i] = cost[i] * cap[i]
    tab[rows, n] = -alpha_max
    done = bland_simplex(tab, basis, rows, w, 60 * rows, 1e-12)
    for i in range(n):
        x_out[i] = 0.0
    alpha = 0.0
    for k in range(rows):
        b = basis[k]
        if b < n:
            x_out[b] = min(max(tab[k, w], 0.0), 1.0) * cap[b]
        elif b == n:
            alpha = min(max(tab[k, w], 0.0), 1.0) * alpha_max
    if not done:
        return math.nan
    return alpha


if AVAILABLE:  # pragma: no cover - depends on the environment
    _margin_lp = _nb.njit(cache=True, nogil=True)(_margin_lp)  # noqa: F811


def _margin_lps(a, r, tol, cap, alpha_max, out):
    """:func:`_margin_lp` (no cost) for each LP of a batch: ``a`` (B, m, n), ``r``/``tol`` (B, m), ``cap`` (B, n)."""
    x = np.zeros(a.shape[2])
    cost = np.zeros(a.shape[2])
    for b in range(a.shape[0]):
        out[b] = _margin_lp(a[b], r[b], tol[b], cap[b], alpha_max, cost, x)


if AVAILABLE:  # pragma: no cover - depends on the environment
    _margin_lps = _nb.njit(cache=True, nogil=True)(_margin_lps)  # noqa: F811


def margin_lp(a, r, tol, cap, alpha_max: float = 10.0, cost=None) -> tuple[float, np.ndarray]:
    """``(α, x)`` of ``max α − cost·x`` s.t. ``|a x − α r| ≤ tol``, ``0 ≤ x ≤ cap``, ``0 ≤ α ≤ alpha_max``.

    ``a`` is (m, n), ``r`` and ``tol`` (m,), ``cap`` and ``cost`` (n,); α is NaN when the simplex
    did not terminate (cycling; not seen in the tests).
    """
    a = np.ascontiguousarray(a, dtype=np.float64)
    n = a.shape[1]
    cap = np.ascontiguousarray(np.maximum(cap, 0.0), dtype=np.float64)
    cost = np.zeros(n) if cost is None else np.ascontiguousarray(cost, dtype=np.float64)
    x = np.zeros(n)
    alpha = _margin_lp(a, np.ascontiguousarray(r, dtype=np.float64), np.ascontiguousarray(tol, dtype=np.float64),
                       cap, float(alpha_max), cost, x)
    return float(alpha), x


def margin_lps(a, r, tol, cap, alpha_max: float = 10.0) -> np.ndarray:
    """α of a batch of :func:`margin_lp` problems without costs in one compiled call (no per-LP overhead).

    ``a`` is (B, m, n), ``r`` (B, m), ``cap`` (B, n); ``tol`` (m,) for all or (B, m). Returns (B,) α
    (NaN where the simplex did not terminate).
    """
    a = np.ascontiguousarray(a, dtype=np.float64)
    nb = a.shape[0]
    r = np.ascontiguousarray(np.broadcast_to(r, (nb, a.shape[1])), dtype=np.float64)
    tol = np.ascontiguousarray(np.broadcast_to(tol, (nb, a.shape[1])), dtype=np.float64)
    cap = np.ascontiguousarray(np.maximum(np.broadcast_to(cap, (nb, a.shape[2])), 0.0), dtype=np.float64)
    out = np.zeros(nb)
    _margin_lps(a, r, tol, cap, float(alpha_max), out)
    return out
