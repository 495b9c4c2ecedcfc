"""The canonical member of a trim family: the compiled kernel of the fast solver's last round.

An over-actuated aircraft trims at a speed on a family of control settings. The fast solver's
rounds end at *some* member (where a Levenberg–Marquardt start stopped, after continuation,
restarts and smoothing), and which one can depend on the last bits of the inputs: a 1e-12
perturbation moved design 679's hover time by 2 %. The canonical round replaces it by the member
a fixed procedure reaches from a fixed start (:func:`aircraftverse.physics.trim._canonical_round`
says which start): the *projection* of the start onto the trim manifold,

``d = argmin ½|d|² + ½|c + Jd|²/μ`` within the bounds of y = [uc..., θ(, φ)] and a trust box
|d|∞ ≤ Δ; y ← y + d when that lowers |c|, else Δ ← |d|∞/4; until every |c_k| ≤
``canonical_residual``, |d|∞ ≤ ``canonical_step`` or ``canonical_iterations`` steps.

c are the six accelerations and the hinges max(0, I_i/I_lim,i − h) of the motor currents (limit
min(I_max, P_max/V_batt), h = ``canonical_margin``), J their Jacobian (analytic in the controls,
forward differences in the attitude) and μ = ``canonical_damping``·|c|·max diag(JᵀJ) (at least
1/``canonical_weight``): the Levenberg–Marquardt damping of Yamashita and Fukushima (2001), which
converges quadratically onto a manifold of solutions (no full-rank J needed) and damps the steps
strongly far from it, where undamped minimum-norm steps bounce chaotically (1e-12 in the inputs
became 5e-3 in the end point). Each step is a continuous function of y and of the aircraft, and
near the end the steps are tiny, so the end point moves with the inputs by about as much as they
do: a 1e-12 perturbation moves the labels by ≤ 1e-7 on 300 generated designs, median 5e-13
(benchmarks/bench_trim_stability.py). With one trim per speed the projection is that trim,
converged; where the controls saturate it is a least-squares point in the bounds.

Each step is a small box-constrained least-squares problem, solved exactly by a primal active set
(:func:`_box_min_norm`). All arithmetic is in explicit loops (no BLAS): the same bytes on every
machine.
"""

from __future__ import annotations

import math

import numpy as np

from ._kernels import _FALSE, _TRUE, AVAILABLE, TrimArrays, _eval_row, _f64, _solve

__all__ = ["project_batch", "canonical_chain", "box_min_norm"]


def _gradient(jr, c, dg, rho, d, r, grad):
    """grad = Dd + ρJᵀ(c + Jd) (r = c + Jd is left in ``r``)."""
    m, n = jr.shape
    for k in range(m):
        v = c[k]
        for j in range(n):
            v += jr[k, j] * d[j]
        r[k] = v
    for j in range(n):
        v = dg[j] * d[j]
        for k in range(m):
            v += rho * jr[k, j] * r[k]
        grad[j] = v


