"""Trim: find controls and attitude with zero body accelerations, for a sweep of speeds.

A *trim pass* (fdm-spec §1.8) sweeps the forward speed V = 0…50 m/s. The unknowns are every
control channel ``uc ∈ [0, 1]`` and the pitch θ (straight, level flight) or the roll φ and pitch θ
(steady turn of radius R, world yaw rate V/R). The residual vector is

``z = (w1·U̇, w1·V̇, w1·Ẇ, w2·Ṗ, w2·Q̇, w2·Ṙ, w3·√P_1, …, w3·√P_Np)``

with the weights (1, 1, 1e-4) and P_i the electrical power of motor i, so that Σz² is the squared
acceleration plus a tiny power penalty that picks one solution for over-actuated aircraft. A speed
is *trimmed* when max |acceleration| ≤ 0.01.

Two solvers:

* ``"fast"`` (default): a bounded (projected) Levenberg–Marquardt from several starts per speed.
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
  less power than the original between 20 and 30 m/s; see docs/physics.md.) Last, the
  **canonical round** (:mod:`._canonical`): which member of a trim family the rounds end at can
  depend on the last bits of the inputs (where a start stopped, which candidate's cost was lower
  by a rounding error), so every trim is replaced by the projection onto the trim manifold of a
  start that does not depend on them — uc = 0.5 at the pitch with the thrust up for the first
  trimmed speed of the straight pass, the straight trim of the same speed for a turn, and then
  the canonical trim of the speed before — with damped minimum-norm steps that converge onto the
  manifold (a 1e-12 perturbation of the inputs moves the labels by ~1e-10). Where that fails
  (not a trim, or over a limit the rounds' trim kept), the rounds' trim is projected instead.
* ``"reference"``: the original procedure — Nelder–Mead (reflection 1, contraction 0.5,
  expansion 2, ≤ 2000 iterations, stop when 2|f_hi − f_lo|/(|f_hi| + |f_lo| + 1) ≤ 1e-10) with up
  to 7 passes from scratch at each speed (uc = 0.5, θ = 0, steps +0.1; uc = 0.3, steps +0.4;
  uc = 0.7, θ = 0.5, steps −0.4; then restarts from the best point with ±0.1 steps), and the
  out-of-bounds cost 1e7 on every residual. The speeds are independent, so they are run in lock
  step as one batch (this changes nothing in the algorithm).

The fast solver's constants are one record, :data:`~aircraftverse.physics.constants.FAST_SOLVER`;
its Levenberg–Marquardt and residual Jacobian run in the compiled kernel (:mod:`._kernels`),
the rounds around them here. :mod:`.oracle` has the numpy counterparts (the tests' oracle), as a
:class:`TrimProblem` subclass that :func:`solve_pass` accepts as ``problem_type``.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Literal, NamedTuple, Optional

import numpy as np

from .. import _libm as libm
from . import _canonical, _kernels
from ._kernels import TrimArrays
from .constants import FAST_SOLVER, FastSolverSettings
from .dynamics import FlightState, dynamics_of

__all__ = ["TrimProblem", "TrimSolution", "Residuals", "Score", "ResidualJacobian", "LMResult", "ProjectionResult",
           "Incumbent",
           "fast_pass", "solve_pass", "solve_problem", "SolverName"]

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


class Residuals(NamedTuple):
    """Residual vectors of a batch of B solution vectors (:meth:`TrimProblem.residuals`)."""

    z: np.ndarray                   #: (B, m [+ n_ch]) [-]
    acc: np.ndarray                 #: (B, 6) [m/s^2, rad/s^2]
    omega_rad_s: np.ndarray         #: (B, Np)
    motor_current_A: np.ndarray     #: (B, Np)


@dataclass(frozen=True)
class Score:
    """The fast solver's uniform comparison of B solution vectors (:meth:`TrimProblem.score`)."""

    cost: np.ndarray                #: (B,) Σz² with the pull and the power offset [-]
    acc: np.ndarray                 #: (B, 6) [m/s^2, rad/s^2]
    within: np.ndarray              #: (B,) every motor current within min(I_max, P_max/V_batt)


