"""Numpy counterparts of the compiled kernels: the test oracle of :mod:`._kernels`.

Production code never runs this module. The tests (and ``benchmarks/bench_fdm.py``) compare the
compiled kernel with it: the same formulas written as batched numpy, so that a change to one
that is not made to the other shows up as a disagreement beyond rounding.

* :class:`NumpyDynamics` — :meth:`~aircraftverse.physics.dynamics.Dynamics.accelerations` and
  :meth:`~aircraftverse.physics.dynamics.Dynamics.linearisation` in numpy (the analytic control
  derivatives from the implicit motor-speed derivative, :func:`throttle_derivatives`);
* :func:`residual_jacobian` and :func:`lm_batch` — the fast solver's residual Jacobian and its
  bounded Levenberg–Marquardt, batched over all starts at once;
* :class:`NumpyTrimProblem` — a :class:`~aircraftverse.physics.trim.TrimProblem` that uses all of
  the above, so that a whole pass or sweep runs on the oracle:
  ``sweep(model, problem_type=NumpyTrimProblem)`` (its last round, the canonical projection of
  :mod:`._canonical`, runs compiled in both).

All of them read the same records as the kernel: the aircraft's
:class:`~aircraftverse.physics.dynamics.ModelArrays`, the pass's
:class:`~aircraftverse.physics._kernels.TrimArrays` and the solver's
:class:`~aircraftverse.physics.constants.FastSolverSettings`.
"""

from __future__ import annotations

from typing import NamedTuple, Optional

import numpy as np

from .aero import wing_coefficients
from .dynamics import Accelerations, Dynamics, Linearisation, _cross, dynamics_of, numpy_loads
from .propulsion import RotorOperatingPoint, RotorSet
from .trim import LMResult, ResidualJacobian, TrimProblem

__all__ = ["NumpyDynamics", "NumpyTrimProblem", "RotorDerivatives", "throttle_derivatives", "residual_jacobian",
           "lm_batch"]


class RotorDerivatives(NamedTuple):
    """Derivatives of a :class:`~aircraftverse.physics.propulsion.RotorOperatingPoint` with respect to
    each rotor's throttle at fixed inflow (right-hand derivatives at uc = 0); each (B, Np)."""

    d_omega: np.ndarray         #: [rad/s]
    d_thrust: np.ndarray        #: [N]
    d_torque: np.ndarray        #: [N*m]
    d_power: np.ndarray         #: [W]
    d_current: np.ndarray       #: [A]


def throttle_derivatives(rs: RotorSet, op: RotorOperatingPoint, battery_voltage,
                         esc_efficiency: float) -> RotorDerivatives:
    """The implicit derivative of the motor torque balance F(ω, V_m) = a(V_m) − bω − Cp·kp·ω² = 0."""
    omega, j = op.omega_rad_s, op.j
    w = np.maximum(omega, 1e-9)
    c = op.slopes
    ct, cp = c.ct, c.cp
    kt, rw, kv = rs.kt_Nm_per_A, rs.resistance_ohm, rs.kv_rad_s_per_V
    bc = rw * rs.idle_current_A
    b = kt / (rw * kv)
    kp = rs.k_power
    wj = w * j
    w2 = omega * omega
    gq = 2.0 * w * cp - wj * c.dcp_dj + w2 * c.dcp_domega          # d(Cp·ω²)/dω
    df = np.minimum(-b - kp * gq, -1e-3 * b)
    dvm = battery_voltage - bc                                     # dV_m/duc
    d_omega = (kt / rw) * dvm / (-df)
    gt = 2.0 * w * ct - wj * c.dct_dj + w2 * c.dct_domega          # d(Ct·ω²)/dω
    d_thrust = np.where(ct > 0.0, rs.k_thrust * gt, 0.0) * d_omega
    d_torque = np.where(cp > 0.0, kp * gq, 0.0) * d_omega
    unclamped = (op.voltage_V - omega / kv) / rw > rs.idle_current_A
    d_current = np.where(unclamped, (dvm - d_omega / kv) / rw, 0.0)
    d_power = (dvm * op.current_A + op.voltage_V * d_current) / esc_efficiency
    return RotorDerivatives(d_omega, d_thrust, d_torque, d_power, d_current)