def _box_min_norm(jr, c, dg, rho, lo, hi, d, active, a, t, u, r, grad, w, p):
    """d = argmin ½dᵀDd + ½ρ|c + Jd|² over lo ≤ d ≤ hi (J = jr (m, n), D = diag(dg) > 0,
    lo ≤ 0 ≤ hi), by a primal active set from d = 0; ``active`` (n,) int8: 0 free, −1 at lo, +1
    at hi. The Newton step on the free variables uses the m × m form
    H_FF⁻¹v = D⁻¹v − D⁻¹J_Fᵀ(I/ρ + J_F D⁻¹J_Fᵀ)⁻¹J_F D⁻¹v (m ≤ n: the constraints are few).
    Returns the number of iterations, −1 if the limit was reached or a system was singular."""
    m, n = jr.shape
    for i in range(n):
        d[i] = 0.0
        active[i] = 0
    for it in range(4 * n + 10):
        _gradient(jr, c, dg, rho, d, r, grad)
        if it == 0:
            for j in range(n):
                if lo[j] >= 0.0 and grad[j] > 0.0:
                    active[j] = -1
                elif hi[j] <= 0.0 and grad[j] < 0.0:
                    active[j] = 1
        nf = 0
        for j in range(n):
            if active[j] == 0:
                nf += 1
        if nf:
            for j in range(n):
                w[j] = grad[j] / dg[j] if active[j] == 0 else 0.0
            for k in range(m):
                v = 0.0
                for j in range(n):
                    v += jr[k, j] * w[j]
                t[k] = v
                for q in range(k, m):
                    v = 0.0
                    for j in range(n):
                        if active[j] == 0:
                            v += jr[k, j] * jr[q, j] / dg[j]
                    a[k, q] = v
                    a[q, k] = v
                a[k, k] += 1.0 / rho
            if not _solve(a, t, u):
                return -1
            alpha = 1.0
            block = -1
            for j in range(n):
                if active[j] == 0:
                    v = 0.0
                    for k in range(m):
                        v += jr[k, j] * u[k]
                    pj = -(w[j] - v / dg[j])
                    p[j] = pj
                    if pj < 0.0 and d[j] + pj < lo[j]:
                        f = (lo[j] - d[j]) / pj
                        if f < alpha:
                            alpha = f
                            block = j
                    elif pj > 0.0 and d[j] + pj > hi[j]:
                        f = (hi[j] - d[j]) / pj
                        if f < alpha:
                            alpha = f
                            block = j
            for j in range(n):
                if active[j] == 0:
                    d[j] = min(max(d[j] + alpha * p[j], lo[j]), hi[j])
            if block >= 0:
                if p[block] < 0.0:
                    d[block] = lo[block]
                    active[block] = -1
                else:
                    d[block] = hi[block]
                    active[block] = 1
                continue
            _gradient(jr, c, dg, rho, d, r, grad)
        # release the bound whose multiplier has the wrong sign by the most
        worst = 0.0
        rel = -1
        for j in range(n):
            if active[j] == -1 and -grad[j] > worst:
                worst = -grad[j]
                rel = j
            elif active[j] == 1 and grad[j] > worst:
                worst = grad[j]
                rel = j
        if rel < 0:
            return it
        active[rel] = 0
    return -1


def _point(M, P, S, y, spd, yaw, og, use_guess, c, jc, W):
    """Constraint residuals c (6 accelerations, then Np current hinges) and their Jacobian jc
    (n, 6 + Np) at one point: analytic in the controls, forward differences in the attitude.
    The motor speeds are left in ``W[2]``."""
    (lo, hi, weights, w3, n_ch, n_att, tol, current_limit_A) = P     # TrimArrays field order (tested)
    (scr, vec, om, power, cur, dacc, dpow, dcur, acc, yp, acc2, pow2, om2, cur2) = W
    n_p = current_limit_A.shape[0]
    n = n_ch + n_att
    iters = S.newton_warm if use_guess else S.newton_cold
    margin = S.canonical_margin
    phi = y[n_ch + 1] if n_att == 2 else 0.0
    _eval_row(M, y[:n_ch], y[n_ch], phi, spd, yaw, og, use_guess, iters, _TRUE, scr, vec, acc, power, om, dacc, dpow,
              cur, dcur)
    for k in range(6):
        c[k] = acc[k]
    for i in range(n_p):
        ex = cur[i] / current_limit_A[i] - margin
        c[6 + i] = ex if ex > 0.0 else 0.0
    for j in range(n_ch):
        for k in range(6):
            jc[j, k] = dacc[k, j]
        for i in range(n_p):
            jc[j, 6 + i] = dcur[i, j] / current_limit_A[i] if c[6 + i] > 0.0 else 0.0
    step = S.attitude_step_rad
    for a in range(n_att):
        for k in range(n):
            yp[k] = y[k]
        hstep = -step if y[n_ch + a] + step > hi[n_ch + a] else step
        yp[n_ch + a] += hstep
        php = yp[n_ch + 1] if n_att == 2 else 0.0
        _eval_row(M, yp[:n_ch], yp[n_ch], php, spd, yaw, om, _TRUE, iters, _FALSE, scr, vec, acc2, pow2, om2, dacc,
                  dpow, cur2, dcur)
        for k in range(6):
            jc[n_ch + a, k] = (acc2[k] - acc[k]) / hstep
        for i in range(n_p):
            ex = cur2[i] / current_limit_A[i] - margin
            jc[n_ch + a, 6 + i] = ((ex if ex > 0.0 else 0.0) - c[6 + i]) / hstep