@dataclass(frozen=True)
class ResidualJacobian:
    """Residuals and their Jacobian at B points (:meth:`TrimProblem.residual_jacobian`)."""

    z: np.ndarray                   #: (B, M) [-]
    jt: np.ndarray                  #: (B, n, M) Jacobian, transposed
    acc: np.ndarray                 #: (B, 6) [m/s^2, rad/s^2]
    omega_rad_s: np.ndarray         #: (B, Np)


@dataclass(frozen=True)
class ProjectionResult:
    """Where the canonical round's projection ended, per start (:meth:`TrimProblem.project`)."""

    y: np.ndarray                   #: (B, n) [-, rad]
    acc: np.ndarray                 #: (B, 6) [m/s^2, rad/s^2]
    converged: np.ndarray           #: (B,) the steps fell below ``canonical_step``


@dataclass(frozen=True)
class LMResult:
    """Where the fast solver's Levenberg–Marquardt stopped, per start (:meth:`TrimProblem.lm`)."""

    y: np.ndarray                   #: (B, n) [-, rad]
    acc: np.ndarray                 #: (B, 6) [m/s^2, rad/s^2]
    cost: np.ndarray                #: (B,) Σz² with the weights the start ended with [-]


class TrimProblem:
    """The residual function of one pass (straight or turning) for a batch of speeds.

    Parameters
    ----------
    model
        :class:`~aircraftverse.physics.model.AircraftModel`.
    radius_m
        Turn radius (positive clockwise seen from above) or None for straight flight [m].
    solver_settings
        The fast solver's constants (:class:`~aircraftverse.physics.constants.FastSolverSettings`).
    """

    def __init__(self, model, radius_m: Optional[float] = None, solver_settings: FastSolverSettings = FAST_SOLVER):
        self.model = model
        self.dyn = self._dynamics(model)
        s = model.settings
        self.settings = s
        self.solver = solver_settings
        self.radius_m = radius_m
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
        rs = self.dyn.rotors
        with np.errstate(divide="ignore"):
            p_lim = np.where(rs.max_power_W > 0, rs.max_power_W / self.dyn.rotor_voltage_V, np.inf)
        #: motor-current limit of the warning rules (fdm-spec §1.8), min(I_max, P_max/V_batt) [A]
        self.current_limit_A = np.minimum(rs.max_current_A, p_lim)
        axis = rs.axis.sum(axis=0)
        #: pitch at which the summed thrust axis points up (0 for multirotors, π/2 for tail-sitters) [rad]
        self.theta_hover_rad = float(np.clip(libm.arctan2(axis[0], -axis[2]), -s.max_pitch_rad, s.max_pitch_rad))
        #: the pass's constants as the compiled kernel reads them
        self.arrays = TrimArrays(lo=lo, hi=hi, weights=self.weights, w3=float(w3), n_ch=int(self.n_ch),
                                 n_att=int(self.n - self.n_ch), tol=float(self.tol),
                                 current_limit_A=np.ascontiguousarray(self.current_limit_A, dtype=np.float64))

    @staticmethod
    def _dynamics(model):
        return dynamics_of(model)

    def yaw_rate(self, speeds):
        """World yaw rate V/R of each speed (0 in straight flight) [rad/s]."""
        speeds = np.asarray(speeds, dtype=float)
        return speeds / self.radius_m if self.turning else np.zeros_like(speeds)

    def split(self, y):
        """``(uc, θ, φ)`` of solution vectors (B, n)."""
        uc = y[:, : self.n_ch]
        theta = y[:, self.n_ch]
        phi = y[:, self.n_ch + 1] if self.turning else np.zeros(y.shape[0])
        return uc, theta, phi

    def residuals(self, y, speeds, *, omega_guess=None, newton_iterations=8, power_offset_W=1.0,
                  surface_weight=0.0) -> Residuals:
        """Residual vectors of solution vectors y (B, n) at ``speeds`` (B,).

        ``power_offset_W`` adds a constant to every motor power under the square root (1 W in the
        fast solver so that √P stays differentiable at 0; the minimiser of Σz² is unchanged).
        ``surface_weight`` > 0 appends ``surface_weight·(uc − 0.5)`` for every channel (the fast
        solver's preference for the trim nearest the original's start point uc = 0.5).
        """
        uc, theta, phi = self.split(y)
        speeds = np.asarray(speeds, dtype=float)
        out = self.dyn.accelerations(uc, theta, phi, speeds, self.yaw_rate(speeds), omega_guess=omega_guess,
                                     newton_iterations=newton_iterations)
        self.evaluations += y.shape[0]
        extra = self.n_ch if surface_weight > 0 else 0
        z = np.empty((y.shape[0], self.m + extra))
        z[:, :6] = out.acc * self.weights
        z[:, 6 : self.m] = self.w3 * np.sqrt(np.abs(out.motor_power_W) + power_offset_W)
        if extra:
            z[:, self.m :] = surface_weight * (uc - 0.5)
        return Residuals(z, out.acc, out.omega_rad_s, out.motor_current_A)

    def score(self, y, speeds) -> Score:
        """The fast solver's uniform comparison of solutions y (B, n): Σz² of :meth:`residuals`
        with the pull towards uc = 0.5 and the power offset of the solver settings, the
        accelerations, and whether every motor current is within the warning limit."""
        res = self.residuals(y, speeds, surface_weight=self.solver.surface_weight,
                             power_offset_W=self.solver.power_offset_W)
        return Score(np.einsum("bm,bm->b", res.z, res.z), res.acc,
                     np.all(res.motor_current_A <= self.current_limit_A, axis=1))

    def state(self, y, speeds) -> FlightState:
        """The :class:`~aircraftverse.physics.dynamics.FlightState` at solutions y."""
        uc, theta, phi = self.split(y)
        return self.dyn.state(uc, theta, phi, np.asarray(speeds, float), self.yaw_rate(speeds))

    def start(self, count, uc=0.5, theta=0.0, phi=0.0):
        """(count, n) start vectors."""
        y = np.full((count, self.n), float(uc))
        y[:, self.n_ch] = theta
        if self.turning:
            y[:, self.n_ch + 1] = phi
        return y

    def residual_jacobian(self, y, speeds, omega_guess=None, *, surface_weight: float) -> ResidualJacobian:
        """Residuals (with the pull ``surface_weight``) and their Jacobian at points y (B, n).

        The control columns are analytic (:meth:`Dynamics.linearisation`), the attitude columns
        (θ, and φ in a turn) forward differences; compiled kernel.
        """
        speeds = np.asarray(speeds, dtype=float)
        z, jt, acc, om = _kernels.residual_jacobian(self.dyn.kernel_arrays, self.arrays, self.solver, y, speeds,
                                                    self.yaw_rate(speeds), omega_guess, surface_weight)
        self.evaluations += y.shape[0] * (1 + self.n - self.n_ch)
        return ResidualJacobian(z, jt, acc, om)

    def lm(self, y0, speeds, *, max_iter: int, limit_weight: Optional[float] = None) -> LMResult:
        """The fast solver's bounded Levenberg–Marquardt from every row of y0 (B, n) at ``speeds`` (B,).

        With ``limit_weight`` the residuals get a hinge on the motor currents over
        ``limit_margin`` of the current limit (the limit round). Compiled kernel, one start at a
        time.
        """
        speeds = np.asarray(speeds, dtype=float)
        y, acc, cost, evals = _kernels.lm_batch(self.dyn.kernel_arrays, self.arrays, self.solver, y0, speeds,
                                                self.yaw_rate(speeds), max_iter=max_iter, limit_weight=limit_weight)
        self.evaluations += evals
        return LMResult(y, acc, cost)

    def project(self, y0, speeds) -> ProjectionResult:
        """Every row of y0 (B, n) projected onto the trim manifold at ``speeds`` (B,) as the
        canonical round does (:mod:`._canonical`; compiled kernel)."""
        speeds = np.asarray(speeds, dtype=float)
        y, acc, conv, evals = _canonical.project_batch(self.dyn.kernel_arrays, self.arrays, self.solver, y0, speeds,
                                                       self.yaw_rate(speeds))
        self.evaluations += evals
        return ProjectionResult(y, acc, conv)

    def limits_ok(self, y, speeds) -> np.ndarray:
        """(B,) bool: every motor current within min(I_max, P_max/V_batt) and every wing load within
        its maximum at solutions y (the warning rules of fdm-spec §1.8 besides convergence)."""
        out = self.state(y, speeds)
        ok = np.all(out.motor_current_A <= self.current_limit_A, axis=1)
        if self.dyn.n_wings:
            ok &= np.all(out.wing_load_N <= self.dyn.wing_max_load_N, axis=1)
        return ok


