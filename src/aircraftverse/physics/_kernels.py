"""Optional compiled (numba) kernel of :meth:`Dynamics.evaluate` (accelerations, motor powers and
speeds, and the analytic control Jacobian) — the inner loop of the fast trim solver.

The kernel is the same arithmetic as the numpy code of :mod:`.dynamics` and :mod:`.propulsion`
(same formulas, same motor-speed Newton iteration, same forward difference of the wing
coefficients), one case at a time, so the two paths agree to rounding (≈1e-12 relative; tested).
It is used when numba imports and ``AIRCRAFTVERSE_NO_NUMBA`` is not set; otherwise the numpy
path runs. Compilation (a few seconds) happens on the first call and is cached on disk
(``cache=True``).
"""

from __future__ import annotations

import math
import os

import numpy as np

__all__ = ["AVAILABLE", "evaluate_batch", "lm_batch", "minimax_step"]

AVAILABLE = False
if not os.environ.get("AIRCRAFTVERSE_NO_NUMBA"):
    try:  # pragma: no cover - depends on the environment
        import numba as _nb

        AVAILABLE = True
    except Exception:  # ImportError, or a numba/numpy version mismatch
        AVAILABLE = False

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


def _eval_row(C, ucr, theta, phi, speed, yaw_rate, ogr, use_guess, iterations, jacobian, scr, vec,
              acc_out, power_out, omega_out, dacc_out, dpow_out, cur_out, dcur_out):
    """One case of :meth:`Dynamics.evaluate` (accelerations, motor power/speed/current and, with
    ``jacobian``, the analytic control derivatives); C is :func:`_constants`, scr (5, Np) and
    vec (≥ 40,) are scratch."""
    (channel, axis, r_cross_n, spin, rot_inertia, diameter, kv, kt, rw, i0, k_thrust, k_power, cp00,
     volt, eta, j_axes, w_axes, ct_tab, cp_tab, nj, nw, jac_thrust, jac_torque, h_axis,
     mass, inertia, inv, g, rho, areas, r_fuse, r_pts,
     r_wing, w_ny, w_nz, w_inc, w_area, w_a, w_cl0, w_clmax, w_clmin, w_cd0, w_k, w_cdfp,
     w_ch1, w_ch2, w_bias1, w_bias2, d_min, d_range, tau_a, wing_channels) = C
    n_p = channel.shape[0]
    n_w = r_wing.shape[0]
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
    v = speed
    r_w = yaw_rate
    v_b[0], v_b[1], v_b[2] = v * ct_, v * (sp * st), v * (cp_ * st)
    c_z[0], c_z[1], c_z[2] = -st, sp * ct_, cp_ * ct_
    om[0], om[1], om[2] = r_w * c_z[0], r_w * c_z[1], r_w * c_z[2]
    rotating = r_w != 0.0
    # ---------------- rotors: steady motor speed (propulsion.solve_motor_speed)
    for i in range(n_p):
        u = ucr[channel[i]]
        v_ax = v_b[0] * axis[i, 0] + v_b[1] * axis[i, 1] + v_b[2] * axis[i, 2]
        if v_ax < 0.0:
            v_ax = 0.0
        bc = rw[i] * i0[i]
        on = u > 0.0
        v_m = (volt[i] - bc) * u + bc if on else 0.0
        a = kt[i] / rw[i] * (v_m - rw[i] * i0[i])
        bb = kt[i] / (rw[i] * kv[i])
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
        vd = v_ax * _TWO_PI / diameter[i]
        for _ in range(iterations):
            w = max(omega, 1e-9)
            jj = vd / w
            _coeffs(i, jj, w, j_axes, w_axes, ct_tab, cp_tab, nj, nw, co)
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
        jj = v_ax * _TWO_PI / (w * diameter[i])
        _coeffs(i, jj, w, j_axes, w_axes, ct_tab, cp_tab, nj, nw, co)
        w2 = omega * omega
        thrust_p[i] = max(co[0], 0.0) * k_thrust[i] * w2
        shaft = max(co[1], 0.0) * kp * w2 * omega
        torque_p[i] = shaft / w if on else 0.0
        cur = max((v_m - omega / kv[i]) / rw[i], i0[i]) if on else 0.0
        power_out[i] = v_m * cur / eta
        omega_out[i] = omega
        cur_out[i] = cur
        if jacobian:
            wj = w * jj
            gq = 2.0 * w * co[1] - wj * co[2] + w2 * co[3]
            dfi = min(-bb - kp * gq, -1e-3 * bb)
            dvm = volt[i] - bc
            d_omega = (kt[i] / rw[i]) * dvm / (-dfi)
            gt = 2.0 * w * co[0] - wj * co[4] + w2 * co[5]
            dth[i] = (k_thrust[i] * gt if co[0] > 0.0 else 0.0) * d_omega
            dtq[i] = (kp * gq if co[1] > 0.0 else 0.0) * d_omega
            dom[i] = d_omega
            d_cur = (dvm - d_omega / kv[i]) / rw[i] if (v_m - omega / kv[i]) / rw[i] > i0[i] else 0.0
            d_pow = (dvm * cur + v_m * d_cur) / eta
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
            ms += thrust_p[i] * r_cross_n[i, k] - spin[i] * torque_p[i] * axis[i, k]
            hs += rot_inertia[i] * spin[i] * omega_out[i] * axis[i, k]
        force[k] = fs
        mom[k] = ms
        hrot[k] = hs
    if rotating:
        mom[0] -= om[1] * hrot[2] - om[2] * hrot[1]
        mom[1] -= om[2] * hrot[0] - om[0] * hrot[2]
        mom[2] -= om[0] * hrot[1] - om[1] * hrot[0]
        # body drag at two half-area points r_fuse ± k
        for pt in range(2):
            rx, ry, rz = r_pts[pt, 0], r_pts[pt, 1], r_pts[pt, 2]
            vl[0] = v_b[0] + (om[1] * rz - om[2] * ry)
            vl[1] = v_b[1] + (om[2] * rx - om[0] * rz)
            vl[2] = v_b[2] + (om[0] * ry - om[1] * rx)
            for k in range(3):
                fw[k] = 0.5 * (-0.5 * rho * areas[k] * abs(vl[k]) * vl[k])
                force[k] += fw[k]
            mom[0] += ry * fw[2] - rz * fw[1]
            mom[1] += rz * fw[0] - rx * fw[2]
            mom[2] += rx * fw[1] - ry * fw[0]
    else:
        for k in range(3):
            fw[k] = -0.5 * rho * areas[k] * abs(v_b[k]) * v_b[k]
            force[k] += fw[k]
        rx, ry, rz = r_fuse[0], r_fuse[1], r_fuse[2]
        mom[0] += ry * fw[2] - rz * fw[1]
        mom[1] += rz * fw[0] - rx * fw[2]
        mom[2] += rx * fw[1] - ry * fw[0]
    if jacobian:
        for k in range(6):
            for c in range(n_ch):
                dacc_out[k, c] = 0.0
    # ---------------- wings
    for wi in range(n_w):
        rx, ry, rz = r_wing[wi, 0], r_wing[wi, 1], r_wing[wi, 2]
        if rotating:
            u_w = v_b[0] + (om[1] * rz - om[2] * ry)
            v_w = v_b[1] + (om[2] * rx - om[0] * rz)
            w_w = v_b[2] + (om[0] * ry - om[1] * rx)
        else:
            u_w, v_w, w_w = v_b[0], v_b[1], v_b[2]
        vn = w_w * w_nz[wi] + v_w * w_ny[wi]
        alpha = math.atan2(vn, u_w)
        d1 = w_bias1[wi] * (d_min + d_range * ucr[w_ch1[wi]]) if w_ch1[wi] >= 0 else 0.0
        d2 = w_bias2[wi] * (d_min + d_range * ucr[w_ch2[wi]]) if w_ch2[wi] >= 0 else 0.0
        alpha_e = alpha + tau_a * (d1 + d2) + w_inc[wi]
        cl, cd = _wing_cl_cd(alpha_e, w_a[wi], w_cl0[wi], w_clmax[wi], w_clmin[wi], w_cd0[wi], w_k[wi], w_cdfp[wi])
        qs = 0.5 * rho * (u_w * u_w + vn * vn) * w_area[wi]
        lift = qs * cl
        drag = qs * cd
        sa, ca = math.sin(alpha), math.cos(alpha)
        fperp = -lift * ca - drag * sa
        fw[0], fw[1], fw[2] = lift * sa - drag * ca, fperp * w_ny[wi], fperp * w_nz[wi]
        for k in range(3):
            force[k] += fw[k]
        mom[0] += ry * fw[2] - rz * fw[1]
        mom[1] += rz * fw[0] - rx * fw[2]
        mom[2] += rx * fw[1] - ry * fw[0]
        if jacobian:
            hh = 1e-7
            cl2, cd2 = _wing_cl_cd(alpha_e + hh, w_a[wi], w_cl0[wi], w_clmax[wi], w_clmin[wi], w_cd0[wi], w_k[wi], w_cdfp[wi])
            dl = qs * (cl2 - cl) / hh
            dd = qs * (cd2 - cd) / hh
            dfp = -dl * ca - dd * sa
            dfw[0], dfw[1], dfw[2] = dl * sa - dd * ca, dfp * w_ny[wi], dfp * w_nz[wi]
            mx = ry * dfw[2] - rz * dfw[1]
            my = rz * dfw[0] - rx * dfw[2]
            mz = rx * dfw[1] - ry * dfw[0]
            for k in range(3):
                d_rot[k] = dfw[k] / mass
                d_rot[3 + k] = mx * inv[k, 0] + my * inv[k, 1] + mz * inv[k, 2]
            for c in range(n_ch):
                wc = wing_channels[wi, c]
                if wc != 0.0:
                    for k in range(6):
                        dacc_out[k, c] += d_rot[k] * wc
    # ---------------- rigid body
    for k in range(3):
        acc_out[k] = g * c_z[k] + force[k] / mass
    if rotating:
        p, q, r = om[0], om[1], om[2]
        acc_out[0] += r * v_b[1] - q * v_b[2]
        acc_out[1] += p * v_b[2] - r * v_b[0]
        acc_out[2] += q * v_b[0] - p * v_b[1]
        iw0 = inertia[0, 0] * p + inertia[0, 1] * q + inertia[0, 2] * r
        iw1 = inertia[1, 0] * p + inertia[1, 1] * q + inertia[1, 2] * r
        iw2 = inertia[2, 0] * p + inertia[2, 1] * q + inertia[2, 2] * r
        mom[0] -= q * iw2 - r * iw1
        mom[1] -= r * iw0 - p * iw2
        mom[2] -= p * iw1 - q * iw0
    for k in range(3):
        acc_out[3 + k] = mom[0] * inv[k, 0] + mom[1] * inv[k, 1] + mom[2] * inv[k, 2]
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
                    d_rot[3 + k] -= cx * inv[k, 0] + cy * inv[k, 1] + cz * inv[k, 2]
            c = channel[i]
            for k in range(6):
                dacc_out[k, c] += d_rot[k]


