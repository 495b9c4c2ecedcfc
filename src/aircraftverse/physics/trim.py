"""Trim: find controls and attitude with zero body accelerations, for a sweep of speeds.

A *trim pass* (fdm-spec §1.8) sweeps the forward speed V = 0…50 m/s. The unknowns are every
control channel ``uc ∈ [0, 1]`` and the pitch θ (straight, level flight) or the roll φ and pitch θ
(steady turn of radius R, world yaw rate V/R). The residual vector is

``z = (w1·U̇, w1·V̇, w1·Ẇ, w2·Ṗ, w2·Q̇, w2·Ṙ, w3·√P_1, …, w3·√P_Np)``

with the weights (1, 1, 1e-4) and P_i the electrical power of motor i, so that Σz² is the squared
acceleration plus a tiny power penalty that picks one solution for over-actuated aircraft. A speed
is *trimmed* when max |acceleration| ≤ 0.01.

Two solvers:

* ``"fast"`` (default): a batched, bounded (projected) Levenberg–Marquardt on all speeds at once.
  The Jacobian columns of the control channels are analytic (implicit derivative of the motor
  torque balance; each throttle acts only on its own rotors, each wing channel through dα_e/duc),
  the attitude columns are forward differences in the same vectorised call; motor speeds are
  warm-started from the previous iterate. Rejected steps near a trim get a second-order
  correction (a minimum-norm Gauss–Newton step back onto the curved trim manifold). A start
  stops when converged, at a local minimum, or when it no longer makes progress far from a trim.
  Then warm starts from converged neighbouring speeds, restarts from the original's start points
  for the open speeds within 5 m/s of the trimmed envelope (all speeds when nothing trimmed;
  every 4th farther out, and continuation again from what they find), a
  smoothing round (neighbours' trims, skipping those on the same branch), a minimax round at the
  envelope's edge, and a limit round. Every start is judged by one score (the residual with the
  pull below; converged beats open, then within the motor limits beats over them, then the
  lower score). For over-actuated
  aircraft the force balance leaves a family of trims; the original's simplex stops anywhere in
  it, in practice close to its start uc = 0.5 (its power penalty is far too weak to move it). The
  fast solver therefore adds ``0.02·(uc − 0.5)`` for every channel to the residuals and solves to
  convergence: the trim nearest the original's start. That pull is dropped for a start that
  stops short of a trim (max |acc| < 2: saturated controls, or a dead end of the trim family
  such as design_12 at 18 m/s), and its accelerations over
  tolerance are weighted up (towards the max-norm trim criterion). The limit round: a trim with
  a motor over min(I_max, P_max/V_batt) is moved, by a hinge residual, to a member of its
  family within the limits where there is one (and from there to its neighbours). (A pure
  minimum-power trim uses the wing flaps of the SwRI example as lift devices and needs 5–10 %
  less power than the original between 20 and 30 m/s; see docs/physics.md.)
* ``"reference"``: the original procedure — Nelder–Mead (reflection 1, contraction 0.5,
  expansion 2, ≤ 2000 iterations, stop when 2|f_hi − f_lo|/(|f_hi| + |f_lo| + 1) ≤ 1e-10) with up
  to 7 passes from scratch at each speed (uc = 0.5, θ = 0, steps +0.1; uc = 0.3, steps +0.4;
  uc = 0.7, θ = 0.5, steps −0.4; then restarts from the best point with ±0.1 steps), and the
  out-of-bounds cost 1e7 on every residual. The speeds are independent, so they are run in lock
  step as one batch (this changes nothing in the algorithm).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Literal, Optional

import numpy as np

from . import _kernels
from .dynamics import dynamics_of

__all__ = ["TrimProblem", "TrimSolution", "solve_pass", "SolverName"]

logger = logging.getLogger(__name__)
logger.addHandler(logging.NullHandler())

SolverName = Literal["fast", "reference"]


@dataclass
class TrimSolution:
    """Raw result of one trim pass (one row per speed).

    Attributes
    ----------
    speeds
        (S,) forward speeds [m/s].
    y
        (S, n) solution vectors ``[uc..., θ(, φ)]`` [-, rad].
    acc
        (S, 6) accelerations at the solution [m/s^2, rad/s^2].
    cost
        (S,) Σz² [-].
    converged
        (S,) bool, max |acc| ≤ tolerance.
    evaluations
        Number of single-case model evaluations spent [-].
    """

    speeds: np.ndarray
    y: np.ndarray
    acc: np.ndarray
    cost: np.ndarray
    converged: np.ndarray
    evaluations: int


class TrimProblem:
    """The residual function of one pass (straight or turning) for a batch of speeds.

    Parameters
    ----------
    model
        :class:`~aircraftverse.physics.model.AircraftModel`.
    radius_m
        Turn radius (positive clockwise seen from above) or None for straight flight [m].
    """

    def __init__(self, model, radius_m: Optional[float] = None):
        self.model = model
        self.dyn = dynamics_of(model)
        s = model.settings
        self.settings = s
        self.radius = radius_m
        self.turning = radius_m is not None
        self.n_ch = self.dyn.n_controls
        self.n = self.n_ch + (2 if self.turning else 1)
        self.n_prop = self.dyn.rotors.n
        self.m = 6 + self.n_prop
        lo = np.zeros(self.n)
        hi = np.ones(self.n)
        lo[self.n_ch], hi[self.n_ch] = -s.max_pitch_rad, s.max_pitch_rad
        if self.turning:
            lo[self.n_ch + 1], hi[self.n_ch + 1] = -s.max_roll_rad, s.max_roll_rad
        self.lo, self.hi = lo, hi
        w1, w2, w3 = s.residual_weights
        self.weights = np.array([w1, w1, w1, w2, w2, w2])
        self.w3 = w3
        self.tol = s.acceleration_tolerance
        self.evaluations = 0
        #: channels pulled towards the original's start value 0.5 by the fast solver (all of them)
        self.surface_channels = np.arange(self.n_ch, dtype=np.intp)
        rs = self.dyn.rotors
        with np.errstate(divide="ignore"):
            p_lim = np.where(rs.p_max > 0, rs.p_max / self.dyn.prop_voltage, np.inf)
        #: motor-current limit of the warning rules (fdm-spec §1.8), min(I_max, P_max/V_batt) [A]
        self.current_limit = np.minimum(rs.i_max, p_lim)
        axis = self.dyn.rotors.axis.sum(axis=0)
        #: pitch at which the summed thrust axis points up (0 for multirotors, π/2 for tail-sitters)
        self.theta_hover = float(np.clip(np.arctan2(axis[0], -axis[2]), -s.max_pitch_rad, s.max_pitch_rad))

    def yaw_rate(self, speeds):
        """World yaw rate V/R of each speed (0 in straight flight) [rad/s]."""
        speeds = np.asarray(speeds, dtype=float)
        return speeds / self.radius if self.turning else np.zeros_like(speeds)

    def split(self, y):
        """``(uc, θ, φ)`` of solution vectors (B, n)."""
        uc = y[:, : self.n_ch]
        theta = y[:, self.n_ch]
        phi = y[:, self.n_ch + 1] if self.turning else np.zeros(y.shape[0])
        return uc, theta, phi

    def residuals(self, y, speeds, *, omega_guess=None, newton_iterations=8, power_offset_w=1.0, surface_weight=0.0,
                  currents=False):
        """Residual vectors z (B, m [+ surfaces]), accelerations (B, 6) and motor speeds (B, Np).

        ``power_offset_w`` adds a constant to every motor power under the square root (1 W in the
        fast solver so that √P stays differentiable at 0; the minimiser of Σz² is unchanged).
        ``surface_weight`` > 0 appends ``surface_weight·(uc − 0.5)`` for every channel (the fast
        solver's preference for the trim nearest the original's start point uc = 0.5).
        ``currents`` also returns the motor currents (B, Np) last.
        """
        uc, theta, phi = self.split(y)
        speeds = np.asarray(speeds, dtype=float)
        out = self.dyn.evaluate(uc, theta, phi, speeds, self.yaw_rate(speeds), omega_guess=omega_guess,
                                newton_iterations=newton_iterations, currents=currents)
        acc, power, omega = out[:3]
        self.evaluations += y.shape[0]
        extra = self.surface_channels.size if surface_weight > 0 else 0
        z = np.empty((y.shape[0], self.m + extra))
        z[:, :6] = acc * self.weights
        z[:, 6 : self.m] = self.w3 * np.sqrt(np.abs(power) + power_offset_w)
        if extra:
            z[:, self.m :] = surface_weight * (uc[:, self.surface_channels] - 0.5)
        return (z, acc, omega, out[3]) if currents else (z, acc, omega)

    def score(self, y, speeds):
        """The fast solver's uniform comparison of solutions y (B, n).

        Returns ``(cost, acc, within)``: Σz² of :meth:`residuals` with the pull towards uc = 0.5
        (weight SURFACE_WEIGHT) and the 1 W power offset, the accelerations (B, 6), and whether
        every motor current is within the warning limit min(I_max, P_max/V_batt) (B,).
        """
        z, acc, _, current = self.residuals(y, speeds, surface_weight=SURFACE_WEIGHT, currents=True)
        return np.einsum("bm,bm->b", z, z), acc, np.all(current <= self.current_limit, axis=1)

    def full(self, y, speeds):
        """The full evaluation dict of :meth:`Dynamics.evaluate` at solutions y."""
        uc, theta, phi = self.split(y)
        return self.dyn.evaluate(uc, theta, phi, np.asarray(speeds, float), self.yaw_rate(speeds), full=True)

    def start(self, count, uc=0.5, theta=0.0, phi=0.0):
        """(count, n) start vectors."""
        y = np.full((count, self.n), float(uc))
        y[:, self.n_ch] = theta
        if self.turning:
            y[:, self.n_ch + 1] = phi
        return y


# ---------------------------------------------------------------------- fast solver


#: weight of (uc − 0.5) of every channel in the fast solver's residuals [-]
SURFACE_WEIGHT = 2e-2
#: a trimmed start stops when one step lowers its cost by less than this fraction [-]
SETTLE_GAIN = 1e-4
#: weight of the motor-current limit residual of the fast solver's limit round [-]
LIMIT_WEIGHT = 1.0
#: the limit residual starts at this fraction of the motor-current limit [-]
LIMIT_MARGIN = 0.98
#: LM iteration limit of the rounds after the first (starts from neighbouring trims, restarts) [-]
LATER_ITERATIONS = 20
#: a start that stops short of a trim with max |acc| below this drops the pull towards uc = 0.5 [-]
RELEASE_ACC = 2.0
#: the smoothing round skips a neighbour's trim closer than this (max-norm) to a speed's own [-, rad]
SMOOTH_SAME_BRANCH = 0.05
#: restarts at every open speed at most this far from a trimmed one (when there is one) [m/s]
RESTART_WINDOW = 5.0
#: ... and at every RESTART_STRIDE-th open speed farther out [-]
RESTART_STRIDE = 4
#: Newton steps of the motor-speed solve from the previous iterate's speeds [-]
NEWTON_WARM = 2


def _jacobian_batch(problem: TrimProblem, y, speeds, omega_guess, *, step=1e-6, surface_weight=SURFACE_WEIGHT, power_offset_w=1.0,
                    acc_weight=None, limit_weight=None):
    """Residuals z (B, M), Jacobian transposed Jᵀ (B, n, M), accelerations (B, 6) and ω (B, Np).

    The control columns are analytic (:meth:`Dynamics.evaluate` with ``jacobian``); the attitude
    columns (θ, and φ in a turn) are forward differences, evaluated in the same batched call.
    """
    b, n = y.shape
    n_ch, n_att, m = problem.n_ch, n - problem.n_ch, problem.m
    h = np.where(y[:, n_ch:] + step > problem.hi[n_ch:], -step, step)       # (b, n_att)
    yb = np.repeat(y[None], 1 + n_att, axis=0)                              # (1 + n_att, b, n)
    for k in range(n_att):
        yb[1 + k, :, n_ch + k] += h[:, k]
    yb = yb.reshape(-1, n)
    spd = np.tile(speeds, 1 + n_att)
    og = None if omega_guess is None else np.tile(omega_guess, (1 + n_att, 1))
    uc, theta, phi = problem.split(yb)
    limits = limit_weight is not None
    res = problem.dyn.evaluate(
        uc, theta, phi, spd, problem.yaw_rate(spd), omega_guess=og, newton_iterations=8 if og is None else NEWTON_WARM,
        jacobian="current" if limits else True,
    )
    acc, power, omega, dacc, dpow = res[:5]
    problem.evaluations += yb.shape[0]
    sw = np.broadcast_to(np.asarray(surface_weight, dtype=float), (b,))     # per-row weight
    aw = problem.weights if acc_weight is None else acc_weight * problem.weights  # (6,) or (b, 6)
    extra = problem.surface_channels.size
    n_lim = problem.n_prop if limits else 0
    root = np.sqrt(np.abs(power) + power_offset_w)
    z = np.empty((yb.shape[0], m + extra + n_lim))
    z[:, :6] = acc * (aw if aw.ndim == 1 else np.tile(aw, (1 + n_att, 1)))
    z[:, 6:m] = problem.w3 * root
    if extra:
        z[:, m : m + extra] = np.tile(sw, 1 + n_att)[:, None] * (uc[:, problem.surface_channels] - 0.5)
    if limits:
        # hinge on the motor-current limits of the warning rules: I ≤ min(I_max, P_max/V_batt)
        lw = np.broadcast_to(np.asarray(limit_weight, dtype=float), (b,))
        excess = res[5] / problem.current_limit - LIMIT_MARGIN
        over = excess > 0.0
        z[:, m + extra:] = np.tile(lw, 1 + n_att)[:, None] * np.where(over, excess, 0.0)
    jt = np.zeros((b, n, m + extra + n_lim))
    jt[:, :n_ch, :6] = np.swapaxes(dacc[:b], 1, 2) * (aw if aw.ndim == 1 else aw[:, None, :])
    jt[:, :n_ch, 6:m] = np.swapaxes(dpow[:b] * (problem.w3 * 0.5 * np.sign(power[:b]) / root[:b])[:, :, None], 1, 2)
    if extra:
        jt[:, problem.surface_channels, m + np.arange(extra)] = sw[:, None]
    if limits:
        dl = res[6][:b] * (np.where(over[:b], lw[:, None], 0.0) / problem.current_limit)[:, :, None]
        jt[:, :n_ch, m + extra:] = np.swapaxes(dl, 1, 2)
    z3 = z.reshape(1 + n_att, b, -1)
    jt[:, n_ch:, :] = np.swapaxes((z3[1:] - z3[:1]) / h.T[:, :, None], 0, 1)
    return z3[0], jt, acc[:b], omega[:b]


def _lm_batch(problem: TrimProblem, y0, speeds, *, max_iter=40, hopeless_gain=0.02, hopeless_after=3, settle_gain=SETTLE_GAIN, soc_acc=0.1, release_acc=RELEASE_ACC, limit_weight=None):
    """Bounded Levenberg–Marquardt on many speeds at once; returns (y, acc, cost).

    With the compiled kernel available (:mod:`._kernels`, numba) the same algorithm runs one
    start at a time in compiled code (same results to rounding)."""
    if problem.dyn.use_kernel and _kernels.AVAILABLE and problem.surface_channels.size == problem.n_ch:
        return _kernels.lm_batch(problem, y0, speeds, max_iter=max_iter, hopeless_gain=hopeless_gain, hopeless_after=hopeless_after,
                                 settle_gain=settle_gain, soc_acc=soc_acc, release_acc=release_acc, limit_weight=limit_weight,
                                 surface_weight=SURFACE_WEIGHT)
    lo, hi = problem.lo, problem.hi
    s_count, n = y0.shape
    y = np.clip(y0, lo, hi)
    eye = np.eye(n)

    sw = np.full(s_count, SURFACE_WEIGHT)
    m = problem.m

    aw = np.ones((s_count, 6))   # extra weights of the accelerations (raised on a released start)

    def eval_jac(y, spd, og, rows):
        return _jacobian_batch(problem, y, spd, og, surface_weight=sw[rows], acc_weight=aw[rows], limit_weight=limit_weight)

    z, jt, acc, om = eval_jac(y, speeds, None, slice(None))
    cost = np.einsum("bm,bm->b", z, z)
    lam = np.full(s_count, 1e-3)
    active = np.ones(s_count, dtype=bool)
    tol_done = 0.05 * problem.tol
    slow = np.zeros(s_count, dtype=int)   # consecutive iterations without real progress
    for _ in range(max_iter):
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        a = jt[idx] @ np.swapaxes(jt[idx], 1, 2)
        g = np.einsum("bnm,bm->bn", jt[idx], z[idx])
        diag = np.einsum("bii->bi", a)
        damped = a + (lam[idx, None] * (diag + 1e-9 * (1.0 + diag.max(axis=1, keepdims=True))))[:, :, None] * eye
        # projected step: a variable on a bound that the gradient pushes outwards stays there
        yi = y[idx]
        fixed = ((yi <= lo + 1e-12) & (g > 0.0)) | ((yi >= hi - 1e-12) & (g < 0.0))
        if fixed.any():
            free = (~fixed).astype(float)
            damped = damped * free[:, :, None] * free[:, None, :] + fixed[:, :, None] * eye
            g = g * free
        try:
            delta = -np.linalg.solve(damped, g[:, :, None])[:, :, 0]
        except np.linalg.LinAlgError:
            delta = -g / (np.einsum("bii->bi", damped) + 1e-12)
        yt = np.clip(y[idx] + delta, lo, hi)
        # reduction of Σz² predicted by the linear model of the (clipped) step
        zlin = z[idx] + np.einsum("bnm,bn->bm", jt[idx], yt - y[idx])
        predicted = cost[idx] - np.einsum("bm,bm->b", zlin, zlin)
        zt, jtt, acct, omt = eval_jac(yt, speeds[idx], om[idx], idx)
        ct = np.einsum("bm,bm->b", zt, zt)
        # second-order correction: near a trim a rejected step usually left the curved trim
        # manifold; pull it back with a minimum-norm Gauss-Newton step on the accelerations
        # (Jacobian of the trial point) and try again
        soc = (ct >= cost[idx]) & (np.abs(acc[idx]).max(axis=1) <= soc_acc)
        if soc.any():
            ks = np.flatnonzero(soc)
            at = jtt[ks, :, :6]                                         # (k, n, 6) = Aᵀ
            aat = np.swapaxes(at, 1, 2) @ at                            # (k, 6, 6)
            mu = 1e-12 * (1.0 + np.einsum("bii->b", aat))
            w = np.linalg.solve(aat + mu[:, None, None] * np.eye(6), zt[ks, :6, None])
            yc = np.clip(yt[ks] - (at @ w)[:, :, 0], lo, hi)
            zc, jc, accc, omc = eval_jac(yc, speeds[idx[ks]], omt[ks], idx[ks])
            cc = np.einsum("bm,bm->b", zc, zc)
            better = cc < ct[ks]
            kb = ks[better]
            yt[kb], zt[kb], jtt[kb], acct[kb], omt[kb], ct[kb] = yc[better], zc[better], jc[better], accc[better], omc[better], cc[better]
        ok = ct < cost[idx]
        gain = cost[idx] - ct
        acc_idx = idx[ok]
        y[acc_idx], z[acc_idx], jt[acc_idx], acc[acc_idx], om[acc_idx] = yt[ok], zt[ok], jtt[ok], acct[ok], omt[ok]
        cost[acc_idx] = ct[ok]
        lam[idx] = np.where(ok, np.maximum(lam[idx] * 0.2, 1e-12), lam[idx] * 10.0)
        amax = np.abs(acc[idx]).max(axis=1)
        small_acc = amax <= tol_done
        # converged: a trim whose step gained (or, at the minimum, could gain) almost nothing,
        # or any local minimum of Σz² (the linear model predicts no gain at all)
        tiny = predicted <= settle_gain * cost[idx]
        settled = ((amax <= problem.tol) & ((ok & (gain <= settle_gain * ct)) | tiny)) | (predicted <= 1e-12 * cost[idx])
        stalled = lam[idx] > 1e8
        stuck = ~ok & small_acc & (lam[idx] > 1e3)
        # far from a trim and no longer making progress: give up on this start
        far = np.abs(acc[idx]).max(axis=1) > problem.tol
        slow[idx] = np.where(far & (np.maximum(gain, 0.0) < hopeless_gain * cost[idx]), slow[idx] + 1, 0)
        hopeless = slow[idx] >= hopeless_after
        done = settled | stalled | stuck | hopeless
        # the pull towards uc = 0.5 must not prevent a trim: a start that stops close to one
        # (typically with saturated controls) drops it and goes on
        release = done & (amax > problem.tol) & (amax < release_acc) & (sw[idx] > 0)
        if release.any():
            ri = idx[release]
            sw[ri] = 0.0
            z[ri, m : m + problem.n_ch] = 0.0
            jt[ri, :, m : m + problem.n_ch] = 0.0
            # towards the max-norm criterion of a trim: weight up the accelerations over tolerance
            f = np.where(np.abs(acc[ri]) > problem.tol, 4.0, 1.0)
            aw[ri] *= f
            z[ri, :6] *= f
            jt[ri, :, :6] *= f[:, None, :]
            cost[ri] = np.einsum("bm,bm->b", z[ri], z[ri])
            lam[ri] = 1e-3
            slow[ri] = 0
            done &= ~release
        active[idx[done]] = False
    return y, acc, cost


def _fast_pass(problem: TrimProblem, speeds, seeds=None) -> TrimSolution:
    speeds = np.asarray(speeds, dtype=float)
    s_count = speeds.size
    tol = problem.tol
    best_y = problem.start(s_count)
    best_acc = np.full((s_count, 6), np.inf)
    best_cost = np.full(s_count, np.inf)

    best_ok = np.zeros(s_count, dtype=bool)    # within the motor limits (meaningful when converged)

    def absorb(idx, y, acc, cost, ok):
        # a converged trim beats an open one, a trim within the motor limits one over them,
        # then the lower (uniformly weighted) cost wins
        conv_new = np.abs(acc).max(axis=1) <= tol
        conv_old = np.abs(best_acc[idx]).max(axis=1) <= tol
        ok_new, ok_old = ok | ~conv_new, best_ok[idx] | ~conv_old
        better = (conv_new & ~conv_old) | ((conv_new == conv_old) & ((ok_new & ~ok_old)
                                                                     | ((ok_new == ok_old) & (cost < best_cost[idx]))))
        sel = idx[better]
        best_y[sel], best_acc[sel], best_cost[sel], best_ok[sel] = y[better], acc[better], cost[better], ok[better]

    def converged():
        return np.abs(best_acc).max(axis=1) <= tol

    idx_all = np.arange(s_count)

    def run(idx, y0, max_iter=LATER_ITERATIONS):
        y, _, _ = _lm_batch(problem, y0, speeds[idx], max_iter=max_iter)
        # starts end with different residual weights (a released start has no pull towards 0.5):
        # compare them all by the same score
        cost, acc, ok = problem.score(y, speeds[idx])
        absorb_many(idx, y, acc, cost, ok)

    def absorb_many(idx, y, acc, cost, ok):
        # rows may repeat a speed: absorb them one start at a time
        order = np.argsort(idx, kind="stable")
        idx, y, acc, cost, ok = idx[order], y[order], acc[order], cost[order], ok[order]
        first = np.r_[True, idx[1:] != idx[:-1]]
        while idx.size:
            absorb(idx[first], y[first], acc[first], cost[first], ok[first])
            idx, y, acc, cost, ok = idx[~first], y[~first], acc[~first], cost[~first], ok[~first]
            first = np.r_[True, idx[1:] != idx[:-1]] if idx.size else first[:0]

    # round 1: every speed from a start with the thrust pointing up, and a nose-down variant
    th0 = problem.theta_hover
    starts = [(0.5, th0), (0.5, th0 - 0.6 * np.sign(th0 if th0 else 1.0))]
    rows0 = [idx_all] * len(starts)
    y_starts = [problem.start(s_count, u, t) for u, t in starts]
    if seeds is not None:
        # extra starts given per speed (a turning pass: the straight trims of the same speeds)
        seeds = np.asarray(seeds, dtype=float)
        ok = np.all(np.isfinite(seeds), axis=1)
        rows0.append(idx_all[ok])
        y_starts.append(np.clip(seeds[ok], problem.lo, problem.hi))
    run(np.concatenate(rows0), np.concatenate(y_starts), max_iter=40)

    def continuation():
        # every open speed starts from the nearest converged speed(s), while that helps
        for _ in range(8):
            conv = converged()
            open_idx = np.flatnonzero(~conv)
            if open_idx.size == 0 or not conv.any():
                return
            conv_idx = np.flatnonzero(conv)
            rows, y0 = [], []
            for i in open_idx:
                below = conv_idx[conv_idx < i]
                above = conv_idx[conv_idx > i]
                for j in ((below[-1],) if below.size else ()) + ((above[0],) if above.size else ()):
                    rows.append(i)
                    y0.append(best_y[j])
            before = conv.sum()
            run(np.array(rows), np.array(y0))
            if converged().sum() == before:
                return

    continuation()
    # restarts from the original's start points: every open speed near the trimmed envelope (all
    # of them when nothing trimmed yet), and every RESTART_STRIDE-th one farther out; an island of
    # trims found there is filled in by continuation
    conv = converged()
    open_idx = np.flatnonzero(~conv)
    if conv.any() and open_idx.size:
        gap = np.abs(speeds[open_idx, None] - speeds[None, conv]).min(axis=1)
        pick = gap <= RESTART_WINDOW
        pick[np.flatnonzero(~pick)[::RESTART_STRIDE]] = True
        open_idx = open_idx[pick]
    if open_idx.size:
        before = conv.sum()
        extra = [(0.3, 0.0), (0.7, 0.5), (0.7, -0.5), (0.9, 0.2)]
        run(np.concatenate([open_idx] * len(extra)), np.concatenate([problem.start(open_idx.size, u, t) for u, t in extra]))
        if converged().sum() > before:
            continuation()
    # smoothing: the cost has local minima (wing stall); every speed tries its neighbours' trims.
    # A neighbour's trim close to this speed's own (same branch) would only lead back to it,
    # and the second sweep tries only the neighbours that changed in the first.
    changed = np.ones(s_count, dtype=bool)
    for _ in range(2):
        conv = converged()
        rows, y0 = [], []
        for i in range(s_count):
            for j in (i - 1, i + 1):
                if (0 <= j < s_count and conv[j] and changed[j]
                        and not (conv[i] and np.abs(best_y[j] - best_y[i]).max() < SMOOTH_SAME_BRANCH)):
                    rows.append(i)
                    y0.append(best_y[j])
        if not rows:
            break
        before_y = best_y.copy()
        before = best_cost.copy()
        run(np.array(rows), np.array(y0))
        # a real change: the cost fell by more than 0.1 %, or it rose (the ranking puts a new
        # convergence or a trim within the motor limits before the cost)
        moved = np.any(best_y != before_y, axis=1)
        changed = moved & ((best_cost < before * (1 - 1e-3)) | (best_cost > before))
        if not changed.any():
            break
    _minimax_round(problem, speeds, best_y, best_acc, best_cost, tol)
    _limit_round(problem, speeds, best_y, best_acc, best_cost, tol)
    return TrimSolution(speeds, best_y, best_acc, best_cost, converged(), problem.evaluations)


#: open speeds whose best max |acc| is below this get the minimax round [m/s^2, rad/s^2]
MINIMAX_ACC = 0.1
#: iterations of the minimax round [-]
MINIMAX_ITERATIONS = 6


def _minimax_round(problem: TrimProblem, speeds, best_y, best_acc, best_cost, tol):
    """Open speeds close to a trim: minimise max |acc| (the trim criterion) directly.

    Least squares is the wrong criterion where the controls saturate: the trim test is
    max |acc| ≤ tol, and a bounded least-squares minimum can miss it although a feasible point
    exists (design_2 turning at 4 m/s: LM stops at 0.015–0.08, the minimax optimum is 0.004–0.006).
    Sequential linear programming: minimise t subject to |acc + J·d| ≤ t, the bounds, and a
    trust region |d| ≤ Δ (halved on a rejected step); each LP is a small dense simplex
    (:func:`._kernels.minimax_step`, ≈5 µs compiled). In place on best_*.
    """
    amax = np.abs(best_acc).max(axis=1)
    conv = amax <= tol
    # only at the edge of the trimmed envelope (a converged neighbour): that is where the
    # controls saturate, and one LP per speed and iteration is not cheap
    edge = np.zeros_like(conv)
    edge[1:] |= conv[:-1]
    edge[:-1] |= conv[1:]
    idx = np.flatnonzero(~conv & edge & (amax < MINIMAX_ACC))
    if idx.size == 0:
        return
    y = best_y[idx].copy()
    spd = speeds[idx]
    cur = amax[idx].copy()
    delta = np.full(idx.size, 0.05)
    live = np.ones(idx.size, dtype=bool)
    _, jt, acc, om = _jacobian_batch(problem, y, spd, None, surface_weight=0.0)
    for _ in range(MINIMAX_ITERATIONS):
        rows = np.flatnonzero(live)
        if rows.size == 0:
            break
        trial = y[rows].copy()
        for k, r in enumerate(rows):
            jac = jt[r, :, :6].T / problem.weights[:, None]                   # (6, n)
            lo = np.maximum(problem.lo - y[r], -delta[r])
            hi = np.minimum(problem.hi - y[r], delta[r])
            d, _t = _kernels.minimax_step(jac, acc[r], lo, hi)
            if d is not None:
                trial[k] = np.clip(y[r] + d, problem.lo, problem.hi)
        _, jtt, acct, omt = _jacobian_batch(problem, trial, spd[rows], om[rows], surface_weight=0.0)
        new = np.abs(acct).max(axis=1)
        ok = new < cur[rows]
        ri = rows[ok]
        y[ri], jt[ri], acc[ri], om[ri], cur[ri] = trial[ok], jtt[ok], acct[ok], omt[ok], new[ok]
        delta[rows[~ok]] *= 0.5
        live &= (cur > 0.8 * tol) & (delta > 1e-4)
    better = cur < amax[idx]
    sel = idx[better]
    if sel.size:
        cost, a, _ = problem.score(y[better], speeds[sel])
        best_y[sel], best_acc[sel], best_cost[sel] = y[better], a, cost


def _limit_round(problem: TrimProblem, speeds, best_y, best_acc, best_cost, tol):
    """Trims that break a motor limit: look for another trim of the family within the limits.

    The trim of an over-actuated aircraft is a family; the fast solver's pick (nearest uc = 0.5)
    can put one motor over its current or power limit where the family has members within them
    (AircraftVerse design_10 hovers at frac_amp 0.82 in the reference; our first pick has one
    motor at 1.22). A hinge residual on I/I_lim − 0.98 moves the trim inside; the new trim is
    kept only if it is converged and within the limits. (In place on best_*.)
    """
    conv = np.abs(best_acc).max(axis=1) <= tol
    idx = np.flatnonzero(conv)
    if idx.size == 0:
        return
    _, _, within = problem.score(best_y[idx], speeds[idx])
    idx = idx[~within]
    if idx.size == 0:
        return
    over = np.zeros(speeds.size, dtype=bool)
    over[idx] = True
    rows, y0 = idx, best_y[idx].copy()
    for _ in range(4):
        y, _, _ = _lm_batch(problem, y0, speeds[rows], max_iter=LATER_ITERATIONS, limit_weight=LIMIT_WEIGHT)
        cost, acc, within = problem.score(y, speeds[rows])
        ok = (np.abs(acc).max(axis=1) <= tol) & within & over[rows]
        for r, yy, aa, cc in zip(rows[ok], y[ok], acc[ok], cost[ok]):
            if over[r]:
                best_y[r], best_acc[r], best_cost[r] = yy, aa, cc
                over[r] = False
        # continuation: a speed still over its limits starts from its neighbours' new trims
        fixed_now = set(rows[ok].tolist())
        nxt, starts = [], []
        for i in np.flatnonzero(over):
            for j in (i - 1, i + 1):
                if j in fixed_now:
                    nxt.append(i)
                    starts.append(best_y[j])
        if not nxt:
            break
        rows, y0 = np.array(nxt), np.array(starts)


# ---------------------------------------------------------------------- reference solver


def _nm_cost(problem: TrimProblem, y, speeds):
    """Σz² with the original's out-of-bounds rule (1e7 on every residual)."""
    out = (y < problem.lo).any(axis=1) | (y > problem.hi).any(axis=1)
    cost = np.full(y.shape[0], problem.m * problem.settings.out_of_bounds_cost**2)
    acc = np.full((y.shape[0], 6), problem.settings.out_of_bounds_cost)
    inside = ~out
    if inside.any():
        z, a, _ = problem.residuals(y[inside], speeds[inside], power_offset_w=0.0)
        cost[inside] = np.einsum("bm,bm->b", z, z)
        acc[inside] = a
    return cost, acc