def _point_work(n_p, n_ch, n):
    """Scratch arrays of :func:`_point`."""
    return (np.empty((5, n_p)), np.empty(40), np.empty(n_p), np.empty(n_p), np.empty(n_p), np.empty((6, n_ch)),
            np.empty((n_p, n_ch)), np.empty((n_p, n_ch)), np.empty(6), np.empty(n), np.empty(6), np.empty(n_p),
            np.empty(n_p), np.empty(n_p))


def _project_work(n_p, n_ch, n):
    """Scratch arrays of :func:`_project_row`."""
    mc = 6 + n_p
    return (_point_work(n_p, n_ch, n), np.empty(mc), np.empty((n, mc)), np.empty((mc, n)), np.empty(mc), np.empty(n),
            np.empty(n), np.empty(n), np.empty(n, dtype=np.int8), np.empty((mc, mc)), np.empty(mc), np.empty(mc),
            np.empty(mc), np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(mc),
            np.empty((n, mc)), np.empty(n_p))


def _project_row(M, P, S, y, spd, yaw, X):
    """Project y (n,, overwritten) onto the trim manifold at one speed (module docstring); X is
    :func:`_project_work`. Returns ``(converged, evaluations)`` (converged: |c| or the step fell
    below its threshold, or no step within ``canonical_step`` lowers |c|); the constraint
    residuals (accelerations first) are left in ``X[1]``, the motor currents in ``X[0][4]``."""
    (lo, hi, weights, w3, n_ch, n_att, tol, current_limit_A) = P     # TrimArrays field order (tested)
    (W, c, jc, jr, cr, d, dl, du, active, a, t, u, r, grad, w, p, dg, yt, ct, jct, om_keep) = X
    n = n_ch + n_att
    mc = c.shape[0]
    rho = S.canonical_weight
    delta = S.canonical_trust
    om = W[2]
    for k in range(n):
        y[k] = min(max(y[k], lo[k]), hi[k])
    _point(M, P, S, y, spd, yaw, om, _FALSE, c, jc, W)
    evals = 1 + n_att
    # the steps are minimum-norm in y (D = I); the damping scales with the largest column of J
    dmx = 0.0
    for i in range(n):
        v = 0.0
        for k in range(mc):
            v += jc[i, k] * jc[i, k]
        dg[i] = 1.0
        if v > dmx:
            dmx = v
    cost = 0.0
    for k in range(mc):
        cost += c[k] * c[k]
    for it in range(S.canonical_iterations):
        if it == S.canonical_give_up:
            # still no trim this late: it will not become one (a least-squares point that is a
            # trim, where the controls saturate, converges linearly and gets the remaining steps)
            cmax = 0.0
            for k in range(6):
                if abs(c[k]) > cmax:
                    cmax = abs(c[k])
            if cmax > tol:
                return False, evals
        # the step minimising ½dᵀDd + ½ρ|c + Jd|² within the bounds and the trust box; the rows of
        # J: the accelerations and the active current hinges
        m = 0
        for k in range(mc):
            if k < 6 or c[k] > 0.0:
                cr[m] = c[k]
                for j in range(n):
                    jr[m, j] = jc[j, k]
                m += 1
        for i in range(n):
            dl[i] = max(lo[i] - y[i], -delta)
            du[i] = min(hi[i] - y[i], delta)
        # Levenberg–Marquardt damping μ = θ·|c|·max diag(JᵀJ) (Yamashita–Fukushima): strong far
        # from the manifold, vanishing on it (quadratic convergence without a full-rank J)
        rho = min(S.canonical_weight, 1.0 / (S.canonical_damping * math.sqrt(cost) * dmx + 1e-300))
        _box_min_norm(jr[:m], cr[:m], dg, rho, dl, du, d, active, a[:m, :m], t[:m], u[:m], r[:m], grad, w, p)
        dmax = 0.0
        for i in range(n):
            if abs(d[i]) > dmax:
                dmax = abs(d[i])
            yt[i] = min(max(y[i] + d[i], lo[i]), hi[i])
        if dmax <= S.canonical_step:
            for i in range(n):
                y[i] = yt[i]
            return True, evals
        for k in range(om.shape[0]):
            om_keep[k] = om[k]
        _point(M, P, S, yt, spd, yaw, om, _TRUE, ct, jct, W)
        evals += 1 + n_att
        cost_t = 0.0
        for k in range(mc):
            cost_t += ct[k] * ct[k]
        if cost_t < cost:
            # a step that lowers |c| is taken; the trust box grows after a step that reached it
            for i in range(n):
                y[i] = yt[i]
                for k in range(mc):
                    jc[i, k] = jct[i, k]
            for k in range(mc):
                c[k] = ct[k]
            cost = cost_t
            if dmax >= 0.5 * delta:
                delta = min(2.0 * delta, S.canonical_trust)
            cmax = 0.0
            for k in range(mc):
                if abs(c[k]) > cmax:
                    cmax = abs(c[k])
            if cmax <= S.canonical_residual:
                return True, evals
        else:
            for k in range(om.shape[0]):
                om[k] = om_keep[k]
            delta = 0.25 * dmax
            if delta <= S.canonical_step:
                return True, evals
    return False, evals