def _evaluate_batch(C, uc, theta, phi, speed, yaw_rate, omega_guess, use_guess, iterations, jacobian,
                    acc_out, power_out, omega_out, dacc_out, dpow_out, cur_out, dcur_out):
    n_p = C[0].shape[0]
    scr = np.empty((5, n_p))
    vec = np.empty(40)
    for b in range(uc.shape[0]):
        og = omega_guess[b] if use_guess else omega_out[b]
        if jacobian:
            _eval_row(C, uc[b], theta[b], phi[b], speed[b], yaw_rate[b], og, use_guess, iterations, True, scr, vec,
                      acc_out[b], power_out[b], omega_out[b], dacc_out[b], dpow_out[b], cur_out[b], dcur_out[b])
        else:
            _eval_row(C, uc[b], theta[b], phi[b], speed[b], yaw_rate[b], og, use_guess, iterations, False, scr, vec,
                      acc_out[b], power_out[b], omega_out[b], dacc_out[0], dpow_out[0], cur_out[b], dcur_out[0])


# ---------------------------------------------------------------------- the fast solver's LM

def _fill_z(z, acc, power, ucr, cur, aw, weights, w3, sw, m, n_ch, lim_on, lw, cur_lim):
    """Residual vector of trim._jacobian_batch at one evaluated case."""
    for k in range(6):
        z[k] = acc[k] * (aw[k] * weights[k])
    n_p = power.shape[0]
    for i in range(n_p):
        z[6 + i] = w3 * math.sqrt(abs(power[i]) + 1.0)
    for c in range(n_ch):
        z[m + c] = sw * (ucr[c] - 0.5)
    if lim_on:
        for i in range(n_p):
            ex = cur[i] / cur_lim[i] - 0.98
            z[m + n_ch + i] = lw * ex if ex > 0.0 else 0.0