def _nelder_mead_batch(problem: TrimProblem, simplex, speeds, *, max_iter=2000, ftol=1e-10):
    """Numerical-Recipes style Nelder–Mead on many independent problems in lock step."""
    s_count, n1, n = simplex.shape
    p = simplex.copy()
    y, _ = _nm_cost(problem, p.reshape(-1, n), np.repeat(speeds, n1))
    y = y.reshape(s_count, n1)
    it = np.zeros(s_count, dtype=int)
    active = np.ones(s_count, dtype=bool)
    rows = np.arange(s_count)

    def amotry(idx, ihi, fac):
        psum = p[idx].sum(axis=1)
        fac1 = (1.0 - fac) / n
        fac2 = fac1 - fac
        ptry = psum * fac1 - p[idx, ihi] * fac2
        ytry, _ = _nm_cost(problem, ptry, speeds[idx])
        better = ytry < y[idx, ihi]
        bi = idx[better]
        p[bi, ihi[better]] = ptry[better]
        y[bi, ihi[better]] = ytry[better]
        return ytry

    while True:
        idx = rows[active]
        if idx.size == 0:
            break
        order = np.argsort(y[idx], axis=1, kind="stable")
        ilo, ihi, inhi = order[:, 0], order[:, -1], order[:, -2]
        ylo, yhi = y[idx, ilo], y[idx, ihi]
        rtol = 2.0 * np.abs(yhi - ylo) / (np.abs(yhi) + np.abs(ylo) + 1.0)
        stop = (rtol <= ftol) | (it[idx] >= max_iter)
        active[idx[stop]] = False
        keep = ~stop
        idx, ilo, ihi, inhi = idx[keep], ilo[keep], ihi[keep], inhi[keep]
        if idx.size == 0:
            break
        it[idx] += 1
        ylo = y[idx, ilo]
        yinhi = y[idx, inhi]
        ytry = amotry(idx, ihi, -1.0)
        expand = ytry <= ylo
        contract = ~expand & (ytry >= yinhi)
        if expand.any():
            amotry(idx[expand], ihi[expand], 2.0)
        if contract.any():
            ci = idx[contract]
            ysave = y[ci, ihi[contract]]
            yc = amotry(ci, ihi[contract], 0.5)
            shrink = yc >= ysave
            if shrink.any():
                si = ci[shrink]
                lo_pts = p[si, ilo[contract][shrink]]
                p[si] = 0.5 * (p[si] + lo_pts[:, None, :])
                yy, _ = _nm_cost(problem, p[si].reshape(-1, n), np.repeat(speeds[si], n1))
                y[si] = yy.reshape(si.size, n1)
    best = np.argmin(y, axis=1)
    return p[rows, best], y[rows, best], it