# ---------------------------------------------------------------------- fast solver


@dataclass
class Incumbent:
    """The best start found so far at each speed of a pass (updated in place).

    A converged start beats an open one, a converged start within the motor limits one over
    them, then the lower (uniformly weighted) cost wins (:meth:`absorb`).
    """

    y: np.ndarray           #: (S, n)
    acc: np.ndarray         #: (S, 6)
    cost: np.ndarray        #: (S,)
    within: np.ndarray      #: (S,) within the motor limits (meaningful when converged)
    tol: float

    @classmethod
    def empty(cls, problem: TrimProblem, count: int) -> "Incumbent":
        """No start yet at any of ``count`` speeds."""
        return cls(problem.start(count), np.full((count, 6), np.inf), np.full(count, np.inf),
                   np.zeros(count, dtype=bool), problem.tol)

    def converged(self) -> np.ndarray:
        """(S,) bool, max |acc| ≤ tolerance."""
        return np.abs(self.acc).max(axis=1) <= self.tol

    def absorb(self, idx, y, acc, cost, within) -> None:
        """Keep each candidate (speed index ``idx``) that beats the incumbent; ``idx`` may repeat
        a speed (its candidates are then absorbed one after the other, in the given order)."""
        order = np.argsort(idx, kind="stable")
        idx, y, acc, cost, within = idx[order], y[order], acc[order], cost[order], within[order]
        first = np.r_[True, idx[1:] != idx[:-1]]
        while idx.size:
            self._absorb_unique(idx[first], y[first], acc[first], cost[first], within[first])
            idx, y, acc, cost, within = idx[~first], y[~first], acc[~first], cost[~first], within[~first]
            first = np.r_[True, idx[1:] != idx[:-1]] if idx.size else first[:0]

    def _absorb_unique(self, idx, y, acc, cost, ok) -> None:
        conv_new = np.abs(acc).max(axis=1) <= self.tol
        conv_old = np.abs(self.acc[idx]).max(axis=1) <= self.tol
        ok_new, ok_old = ok | ~conv_new, self.within[idx] | ~conv_old
        better = (conv_new & ~conv_old) | ((conv_new == conv_old) & ((ok_new & ~ok_old)
                                                                     | ((ok_new == ok_old) & (cost < self.cost[idx]))))
        sel = idx[better]
        self.y[sel], self.acc[sel], self.cost[sel], self.within[sel] = y[better], acc[better], cost[better], ok[better]

    def replace(self, idx, y, acc, cost) -> None:
        """Put these candidates in place unconditionally (``within`` is left as it was)."""
        self.y[idx], self.acc[idx], self.cost[idx] = y, acc, cost