class NumpyDynamics(Dynamics):
    """:class:`~aircraftverse.physics.dynamics.Dynamics` with the accelerations and the
    linearisation in numpy (the oracle of the compiled kernel); :meth:`state` is unchanged."""

    def accelerations(self, uc, theta, phi, speed, yaw_rate, *, omega_guess=None,
                      newton_iterations: int = 8) -> Accelerations:
        ld = numpy_loads(self.arrays, self.rotors, uc, theta, phi, speed, yaw_rate, omega_guess=omega_guess,
                         newton_iterations=newton_iterations)
        op = ld.rotors
        return Accelerations(ld.acc, op.power_W, op.omega_rad_s, op.current_A)

    def linearisation(self, uc, theta, phi, speed, yaw_rate, *, omega_guess=None,
                      newton_iterations: int = 8) -> Linearisation:
        a = self.arrays
        ld = numpy_loads(a, self.rotors, uc, theta, phi, speed, yaw_rate, omega_guess=omega_guess,
                         newton_iterations=newton_iterations)
        op, fr = ld.rotors, ld.frame
        der = throttle_derivatives(self.rotors, op, a.rotor_voltage_V, a.esc_efficiency)
        d_rot = der.d_thrust[:, :, None] * a.jac_thrust + der.d_torque[:, :, None] * a.jac_torque  # (B, Np, 6)
        if fr.rotating:
            d_rot[:, :, 3:] -= ((_cross(fr.rates[:, None, :], a.h_axis[None]) * der.d_omega[:, :, None])
                                @ a.inertia_inv.T)
        dacc = np.einsum("bpk,pc->bkc", d_rot, a.rotor_channels)
        if ld.wings is not None:
            wg, h = ld.wings, a.wing_slope_step_rad
            cl2, cd2 = wing_coefficients(wg.alpha_e + h, a.wing_lift_slope_per_rad, a.wing_cl0, a.wing_cl_max,
                                         a.wing_cl_min, a.wing_cd0, a.wing_k, a.wing_cd_flat_plate)
            dl = wg.qs * (cl2 - wg.cl) / h
            dd = wg.qs * (cd2 - wg.cd) / h
            sa, ca = wg.sin_alpha, wg.cos_alpha
            dfp = -dl * ca - dd * sa
            df_w = np.stack([dl * sa - dd * ca, dfp * a.wing_ny, dfp * a.wing_nz], axis=-1)   # (B, Nw, 3)
            dacc_w = np.concatenate([df_w / a.mass_kg, _cross(a.r_wing_m[None, :, :], df_w) @ a.inertia_inv.T], axis=-1)
            dacc += np.einsum("bwk,wc->bkc", dacc_w, a.wing_channels)
        return Linearisation(ld.acc, op.power_W, op.omega_rad_s, op.current_A, dacc,
                             der.d_power[:, :, None] * a.rotor_channels, der.d_current[:, :, None] * a.rotor_channels)