def _project_kernel(M, P, S, y0, speeds, yaw, y_out, acc_out, conv_out):
    """:func:`_project_row` of every row of y0; returns the evaluations spent."""
    (lo, hi, weights, w3, n_ch, n_att, tol, current_limit_A) = P     # TrimArrays field order (tested)
    n_p = current_limit_A.shape[0]
    n = n_ch + n_att
    X = _project_work(n_p, n_ch, n)
    y = np.empty(n)
    evals = 0
    for r in range(y0.shape[0]):
        for k in range(n):
            y[k] = y0[r, k]
        ok, ev = _project_row(M, P, S, y, speeds[r], yaw[r], X)
        evals += ev
        for k in range(n):
            y_out[r, k] = y[k]
        for k in range(6):
            acc_out[r, k] = X[1][k]
        conv_out[r] = ok
    return evals


def _chain_kernel(M, P, S, y_inc, trimmed, limits_before, seeds, has_seed, root, speeds, yaw, y_out, acc_out, how):
    """The canonical round of one pass (speeds ascending): each trimmed speed projected from its
    seed (if given) or ``root``, failing that from the canonical trim of the speed before it,
    failing that from the rounds' trim ``y_inc``. A projection counts
    when it ends at a trim (max |acc| ≤ tol; where the controls saturate that is the least-squares
    point in the bounds, not a zero of the accelerations) with every motor current within its
    limit, or the rounds' trim was over a limit too. ``how`` (S,): 0 the rounds' trim kept, 1 projected from
    the chain, 2 from the rounds' trim. Returns the evaluations spent."""
    (lo, hi, weights, w3, n_ch, n_att, tol, current_limit_A) = P     # TrimArrays field order (tested)
    n_p = current_limit_A.shape[0]
    n = n_ch + n_att
    X = _project_work(n_p, n_ch, n)
    cur = X[0][4]
    y = np.empty(n)
    prev = np.empty(n)
    have_prev = False
    evals = 0
    for i in range(speeds.shape[0]):
        for k in range(n):
            y_out[i, k] = y_inc[i, k]
        for k in range(6):
            acc_out[i, k] = np.nan
        how[i] = 0
        if not trimmed[i]:
            have_prev = False
            continue
        for attempt in range(3):
            if attempt == 1 and not have_prev:
                continue
            for k in range(n):
                if attempt == 0:
                    y[k] = seeds[i, k] if has_seed[i] else root[k]
                elif attempt == 1:
                    y[k] = prev[k]
                else:
                    y[k] = y_inc[i, k]
            _, ev = _project_row(M, P, S, y, speeds[i], yaw[i], X)
            evals += ev
            # a motor is off at uc = 0 and draws its idle current at any uc > 0: a channel the
            # projection drives towards 0 is switched off (else |c| alone decides between ~1e-9
            # and 0, and the idle currents with it)
            snapped = False
            for k in range(n_ch):
                if 0.0 < y[k] <= S.canonical_off:
                    y[k] = 0.0
                    snapped = True
            if snapped:
                _point(M, P, S, y, speeds[i], yaw[i], X[0][2], _TRUE, X[1], X[2], X[0])
                evals += 1 + n_att
            amax = 0.0
            for k in range(6):
                if abs(X[1][k]) > amax:
                    amax = abs(X[1][k])
            within = True
            for k in range(n_p):
                if cur[k] > current_limit_A[k]:
                    within = False
            if amax <= tol and (within or not limits_before[i]):
                for k in range(n):
                    y_out[i, k] = y[k]
                for k in range(6):
                    acc_out[i, k] = X[1][k]
                how[i] = 1 if attempt < 2 else 2
                break
        # the next speed continues from this trim if it came from a fixed start and is on the
        # manifold: a least-squares point of saturated controls (|acc| > 0) need not be unique,
        # and the rounds' trim depends on the last bits, so the chain restarts instead
        on = how[i] == 1
        for k in range(6):
            if not abs(acc_out[i, k]) <= S.canonical_chain_acc:
                on = False
        if on:
            for k in range(n):
                prev[k] = y_out[i, k]
        have_prev = on
    return evals