def _run_starts(problem: TrimProblem, speeds, inc: Incumbent, idx, y0, max_iter: int) -> None:
    """LM from starts y0 at speeds ``speeds[idx]``; each result is scored the same way and absorbed."""
    y = problem.lm(y0, speeds[idx], max_iter=max_iter).y
    # starts end with different residual weights (a released start has no pull towards 0.5):
    # compare them all by the same score
    sc = problem.score(y, speeds[idx])
    inc.absorb(idx, y, sc.acc, sc.cost, sc.within)


def _first_round(problem: TrimProblem, speeds, inc: Incumbent, seeds) -> None:
    """Every speed from a start with the thrust pointing up, a nose-down variant and the seeds."""
    s_count = speeds.size
    idx_all = np.arange(s_count)
    th0 = problem.theta_hover_rad
    starts = [(0.5, th0), (0.5, th0 - 0.6 * np.sign(th0 if th0 else 1.0))]
    rows0 = [idx_all] * len(starts)
    y_starts = [problem.start(s_count, u, t) for u, t in starts]
    if seeds is not None:
        # extra starts given per speed (a turning pass: the straight trims of the same speeds)
        seeds = np.asarray(seeds, dtype=float)
        ok = np.all(np.isfinite(seeds), axis=1)
        rows0.append(idx_all[ok])
        y_starts.append(np.clip(seeds[ok], problem.lo, problem.hi))
    _run_starts(problem, speeds, inc, np.concatenate(rows0), np.concatenate(y_starts), problem.solver.first_iterations)