def residual_jacobian(problem: TrimProblem, y, speeds, omega_guess=None, *, surface_weight=None, acc_weight=None,
                      limit_weight=None):
    """Residuals z (B, M), Jacobian transposed Jᵀ (B, n, M), accelerations (B, 6) and ω (B, Np).

    The control columns are analytic (``problem.dyn.linearisation``); the attitude columns (θ,
    and φ in a turn) are forward differences, evaluated in the same batched call.
    ``surface_weight`` (scalar or (B,); default the solver's) weights the pull towards 0.5,
    ``acc_weight`` (6,) or (B, 6) multiplies the acceleration weights, ``limit_weight`` (scalar
    or (B,)) adds the motor-current hinge of the limit round.
    """
    s = problem.solver
    surface_weight = s.surface_weight if surface_weight is None else surface_weight
    b, n = y.shape
    n_ch, n_att, m = problem.n_ch, n - problem.n_ch, problem.m
    step = s.attitude_step_rad
    h = np.where(y[:, n_ch:] + step > problem.hi[n_ch:], -step, step)       # (b, n_att)
    yb = np.repeat(y[None], 1 + n_att, axis=0)                              # (1 + n_att, b, n)
    for k in range(n_att):
        yb[1 + k, :, n_ch + k] += h[:, k]
    yb = yb.reshape(-1, n)
    spd = np.tile(speeds, 1 + n_att)
    og = None if omega_guess is None else np.tile(omega_guess, (1 + n_att, 1))
    uc, theta, phi = problem.split(yb)
    res = problem.dyn.linearisation(uc, theta, phi, spd, problem.yaw_rate(spd), omega_guess=og,
                                    newton_iterations=s.newton_cold if og is None else s.newton_warm)
    problem.evaluations += yb.shape[0]
    sw = np.broadcast_to(np.asarray(surface_weight, dtype=float), (b,))     # per-row weight
    aw = problem.weights if acc_weight is None else acc_weight * problem.weights  # (6,) or (b, 6)
    limits = limit_weight is not None
    n_lim = problem.n_prop if limits else 0
    power = res.motor_power_W
    root = np.sqrt(np.abs(power) + s.power_offset_W)
    z = np.empty((yb.shape[0], m + n_ch + n_lim))
    z[:, :6] = res.acc * (aw if aw.ndim == 1 else np.tile(aw, (1 + n_att, 1)))
    z[:, 6:m] = problem.w3 * root
    z[:, m : m + n_ch] = np.tile(sw, 1 + n_att)[:, None] * (uc - 0.5)
    if limits:
        # hinge on the motor-current limits of the warning rules: I ≤ min(I_max, P_max/V_batt)
        lw = np.broadcast_to(np.asarray(limit_weight, dtype=float), (b,))
        excess = res.motor_current_A / problem.current_limit_A - s.limit_margin
        over = excess > 0.0
        z[:, m + n_ch:] = np.tile(lw, 1 + n_att)[:, None] * np.where(over, excess, 0.0)
    jt = np.zeros((b, n, m + n_ch + n_lim))
    jt[:, :n_ch, :6] = np.swapaxes(res.dacc_duc[:b], 1, 2) * (aw if aw.ndim == 1 else aw[:, None, :])
    jt[:, :n_ch, 6:m] = np.swapaxes(res.dpower_duc[:b] * (problem.w3 * 0.5 * np.sign(power[:b]) / root[:b])[:, :, None],
                                    1, 2)
    jt[:, np.arange(n_ch), m + np.arange(n_ch)] = sw[:, None]
    if limits:
        dl = res.dcurrent_duc[:b] * (np.where(over[:b], lw[:, None], 0.0) / problem.current_limit_A)[:, :, None]
        jt[:, :n_ch, m + n_ch:] = np.swapaxes(dl, 1, 2)
    z3 = z.reshape(1 + n_att, b, -1)
    jt[:, n_ch:, :] = np.swapaxes((z3[1:] - z3[:1]) / h.T[:, :, None], 0, 1)
    return ResidualJacobian(z3[0], jt, res.acc[:b], res.omega_rad_s[:b])


class _LMState:
    """The batched LM's per-start state (all starts at once)."""

    def __init__(self, problem: TrimProblem, y0, speeds, limit_weight):
        s = problem.solver
        self.problem, self.speeds, self.limit_weight = problem, speeds, limit_weight
        s_count = y0.shape[0]
        self.sw = np.full(s_count, s.surface_weight)
        self.aw = np.ones((s_count, 6))   # extra weights of the accelerations (raised on a released start)
        self.y = np.clip(y0, problem.lo, problem.hi)
        rj = self.eval(self.y, speeds, None, slice(None))
        self.z, self.jt, self.acc, self.om = rj.z, rj.jt, rj.acc, rj.omega_rad_s
        self.cost = np.einsum("bm,bm->b", self.z, self.z)
        self.lam = np.full(s_count, s.lambda_start)
        self.active = np.ones(s_count, dtype=bool)
        self.slow = np.zeros(s_count, dtype=int)   # consecutive iterations without real progress

    def eval(self, y, spd, og, rows):
        return residual_jacobian(self.problem, y, spd, og, surface_weight=self.sw[rows], acc_weight=self.aw[rows],
                                 limit_weight=self.limit_weight)


