"""The compiled (numba) kernels of the flight dynamics and of the fast trim solver's inner loop.

* :func:`accelerations` / :func:`linearisation` — :meth:`Dynamics.accelerations` and
  :meth:`Dynamics.linearisation` (motor-speed Newton solve, table lookup, forces, the analytic
  control Jacobian), one case at a time;
* :func:`lm_batch` — the fast solver's bounded Levenberg–Marquardt, one start at a time;
* :func:`residual_jacobian` — the solver's residual vector and Jacobian of a batch of points
  (the minimax round's linearisation);
* :func:`minimax_step` — the minimax round's small LP (dense simplex).

Every kernel reads the aircraft from one :class:`~aircraftverse.physics.dynamics.ModelArrays`
record, the trim problem from one :class:`TrimArrays` record and the solver constants from
:class:`~aircraftverse.physics.constants.FastSolverSettings`, by name. This is the one
implementation production code runs; :mod:`.oracle` holds the numpy counterparts that the tests
compare it with (same formulas, same motor-speed iteration, same forward difference of the wing
coefficients; they agree to rounding).

When numba does not import (or ``AIRCRAFTVERSE_NO_NUMBA`` is set) the same functions run as plain
Python (same algorithm, about a hundred times slower). Compilation (~30 s) happens on the first
call and is cached on disk (``cache=True``).
"""

from __future__ import annotations

import logging
import math
import os
from typing import NamedTuple

import numpy as np

__all__ = ["AVAILABLE", "TrimArrays", "bland_simplex", "flat", "accelerations", "linearisation", "lm_batch",
           "residual_jacobian", "minimax_step"]

logger = logging.getLogger(__name__)
logger.addHandler(logging.NullHandler())

AVAILABLE = False
if not os.environ.get("AIRCRAFTVERSE_NO_NUMBA"):
    try:  # pragma: no cover - depends on the environment
        import numba as _nb

        AVAILABLE = True
    except Exception:  # ImportError, or a numba/numpy version mismatch
        AVAILABLE = False
if not AVAILABLE:  # pragma: no cover - depends on the environment
    logger.warning("numba is not available (or AIRCRAFTVERSE_NO_NUMBA is set): the flight-dynamics kernels run as "
                   "plain Python, about 100x slower")


# Flags the kernels pass to each other: numpy booleans, which numba types as ``bool``. A literal True or
# False would be typed Literal[bool] and compile a separate specialisation of the callee per value
# (_eval_row six times, _resjac_row three): most of the first-run compile time.
_TRUE = np.bool_(True)
_FALSE = np.bool_(False)


class TrimArrays(NamedTuple):
    """One trim pass's constants, as the LM kernel reads them (built by :class:`~.trim.TrimProblem`)."""

    lo: np.ndarray              #: (n,) lower bounds of [uc..., θ(, φ)] [-, rad]
    hi: np.ndarray              #: (n,) upper bounds [-, rad]
    weights: np.ndarray         #: (6,) residual weights of the accelerations [-]
    w3: float                   #: weight of √P [-]
    n_ch: int                   #: control channels
    n_att: int                  #: attitude unknowns (1 straight, 2 turning)
    tol: float                  #: acceleration tolerance [m/s^2 | rad/s^2]
    current_limit_A: np.ndarray  #: (Np,) min(I_max, P_max/V_batt)


_TWO_PI = 2.0 * math.pi
_HALF_PI = 0.5 * math.pi


def _locate(q, axis, n):
    """Lower node k, weight t (clamped to [0, 1]), spacing h and 'strictly inside' of q on axis[:n]."""
    k = 0
    # number of nodes <= q, minus 1 (searchsorted side='right'), clamped to [0, n-2]
    while k < n and axis[k] <= q:
        k += 1
    k -= 1
    if k < 0:
        k = 0
    if k > n - 2:
        k = n - 2
    x0 = axis[k]
    h = axis[k + 1] - x0
    t = (q - x0) / h
    inside = 1.0 if (t > 0.0 and t < 1.0) else 0.0
    if t < 0.0:
        t = 0.0
    elif t > 1.0:
        t = 1.0
    return k, t, h, inside


def _coeffs(i, j, w, j_axes, w_axes, ct_tab, cp_tab, nj, nw, out):
    """Bilinear Ct, Cp and their J/ω derivatives of rotor i; out = (ct, cp, dcpj, dcpw, dctj, dctw)."""
    kj, tj, hj, in_j = _locate(j, j_axes[i], nj)
    kw, tw, hw, in_w = _locate(w, w_axes[i], nw)
    i00 = (i * nw + kw) * nj + kj
    i10 = i00 + nj
    p00, p01, p10, p11 = cp_tab[i00], cp_tab[i00 + 1], cp_tab[i10], cp_tab[i10 + 1]
    a0 = p00 + tj * (p01 - p00)
    a1 = p10 + tj * (p11 - p10)
    c00, c01, c10, c11 = ct_tab[i00], ct_tab[i00 + 1], ct_tab[i10], ct_tab[i10 + 1]
    b0 = c00 + tj * (c01 - c00)
    b1 = c10 + tj * (c11 - c10)
    out[0] = b0 + tw * (b1 - b0)
    out[1] = a0 + tw * (a1 - a0)
    out[2] = ((1.0 - tw) * (p01 - p00) + tw * (p11 - p10)) / hj * in_j
    out[3] = (a1 - a0) / hw * in_w
    out[4] = ((1.0 - tw) * (c01 - c00) + tw * (c11 - c10)) / hj * in_j
    out[5] = (b1 - b0) / hw * in_w