def _continuation_round(problem: TrimProblem, speeds, inc: Incumbent) -> None:
    """Every open speed starts from the nearest converged speed on each side, while that helps.

    A start that failed is not repeated: when a round adds no trim, each open speed within
    ``restart_window_m_s`` of a converged one tries the next-nearest converged speed on that side
    instead (the nearest trim can lie on a branch from which the next speed is out of reach, while
    a trim two speeds away is not: which one the first rounds found can depend on the last bits).
    """
    window = problem.solver.restart_window_m_s
    tried: set[tuple[int, int]] = set()
    for _ in range(8):
        conv = inc.converged()
        open_idx = np.flatnonzero(~conv)
        if open_idx.size == 0 or not conv.any():
            return
        conv_idx = np.flatnonzero(conv)
        rows, y0 = [], []
        for i in open_idx:
            below = conv_idx[conv_idx < i][::-1]
            above = conv_idx[conv_idx > i]
            for side in (below, above):
                for n, j in enumerate(side.tolist()):
                    if n and abs(speeds[i] - speeds[j]) > window:
                        break
                    if (i, j) not in tried:
                        tried.add((i, j))
                        rows.append(i)
                        y0.append(inc.y[j])
                        break
        if not rows:
            return
        _run_starts(problem, speeds, inc, np.array(rows), np.array(y0), problem.solver.later_iterations)


def _restart_round(problem: TrimProblem, speeds, inc: Incumbent) -> None:
    """Restarts from the original's start points: every open speed near the trimmed envelope (all
    of them when nothing trimmed yet), and every ``restart_stride``-th one farther out; an island
    of trims found there is filled in by continuation."""
    s = problem.solver
    conv = inc.converged()
    open_idx = np.flatnonzero(~conv)
    if conv.any() and open_idx.size:
        gap = np.abs(speeds[open_idx, None] - speeds[None, conv]).min(axis=1)
        pick = gap <= s.restart_window_m_s
        pick[np.flatnonzero(~pick)[:: s.restart_stride]] = True
        open_idx = open_idx[pick]
    if open_idx.size:
        before = conv.sum()
        extra = [(0.3, 0.0), (0.7, 0.5), (0.7, -0.5), (0.9, 0.2)]
        _run_starts(problem, speeds, inc, np.concatenate([open_idx] * len(extra)),
                    np.concatenate([problem.start(open_idx.size, u, t) for u, t in extra]), s.later_iterations)
        if inc.converged().sum() > before:
            _continuation_round(problem, speeds, inc)


def _smoothing_round(problem: TrimProblem, speeds, inc: Incumbent) -> None:
    """The cost has local minima (wing stall): every speed tries its neighbours' trims.

    A neighbour's trim close to this speed's own (same branch) would only lead back to it, and
    the second sweep tries only the neighbours that changed in the first.
    """
    s_count = speeds.size
    changed = np.ones(s_count, dtype=bool)
    for _ in range(2):
        conv = inc.converged()
        rows, y0 = [], []
        for i in range(s_count):
            for j in (i - 1, i + 1):
                if (0 <= j < s_count and conv[j] and changed[j]
                        and not (conv[i] and np.abs(inc.y[j] - inc.y[i]).max() < problem.solver.smooth_same_branch)):
                    rows.append(i)
                    y0.append(inc.y[j])
        if not rows:
            break
        before_y = inc.y.copy()
        before = inc.cost.copy()
        _run_starts(problem, speeds, inc, np.array(rows), np.array(y0), problem.solver.later_iterations)
        # a real change: the cost fell by more than 0.1 %, or it rose (the ranking puts a new
        # convergence or a trim within the motor limits before the cost)
        moved = np.any(inc.y != before_y, axis=1)
        changed = moved & ((inc.cost < before * (1 - 1e-3)) | (inc.cost > before))
        if not changed.any():
            break