def _resjac_row(C, y, spd, yaw, og, use_guess, n_ch, n_att, hi, weights, aw, w3, sw, lim_on, lw, cur_lim, step,
                z, jt, acc, om, S):
    """z (M,), Jᵀ (n, M), acc (6,), ω (Np,) of one start (trim._jacobian_batch for one row)."""
    (scr, vec, power, cur, dacc, dpow, dcur, acc2, pow2, om2, cur2, z2, yp) = S
    n_p = power.shape[0]
    m = 6 + n_p
    n = n_ch + n_att
    big_m = z.shape[0]
    iters = 2 if use_guess else 8
    phi = y[n_ch + 1] if n_att == 2 else 0.0
    ucr = y[:n_ch]
    _eval_row(C, ucr, y[n_ch], phi, spd, yaw, og, use_guess, iters, True, scr, vec, acc, power, om, dacc, dpow, cur, dcur)
    _fill_z(z, acc, power, ucr, cur, aw, weights, w3, sw, m, n_ch, lim_on, lw, cur_lim)
    for j in range(n):
        for k in range(big_m):
            jt[j, k] = 0.0
    for c in range(n_ch):
        for k in range(6):
            jt[c, k] = dacc[k, c] * (aw[k] * weights[k])
        for i in range(n_p):
            root = math.sqrt(abs(power[i]) + 1.0)
            sg = 1.0 if power[i] > 0.0 else (-1.0 if power[i] < 0.0 else 0.0)
            jt[c, 6 + i] = dpow[i, c] * (w3 * 0.5 * sg / root)
        jt[c, m + c] = sw
        if lim_on:
            for i in range(n_p):
                if cur[i] / cur_lim[i] - 0.98 > 0.0:
                    jt[c, m + n_ch + i] = dcur[i, c] * (lw / cur_lim[i])
    for a in range(n_att):
        for k in range(n):
            yp[k] = y[k]
        h = -step if y[n_ch + a] + step > hi[n_ch + a] else step
        yp[n_ch + a] += h
        php = yp[n_ch + 1] if n_att == 2 else 0.0
        _eval_row(C, yp[:n_ch], yp[n_ch], php, spd, yaw, og, use_guess, iters, False, scr, vec, acc2, pow2, om2,
                  dacc, dpow, cur2, dcur)
        _fill_z(z2, acc2, pow2, yp[:n_ch], cur2, aw, weights, w3, sw, m, n_ch, lim_on, lw, cur_lim)
        for k in range(big_m):
            jt[n_ch + a, k] = (z2[k] - z[k]) / h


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