def _lm_step(st: _LMState, idx):
    """Damped, projected Gauss–Newton step of the starts idx; returns (trial, predicted gain)."""
    problem, s = st.problem, st.problem.solver
    lo, hi = problem.lo, problem.hi
    n = st.y.shape[1]
    eye = np.eye(n)
    a = st.jt[idx] @ np.swapaxes(st.jt[idx], 1, 2)
    g = np.einsum("bnm,bm->bn", st.jt[idx], st.z[idx])
    diag = np.einsum("bii->bi", a)
    damping = st.lam[idx, None] * (diag + s.damping_floor * (1.0 + diag.max(axis=1, keepdims=True)))
    damped = a + damping[:, :, None] * eye
    # projected step: a variable on a bound that the gradient pushes outwards stays there
    yi = st.y[idx]
    fixed = ((yi <= lo + s.bound_tol) & (g > 0.0)) | ((yi >= hi - s.bound_tol) & (g < 0.0))
    if fixed.any():
        free = (~fixed).astype(float)
        damped = damped * free[:, :, None] * free[:, None, :] + fixed[:, :, None] * eye
        g = g * free
    try:
        delta = -np.linalg.solve(damped, g[:, :, None])[:, :, 0]
    except np.linalg.LinAlgError:
        delta = -g / (np.einsum("bii->bi", damped) + 1e-12)
    yt = np.clip(yi + delta, lo, hi)
    # reduction of Σz² predicted by the linear model of the (clipped) step
    zlin = st.z[idx] + np.einsum("bnm,bn->bm", st.jt[idx], yt - yi)
    return yt, st.cost[idx] - np.einsum("bm,bm->b", zlin, zlin)


class _Trial(NamedTuple):
    y: np.ndarray
    z: np.ndarray
    jt: np.ndarray
    acc: np.ndarray
    omega_rad_s: np.ndarray


def _second_order_correction(st: _LMState, idx, rj: _Trial, ct):
    """Near a trim a rejected step usually left the curved trim manifold: pull it back with a
    minimum-norm Gauss-Newton step on the accelerations (Jacobian of the trial point)."""
    problem, s = st.problem, st.problem.solver
    yt, zt, jtt, acct, omt = rj.y, rj.z, rj.jt, rj.acc, rj.omega_rad_s
    soc = (ct >= st.cost[idx]) & (np.abs(st.acc[idx]).max(axis=1) <= s.soc_acc)
    if not soc.any():
        return
    ks = np.flatnonzero(soc)
    at = jtt[ks, :, :6]                                         # (k, n, 6) = Aᵀ
    aat = np.swapaxes(at, 1, 2) @ at                            # (k, 6, 6)
    mu = s.soc_regularisation * (1.0 + np.einsum("bii->b", aat))
    w = np.linalg.solve(aat + mu[:, None, None] * np.eye(6), zt[ks, :6, None])
    yc = np.clip(yt[ks] - (at @ w)[:, :, 0], problem.lo, problem.hi)
    rc = st.eval(yc, st.speeds[idx[ks]], omt[ks], idx[ks])
    cc = np.einsum("bm,bm->b", rc.z, rc.z)
    better = cc < ct[ks]
    kb = ks[better]
    yt[kb], zt[kb], jtt[kb], acct[kb], omt[kb], ct[kb] = (yc[better], rc.z[better], rc.jt[better], rc.acc[better],
                                                          rc.omega_rad_s[better], cc[better])