def _minimax_round(problem: TrimProblem, speeds, inc: Incumbent) -> None:
    """Open speeds close to a trim: minimise max |acc| (the trim criterion) directly.

    Least squares is the wrong criterion where the controls saturate: the trim test is
    max |acc| ≤ tol, and a bounded least-squares minimum can miss it although a feasible point
    exists (design_2 turning at 4 m/s: LM stops at 0.015–0.08, the minimax optimum is 0.004–0.006).
    Sequential linear programming: minimise t subject to |acc + J·d| ≤ t, the bounds, and a
    trust region |d| ≤ Δ (halved on a rejected step); each LP is a small dense simplex
    (:func:`._kernels.minimax_step`, ≈5 µs compiled).
    """
    s, tol = problem.solver, problem.tol
    amax = np.abs(inc.acc).max(axis=1)
    conv = amax <= tol
    # only at the edge of the trimmed envelope (a converged neighbour): that is where the
    # controls saturate, and one LP per speed and iteration is not cheap
    edge = np.zeros_like(conv)
    edge[1:] |= conv[:-1]
    edge[:-1] |= conv[1:]
    idx = np.flatnonzero(~conv & edge & (amax < s.minimax_acc))
    if idx.size == 0:
        return
    y = inc.y[idx].copy()
    spd = speeds[idx]
    cur = amax[idx].copy()
    delta = np.full(idx.size, s.minimax_trust)
    live = np.ones(idx.size, dtype=bool)
    rj = problem.residual_jacobian(y, spd, None, surface_weight=0.0)
    jt, acc, om = rj.jt, rj.acc, rj.omega_rad_s
    for _ in range(s.minimax_iterations):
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
        rt = problem.residual_jacobian(trial, spd[rows], om[rows], surface_weight=0.0)
        new = np.abs(rt.acc).max(axis=1)
        ok = new < cur[rows]
        ri = rows[ok]
        y[ri], jt[ri], acc[ri], om[ri], cur[ri] = trial[ok], rt.jt[ok], rt.acc[ok], rt.omega_rad_s[ok], new[ok]
        delta[rows[~ok]] *= 0.5
        live &= (cur > 0.8 * tol) & (delta > 1e-4)
    better = cur < amax[idx]
    sel = idx[better]
    if sel.size:
        sc = problem.score(y[better], speeds[sel])
        inc.replace(sel, y[better], sc.acc, sc.cost)


def _limit_round(problem: TrimProblem, speeds, inc: Incumbent) -> None:
    """Trims that break a motor limit: look for another trim of the family within the limits.

    The trim of an over-actuated aircraft is a family; the fast solver's pick (nearest uc = 0.5)
    can put one motor over its current or power limit where the family has members within them
    (AircraftVerse design_10 hovers at frac_amp 0.82 in the reference; our first pick has one
    motor at 1.22). A hinge residual on I/I_lim − ``limit_margin`` moves the trim inside; the new
    trim is kept only if it is converged and within the limits.
    """
    s, tol = problem.solver, problem.tol
    idx = np.flatnonzero(inc.converged())
    if idx.size == 0:
        return
    idx = idx[~problem.score(inc.y[idx], speeds[idx]).within]
    if idx.size == 0:
        return
    over = np.zeros(speeds.size, dtype=bool)
    over[idx] = True
    rows, y0 = idx, inc.y[idx].copy()
    for _ in range(4):
        y = problem.lm(y0, speeds[rows], max_iter=s.later_iterations, limit_weight=s.limit_weight).y
        sc = problem.score(y, speeds[rows])
        ok = (np.abs(sc.acc).max(axis=1) <= tol) & sc.within & over[rows]
        for r, yy, aa, cc in zip(rows[ok], y[ok], sc.acc[ok], sc.cost[ok]):
            if over[r]:
                inc.replace(r, yy, aa, cc)
                over[r] = False
        # continuation: a speed still over its limits starts from its neighbours' new trims
        fixed_now = set(rows[ok].tolist())
        nxt, starts = [], []
        for i in np.flatnonzero(over):
            for j in (i - 1, i + 1):
                if j in fixed_now:
                    nxt.append(i)
                    starts.append(inc.y[j])
        if not nxt:
            break
        rows, y0 = np.array(nxt), np.array(starts)