def _lm_kernel(C, y0, speeds, yaw, lo, hi, weights, w3, n_ch, n_att, tol, max_iter, hopeless_gain, hopeless_after,
               settle_gain, soc_acc, release_acc, sw0, lim_on, lw, cur_lim, big_m, y_out, acc_out, cost_out):
    """trim._lm_batch, one start at a time. Returns the number of single-case evaluations."""
    n_p = C[0].shape[0]
    n = n_ch + n_att
    m = 6 + n_p
    S = (np.empty((5, n_p)), np.empty(40), np.empty(n_p), np.empty(n_p), np.empty((6, n_ch)), np.empty((n_p, n_ch)),
         np.empty((n_p, n_ch)), np.empty(6), np.empty(n_p), np.empty(n_p), np.empty(n_p), np.empty(big_m), np.empty(n))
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
    tol_done = 0.05 * tol
    for s in range(y0.shape[0]):
        spd = speeds[s]
        yr = yaw[s]
        for k in range(n):
            y[k] = min(max(y0[s, k], lo[k]), hi[k])
        for k in range(6):
            aw[k] = 1.0
        sw = sw0
        _resjac_row(C, y, spd, yr, om, False, n_ch, n_att, hi, weights, aw, w3, sw, lim_on, lw, cur_lim, 1e-6,
                    z, jt, acc, om, S)
        evals += 1 + n_att
        cost = _dot(z, z)
        lam = 1e-3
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
                a[i, i] += lam * (a[i, i] + 1e-9 * (1.0 + dmax))
            for i in range(n):
                fixed[i] = (y[i] <= lo[i] + 1e-12 and g[i] > 0.0) or (y[i] >= hi[i] - 1e-12 and g[i] < 0.0)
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
            _resjac_row(C, yt, spd, yr, om, True, n_ch, n_att, hi, weights, aw, w3, sw, lim_on, lw, cur_lim, 1e-6,
                        zt, jtt, acct, omt, S)
            evals += 1 + n_att
            ct = _dot(zt, zt)
            if ct >= cost and _amax(acc) <= soc_acc:
                # second-order correction: minimum-norm Gauss-Newton step on the accelerations
                tr = 0.0
                for i in range(6):
                    for j in range(6):
                        v = 0.0
                        for k in range(n):
                            v += jtt[k, i] * jtt[k, j]
                        aat[i, j] = v
                    tr += aat[i, i]
                mu = 1e-12 * (1.0 + tr)
                for i in range(6):
                    aat[i, i] += mu
                    r6[i] = zt[i]
                if _solve(aat, r6, w6):
                    for k in range(n):
                        v = 0.0
                        for i in range(6):
                            v += jtt[k, i] * w6[i]
                        yc[k] = min(max(yt[k] - v, lo[k]), hi[k])
                    _resjac_row(C, yc, spd, yr, omt, True, n_ch, n_att, hi, weights, aw, w3, sw, lim_on, lw, cur_lim,
                                1e-6, zc, jc, accc, omc, S)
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
                lam = max(lam * 0.2, 1e-12)
            else:
                lam = lam * 10.0
            amax = _amax(acc)
            small_acc = amax <= tol_done
            tiny = predicted <= settle_gain * cost
            settled = ((amax <= tol) and ((ok and gain <= settle_gain * ct) or tiny)) or (predicted <= 1e-12 * cost)
            stalled = lam > 1e8
            stuck = (not ok) and small_acc and lam > 1e3
            far = amax > tol
            if far and max(gain, 0.0) < hopeless_gain * cost:
                slow += 1
            else:
                slow = 0
            hopeless = slow >= hopeless_after
            done = settled or stalled or stuck or hopeless
            if done and amax > tol and amax < release_acc and sw > 0.0:
                # release the pull towards uc = 0.5; weight up the accelerations over tolerance
                sw = 0.0
                for c in range(n_ch):
                    z[m + c] = 0.0
                    for i in range(n):
                        jt[i, m + c] = 0.0
                for k in range(6):
                    f = 4.0 if abs(acc[k]) > tol else 1.0
                    aw[k] *= f
                    z[k] *= f
                    for i in range(n):
                        jt[i, k] *= f
                cost = _dot(z, z)
                lam = 1e-3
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
    eps = 1e-12
    done = False
    for _it in range(50 * r):
        col = -1
        for j in range(w):      # Bland: the first improving column
            if tab[r, j] < -eps:
                col = j
                break
        if col < 0:
            done = True
            break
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
            break               # unbounded: cannot happen (q <= T0)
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
    _resjac_row = _jit(_resjac_row)
    _solve = _jit(_solve)
    _dot = _jit(_dot)
    _amax = _jit(_amax)
    _lm_kernel = _jit(_lm_kernel)
    _minimax_lp = _jit(_minimax_lp)