def _wing_cl_cd(alpha, a, cl0, cl_max, cl_min, cd0, k, cd_fp):
    al = math.atan2(math.sin(alpha), math.cos(alpha))
    a_max = (cl_max - cl0) / a
    a_min = (cl_min - cl0) / a
    if abs(al) > _HALF_PI:
        cl = cd_fp * math.sin(2.0 * al)
        sep = cd_fp * 0.5 * (1.0 - math.cos(2.0 * al))
    elif al > a_max:
        cl = cl_max * (_HALF_PI - al) / (_HALF_PI - a_max)
        sep = cd_fp * (al - a_max) / (_HALF_PI - a_max)
    elif al < a_min:
        cl = cl_min * (al + _HALF_PI) / (a_min + _HALF_PI)
        sep = cd_fp * (a_min - al) / (a_min + _HALF_PI)
    else:
        cl = cl0 + a * al
        sep = 0.0
    return cl, cd0 + k * cl * cl + sep


def _eval_row(M, ucr, theta, phi, speed, yaw_rate, ogr, use_guess, iterations, jacobian, scr, vec,
              acc_out, power_out, omega_out, dacc_out, dpow_out, cur_out, dcur_out):
    """One case of :meth:`Dynamics.linearisation` (accelerations, motor power/speed/current and, with
    ``jacobian``, the analytic control derivatives); M is the :class:`ModelArrays` (as a plain
    tuple, :func:`flat`), scr (5, Np) and vec (≥ 40,) are scratch."""
    # unpacked in ModelArrays field order, each local named as its field (a test checks this):
    # tuple unpacking compiles to faster code than attribute access on the record (~10 %)
    (channel, axis, r_cross_axis_m, spin, rotor_inertia_kg_m2, diameter_m, kv_rad_s_per_V, kt_Nm_per_A,
     resistance_ohm, idle_current_A, k_thrust, k_power, cp00, rotor_voltage_V, esc_efficiency, j_axes,
     omega_axes, ct_table, cp_table, nj, nw, jac_thrust, jac_torque, h_axis, rotor_channels, rotor_batteries,
     mass_kg, inertia_kg_m2, inertia_inv, gravity_m_s2, air_density_kg_m3, drag_areas_m2, r_drag_m,
     r_drag_points_m, r_wing_m, wing_ny, wing_nz, wing_incidence_rad, wing_area_m2, wing_lift_slope_per_rad,
     wing_cl0, wing_cl_max, wing_cl_min, wing_cd0, wing_k, wing_cd_flat_plate, wing_channel1, wing_channel2,
     wing_bias1, wing_bias2, delta_min_rad, delta_range_rad, tau_a, wing_channels, wing_slope_step_rad) = M
    n_p = channel.shape[0]
    n_w = r_wing_m.shape[0]
    n_ch = ucr.shape[0]
    co = vec[0:6]
    force = vec[6:9]
    mom = vec[9:12]
    v_b = vec[12:15]
    om = vec[15:18]
    c_z = vec[18:21]
    hrot = vec[21:24]
    d_rot = vec[24:30]
    fw = vec[30:33]
    dfw = vec[33:36]
    vl = vec[36:39]
    thrust_p = scr[0]
    torque_p = scr[1]
    dth = scr[2]
    dtq = scr[3]
    dom = scr[4]
    st, ct_ = math.sin(theta), math.cos(theta)
    sp, cp_ = math.sin(phi), math.cos(phi)
    v_b[0], v_b[1], v_b[2] = speed * ct_, speed * (sp * st), speed * (cp_ * st)
    c_z[0], c_z[1], c_z[2] = -st, sp * ct_, cp_ * ct_
    om[0], om[1], om[2] = yaw_rate * c_z[0], yaw_rate * c_z[1], yaw_rate * c_z[2]
    rotating = yaw_rate != 0.0
    # ---------------- rotors: steady motor speed (propulsion.solve_motor_speed)
    for i in range(n_p):
        u = ucr[channel[i]]
        v_ax = v_b[0] * axis[i, 0] + v_b[1] * axis[i, 1] + v_b[2] * axis[i, 2]
        if v_ax < 0.0:
            v_ax = 0.0
        bc = resistance_ohm[i] * idle_current_A[i]
        on = u > 0.0
        v_m = (rotor_voltage_V[i] - bc) * u + bc if on else 0.0
        a = kt_Nm_per_A[i] / resistance_ohm[i] * (v_m - resistance_ohm[i] * idle_current_A[i])
        bb = kt_Nm_per_A[i] / (resistance_ohm[i] * kv_rad_s_per_V[i])
        kp = k_power[i]
        on_a = a > 0.0
        if not on_a:
            a = 0.0
        c0 = max(cp00[i], 1e-6) * kp
        if use_guess and ogr[i] > 0.0:
            omega = ogr[i]
        else:
            omega = (-bb + math.sqrt(bb * bb + 4.0 * c0 * a)) / (2.0 * c0)
        omega_free = a / bb
        hi = 4.0 * omega_free + 1.0
        lo = 0.0
        vd = v_ax * _TWO_PI / diameter_m[i]
        for _ in range(iterations):
            w = max(omega, 1e-9)
            jj = vd / w
            _coeffs(i, jj, w, j_axes, omega_axes, ct_table, cp_table, nj, nw, co)
            f = a - bb * w - co[1] * kp * w * w
            df = -bb - kp * (2.0 * w * co[1] - w * jj * co[2] + w * w * co[3])
            if f > 0.0:
                lo = max(lo, w)
            else:
                hi = min(hi, w)
            df = min(df, -0.1 * bb)
            step = w - f / df
            if step < lo or step > hi:
                omega = 0.5 * (lo + hi)
            else:
                omega = step
        if not on_a:
            omega = 0.0
        # ---------------- operating point (propulsion.motor_operating_point)
        w = max(omega, 1e-9)
        jj = v_ax * _TWO_PI / (w * diameter_m[i])
        _coeffs(i, jj, w, j_axes, omega_axes, ct_table, cp_table, nj, nw, co)
        w2 = omega * omega
        thrust_p[i] = max(co[0], 0.0) * k_thrust[i] * w2
        shaft = max(co[1], 0.0) * kp * w2 * omega
        torque_p[i] = shaft / w if on else 0.0
        cur = max((v_m - omega / kv_rad_s_per_V[i]) / resistance_ohm[i], idle_current_A[i]) if on else 0.0
        power_out[i] = v_m * cur / esc_efficiency
        omega_out[i] = omega
        cur_out[i] = cur
        if jacobian:
            wj = w * jj
            gq = 2.0 * w * co[1] - wj * co[2] + w2 * co[3]
            dfi = min(-bb - kp * gq, -1e-3 * bb)
            dvm = rotor_voltage_V[i] - bc
            d_omega = (kt_Nm_per_A[i] / resistance_ohm[i]) * dvm / (-dfi)
            gt = 2.0 * w * co[0] - wj * co[4] + w2 * co[5]
            dth[i] = (k_thrust[i] * gt if co[0] > 0.0 else 0.0) * d_omega
            dtq[i] = (kp * gq if co[1] > 0.0 else 0.0) * d_omega
            dom[i] = d_omega
            d_cur = ((dvm - d_omega / kv_rad_s_per_V[i]) / resistance_ohm[i]
                     if (v_m - omega / kv_rad_s_per_V[i]) / resistance_ohm[i] > idle_current_A[i] else 0.0)
            d_pow = (dvm * cur + v_m * d_cur) / esc_efficiency
            for c in range(n_ch):
                dpow_out[i, c] = 0.0
                dcur_out[i, c] = 0.0
            dpow_out[i, channel[i]] = d_pow
            dcur_out[i, channel[i]] = d_cur
    # forces and moments of the rotors
    for k in range(3):
        fs = 0.0
        ms = 0.0
        hs = 0.0
        for i in range(n_p):
            fs += thrust_p[i] * axis[i, k]
            ms += thrust_p[i] * r_cross_axis_m[i, k] - spin[i] * torque_p[i] * axis[i, k]
            hs += rotor_inertia_kg_m2[i] * spin[i] * omega_out[i] * axis[i, k]
        force[k] = fs
        mom[k] = ms
        hrot[k] = hs
    if rotating:
        mom[0] -= om[1] * hrot[2] - om[2] * hrot[1]
        mom[1] -= om[2] * hrot[0] - om[0] * hrot[2]
        mom[2] -= om[0] * hrot[1] - om[1] * hrot[0]
        # body drag at two half-area points r_drag_m ± k
        for pt in range(2):
            rx, ry, rz = r_drag_points_m[pt, 0], r_drag_points_m[pt, 1], r_drag_points_m[pt, 2]
            vl[0] = v_b[0] + (om[1] * rz - om[2] * ry)
            vl[1] = v_b[1] + (om[2] * rx - om[0] * rz)
            vl[2] = v_b[2] + (om[0] * ry - om[1] * rx)
            for k in range(3):
                fw[k] = 0.5 * (-0.5 * air_density_kg_m3 * drag_areas_m2[k] * abs(vl[k]) * vl[k])
                force[k] += fw[k]
            mom[0] += ry * fw[2] - rz * fw[1]
            mom[1] += rz * fw[0] - rx * fw[2]
            mom[2] += rx * fw[1] - ry * fw[0]
    else:
        for k in range(3):
            fw[k] = -0.5 * air_density_kg_m3 * drag_areas_m2[k] * abs(v_b[k]) * v_b[k]
            force[k] += fw[k]
        rx, ry, rz = r_drag_m[0], r_drag_m[1], r_drag_m[2]
        mom[0] += ry * fw[2] - rz * fw[1]
        mom[1] += rz * fw[0] - rx * fw[2]
        mom[2] += rx * fw[1] - ry * fw[0]
    if jacobian:
        for k in range(6):
            for c in range(n_ch):
                dacc_out[k, c] = 0.0
    # ---------------- wings
    for wi in range(n_w):
        rx, ry, rz = r_wing_m[wi, 0], r_wing_m[wi, 1], r_wing_m[wi, 2]
        if rotating:
            u_w = v_b[0] + (om[1] * rz - om[2] * ry)
            v_w = v_b[1] + (om[2] * rx - om[0] * rz)
            w_w = v_b[2] + (om[0] * ry - om[1] * rx)
        else:
            u_w, v_w, w_w = v_b[0], v_b[1], v_b[2]
        vn = w_w * wing_nz[wi] + v_w * wing_ny[wi]
        alpha = math.atan2(vn, u_w)
        d1 = (wing_bias1[wi] * (delta_min_rad + delta_range_rad * ucr[wing_channel1[wi]])
              if wing_channel1[wi] >= 0 else 0.0)
        d2 = (wing_bias2[wi] * (delta_min_rad + delta_range_rad * ucr[wing_channel2[wi]])
              if wing_channel2[wi] >= 0 else 0.0)
        alpha_e = alpha + tau_a * (d1 + d2) + wing_incidence_rad[wi]
        cl, cd = _wing_cl_cd(alpha_e, wing_lift_slope_per_rad[wi], wing_cl0[wi], wing_cl_max[wi], wing_cl_min[wi],
                             wing_cd0[wi], wing_k[wi], wing_cd_flat_plate[wi])
        qs = 0.5 * air_density_kg_m3 * (u_w * u_w + vn * vn) * wing_area_m2[wi]
        lift = qs * cl
        drag = qs * cd
        sa, ca = math.sin(alpha), math.cos(alpha)
        fperp = -lift * ca - drag * sa
        fw[0], fw[1], fw[2] = lift * sa - drag * ca, fperp * wing_ny[wi], fperp * wing_nz[wi]
        for k in range(3):
            force[k] += fw[k]
        mom[0] += ry * fw[2] - rz * fw[1]
        mom[1] += rz * fw[0] - rx * fw[2]
        mom[2] += rx * fw[1] - ry * fw[0]
        if jacobian:
            hh = wing_slope_step_rad
            cl2, cd2 = _wing_cl_cd(alpha_e + hh, wing_lift_slope_per_rad[wi], wing_cl0[wi], wing_cl_max[wi],
                                   wing_cl_min[wi], wing_cd0[wi], wing_k[wi], wing_cd_flat_plate[wi])
            dl = qs * (cl2 - cl) / hh
            dd = qs * (cd2 - cd) / hh
            dfp = -dl * ca - dd * sa
            dfw[0], dfw[1], dfw[2] = dl * sa - dd * ca, dfp * wing_ny[wi], dfp * wing_nz[wi]
            mx = ry * dfw[2] - rz * dfw[1]
            my = rz * dfw[0] - rx * dfw[2]
            mz = rx * dfw[1] - ry * dfw[0]
            for k in range(3):
                d_rot[k] = dfw[k] / mass_kg
                d_rot[3 + k] = mx * inertia_inv[k, 0] + my * inertia_inv[k, 1] + mz * inertia_inv[k, 2]
            for c in range(n_ch):
                wc = wing_channels[wi, c]
                if wc != 0.0:
                    for k in range(6):
                        dacc_out[k, c] += d_rot[k] * wc
    # ---------------- rigid body
    for k in range(3):
        acc_out[k] = gravity_m_s2 * c_z[k] + force[k] / mass_kg
    if rotating:
        p, q, r = om[0], om[1], om[2]
        acc_out[0] += r * v_b[1] - q * v_b[2]
        acc_out[1] += p * v_b[2] - r * v_b[0]
        acc_out[2] += q * v_b[0] - p * v_b[1]
        iw0 = inertia_kg_m2[0, 0] * p + inertia_kg_m2[0, 1] * q + inertia_kg_m2[0, 2] * r
        iw1 = inertia_kg_m2[1, 0] * p + inertia_kg_m2[1, 1] * q + inertia_kg_m2[1, 2] * r
        iw2 = inertia_kg_m2[2, 0] * p + inertia_kg_m2[2, 1] * q + inertia_kg_m2[2, 2] * r
        mom[0] -= q * iw2 - r * iw1
        mom[1] -= r * iw0 - p * iw2
        mom[2] -= p * iw1 - q * iw0
    for k in range(3):
        acc_out[3 + k] = mom[0] * inertia_inv[k, 0] + mom[1] * inertia_inv[k, 1] + mom[2] * inertia_inv[k, 2]
    if jacobian:
        for i in range(n_p):
            for k in range(6):
                d_rot[k] = dth[i] * jac_thrust[i, k] + dtq[i] * jac_torque[i, k]
            if rotating:
                hx = h_axis[i, 0] * dom[i]
                hy = h_axis[i, 1] * dom[i]
                hz = h_axis[i, 2] * dom[i]
                cx = om[1] * hz - om[2] * hy
                cy = om[2] * hx - om[0] * hz
                cz = om[0] * hy - om[1] * hx
                for k in range(3):
                    d_rot[3 + k] -= cx * inertia_inv[k, 0] + cy * inertia_inv[k, 1] + cz * inertia_inv[k, 2]
            c = channel[i]
            for k in range(6):
                dacc_out[k, c] += d_rot[k]