def _canonical_round(problem: TrimProblem, speeds, inc: Incumbent, seeds=None) -> None:
    """Every trim to the canonical member of its trim family: the projection (:mod:`._canonical`)
    of a start that does not depend on the rounds before (which member they end at can depend on
    the last bits of the inputs; this choice does not).

    Speeds in ascending order, each trimmed speed projected from the canonical trim of the speed
    before it in the pass; the first speed of a run of trimmed speeds from the pass's own start
    (the straight trim of that speed given as a seed, else uc = 0.5 at the pitch with the thrust
    up). A projection is kept when it converged to a trim as free of limit warnings as the
    rounds' one; otherwise that speed is projected from the rounds' trim instead (and the next
    speed continues from there), and failing that the rounds' trim stays.
    """
    conv = inc.converged()
    if not conv.any():
        return
    limits_before = problem.limits_ok(inc.y, speeds)
    root = problem.start(1, 0.5, problem.theta_hover_rad)[0]
    y, acc, how, evals = _canonical.canonical_chain(problem.dyn.kernel_arrays, problem.arrays, problem.solver, inc.y,
                                                    conv, limits_before, seeds, root, speeds,
                                                    problem.yaw_rate(speeds))
    problem.evaluations += evals
    moved = np.flatnonzero(how > 0)
    # the kernel checked the motor currents; the wing loads are checked here
    moved = moved[problem.limits_ok(y[moved], speeds[moved]) | ~limits_before[moved]]
    if moved.size:
        sc = problem.score(y[moved], speeds[moved])
        inc.replace(moved, y[moved], sc.acc, sc.cost)


def fast_pass(problem: TrimProblem, speeds, seeds=None) -> TrimSolution:
    """The fast solver on one pass: the rounds of the module docstring, in order.

    Parameters
    ----------
    problem
        The pass (:class:`TrimProblem`).
    speeds
        (S,) forward speeds [m/s].
    seeds
        Optional (S, n) extra start vectors, one per speed (rows with a NaN are skipped).
    """
    speeds = np.asarray(speeds, dtype=float)
    inc = Incumbent.empty(problem, speeds.size)
    _first_round(problem, speeds, inc, seeds)
    _continuation_round(problem, speeds, inc)
    _restart_round(problem, speeds, inc)
    _smoothing_round(problem, speeds, inc)
    _minimax_round(problem, speeds, inc)
    _limit_round(problem, speeds, inc)
    _canonical_round(problem, speeds, inc, seeds)
    return TrimSolution(speeds, inc.y, inc.acc, inc.cost, inc.converged(), problem.evaluations)


# ---------------------------------------------------------------------- reference solver


def _nm_cost(problem: TrimProblem, y, speeds):
    """Σz² with the original's out-of-bounds rule (1e7 on every residual)."""
    out = (y < problem.lo).any(axis=1) | (y > problem.hi).any(axis=1)
    cost = np.full(y.shape[0], problem.m * problem.settings.out_of_bounds_cost**2)
    acc = np.full((y.shape[0], 6), problem.settings.out_of_bounds_cost)
    inside = ~out
    if inside.any():
        res = problem.residuals(y[inside], speeds[inside], power_offset_W=0.0)
        cost[inside] = np.einsum("bm,bm->b", res.z, res.z)
        acc[inside] = res.acc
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
               seeds=None, problem_type: Optional[type] = None) -> TrimSolution:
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
    problem_type
        The :class:`TrimProblem` class to solve with (default :class:`TrimProblem`; the tests
        pass the numpy oracle, :class:`aircraftverse.physics.oracle.NumpyTrimProblem`).

    Returns
    -------
    TrimSolution
    """
    return solve_problem((problem_type or TrimProblem)(model, radius_m), speeds, solver=solver, max_iter=max_iter,
                         seeds=seeds)


def solve_problem(problem: "TrimProblem", speeds, *, solver: SolverName = "fast", max_iter: int = 2000,
                  seeds=None) -> TrimSolution:
    """:func:`solve_pass` on a :class:`TrimProblem` already built (the sweep reuses it for the trim points)."""
    if solver == "fast":
        return fast_pass(problem, speeds, seeds)
    if solver == "reference":
        return _reference_pass(problem, speeds, max_iter=max_iter)
    raise ValueError(f"solver must be 'fast' or 'reference', got {solver!r}")