def _constants(dyn):
    """The flat argument tuple of the kernel for one :class:`Dynamics` (cached on it)."""
    c = getattr(dyn, "_kernel_args", None)
    if c is not None:
        return c
    rs = dyn.rotors
    f = lambda x: np.ascontiguousarray(x, dtype=np.float64)  # noqa: E731
    if dyn.n_wings:
        wings = (f(dyn.r_wing), f(dyn.w_ny), f(dyn.w_nz), f(dyn.w_incidence), f(dyn.w_area), f(dyn.w_a), f(dyn.w_cl0),
                 f(dyn.w_clmax), f(dyn.w_clmin), f(dyn.w_cd0), f(dyn.w_k), f(dyn.w_cdfp),
                 np.ascontiguousarray(dyn.w_ch1, dtype=np.int64), np.ascontiguousarray(dyn.w_ch2, dtype=np.int64),
                 f(dyn.w_bias1), f(dyn.w_bias2), float(dyn.d_min), float(dyn.d_range), float(dyn.tau_a), f(dyn.wing_channels))
    else:
        z = np.zeros(0)
        zi = np.zeros(0, dtype=np.int64)
        wings = (np.zeros((0, 3)), z, z, z, z, z, z, z, z, z, z, z, zi, zi, z, z, float(dyn.d_min), float(dyn.d_range),
                 float(dyn.tau_a), np.zeros((0, dyn.n_controls)))
    c = (
        np.ascontiguousarray(rs.channel, dtype=np.int64), f(rs.axis), f(dyn.r_cross_n), f(rs.spin), f(rs.rotor_inertia),
        f(rs.diameter), f(rs.kv), f(rs.kt), f(rs.rw), f(rs.i0), f(rs.k_thrust), f(rs.k_power), f(rs.cp00),
        f(dyn.prop_voltage), float(dyn.eta), f(rs.j_axes), f(rs.w_axes), f(rs.ct), f(rs.cp), int(rs.nj), int(rs.nw),
        f(dyn.jac_thrust), f(dyn.jac_torque), f(dyn.h_axis),
        float(dyn.mass), f(dyn.inertia), f(dyn.inertia_inv), float(dyn.g), float(dyn.rho), f(dyn.drag_areas),
        f(dyn.r_fuse), f(dyn.r_drag_pts),
    ) + wings
    dyn._kernel_args = c
    return c