def _evaluate_batch(M, uc, theta, phi, speed, yaw_rate, omega_guess, use_guess, iterations, jacobian,
                    acc_out, power_out, omega_out, dacc_out, dpow_out, cur_out, dcur_out):
    n_p = power_out.shape[1]
    scr = np.empty((5, n_p))
    vec = np.empty(40)
    for b in range(uc.shape[0]):
        og = omega_guess[b] if use_guess else omega_out[b]
        if jacobian:
            _eval_row(M, uc[b], theta[b], phi[b], speed[b], yaw_rate[b], og, use_guess, iterations, _TRUE, scr, vec,
                      acc_out[b], power_out[b], omega_out[b], dacc_out[b], dpow_out[b], cur_out[b], dcur_out[b])
        else:
            _eval_row(M, uc[b], theta[b], phi[b], speed[b], yaw_rate[b], og, use_guess, iterations, _FALSE, scr, vec,
                      acc_out[b], power_out[b], omega_out[b], dacc_out[0], dpow_out[0], cur_out[b], dcur_out[0])


# ---------------------------------------------------------------------- the fast solver's LM

def _fill_z(P, S, z, acc, power, ucr, cur, aw, sw, lim_on, lw):
    """Residual vector of one evaluated case (:class:`TrimProblem` residuals with the pull, the
    power offset and, with ``lim_on``, the motor-current hinge)."""
    (lo, hi, weights, w3, n_ch, n_att, tol, current_limit_A) = P     # TrimArrays field order (tested)
    for k in range(6):
        z[k] = acc[k] * (aw[k] * weights[k])
    n_p = power.shape[0]
    m = 6 + n_p
    for i in range(n_p):
        z[6 + i] = w3 * math.sqrt(abs(power[i]) + S.power_offset_W)
    for c in range(n_ch):
        z[m + c] = sw * (ucr[c] - 0.5)
    if lim_on:
        for i in range(n_p):
            ex = cur[i] / current_limit_A[i] - S.limit_margin
            z[m + n_ch + i] = lw * ex if ex > 0.0 else 0.0


