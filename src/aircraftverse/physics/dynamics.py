"""The static force/moment balance of the SwRI FDM's ``fderiv`` for trim, vectorised over cases.

For a batch of cases (controls ``uc``, roll φ, pitch θ, forward speed V, world yaw rate R_w) this
computes the six body-frame accelerations (U̇, V̇, Ẇ, Ṗ, Q̇, Ṙ) of fdm-spec §1.7 with the motors at
their steady speeds, plus every quantity the trim tables report.

Attitude: ZYX Euler angles with ψ = 0; the world→body matrix is
``C = [[cθ, 0, −sθ], [sφ·sθ, cφ, sφ·cθ], [cφ·sθ, −sφ, cφ·cθ]]``, gravity in body axes is
``g·C[:, 2]``, body velocity ``C·(V, 0, 0)`` and body rates ``C·(0, 0, R_w)`` (no wind).
"""

from __future__ import annotations

import numpy as np

from . import _kernels
from .aero import body_drag, wing_coefficients
from .constants import DEG
from .propulsion import RotorSet, motor_operating_point

__all__ = ["Dynamics", "dynamics_of"]


def _cross(a, b):
    """Cross product on the last axis (broadcasting), without numpy.cross's overhead."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def dynamics_of(model) -> "Dynamics":
    """The (cached) :class:`Dynamics` of an :class:`~aircraftverse.physics.model.AircraftModel`."""
    dyn = model._cache.get("dynamics")
    if dyn is None:
        dyn = Dynamics(model)
        model._cache["dynamics"] = dyn
    return dyn


class Dynamics:
    """Vectorised evaluation of one aircraft's steady accelerations.

    Parameters
    ----------
    model
        The :class:`~aircraftverse.physics.model.AircraftModel`.
    """

    #: use the compiled kernel (:mod:`._kernels`, numba) for the non-``full`` evaluations when it is
    #: available; False forces the numpy path (same results to rounding)
    use_kernel = True

    def __init__(self, model):
        s = model.settings
        self.model = model
        self.settings = s
        self.rho = s.air_density
        self.g = s.gravity
        self.mass = model.mass_kg
        self.cg = model.cg_m
        self.inertia = model.inertia_kg_m2
        self.inertia_inv = np.linalg.inv(model.inertia_kg_m2)
        self.eta = model.esc_efficiency
        self.n_controls = model.n_controls
        self.rotors = RotorSet(model.propellers, ct_scale=s.ct_scale, cp_scale=s.cp_scale, air_density=s.air_density)
        rs = self.rotors
        self.r_prop = rs.position - self.cg               # (Np, 3)
        self.n_prop = rs.axis
        self.r_cross_n = np.cross(self.r_prop, rs.axis)     # (Np, 3) moment arm of unit thrust
        self.batt_voltage = np.array([b.voltage_v for b in model.batteries])
        self.prop_voltage = self.batt_voltage[rs.battery]
        self.batt_capacity_mah = np.array([b.capacity_mah for b in model.batteries])
        self.batt_cont_a = np.array([b.continuous_current_a for b in model.batteries])
        self.n_batt = len(model.batteries)
        # battery incidence matrix (Np, Nb)
        self.prop_to_batt = np.zeros((rs.n, self.n_batt))
        self.prop_to_batt[np.arange(rs.n), rs.battery] = 1.0
        # wings
        wings = model.wings
        self.n_wings = len(wings)
        if wings:
            self.r_wing = np.array([w.position_m for w in wings]) - self.cg
            normals = np.array([w.normal for w in wings], dtype=float)
            horizontal = np.abs(normals[:, 1]) < 1e-9
            self.w_incidence = np.arcsin(np.clip(normals[:, 0], -1.0, 1.0))
            ny = np.where(horizontal, 0.0, normals[:, 1])
            nz = np.where(horizontal, 1.0, normals[:, 2])
            self.w_ny, self.w_nz = ny, nz
            self.w_area = np.array([w.area_m2 for w in wings])
            self.w_a = np.array([w.lift_slope_per_rad for w in wings])
            self.w_cl0 = np.array([w.cl0 for w in wings])
            self.w_clmax = np.array([w.cl_max for w in wings])
            self.w_clmin = np.array([w.cl_min for w in wings])
            self.w_cd0 = np.array([w.cd0 for w in wings])
            self.w_k = np.array([w.k for w in wings])
            self.w_cdfp = np.array([w.cd_flat_plate for w in wings])
            self.w_max_load = np.array([w.max_load_n for w in wings])
            self.w_ch1 = np.array([-1 if w.channel is None else w.channel for w in wings], dtype=np.intp)
            self.w_ch2 = np.array([-1 if w.channel2 is None else w.channel2 for w in wings], dtype=np.intp)
            self.w_bias1 = np.array([w.bias1 for w in wings])
            self.w_bias2 = np.array([w.bias2 for w in wings])
        self.d_min = s.wing_delta_min_deg * DEG
        self.d_range = (s.wing_delta_max_deg - s.wing_delta_min_deg) * DEG
        self.tau_a = s.wing_tau_a
        self.drag_areas = model.drag_areas_m2
        self.r_fuse = model.drag_center_m - self.cg
        # body drag under rotation: two half-area points at r_fuse ± k (k = radii of gyration
        # sqrt(I_ii/m)); reproduces the original's turning trims (see docs/physics.md)
        k_gyr = np.sqrt(np.clip(np.diag(self.inertia), 0.0, None) / self.mass)
        if not getattr(s, "rotating_drag_points", True):
            k_gyr = np.zeros(3)
        self.r_drag_pts = np.stack([self.r_fuse + k_gyr, self.r_fuse - k_gyr])     # (2, 3)
        # constant pieces of the analytic control Jacobian
        n_ch = self.n_controls
        inv_t = self.inertia_inv.T
        self.jac_thrust = np.concatenate([self.n_prop / self.mass, self.r_cross_n @ inv_t], axis=1)     # (Np, 6)
        self.jac_torque = np.concatenate([np.zeros_like(self.n_prop), -(rs.spin[:, None] * self.n_prop) @ inv_t], axis=1)
        self.rotor_channels = np.zeros((rs.n, n_ch))                                                    # (Np, n_ch)
        self.rotor_channels[np.arange(rs.n), rs.channel] = 1.0
        self.h_axis = (rs.rotor_inertia * rs.spin)[:, None] * self.n_prop                                # (Np, 3)
        if self.n_wings:
            wmat = np.zeros((self.n_wings, n_ch))   # dα_e/duc of each wing and channel
            for k in range(self.n_wings):
                if self.w_ch1[k] >= 0:
                    wmat[k, self.w_ch1[k]] += self.tau_a * self.w_bias1[k] * self.d_range
                if self.w_ch2[k] >= 0:
                    wmat[k, self.w_ch2[k]] += self.tau_a * self.w_bias2[k] * self.d_range
            self.wing_channels = wmat

    # ------------------------------------------------------------------ evaluation
    def evaluate(self, uc, theta, phi, speed, yaw_rate, *, full: bool = False, omega_guess=None, newton_iterations: int = 8,
                 jacobian: bool = False, currents: bool = False):
        """Accelerations (and, with ``full``, all reported quantities) for a batch of cases.

        Parameters
        ----------
        uc
            (B, n_controls) float control channels [-].
        theta, phi
            (B,) float pitch and roll [rad].
        speed
            (B,) float forward (north) speed [m/s].
        yaw_rate
            (B,) float world yaw rate R_w = V/radius [rad/s].
        full
            Return the full dict rather than ``(acc, motor_power, omega)``.
        omega_guess
            Optional (B, Np) motor speeds to start the steady-speed Newton iteration from [rad/s].
        newton_iterations
            Newton steps of the motor-speed solve (3 suffice with a close ``omega_guess``).
        jacobian
            (Not with ``full``.) Also return the analytic derivatives with respect to the control
            channels: ``dacc`` (B, 6, n_controls) and ``dpower`` (B, Np, n_controls). Throttles
            act through the implicit motor-speed derivative (each channel only on its own
            rotors), wing channels through dα_e/duc; attitude derivatives are not included.
            ``jacobian="current"`` also returns the motor currents (B, Np) and their derivatives
            ``dcurrent`` (B, Np, n_controls).
        currents
            (Without ``full`` and ``jacobian``.) Also return the motor currents (B, Np).

        Returns
        -------
        tuple or dict
            ``(acc (B, 6), motor_power (B, Np), omega (B, Np))`` or a dict with keys ``acc``, ``v_body``,
            ``rates``, ``omega``, ``thrust`` (per rotor), ``current`` (per motor, no ESC loss),
            ``voltage``, ``power`` (V_m·I/η per motor), ``battery_current`` (B, Nb),
            ``total_power``, ``thrust_vec``, ``lift_vec``, ``drag_vec`` (B, 3), ``wing_load``
            (B, Nw), ``wing_alpha``, ``wing_lift`` [SI units].
        """
        if not full and self.use_kernel and _kernels.AVAILABLE:
            return _kernels.evaluate_batch(self, uc, theta, phi, speed, yaw_rate, omega_guess, newton_iterations, jacobian,
                                           currents)
        uc = np.asarray(uc, dtype=float)
        theta = np.asarray(theta, dtype=float)
        phi = np.asarray(phi, dtype=float)
        speed = np.asarray(speed, dtype=float)
        yaw_rate = np.asarray(yaw_rate, dtype=float)
        st, ct = np.sin(theta), np.cos(theta)
        sp, cp = np.sin(phi), np.cos(phi)
        # columns of C we need: C[:,0] (velocity) and C[:,2] (gravity, yaw rate)
        c_x = np.stack([ct, sp * st, cp * st], axis=-1)      # (B, 3)
        c_z = np.stack([-st, sp * ct, cp * ct], axis=-1)     # (B, 3)
        v_b = speed[:, None] * c_x
        om = yaw_rate[:, None] * c_z
        # rotors
        rs = self.rotors
        uc_p = uc[:, rs.channel]
        v_ax = v_b @ self.n_prop.T                            # (B, Np)
        op = motor_operating_point(rs, uc_p, v_ax, self.prop_voltage, self.eta, omega_guess=omega_guess, iterations=newton_iterations,
                                   derivatives=jacobian)
        thrust = op["thrust"]
        force = thrust @ self.n_prop
        moment = thrust @ self.r_cross_n - (rs.spin * op["torque"]) @ self.n_prop
        rotating = bool(np.any(yaw_rate))
        if rotating:
            h_rotor = (rs.rotor_inertia * rs.spin * op["omega"]) @ self.n_prop  # (B, 3) rotor momentum
            moment -= _cross(om, h_rotor)
        # body drag
        if rotating:
            # the flow at two points r_fuse ± k, each with half the drag areas
            rp = self.r_drag_pts
            f_a = 0.5 * body_drag(v_b + _cross(om, rp[0][None, :]), self.drag_areas, self.rho)
            f_b = 0.5 * body_drag(v_b + _cross(om, rp[1][None, :]), self.drag_areas, self.rho)
            f_body = f_a + f_b
            moment = moment + _cross(rp[0][None, :], f_a) + _cross(rp[1][None, :], f_b)
        else:
            f_body = body_drag(v_b, self.drag_areas, self.rho)
            moment = moment + _cross(self.r_fuse, f_body)
        force = force + f_body
        drag_vec = f_body
        lift_vec = np.zeros_like(force)
        wing_out = {}
        if self.n_wings:
            r = self.r_wing                                    # (Nw, 3)
            # local flow: v + Ω × r
            vw = v_b[:, None, :] + _cross(om[:, None, :], r[None, :, :]) if rotating else np.broadcast_to(v_b[:, None, :], (v_b.shape[0], r.shape[0], 3))
            u_w, v_w, w_w = vw[..., 0], vw[..., 1], vw[..., 2]
            vn = w_w * self.w_nz + v_w * self.w_ny
            alpha = np.arctan2(vn, u_w)
            delta = np.where(self.w_ch1 >= 0, self.w_bias1 * (self.d_min + self.d_range * uc[:, self.w_ch1]), 0.0)
            delta2 = np.where(self.w_ch2 >= 0, self.w_bias2 * (self.d_min + self.d_range * uc[:, self.w_ch2]), 0.0)
            alpha_e = alpha + self.tau_a * (delta + delta2) + self.w_incidence
            cl, cd = wing_coefficients(alpha_e, self.w_a, self.w_cl0, self.w_clmax, self.w_clmin, self.w_cd0, self.w_k, self.w_cdfp)
            qs = 0.5 * self.rho * (u_w * u_w + vn * vn) * self.w_area
            lift = qs * cl
            drag = qs * cd
            sa, ca = np.sin(alpha), np.cos(alpha)
            fx = lift * sa - drag * ca
            fperp = -lift * ca - drag * sa
            f_w = np.stack([fx, fperp * self.w_ny, fperp * self.w_nz], axis=-1)  # (B, Nw, 3)
            force = force + f_w.sum(axis=1)
            moment = moment + _cross(r[None, :, :], f_w).sum(axis=1)
            if jacobian:
                h = 1e-7
                cl2, cd2 = wing_coefficients(alpha_e + h, self.w_a, self.w_cl0, self.w_clmax, self.w_clmin, self.w_cd0, self.w_k, self.w_cdfp)
                dl = qs * (cl2 - cl) / h
                dd = qs * (cd2 - cd) / h
                dfp = -dl * ca - dd * sa
                df_w = np.stack([dl * sa - dd * ca, dfp * self.w_ny, dfp * self.w_nz], axis=-1)   # (B, Nw, 3)
                dacc_w = np.concatenate([df_w / self.mass, _cross(r[None, :, :], df_w) @ self.inertia_inv.T], axis=-1)
            if full:
                lv = np.stack([lift * sa, -lift * ca * self.w_ny, -lift * ca * self.w_nz], axis=-1)
                dv = np.stack([-drag * ca, -drag * sa * self.w_ny, -drag * sa * self.w_nz], axis=-1)
                lift_vec = lv.sum(axis=1)
                drag_vec = drag_vec + dv.sum(axis=1)
                wing_out = {"wing_alpha": alpha, "wing_lift": lift, "wing_drag": drag, "wing_load": np.abs(lift)}
        # rigid body
        g_b = self.g * c_z
        p, q, rr = om[:, 0], om[:, 1], om[:, 2]
        u, v, w = v_b[:, 0], v_b[:, 1], v_b[:, 2]
        lin = g_b + force / self.mass
        if rotating:
            lin = lin + np.stack([rr * v - q * w, p * w - rr * u, q * u - p * v], axis=-1)
            moment = moment - _cross(om, om @ self.inertia.T)
        ang = moment @ self.inertia_inv.T
        acc = np.concatenate([lin, ang], axis=-1)
        if jacobian:
            d_rot = op["d_thrust"][:, :, None] * self.jac_thrust + op["d_torque"][:, :, None] * self.jac_torque  # (B, Np, 6)
            if rotating:
                d_rot[:, :, 3:] -= (_cross(om[:, None, :], self.h_axis[None]) * op["d_omega"][:, :, None]) @ self.inertia_inv.T
            dacc = np.einsum("bpk,pc->bkc", d_rot, self.rotor_channels)
            if self.n_wings:
                dacc += np.einsum("bwk,wc->bkc", dacc_w, self.wing_channels)
            dpower = op["d_power"][:, :, None] * self.rotor_channels
            if jacobian == "current":
                dcurrent = op["d_current"][:, :, None] * self.rotor_channels
                return acc, op["power"], op["omega"], dacc, dpower, op["current"], dcurrent
            return acc, op["power"], op["omega"], dacc, dpower
        if not full:
            return (acc, op["power"], op["omega"], op["current"]) if currents else (acc, op["power"], op["omega"])
        batt_current = (op["current"] / self.eta) @ self.prop_to_batt
        out = {
            "acc": acc,
            "v_body": v_b,
            "rates": om,
            "omega": op["omega"],
            "thrust": thrust,
            "current": op["current"],
            "voltage": op["voltage"],
            "power": op["power"],
            "shaft_power": op["shaft_power"],
            "battery_current": batt_current,
            "total_power": op["power"].sum(axis=1),
            "thrust_vec": thrust @ self.n_prop,
            "lift_vec": lift_vec,
            "drag_vec": drag_vec,
        }
        if not wing_out:
            b = uc.shape[0]
            wing_out = {"wing_alpha": np.zeros((b, 0)), "wing_lift": np.zeros((b, 0)), "wing_drag": np.zeros((b, 0)), "wing_load": np.zeros((b, 0))}
        out.update(wing_out)
        return out
