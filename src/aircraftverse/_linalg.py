"""Small linear algebra in a fixed operation order: the same bits whatever BLAS kernel the CPU selects.

numpy hands ``a @ b``, ``np.dot``, ``np.linalg.norm`` of a vector and every ``np.linalg`` solve to
OpenBLAS/LAPACK, whose kernel is chosen per CPU at load time (``OPENBLAS_CORETYPE`` forces one). The
kernels sum in different orders and with or without fused multiply-adds, so the last bits of a product
change from machine to machine — and with them ``Geom.stp``, ``cadfile.stl``, the mass and, through an
over-actuated design's trim, its labels (issue #25). The chain's products are tiny (3-vectors, 3×3
frames, a few dozen rotors), so they are written here as elementwise numpy operations, whose order is
fixed: each output element is ``Σ_k a_ik·b_kj`` added up for k = 0, 1, 2, … one product at a time.
Every function here returns what its numpy namesake returns, to rounding.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["matmul", "vecmat", "dot", "norm", "unit", "inv3", "det3", "solve_least_squares"]


def matmul(a, b) -> np.ndarray:
    """``a @ b`` (numpy's broadcasting and 1-D rules) with the shared axis summed in index order."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if a.ndim == 0 or b.ndim == 0:
        raise ValueError("matmul: scalar operands are not allowed")
    vec_a, vec_b = a.ndim == 1, b.ndim == 1
    if vec_a:
        a = a[None, :]
    if vec_b:
        b = b[:, None]
    n = a.shape[-1]
    if b.shape[-2] != n:
        raise ValueError(f"matmul: shapes {a.shape} and {b.shape} do not align (shared axis {n} vs {b.shape[-2]})")
    if n == 0:
        out = np.zeros(np.broadcast_shapes(a.shape[:-2], b.shape[:-2]) + (a.shape[-2], b.shape[-1]))
    else:
        out = a[..., :, 0:1] * b[..., 0:1, :]
        for k in range(1, n):
            out = out + a[..., :, k:k + 1] * b[..., k:k + 1, :]
    if vec_a:
        out = out[..., 0, :]
    if vec_b:
        out = out[..., 0]
    return out


def vecmat(x, b) -> np.ndarray:
    """``x @ b`` of an (n,) vector and an (n, m) matrix, bit for bit :func:`matmul`'s (the products summed in
    index order), in two numpy calls instead of n: a reduction over the rows of a C-contiguous matrix adds them
    one after the other (numpy sums pairwise only along the contiguous axis; one column goes the long way)."""
    x = np.asarray(x, dtype=float)
    b = np.ascontiguousarray(b, dtype=float)
    if b.ndim != 2 or x.shape != (b.shape[0],):
        raise ValueError(f"vecmat: shapes {x.shape} and {b.shape} do not align; expected (n,) and (n, m)")
    if b.shape[0] == 0 or b.shape[1] < 2:
        return matmul(x, b)
    return np.add.reduce(x[:, None] * b, axis=0)


def dot(a, b) -> float:
    """The dot product of two 1-D vectors, added up in index order."""
    x = np.asarray(a, dtype=float).ravel().tolist()
    y = np.asarray(b, dtype=float).ravel().tolist()
    if len(x) != len(y):
        raise ValueError(f"dot: lengths {len(x)} and {len(y)} differ")
    s = 0.0
    for xi, yi in zip(x, y):
        s += xi * yi
    return s


def norm(v) -> float:
    """Euclidean length of a vector (any shape, taken flat)."""
    return math.sqrt(dot(v, v))


def unit(v) -> np.ndarray:
    """``v / |v|`` as a float array."""
    v = np.asarray(v, dtype=float)
    n = norm(v)
    if n == 0.0:
        raise ValueError("cannot normalise a zero vector")
    return v / n


def det3(m) -> float:
    """Determinant of a 3×3 matrix (cofactor expansion along the first row)."""
    (a, b, c), (d, e, f), (g, h, i) = np.asarray(m, dtype=float).tolist()
    return a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)


def inv3(m) -> np.ndarray:
    """Inverse of a 3×3 matrix (adjugate over the determinant); raises ``ValueError`` when singular."""
    (a, b, c), (d, e, f), (g, h, i) = np.asarray(m, dtype=float).tolist()
    co = [[e * i - f * h, c * h - b * i, b * f - c * e],
          [f * g - d * i, a * i - c * g, c * d - a * f],
          [d * h - e * g, b * g - a * h, a * e - b * d]]
    det = a * co[0][0] + b * co[1][0] + c * co[2][0]
    if det == 0.0 or not math.isfinite(det):
        raise ValueError("inv3: the matrix is singular")
    return np.array(co) / det


def solve_least_squares(a, y) -> np.ndarray:
    """The x minimising |a·x − y|² for a tall (m, n) ``a`` of full column rank, n small.

    Householder QR written out column by column (the order of every sum fixed), then back substitution.
    """
    r = np.array(a, dtype=float)
    q_y = np.array(y, dtype=float).ravel()
    m, n = r.shape
    if m < n or q_y.shape != (m,):
        raise ValueError(f"solve_least_squares: a {r.shape} and y {q_y.shape} do not make a tall system")
    for j in range(n):
        col = r[j:, j].copy()
        alpha = -math.copysign(norm(col), col[0]) if col[0] != 0 else -norm(col)
        if alpha == 0.0:
            raise ValueError("solve_least_squares: a is rank deficient")
        col[0] -= alpha
        vv = dot(col, col)
        if vv == 0.0:
            continue
        for k in range(j, n):
            r[j:, k] = r[j:, k] - (2.0 * dot(col, r[j:, k]) / vv) * col
        q_y[j:] = q_y[j:] - (2.0 * dot(col, q_y[j:]) / vv) * col
    x = np.zeros(n)
    for j in range(n - 1, -1, -1):
        s = q_y[j]
        for k in range(j + 1, n):
            s -= r[j, k] * x[k]
        if r[j, j] == 0.0:
            raise ValueError("solve_least_squares: a is rank deficient")
        x[j] = s / r[j, j]
    return x