def _work(n_p, n_ch, n, big_m):
    """Scratch arrays of :func:`_resjac_row`."""
    return (np.empty((5, n_p)), np.empty(40), np.empty(n_p), np.empty(n_p), np.empty((6, n_ch)), np.empty((n_p, n_ch)),
            np.empty((n_p, n_ch)), np.empty(6), np.empty(n_p), np.empty(n_p), np.empty(n_p), np.empty(big_m),
            np.empty(n))


def _resjac_row(M, P, S, y, spd, yaw, og, use_guess, aw, sw, lim_on, lw, z, jt, acc, om, W):
    """z (M,), Jᵀ (n, M), acc (6,), ω (Np,) of one point: analytic control columns, forward-difference
    attitude columns; W is :func:`_work`."""
    (scr, vec, power, cur, dacc, dpow, dcur, acc2, pow2, om2, cur2, z2, yp) = W
    (lo, hi, weights, w3, n_ch, n_att, tol, current_limit_A) = P     # TrimArrays field order (tested)
    step = S.attitude_step_rad
    n_p = power.shape[0]
    m = 6 + n_p
    n = n_ch + n_att
    big_m = z.shape[0]
    iters = S.newton_warm if use_guess else S.newton_cold
    phi = y[n_ch + 1] if n_att == 2 else 0.0
    ucr = y[:n_ch]
    _eval_row(M, ucr, y[n_ch], phi, spd, yaw, og, use_guess, iters, _TRUE, scr, vec, acc, power, om, dacc, dpow, cur,
              dcur)
    _fill_z(P, S, z, acc, power, ucr, cur, aw, sw, lim_on, lw)
    for j in range(n):
        for k in range(big_m):
            jt[j, k] = 0.0
    for c in range(n_ch):
        for k in range(6):
            jt[c, k] = dacc[k, c] * (aw[k] * weights[k])
        for i in range(n_p):
            root = math.sqrt(abs(power[i]) + S.power_offset_W)
            sg = 1.0 if power[i] > 0.0 else (-1.0 if power[i] < 0.0 else 0.0)
            jt[c, 6 + i] = dpow[i, c] * (w3 * 0.5 * sg / root)
        jt[c, m + c] = sw
        if lim_on:
            for i in range(n_p):
                if cur[i] / current_limit_A[i] - S.limit_margin > 0.0:
                    jt[c, m + n_ch + i] = dcur[i, c] * (lw / current_limit_A[i])
    for a in range(n_att):
        for k in range(n):
            yp[k] = y[k]
        h = -step if y[n_ch + a] + step > hi[n_ch + a] else step
        yp[n_ch + a] += h
        php = yp[n_ch + 1] if n_att == 2 else 0.0
        _eval_row(M, yp[:n_ch], yp[n_ch], php, spd, yaw, og, use_guess, iters, _FALSE, scr, vec, acc2, pow2, om2,
                  dacc, dpow, cur2, dcur)
        _fill_z(P, S, z2, acc2, pow2, yp[:n_ch], cur2, aw, sw, lim_on, lw)
        for k in range(big_m):
            jt[n_ch + a, k] = (z2[k] - z[k]) / h