def _release(st: _LMState, ri) -> None:
    """The pull towards uc = 0.5 must not prevent a trim: a start that stops close to one
    (typically with saturated controls) drops it, weights up its accelerations over tolerance
    (towards the max-norm criterion of a trim) and goes on."""
    problem, s = st.problem, st.problem.solver
    m, n_ch = problem.m, problem.n_ch
    st.sw[ri] = 0.0
    st.z[ri, m : m + n_ch] = 0.0
    st.jt[ri, :, m : m + n_ch] = 0.0
    f = np.where(np.abs(st.acc[ri]) > problem.tol, s.release_factor, 1.0)
    st.aw[ri] *= f
    st.z[ri, :6] *= f
    st.jt[ri, :, :6] *= f[:, None, :]
    st.cost[ri] = np.einsum("bm,bm->b", st.z[ri], st.z[ri])
    st.lam[ri] = s.lambda_start
    st.slow[ri] = 0


def lm_batch(problem: TrimProblem, y0, speeds, *, max_iter: int, limit_weight: Optional[float] = None) -> LMResult:
    """The fast solver's bounded Levenberg–Marquardt on all starts at once (the same algorithm as
    :func:`aircraftverse.physics._kernels.lm_batch`, which runs one start at a time)."""
    s = problem.solver
    speeds = np.asarray(speeds, dtype=float)
    st = _LMState(problem, y0, speeds, limit_weight)
    tol = problem.tol
    for _ in range(max_iter):
        idx = np.flatnonzero(st.active)
        if idx.size == 0:
            break
        yt, predicted = _lm_step(st, idx)
        rt = st.eval(yt, speeds[idx], st.om[idx], idx)
        trial = _Trial(yt, rt.z, rt.jt, rt.acc, rt.omega_rad_s)
        ct = np.einsum("bm,bm->b", trial.z, trial.z)
        _second_order_correction(st, idx, trial, ct)
        ok = ct < st.cost[idx]
        gain = st.cost[idx] - ct
        ai = idx[ok]
        st.y[ai], st.z[ai], st.jt[ai], st.acc[ai] = trial.y[ok], trial.z[ok], trial.jt[ok], trial.acc[ok]
        st.om[ai] = trial.omega_rad_s[ok]
        st.cost[ai] = ct[ok]
        st.lam[idx] = np.where(ok, np.maximum(st.lam[idx] * s.lambda_down, s.lambda_min), st.lam[idx] * s.lambda_up)
        amax = np.abs(st.acc[idx]).max(axis=1)
        # converged: a trim whose step gained (or, at the minimum, could gain) almost nothing,
        # or any local minimum of Σz² (the linear model predicts no gain at all)
        tiny = predicted <= s.settle_gain * st.cost[idx]
        settled = (((amax <= tol) & ((ok & (gain <= s.settle_gain * ct)) | tiny))
                   | (predicted <= s.min_predicted_gain * st.cost[idx]))
        stalled = st.lam[idx] > s.lambda_stalled
        stuck = ~ok & (amax <= s.done_fraction * tol) & (st.lam[idx] > s.lambda_stuck)
        # far from a trim and no longer making progress: give up on this start
        far = amax > tol
        st.slow[idx] = np.where(far & (np.maximum(gain, 0.0) < s.hopeless_gain * st.cost[idx]), st.slow[idx] + 1, 0)
        done = settled | stalled | stuck | (st.slow[idx] >= s.hopeless_after)
        release = done & (amax > tol) & (amax < s.release_acc) & (st.sw[idx] > 0)
        if release.any():
            _release(st, idx[release])
            done &= ~release
        st.active[idx[done]] = False
    return LMResult(st.y, st.acc, st.cost)


class NumpyTrimProblem(TrimProblem):
    """A :class:`~aircraftverse.physics.trim.TrimProblem` on the numpy oracle: :class:`NumpyDynamics`,
    :func:`residual_jacobian` and :func:`lm_batch` instead of the compiled kernel."""

    @staticmethod
    def _dynamics(model):
        return dynamics_of(model, NumpyDynamics)

    def residual_jacobian(self, y, speeds, omega_guess=None, *, surface_weight: float) -> ResidualJacobian:
        return residual_jacobian(self, y, np.asarray(speeds, dtype=float), omega_guess, surface_weight=surface_weight)

    def lm(self, y0, speeds, *, max_iter: int, limit_weight: Optional[float] = None) -> LMResult:
        return lm_batch(self, y0, speeds, max_iter=max_iter, limit_weight=limit_weight)