def _reference_pass(problem: TrimProblem, speeds, *, max_iter=2000, passes=7) -> TrimSolution:
    speeds = np.asarray(speeds, dtype=float)
    s_count, n = speeds.size, problem.n
    best_y = problem.start(s_count)
    best_cost = np.full(s_count, np.inf)
    best_acc = np.full((s_count, 6), np.inf)
    conv = np.zeros(s_count, dtype=bool)
    eye = np.eye(n)
    for k in range(passes):
        idx = np.flatnonzero(~conv)
        if idx.size == 0:
            break
        if k == 0:
            x0, steps = problem.start(idx.size, 0.5, 0.0, 0.0), np.full((idx.size, n), 0.1)
        elif k == 1:
            x0, steps = problem.start(idx.size, 0.3, 0.0, 0.0), np.full((idx.size, n), 0.4)
        elif k == 2:
            x0, steps = problem.start(idx.size, 0.7, 0.5, 0.0), np.full((idx.size, n), -0.4)
        else:
            x0 = best_y[idx].copy()
            steps = np.where(x0 > problem.hi - 0.1, -0.1, 0.1)
        simplex = np.repeat(x0[:, None, :], n + 1, axis=1)
        simplex[:, 1:, :] += eye[None] * steps[:, None, :]
        y, cost, _ = _nelder_mead_batch(problem, simplex, speeds[idx], max_iter=max_iter)
        _, acc = _nm_cost(problem, y, speeds[idx])
        better = cost < best_cost[idx]
        sel = idx[better]
        best_y[sel], best_cost[sel], best_acc[sel] = y[better], cost[better], acc[better]
        conv[idx] = np.abs(best_acc[idx]).max(axis=1) <= problem.tol
    return TrimSolution(speeds, best_y, best_acc, best_cost, conv, problem.evaluations)


def solve_pass(model, speeds, *, radius_m: Optional[float] = None, solver: SolverName = "fast", max_iter: int = 2000,
               seeds=None) -> TrimSolution:
    """Trim ``model`` at every speed of ``speeds`` for one pass.

    Parameters
    ----------
    model
        :class:`~aircraftverse.physics.model.AircraftModel`.
    speeds
        (S,) forward speeds [m/s].
    radius_m
        Turn radius for a turning pass, None for straight flight [m].
    solver
        ``"fast"`` or ``"reference"`` (see the module docstring).
    max_iter
        Nelder–Mead iteration limit per pass of the reference solver [-].
    seeds
        Optional (S, n) extra start vectors of the fast solver, one per speed (rows with a NaN
        are skipped); :func:`~aircraftverse.physics.sweep.sweep` passes the straight trims
        (φ = 0) to the turning passes. The reference solver ignores them.

    Returns
    -------
    TrimSolution
    """
    problem = TrimProblem(model, radius_m)
    if solver == "fast":
        return _fast_pass(problem, speeds, seeds)
    if solver == "reference":
        return _reference_pass(problem, speeds, max_iter=max_iter)
    raise ValueError(f"solver must be 'fast' or 'reference', got {solver!r}")