def _resjac_batch(M, P, S, y, speeds, yaw, omega_guess, use_guess, sw, z_out, jt_out, acc_out, om_out):
    """:func:`_resjac_row` of every row of y (acceleration weights 1, no limit hinge)."""
    n_p = om_out.shape[1]
    n = y.shape[1]
    big_m = z_out.shape[1]
    W = _work(n_p, P.n_ch, n, big_m)
    aw = np.ones(6)
    for b in range(y.shape[0]):
        og = omega_guess[b] if use_guess else om_out[b]
        _resjac_row(M, P, S, y[b], speeds[b], yaw[b], og, use_guess, aw, sw, _FALSE, 0.0, z_out[b], jt_out[b],
                    acc_out[b], om_out[b], W)


def _solve(a, b, x):
    """x = a⁻¹ b by Gaussian elimination with partial pivoting (a, b overwritten); False if singular."""
    n = b.shape[0]
    for c in range(n):
        p = c
        best = abs(a[c, c])
        for r in range(c + 1, n):
            if abs(a[r, c]) > best:
                best = abs(a[r, c])
                p = r
        if best == 0.0 or not math.isfinite(best):
            return False
        if p != c:
            for k in range(n):
                t = a[c, k]
                a[c, k] = a[p, k]
                a[p, k] = t
            t = b[c]
            b[c] = b[p]
            b[p] = t
        piv = a[c, c]
        for r in range(c + 1, n):
            f = a[r, c] / piv
            if f != 0.0:
                for k in range(c, n):
                    a[r, k] -= f * a[c, k]
                b[r] -= f * b[c]
    for c in range(n - 1, -1, -1):
        s = b[c]
        for k in range(c + 1, n):
            s -= a[c, k] * x[k]
        x[c] = s / a[c, c]
    return True


def _dot(a, b):
    s = 0.0
    for k in range(a.shape[0]):
        s += a[k] * b[k]
    return s


def _amax(acc):
    m = 0.0
    for k in range(6):
        if abs(acc[k]) > m:
            m = abs(acc[k])
    return m