def evaluate_batch(dyn, uc, theta, phi, speed, yaw_rate, omega_guess, iterations, jacobian, currents=False):
    """The compiled counterpart of ``Dynamics.evaluate(..., jacobian=..., currents=...)`` (not ``full``).

    Returns ``(acc, power, omega)`` (with ``currents`` also ``current``),
    ``(acc, power, omega, dacc, dpower)`` or with ``jacobian="current"`` also
    ``(current, dcurrent)``, like :meth:`Dynamics.evaluate`.
    """
    f = lambda x: np.ascontiguousarray(x, dtype=np.float64)  # noqa: E731
    uc = f(uc)
    b, n_ch = uc.shape
    n_p = dyn.rotors.n
    jac = bool(jacobian)
    acc = np.empty((b, 6))
    power = np.empty((b, n_p))
    omega = np.empty((b, n_p))
    cur = np.empty((b, n_p))
    shape3 = (b, n_p, n_ch) if jac else (1, n_p, n_ch)
    dacc = np.empty((b, 6, n_ch) if jac else (1, 6, n_ch))
    dpow = np.empty(shape3)
    dcur = np.empty(shape3)
    use_guess = omega_guess is not None
    og = f(omega_guess) if use_guess else omega
    _evaluate_batch(_constants(dyn), uc, f(theta), f(phi), f(speed), f(yaw_rate), og, use_guess, int(iterations), jac,
                    acc, power, omega, dacc, dpow, cur, dcur)
    if not jac:
        return (acc, power, omega, cur) if currents else (acc, power, omega)
    if jacobian == "current":
        return acc, power, omega, dacc, dpow, cur, dcur
    return acc, power, omega, dacc, dpow


def lm_batch(problem, y0, speeds, *, max_iter, hopeless_gain, hopeless_after, settle_gain, soc_acc, release_acc,
             limit_weight, surface_weight):
    """The compiled counterpart of ``trim._lm_batch`` (same algorithm, one start at a time)."""
    dyn = problem.dyn
    y0 = np.ascontiguousarray(y0, dtype=np.float64)
    speeds = np.ascontiguousarray(speeds, dtype=np.float64)
    s_count, n = y0.shape
    n_att = n - problem.n_ch
    lim_on = limit_weight is not None
    big_m = problem.m + problem.surface_channels.size + (problem.n_prop if lim_on else 0)
    y = np.empty((s_count, n))
    acc = np.empty((s_count, 6))
    cost = np.empty(s_count)
    yaw = np.ascontiguousarray(problem.yaw_rate(speeds), dtype=np.float64)
    evals = _lm_kernel(_constants(dyn), y0, speeds, yaw, np.ascontiguousarray(problem.lo, dtype=np.float64),
                       np.ascontiguousarray(problem.hi, dtype=np.float64), np.ascontiguousarray(problem.weights, dtype=np.float64),
                       float(problem.w3), int(problem.n_ch), int(n_att), float(problem.tol), int(max_iter), float(hopeless_gain),
                       int(hopeless_after), float(settle_gain), float(soc_acc), float(release_acc), float(surface_weight),
                       lim_on, float(limit_weight) if lim_on else 0.0,
                       np.ascontiguousarray(problem.current_limit, dtype=np.float64), int(big_m), y, acc, cost)
    problem.evaluations += int(evals)
    return y, acc, cost


def minimax_step(jac, acc, lo, hi):
    """The step d (n,) minimising max |acc + jac·d| within lo ≤ d ≤ hi, and that maximum (or None)."""
    d = np.empty(jac.shape[1])
    t = _minimax_lp(np.ascontiguousarray(jac, dtype=np.float64), np.ascontiguousarray(acc, dtype=np.float64),
                    np.ascontiguousarray(lo, dtype=np.float64), np.ascontiguousarray(hi, dtype=np.float64), d)
    return (d, t) if t == t else (None, None)
