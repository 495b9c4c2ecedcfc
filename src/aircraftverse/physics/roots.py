"""Trim roots with each rotor's torque as the FDM computes it: a damped Gauss-Newton solve of a trim LP's balance.

The trim LPs of the screen (:mod:`.screen`) take a rotor's reaction torque as a fixed share of its
thrust. A quadrotor whose two rotors on each side spin the same way then has its roll and yaw in the same
direction of the thrusts: any lateral imbalance looks untrimmable at the FDM's tolerance. The FDM trims such
designs with uneven splits (design_1528: 8.2 / 17.4 / 6.1 / 18.7 N), because the torque per newton changes
along the rotor's curve at its inflow. With at most six free variables (four rotors, the pitch and the roll)
the balance is a square system: solve it with the tabulated torque and see whether the root lies within the
thrust caps and the angles' intervals.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._kernels import AVAILABLE
from .rotor_tables import inflow_bracket

if AVAILABLE:  # pragma: no cover - depends on the environment
    import numba as _nb

__all__ = ["MAX_ROOT_VARIABLES", "TrimRoots", "trim_roots"]

#: the most free variables (capped above 0) a trim LP may have to be solved for a root: a square system or
#: fewer unknowns than the six balance rows
MAX_ROOT_VARIABLES = 6
_ITERATIONS = 12
_MAX_STEP = 0.5         # the largest change of a variable per iteration, as a share of its range


@dataclass(frozen=True)
class TrimRoots:
    """Per LP row: the balance residual at the solve's end as a multiple of the tolerance (≤ 1: a trim), the
    slack of the variables in their ranges (the least of x/cap and 1 − x/cap; < 0 outside) and the thrusts [N]."""

    residual: np.ndarray    # (G,)
    slack: np.ndarray       # (G,)
    thrust_N: np.ndarray    # (G, n)


def _torque_curves(tables, v_axial) -> tuple[np.ndarray, np.ndarray]:
    """Each rotor's (thrust [N], torque [N m]) along the throttle at each row's axial inflow: (G, n, J) each."""
    k, w = inflow_bracket(v_axial)
    w = w[..., None]
    thrust = np.stack([tb.thrust_N[k[:, i]] * (1.0 - w[:, i]) + tb.thrust_N[k[:, i] + 1] * w[:, i]
                       for i, tb in enumerate(tables)], axis=1)
    torque = np.stack([tb.torque_Nm[k[:, i]] * (1.0 - w[:, i]) + tb.torque_Nm[k[:, i] + 1] * w[:, i]
                       for i, tb in enumerate(tables)], axis=1)
    return thrust, torque


def _solve_rows(a_s, r_s, scale, thrust, torque, axes, spin, q_per_t, tol, n, iterations, max_step, y_out, f_out):
    """The damped Gauss-Newton solve of every row (the kernel of :func:`trim_roots`): variables ``y`` scaled to
    their ranges, rows scaled by the tolerance; writes the end point and the scaled residual."""
    n_g, m_eq, m = a_s.shape
    n_j = thrust.shape[2]
    jac = np.zeros((m_eq, m))
    f = np.zeros(m_eq)
    h = np.zeros((m, m + 1))
    y = np.zeros(m)
    for g in range(n_g):
        for it in range(iterations + 2):
            # the balance and its Jacobian at y (the first pass: the linear system, for the start)
            for k in range(m_eq):
                acc = -r_s[g, k]
                for c in range(m):
                    acc += a_s[g, k, c] * y[c]
                    jac[k, c] = a_s[g, k, c]
                f[k] = acc
            if it > 0:
                for i in range(n):
                    x = y[i] * scale[g, i]
                    j = 1
                    while j < n_j - 1 and thrust[g, i, j] < x:
                        j += 1
                    dt = thrust[g, i, j] - thrust[g, i, j - 1]
                    slope = (torque[g, i, j] - torque[g, i, j - 1]) / max(dt, 1e-9)
                    q = torque[g, i, j - 1] + slope * (x - thrust[g, i, j - 1])
                    for k in range(3):
                        f[3 + k] += spin[i] * (q_per_t[i] * x - q) * axes[i, k] / tol[3 + k]
                        jac[3 + k, i] += spin[i] * (q_per_t[i] - slope) * axes[i, k] * scale[g, i] / tol[3 + k]
            if it == iterations + 1:
                break
            # normal equations with a little damping (a variable without range stays put)
            d_max = 0.0
            for c in range(m):
                for c2 in range(m):
                    acc = 0.0
                    for k in range(m_eq):
                        acc += jac[k, c] * jac[k, c2]
                    h[c, c2] = acc
                acc = 0.0
                for k in range(m_eq):
                    acc += jac[k, c] * f[k]
                h[c, m] = -acc
                d_max = max(d_max, h[c, c])
            for c in range(m):
                h[c, c] += 1e-9 * d_max + 1e-12 + (1.0 if h[c, c] == 0.0 else 0.0)
            # Gaussian elimination with partial pivoting (the system is symmetric positive definite)
            for c in range(m):
                p = c
                for c2 in range(c + 1, m):
                    if abs(h[c2, c]) > abs(h[p, c]):
                        p = c2
                if p != c:
                    for c2 in range(m + 1):
                        h[c, c2], h[p, c2] = h[p, c2], h[c, c2]
                for c2 in range(c + 1, m):
                    w = h[c2, c] / h[c, c]
                    for c3 in range(c, m + 1):
                        h[c2, c3] -= w * h[c, c3]
            big = 0.0
            for c in range(m - 1, -1, -1):
                acc = h[c, m]
                for c2 in range(c + 1, m):
                    acc -= h[c, c2] * h[c2, m]
                h[c, m] = acc / h[c, c]
                big = max(big, abs(h[c, m]))
            if it == 0:
                for c in range(m):          # the start: the linear system's least squares, inside the box
                    y[c] = min(max(h[c, m], 0.0), 1.0)
            else:
                shrink = min(1.0, max_step / max(big, 1e-12))
                for c in range(m):
                    y[c] += shrink * h[c, m]
        for c in range(m):
            y_out[g, c] = y[c]
            y[c] = 0.0
        for k in range(m_eq):
            f_out[g, k] = f[k]


if AVAILABLE:  # pragma: no cover - depends on the environment
    _solve_rows = _nb.njit(cache=True, nogil=True)(_solve_rows)  # noqa: F811


def trim_roots(a, r, caps, v_axial, tol, axes, spin, q_per_t, tables) -> TrimRoots:
    """Solve ``a x = r`` of trim LP rows (``|a x − r| ≤ tol`` at α = 1) with the rotors' reaction torque read
    from their tables (``torque_Nm``) instead of the LPs' fixed ``q_per_t`` share of the thrust.

    ``a`` (G, 6, m): the LP columns, the n rotors first; ``caps`` (G, m) their ranges; ``v_axial`` (G, n)
    each rotor's inflow; ``axes`` (n, 3) the thrust directions; ``spin`` (n,) ±1. Starts from the linear
    system's least-squares point inside the box.
    """
    n = len(spin)
    thrust, torque = _torque_curves(tables, v_axial)
    caps = np.asarray(caps, dtype=float)
    scale = np.ascontiguousarray(np.where(caps > 0, caps, 0.0))
    tol = np.ascontiguousarray(tol, dtype=float)
    a_s = np.ascontiguousarray(a * scale[:, None, :] / tol[None, :, None])
    r_s = np.ascontiguousarray(r / tol[None, :])
    y = np.zeros(caps.shape)
    f = np.zeros(r_s.shape)
    _solve_rows(a_s, r_s, scale, np.ascontiguousarray(thrust), np.ascontiguousarray(torque),
                np.ascontiguousarray(axes, dtype=float), np.ascontiguousarray(spin, dtype=float),
                np.ascontiguousarray(q_per_t, dtype=float), tol, n, _ITERATIONS, _MAX_STEP, y, f)
    slack = np.where(caps > 0, np.minimum(y, 1.0 - y), np.inf).min(axis=1)
    return TrimRoots(np.abs(f).max(axis=1), slack, y[:, :n] * scale[:, :n])