def _lm_kernel(M, P, S, y0, speeds, yaw, max_iter, lim_on, lw, big_m, y_out, acc_out, cost_out):
    """The fast solver's bounded Levenberg–Marquardt, one start at a time (M: ModelArrays, P:
    TrimArrays, S: FastSolverSettings). Returns the number of single-case evaluations."""
    (lo, hi, weights, w3, n_ch, n_att, tol, current_limit_A) = P     # TrimArrays field order (tested)
    n_p = current_limit_A.shape[0]
    n = n_ch + n_att
    m = 6 + n_p
    W = _work(n_p, n_ch, n, big_m)
    y = np.empty(n)
    z = np.empty(big_m)
    jt = np.empty((n, big_m))
    acc = np.empty(6)
    om = np.empty(n_p)
    yt = np.empty(n)
    zt = np.empty(big_m)
    jtt = np.empty((n, big_m))
    acct = np.empty(6)
    omt = np.empty(n_p)
    yc = np.empty(n)
    zc = np.empty(big_m)
    jc = np.empty((n, big_m))
    accc = np.empty(6)
    omc = np.empty(n_p)
    a = np.empty((n, n))
    g = np.empty(n)
    delta = np.empty(n)
    rhs = np.empty(n)
    aat = np.empty((6, 6))
    w6 = np.empty(6)
    r6 = np.empty(6)
    aw = np.empty(6)
    fixed = np.empty(n, dtype=np.bool_)
    zlin = np.empty(big_m)
    evals = 0
    tol_done = S.done_fraction * tol
    for s in range(y0.shape[0]):
        spd = speeds[s]
        yr = yaw[s]
        for k in range(n):
            y[k] = min(max(y0[s, k], lo[k]), hi[k])
        for k in range(6):
            aw[k] = 1.0
        sw = S.surface_weight
        _resjac_row(M, P, S, y, spd, yr, om, _FALSE, aw, sw, lim_on, lw, z, jt, acc, om, W)
        evals += 1 + n_att
        cost = _dot(z, z)
        lam = S.lambda_start
        slow = 0
        for _it in range(max_iter):
            # normal equations, damped
            dmax = 0.0
            for i in range(n):
                for j in range(i, n):
                    v = 0.0
                    for k in range(big_m):
                        v += jt[i, k] * jt[j, k]
                    a[i, j] = v
                    a[j, i] = v
                g[i] = _dot(jt[i], z)
                if a[i, i] > dmax:
                    dmax = a[i, i]
            for i in range(n):
                a[i, i] += lam * (a[i, i] + S.damping_floor * (1.0 + dmax))
            for i in range(n):
                fixed[i] = (y[i] <= lo[i] + S.bound_tol and g[i] > 0.0) or (y[i] >= hi[i] - S.bound_tol and g[i] < 0.0)
            for i in range(n):
                if fixed[i]:
                    g[i] = 0.0
                    for j in range(n):
                        a[i, j] = 0.0
                        a[j, i] = 0.0
                    a[i, i] = 1.0
            for i in range(n):
                rhs[i] = g[i]
            # keep the diagonal for the fallback (the solve overwrites a)
            for i in range(n):
                yc[i] = a[i, i]
            ok_solve = _solve(a, rhs, delta)
            if ok_solve:
                for i in range(n):
                    delta[i] = -delta[i]
            else:
                for i in range(n):
                    delta[i] = -g[i] / (yc[i] + 1e-12)
            for i in range(n):
                yt[i] = min(max(y[i] + delta[i], lo[i]), hi[i])
            for k in range(big_m):
                v = z[k]
                for i in range(n):
                    v += jt[i, k] * (yt[i] - y[i])
                zlin[k] = v
            predicted = cost - _dot(zlin, zlin)
            _resjac_row(M, P, S, yt, spd, yr, om, _TRUE, aw, sw, lim_on, lw, zt, jtt, acct, omt, W)
            evals += 1 + n_att
            ct = _dot(zt, zt)
            if ct >= cost and _amax(acc) <= S.soc_acc:
                # second-order correction: minimum-norm Gauss-Newton step on the accelerations
                tr = 0.0
                for i in range(6):
                    for j in range(6):
                        v = 0.0
                        for k in range(n):
                            v += jtt[k, i] * jtt[k, j]
                        aat[i, j] = v
                    tr += aat[i, i]
                mu = S.soc_regularisation * (1.0 + tr)
                for i in range(6):
                    aat[i, i] += mu
                    r6[i] = zt[i]
                if _solve(aat, r6, w6):
                    for k in range(n):
                        v = 0.0
                        for i in range(6):
                            v += jtt[k, i] * w6[i]
                        yc[k] = min(max(yt[k] - v, lo[k]), hi[k])
                    _resjac_row(M, P, S, yc, spd, yr, omt, _TRUE, aw, sw, lim_on, lw, zc, jc, accc, omc, W)
                    evals += 1 + n_att
                    cc = _dot(zc, zc)
                    if cc < ct:
                        yt[:] = yc
                        zt[:] = zc
                        jtt[:, :] = jc
                        acct[:] = accc
                        omt[:] = omc
                        ct = cc
            ok = ct < cost
            gain = cost - ct
            if ok:
                y[:] = yt
                z[:] = zt
                jt[:, :] = jtt
                acc[:] = acct
                om[:] = omt
                cost = ct
                lam = max(lam * S.lambda_down, S.lambda_min)
            else:
                lam = lam * S.lambda_up
            amax = _amax(acc)
            small_acc = amax <= tol_done
            tiny = predicted <= S.settle_gain * cost
            settled = (((amax <= tol) and ((ok and gain <= S.settle_gain * ct) or tiny))
                       or (predicted <= S.min_predicted_gain * cost))
            stalled = lam > S.lambda_stalled
            stuck = (not ok) and small_acc and lam > S.lambda_stuck
            far = amax > tol
            if far and max(gain, 0.0) < S.hopeless_gain * cost:
                slow += 1
            else:
                slow = 0
            hopeless = slow >= S.hopeless_after
            done = settled or stalled or stuck or hopeless
            if done and amax > tol and amax < S.release_acc and sw > 0.0:
                # release the pull towards uc = 0.5; weight up the accelerations over tolerance
                sw = 0.0
                for c in range(n_ch):
                    z[m + c] = 0.0
                    for i in range(n):
                        jt[i, m + c] = 0.0
                for k in range(6):
                    f = S.release_factor if abs(acc[k]) > tol else 1.0
                    aw[k] *= f
                    z[k] *= f
                    for i in range(n):
                        jt[i, k] *= f
                cost = _dot(z, z)
                lam = S.lambda_start
                slow = 0
                done = False
            if done:
                break
        for k in range(n):
            y_out[s, k] = y[k]
        for k in range(6):
            acc_out[s, k] = acc[k]
        cost_out[s] = cost
    return evals