if AVAILABLE:  # pragma: no branch - depends on the environment
    from numba import njit as _njit

    _jit = _njit(cache=True, fastmath=False, nogil=True)
    _gradient = _jit(_gradient)
    _box_min_norm = _jit(_box_min_norm)
    _point = _jit(_point)
    _point_work = _jit(_point_work)
    _project_work = _jit(_project_work)
    _project_row = _jit(_project_row)
    _project_kernel = _jit(_project_kernel)
    _chain_kernel = _jit(_chain_kernel)



def box_min_norm(jac, c, dg, rho, lo, hi):
    """argmin ½dᵀ diag(dg) d + ½ρ|c + jac·d|² over lo ≤ d ≤ hi (lo ≤ 0 ≤ hi): the kernel's step."""
    jac, c, dg = _f64(jac), _f64(c), _f64(dg)
    m, n = jac.shape
    d = np.empty(n)
    _box_min_norm(jac, c, dg, float(rho), _f64(lo), _f64(hi), d, np.empty(n, dtype=np.int8), np.empty((m, m)),
                  np.empty(m), np.empty(m), np.empty(m), np.empty(n), np.empty(n), np.empty(n))
    return d


def canonical_chain(M, P: TrimArrays, S, y_inc, trimmed, limits_before, seeds, root, speeds, yaw):
    """The canonical round of one pass (:func:`_chain_kernel`); ``seeds`` (S, n) or None (rows with
    a NaN unused). Returns ``(y (S, n), acc (S, 6), how (S,), evaluations)``."""
    y_inc = _f64(y_inc)
    count, n = y_inc.shape
    if seeds is None:
        seeds = np.full((count, n), np.nan)
    seeds = _f64(seeds)
    has_seed = np.all(np.isfinite(seeds), axis=1)
    y = np.empty((count, n))
    acc = np.empty((count, 6))
    how = np.empty(count, dtype=np.int8)
    evals = _chain_kernel(M, P, S, y_inc, np.ascontiguousarray(trimmed, dtype=np.bool_),
                          np.ascontiguousarray(limits_before, dtype=np.bool_),
                          np.ascontiguousarray(np.where(has_seed[:, None], seeds, 0.0)), has_seed, _f64(root),
                          _f64(speeds), _f64(yaw), y, acc, how)
    return y, acc, how, int(evals)


def project_batch(M, P: TrimArrays, S, y0, speeds, yaw):
    """Every row of y0 (B, n) projected onto its trim manifold (:func:`_project_row`)."""
    y0 = _f64(y0)
    count, n = y0.shape
    y = np.empty((count, n))
    acc = np.empty((count, 6))
    conv = np.empty(count, dtype=np.bool_)
    evals = _project_kernel(M, P, S, y0, _f64(speeds), _f64(yaw), y, acc, conv)
    return y, acc, conv, int(evals)