def bland_simplex(tab, basis, r, w, max_iter, eps):
    """Optimise a dense simplex tableau in place with Bland's rule; True when optimal.

    ``tab`` is (r + 1, w + 1): constraint rows 0…r−1 with the right-hand side in column w, the
    reduced costs (of a maximisation) in row r; ``basis`` holds each row's basic column. False
    when ``max_iter`` pivots did not reach the optimum or the LP is unbounded.
    """
    for _it in range(max_iter):
        col = -1
        for j in range(w):      # Bland: the first improving column
            if tab[r, j] < -eps:
                col = j
                break
        if col < 0:
            return True
        row = -1
        best = 0.0
        cmax = 0.0
        for k in range(r):
            if abs(tab[k, col]) > cmax:
                cmax = abs(tab[k, col])
        ptol = max(1e-9 * cmax, 1e-14)
        for k in range(r):
            if tab[k, col] > ptol:
                ratio = max(tab[k, w], 0.0) / tab[k, col]
                if row < 0 or ratio < best - eps or (abs(ratio - best) <= eps and basis[k] < basis[row]):
                    row = k
                    best = ratio
        if row < 0:
            return False        # unbounded
        piv = tab[row, col]
        for j in range(w + 1):
            tab[row, j] /= piv
        for k in range(r + 1):
            if k != row:
                f = tab[k, col]
                if f != 0.0:
                    for j in range(w + 1):
                        tab[k, j] -= f * tab[row, j]
        basis[row] = col
    return False


def _minimax_lp(jac, a, lo, hi, d_out):
    """min_d max_k |a_k + (jac·d)_k| subject to lo ≤ d ≤ hi (lo ≤ 0 ≤ hi); returns that maximum.

    A dense tableau simplex with Bland's rule (the LP is tiny: 12 + n + 1 rows). Substituting
    d = lo + s and t = T0 − q with T0 = max |a + jac·lo| makes s = 0, q = 0 a feasible vertex,
    so no phase 1 is needed; the objective is max q. The accelerations are scaled to max |jac| = 1
    first and the pivot test is relative to the column, so the answer does not depend on the
    Jacobian's units. Returns NaN when it fails to terminate; the maximum returned is evaluated
    at the returned d.
    """
    m6, n = jac.shape
    r = 2 * m6 + n + 1          # rows: two per acceleration, the box of s, q <= T0
    nv = n + 1                  # structural variables s (n), q
    w = nv + r                  # + one slack per row
    tab = np.zeros((r + 1, w + 1))
    scale = 0.0
    for k in range(m6):
        for i in range(n):
            if abs(jac[k, i]) > scale:
                scale = abs(jac[k, i])
    if scale == 0.0:
        scale = 1.0
    base = np.empty(m6)
    t0 = 0.0
    for k in range(m6):
        v = a[k]
        for i in range(n):
            v += jac[k, i] * lo[i]
        base[k] = v / scale
        if abs(base[k]) > t0:
            t0 = abs(base[k])
    for k in range(m6):
        for i in range(n):
            tab[k, i] = jac[k, i] / scale
            tab[m6 + k, i] = -jac[k, i] / scale
        tab[k, n] = 1.0
        tab[m6 + k, n] = 1.0
        tab[k, w] = t0 - base[k]
        tab[m6 + k, w] = t0 + base[k]
    for i in range(n):
        tab[2 * m6 + i, i] = 1.0
        tab[2 * m6 + i, w] = hi[i] - lo[i]
    tab[r - 1, n] = 1.0
    tab[r - 1, w] = t0
    basis = np.empty(r, dtype=np.int64)
    for k in range(r):
        tab[k, nv + k] = 1.0
        basis[k] = nv + k
    tab[r, n] = -1.0            # objective row: reduced costs of max q
    done = bland_simplex(tab, basis, r, w, 50 * r, 1e-12)
    if not done:
        return math.nan
    for i in range(n):
        d_out[i] = lo[i]
    for k in range(r):
        b = basis[k]
        if b < n:
            d_out[b] = lo[b] + tab[k, w]
    for i in range(n):
        d_out[i] = min(max(d_out[i], lo[i]), hi[i])
    t = 0.0
    for k in range(m6):
        v = a[k]
        for i in range(n):
            v += jac[k, i] * d_out[i]
        if abs(v) > t:
            t = abs(v)
    return t



if AVAILABLE:  # pragma: no cover - depends on the environment
    _jit = _nb.njit(cache=True, fastmath=False, nogil=True)
    _locate = _jit(_locate)
    _coeffs = _jit(_coeffs)
    _wing_cl_cd = _jit(_wing_cl_cd)
    _eval_row = _jit(_eval_row)
    _evaluate_batch = _jit(_evaluate_batch)
    _fill_z = _jit(_fill_z)
    _work = _jit(_work)
    _resjac_row = _jit(_resjac_row)
    _resjac_batch = _jit(_resjac_batch)
    _solve = _jit(_solve)
    _dot = _jit(_dot)
    _amax = _jit(_amax)
    _lm_kernel = _jit(_lm_kernel)
    bland_simplex = _jit(bland_simplex)
    _minimax_lp = _jit(_minimax_lp)


def _f64(x):
    return np.ascontiguousarray(x, dtype=np.float64)


def flat(M) -> tuple:
    """The :class:`~aircraftverse.physics.dynamics.ModelArrays` record as the plain tuple the kernels
    take (numba dispatches a plain tuple faster than a NamedTuple; the kernels unpack it in field
    order). :class:`~aircraftverse.physics.dynamics.Dynamics` builds it once, as ``kernel_arrays``."""
    return tuple(M)


def _evaluate(M, uc, theta, phi, speed, yaw_rate, omega_guess, iterations, jacobian: bool):
    uc = _f64(uc)
    b, n_ch = uc.shape
    n_p = M[0].shape[0]             # ModelArrays.channel
    acc = np.empty((b, 6))
    power = np.empty((b, n_p))
    omega = np.empty((b, n_p))
    cur = np.empty((b, n_p))
    shape3 = (b, n_p, n_ch) if jacobian else (1, n_p, n_ch)
    dacc = np.empty((b, 6, n_ch) if jacobian else (1, 6, n_ch))
    dpow = np.empty(shape3)
    dcur = np.empty(shape3)
    use_guess = omega_guess is not None
    og = _f64(omega_guess) if use_guess else omega
    _evaluate_batch(M, uc, _f64(theta), _f64(phi), _f64(speed), _f64(yaw_rate), og, use_guess, int(iterations),
                    jacobian, acc, power, omega, dacc, dpow, cur, dcur)
    return acc, power, omega, cur, dacc, dpow, dcur


def accelerations(M, uc, theta, phi, speed, yaw_rate, omega_guess, iterations):
    """``(acc (B, 6), power (B, Np), omega (B, Np), current (B, Np))`` of a batch of cases (see
    :meth:`~aircraftverse.physics.dynamics.Dynamics.accelerations`); M is :func:`flat` of the
    aircraft's ModelArrays, as in every kernel below."""
    return _evaluate(M, uc, theta, phi, speed, yaw_rate, omega_guess, iterations, False)[:4]


def linearisation(M, uc, theta, phi, speed, yaw_rate, omega_guess, iterations):
    """``(acc, power, omega, current, dacc (B, 6, n_ch), dpower (B, Np, n_ch), dcurrent (B, Np, n_ch))``
    (see :meth:`~aircraftverse.physics.dynamics.Dynamics.linearisation`)."""
    return _evaluate(M, uc, theta, phi, speed, yaw_rate, omega_guess, iterations, True)


def lm_batch(M, P: TrimArrays, S, y0, speeds, yaw, *, max_iter: int, limit_weight=None):
    """The fast solver's Levenberg–Marquardt from every row of y0 (S: the solver settings).

    Returns ``(y (B, n), acc (B, 6), cost (B,), evaluations)``.
    """
    y0 = _f64(y0)
    s_count, n = y0.shape
    lim_on = limit_weight is not None
    n_p = M[0].shape[0]             # ModelArrays.channel
    big_m = 6 + n_p + P.n_ch + (n_p if lim_on else 0)
    y = np.empty((s_count, n))
    acc = np.empty((s_count, 6))
    cost = np.empty(s_count)
    evals = _lm_kernel(M, P, S, y0, _f64(speeds), _f64(yaw), int(max_iter), lim_on,
                       float(limit_weight) if lim_on else 0.0, int(big_m), y, acc, cost)
    return y, acc, cost, int(evals)


def residual_jacobian(M, P: TrimArrays, S, y, speeds, yaw, omega_guess, surface_weight: float):
    """Residuals z (B, M), Jᵀ (B, n, M), accelerations (B, 6) and motor speeds (B, Np) of points y
    (B, n), with the pull ``surface_weight`` and without the limit hinge (M = 6 + Np + n_ch)."""
    y = _f64(y)
    b, n = y.shape
    n_p = M[0].shape[0]             # ModelArrays.channel
    big_m = 6 + n_p + P.n_ch
    z = np.empty((b, big_m))
    jt = np.empty((b, n, big_m))
    acc = np.empty((b, 6))
    om = np.empty((b, n_p))
    use_guess = omega_guess is not None
    og = _f64(omega_guess) if use_guess else om
    _resjac_batch(M, P, S, y, _f64(speeds), _f64(yaw), og, use_guess, float(surface_weight), z, jt, acc, om)
    return z, jt, acc, om


def minimax_step(jac, acc, lo, hi):
    """The step d (n,) minimising max |acc + jac·d| within lo ≤ d ≤ hi, and that maximum (or None)."""
    d = np.empty(jac.shape[1])
    t = _minimax_lp(_f64(jac), _f64(acc), _f64(lo), _f64(hi), d)
    return (d, t) if t == t else (None, None)
