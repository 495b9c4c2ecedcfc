"""The static force/moment balance of the SwRI FDM's ``fderiv`` for trim, vectorised over cases.

For a batch of cases (controls ``uc``, roll φ, pitch θ, forward speed V, world yaw rate R_w) this
computes the six body-frame accelerations (U̇, V̇, Ẇ, Ṗ, Q̇, Ṙ) of fdm-spec §1.7 with the motors at
their steady speeds, plus every quantity the trim tables report.

Attitude: ZYX Euler angles with ψ = 0; the world→body matrix is
``C = [[cθ, 0, −sθ], [sφ·sθ, cφ, sφ·cθ], [cφ·sθ, −sφ, cφ·cθ]]``, gravity in body axes is
``g·C[:, 2]``, body velocity ``C·(V, 0, 0)`` and body rates ``C·(0, 0, R_w)`` (no wind).

One function per result (:class:`Dynamics`):

* :meth:`Dynamics.accelerations` → :class:`Accelerations` (the trim residual's inputs);
* :meth:`Dynamics.linearisation` → :class:`Linearisation` (also the analytic derivatives with
  respect to the control channels);
* :meth:`Dynamics.state` → :class:`FlightState` (everything the trim tables report).

The first two run in the compiled kernel (:mod:`._kernels`), the third in numpy
(:func:`numpy_loads`). Both read the aircraft's constants from one record,
:class:`ModelArrays`, built once per model by :func:`model_arrays`. The numpy counterparts of
the kernel's accelerations and linearisation (the test oracle) are in :mod:`.oracle`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .. import _libm as libm
from .._linalg import inv3, matmul
from . import _kernels
from .aero import body_drag, wing_coefficients
from .constants import DEG
from .propulsion import RotorOperatingPoint, RotorSet, motor_operating_point

__all__ = ["Dynamics", "dynamics_of", "ModelArrays", "model_arrays", "Accelerations", "Linearisation", "FlightState",
           "numpy_loads"]

#: forward-difference step of the wing-channel columns of the linearisation (in α_e) [rad]
WING_SLOPE_STEP = 1e-7


def _cross(a, b):
    """Cross product on the last axis (broadcasting), without numpy.cross's overhead."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


# ---------------------------------------------------------------------- records


class ModelArrays(NamedTuple):
    """One aircraft's constants as flat arrays: the one record read by the compiled kernel and the
    numpy path (built by :func:`model_arrays`). Positions are relative to the CG [m].

    A ``NamedTuple`` so that the numba kernel takes it as one argument and reads it by name.
    Np rotors, Nw wings, Nb batteries, n_ch control channels.
    """

    # rotors
    channel: np.ndarray                 #: (Np,) int64 control channel of each rotor
    axis: np.ndarray                    #: (Np, 3) unit thrust axis [-]
    r_cross_axis_m: np.ndarray          #: (Np, 3) moment arm of unit thrust, (r − cg) × axis [m]
    spin: np.ndarray                    #: (Np,) ±1 [-]
    rotor_inertia_kg_m2: np.ndarray     #: (Np,)
    diameter_m: np.ndarray              #: (Np,)
    kv_rad_s_per_V: np.ndarray          #: (Np,)
    kt_Nm_per_A: np.ndarray             #: (Np,)
    resistance_ohm: np.ndarray          #: (Np,)
    idle_current_A: np.ndarray          #: (Np,)
    k_thrust: np.ndarray                #: (Np,) T = Ct·k_thrust·ω² [kg*m]
    k_power: np.ndarray                 #: (Np,) P = Cp·k_power·ω³ [kg*m^2]
    cp00: np.ndarray                    #: (Np,) scaled Cp at the first J and lowest ω [-]
    rotor_voltage_V: np.ndarray         #: (Np,) voltage of each rotor's battery
    esc_efficiency: float               #: η_ESC [-]
    j_axes: np.ndarray                  #: (Np, nj) advance-ratio nodes (padded) [-]
    omega_axes: np.ndarray              #: (Np, nw) speed nodes (padded) [rad/s]
    ct_table: np.ndarray                #: (Np·nw·nj,) scaled Ct [-]
    cp_table: np.ndarray                #: (Np·nw·nj,) scaled Cp [-]
    nj: int
    nw: int
    jac_thrust: np.ndarray              #: (Np, 6) d(acc)/d(thrust) [1/kg, 1/(kg*m)]
    jac_torque: np.ndarray              #: (Np, 6) d(acc)/d(torque) [1/(kg*m^2)]
    h_axis: np.ndarray                  #: (Np, 3) rotor angular momentum per rad/s [kg*m^2]
    rotor_channels: np.ndarray          #: (Np, n_ch) 0/1 incidence of rotors and channels
    rotor_batteries: np.ndarray         #: (Np, Nb) 0/1 incidence of rotors and batteries
    # body
    mass_kg: float
    inertia_kg_m2: np.ndarray           #: (3, 3)
    inertia_inv: np.ndarray             #: (3, 3) [1/(kg*m^2)]
    gravity_m_s2: float
    air_density_kg_m3: float
    drag_areas_m2: np.ndarray           #: (3,)
    r_drag_m: np.ndarray                #: (3,) drag centre
    r_drag_points_m: np.ndarray         #: (2, 3) drag centre ± radii of gyration (rotating flow)
    # wings
    r_wing_m: np.ndarray                #: (Nw, 3)
    wing_ny: np.ndarray                 #: (Nw,) normal (horizontal normals replaced by (0, 0, 1)) [-]
    wing_nz: np.ndarray                 #: (Nw,) [-]
    wing_incidence_rad: np.ndarray      #: (Nw,)
    wing_area_m2: np.ndarray            #: (Nw,)
    wing_lift_slope_per_rad: np.ndarray  #: (Nw,)
    wing_cl0: np.ndarray                #: (Nw,) [-]
    wing_cl_max: np.ndarray             #: (Nw,) [-]
    wing_cl_min: np.ndarray             #: (Nw,) [-]
    wing_cd0: np.ndarray                #: (Nw,) [-]
    wing_k: np.ndarray                  #: (Nw,) [-]
    wing_cd_flat_plate: np.ndarray      #: (Nw,) [-]
    wing_channel1: np.ndarray           #: (Nw,) int64 aileron channel, −1 for none
    wing_channel2: np.ndarray           #: (Nw,) int64 flap channel, −1 for none
    wing_bias1: np.ndarray              #: (Nw,) [-]
    wing_bias2: np.ndarray              #: (Nw,) [-]
    delta_min_rad: float
    delta_range_rad: float
    tau_a: float                        #: flap effectiveness [-]
    wing_channels: np.ndarray           #: (Nw, n_ch) dα_e/duc [rad]
    wing_slope_step_rad: float          #: forward-difference step of dC/dα_e in the linearisation


class Accelerations(NamedTuple):
    """What the trim residuals need at a batch of B cases (:meth:`Dynamics.accelerations`)."""

    acc: np.ndarray                 #: (B, 6) U̇, V̇, Ẇ [m/s^2], Ṗ, Q̇, Ṙ [rad/s^2]
    motor_power_W: np.ndarray       #: (B, Np) V_m·I/η_ESC
    omega_rad_s: np.ndarray         #: (B, Np) motor speeds
    motor_current_A: np.ndarray     #: (B, Np) motor currents (no ESC loss)


class Linearisation(NamedTuple):
    """:class:`Accelerations` plus their analytic derivatives with respect to the control channels.

    Throttles act through the implicit motor-speed derivative (each channel only on its own
    rotors), wing channels through dα_e/duc (a forward difference of the wing coefficients);
    attitude derivatives are not included.
    """

    acc: np.ndarray                 #: (B, 6) [m/s^2, rad/s^2]
    motor_power_W: np.ndarray       #: (B, Np)
    omega_rad_s: np.ndarray         #: (B, Np)
    motor_current_A: np.ndarray     #: (B, Np)
    dacc_duc: np.ndarray            #: (B, 6, n_ch) [m/s^2, rad/s^2 per unit uc]
    dpower_duc: np.ndarray          #: (B, Np, n_ch) [W]
    dcurrent_duc: np.ndarray        #: (B, Np, n_ch) [A]


@dataclass(frozen=True)
class FlightState:
    """Every reported quantity at a batch of B cases (:meth:`Dynamics.state`), SI units."""

    acc: np.ndarray                 #: (B, 6) [m/s^2, rad/s^2]
    v_body_m_s: np.ndarray          #: (B, 3) body velocity
    rates_rad_s: np.ndarray         #: (B, 3) body rates
    omega_rad_s: np.ndarray         #: (B, Np) motor speeds
    motor_thrust_N: np.ndarray      #: (B, Np) per rotor
    motor_current_A: np.ndarray     #: (B, Np) per motor, no ESC loss
    motor_voltage_V: np.ndarray     #: (B, Np) ESC output V_m
    motor_power_W: np.ndarray       #: (B, Np) V_m·I/η_ESC
    shaft_power_W: np.ndarray       #: (B, Np)
    battery_current_A: np.ndarray   #: (B, Nb) with the ESC loss
    total_power_W: np.ndarray       #: (B,) Σ motor power
    thrust_vec_N: np.ndarray        #: (B, 3) Σ rotor thrust, body axes
    lift_vec_N: np.ndarray          #: (B, 3) Σ wing lift, body axes
    drag_vec_N: np.ndarray          #: (B, 3) body drag + Σ wing drag, body axes
    wing_alpha_rad: np.ndarray      #: (B, Nw) geometric angle of attack
    wing_lift_N: np.ndarray         #: (B, Nw)
    wing_drag_N: np.ndarray         #: (B, Nw)

    @property
    def wing_load_N(self) -> np.ndarray:
        """(B, Nw) wing load |(L, D)| (compared with the wing's ``max_load_N``) [N]."""
        return np.hypot(self.wing_lift_N, self.wing_drag_N)


# ---------------------------------------------------------------------- the constants


def _wing_arrays(model, n_ch: int, cg, tau_a: float, d_range: float) -> dict:
    f = _kernels._f64
    wings = model.wings
    if not wings:
        z = np.zeros(0)
        zi = np.zeros(0, dtype=np.int64)
        return dict(r_wing_m=np.zeros((0, 3)), wing_ny=z, wing_nz=z, wing_incidence_rad=z, wing_area_m2=z,
                    wing_lift_slope_per_rad=z, wing_cl0=z, wing_cl_max=z, wing_cl_min=z, wing_cd0=z, wing_k=z,
                    wing_cd_flat_plate=z, wing_channel1=zi, wing_channel2=zi, wing_bias1=z, wing_bias2=z,
                    wing_channels=np.zeros((0, n_ch)))
    normals = np.array([w.normal for w in wings], dtype=float)
    horizontal = np.abs(normals[:, 1]) < 1e-9
    ch1 = np.array([-1 if w.channel is None else w.channel for w in wings], dtype=np.int64)
    ch2 = np.array([-1 if w.channel2 is None else w.channel2 for w in wings], dtype=np.int64)
    bias1 = np.array([w.bias1 for w in wings])
    bias2 = np.array([w.bias2 for w in wings])
    wmat = np.zeros((len(wings), n_ch))   # dα_e/duc of each wing and channel
    for k in range(len(wings)):
        if ch1[k] >= 0:
            wmat[k, ch1[k]] += tau_a * bias1[k] * d_range
        if ch2[k] >= 0:
            wmat[k, ch2[k]] += tau_a * bias2[k] * d_range
    return dict(
        r_wing_m=f(np.array([w.position_m for w in wings]) - cg),
        wing_ny=f(np.where(horizontal, 0.0, normals[:, 1])),
        wing_nz=f(np.where(horizontal, 1.0, normals[:, 2])),
        wing_incidence_rad=f(libm.arcsin(np.clip(normals[:, 0], -1.0, 1.0))),
        wing_area_m2=f([w.area_m2 for w in wings]),
        wing_lift_slope_per_rad=f([w.lift_slope_per_rad for w in wings]),
        wing_cl0=f([w.cl0 for w in wings]),
        wing_cl_max=f([w.cl_max for w in wings]),
        wing_cl_min=f([w.cl_min for w in wings]),
        wing_cd0=f([w.cd0 for w in wings]),
        wing_k=f([w.k for w in wings]),
        wing_cd_flat_plate=f([w.cd_flat_plate for w in wings]),
        wing_channel1=ch1, wing_channel2=ch2, wing_bias1=f(bias1), wing_bias2=f(bias2), wing_channels=f(wmat),
    )


def model_arrays(model, rotors: RotorSet) -> ModelArrays:
    """The :class:`ModelArrays` of an :class:`~.model.AircraftModel` (the one place they are built).

    Parameters
    ----------
    model
        The aircraft.
    rotors
        Its :class:`~aircraftverse.physics.propulsion.RotorSet` (tables scaled by the settings).
    """
    f = _kernels._f64
    s = model.settings
    rs = rotors
    mass = float(model.mass_kg)
    cg = model.cg_m
    inertia = model.inertia_kg_m2
    inertia_inv = inv3(inertia)
    n_ch = model.n_controls
    batt_voltage = np.array([b.voltage_V for b in model.batteries])
    r_cross_n = np.cross(rs.position - cg, rs.axis)
    rotor_channels = np.zeros((rs.n, n_ch))
    rotor_channels[np.arange(rs.n), rs.channel] = 1.0
    rotor_batteries = np.zeros((rs.n, len(model.batteries)))
    rotor_batteries[np.arange(rs.n), rs.battery] = 1.0
    # body drag under rotation: two half-area points at r_fuse ± k (k = radii of gyration
    # sqrt(I_ii/m)); reproduces the original's turning trims (see docs/physics.md)
    r_fuse = model.drag_center_m - cg
    k_gyr = np.sqrt(np.clip(np.diag(inertia), 0.0, None) / mass)
    if not s.rotating_drag_points:
        k_gyr = np.zeros(3)
    inv_t = inertia_inv.T
    d_min = s.wing_delta_min_deg * DEG
    d_range = (s.wing_delta_max_deg - s.wing_delta_min_deg) * DEG
    return ModelArrays(
        channel=np.ascontiguousarray(rs.channel, dtype=np.int64), axis=f(rs.axis), r_cross_axis_m=f(r_cross_n),
        spin=f(rs.spin), rotor_inertia_kg_m2=f(rs.rotor_inertia), diameter_m=f(rs.diameter),
        kv_rad_s_per_V=f(rs.kv_rad_s_per_V), kt_Nm_per_A=f(rs.kt_Nm_per_A), resistance_ohm=f(rs.resistance_ohm),
        idle_current_A=f(rs.idle_current_A), k_thrust=f(rs.k_thrust), k_power=f(rs.k_power), cp00=f(rs.cp00),
        rotor_voltage_V=f(batt_voltage[rs.battery]), esc_efficiency=float(model.esc_efficiency),
        j_axes=f(rs.j_axes), omega_axes=f(rs.w_axes), ct_table=f(rs.ct), cp_table=f(rs.cp), nj=int(rs.nj),
        nw=int(rs.nw),
        jac_thrust=f(np.concatenate([rs.axis / mass, matmul(r_cross_n, inv_t)], axis=1)),
        jac_torque=f(np.concatenate([np.zeros_like(rs.axis), matmul(-(rs.spin[:, None] * rs.axis), inv_t)], axis=1)),
        h_axis=f((rs.rotor_inertia * rs.spin)[:, None] * rs.axis),
        rotor_channels=rotor_channels, rotor_batteries=rotor_batteries,
        mass_kg=mass, inertia_kg_m2=f(inertia), inertia_inv=f(inertia_inv), gravity_m_s2=float(s.gravity),
        air_density_kg_m3=float(s.air_density), drag_areas_m2=f(model.drag_areas_m2), r_drag_m=f(r_fuse),
        r_drag_points_m=f(np.stack([r_fuse + k_gyr, r_fuse - k_gyr])),
        delta_min_rad=float(d_min), delta_range_rad=float(d_range), tau_a=float(s.wing_tau_a),
        wing_slope_step_rad=WING_SLOPE_STEP,
        **_wing_arrays(model, n_ch, cg, s.wing_tau_a, d_range),
    )


# ---------------------------------------------------------------------- numpy evaluation


class BodyFrame(NamedTuple):
    """The FDM's flight condition in the body frame at an attitude (ZYX Euler angles, ψ = 0; fdm-spec §1.8)."""

    c_z: np.ndarray        # (B, 3) third column of C (gravity, yaw rate)
    v_body: np.ndarray     # (B, 3) [m/s]
    rates: np.ndarray      # (B, 3) [rad/s]
    rotating: bool


class _Wings(NamedTuple):
    alpha: np.ndarray      # (B, Nw) [rad]
    alpha_e: np.ndarray    # (B, Nw) effective angle of attack [rad]
    cl: np.ndarray
    cd: np.ndarray
    qs: np.ndarray         # (B, Nw) dynamic pressure × area [N]
    lift: np.ndarray       # (B, Nw) [N]
    drag: np.ndarray       # (B, Nw) [N]
    sin_alpha: np.ndarray
    cos_alpha: np.ndarray
    force: np.ndarray      # (B, Nw, 3) [N]


class NumpyLoads(NamedTuple):
    """The numpy evaluation of one batch with its intermediates (:func:`numpy_loads`)."""

    frame: BodyFrame
    uc_prop: np.ndarray            # (B, Np) throttle of each rotor [-]
    rotors: RotorOperatingPoint
    body_drag: np.ndarray          # (B, 3) [N]
    wings: _Wings | None           # None without wings
    acc: np.ndarray                # (B, 6)


def body_frame(theta, phi, speed, yaw_rate) -> BodyFrame:
    """The :class:`BodyFrame` of a batch: pitch θ and roll φ [rad], air speed [m/s] and world yaw rate [rad/s]."""
    st, ct = np.sin(theta), np.cos(theta)
    sp, cp = np.sin(phi), np.cos(phi)
    # columns of C we need: C[:,0] (velocity) and C[:,2] (gravity, yaw rate)
    c_x = np.stack([ct, sp * st, cp * st], axis=-1)      # (B, 3)
    c_z = np.stack([-st, sp * ct, cp * ct], axis=-1)     # (B, 3)
    return BodyFrame(c_z, speed[:, None] * c_x, yaw_rate[:, None] * c_z, bool(np.any(yaw_rate)))


def _wing_loads(a: ModelArrays, uc, fr: BodyFrame) -> _Wings:
    r = a.r_wing_m                                      # (Nw, 3)
    v_b = fr.v_body
    # local flow: v + Ω × r
    vw = (v_b[:, None, :] + _cross(fr.rates[:, None, :], r[None, :, :]) if fr.rotating
          else np.broadcast_to(v_b[:, None, :], (v_b.shape[0], r.shape[0], 3)))
    u_w, v_w, w_w = vw[..., 0], vw[..., 1], vw[..., 2]
    vn = w_w * a.wing_nz + v_w * a.wing_ny
    alpha = libm.arctan2(vn, u_w)
    ch1, ch2 = a.wing_channel1, a.wing_channel2
    delta = np.where(ch1 >= 0, a.wing_bias1 * (a.delta_min_rad + a.delta_range_rad * uc[:, ch1]), 0.0)
    delta2 = np.where(ch2 >= 0, a.wing_bias2 * (a.delta_min_rad + a.delta_range_rad * uc[:, ch2]), 0.0)
    alpha_e = alpha + a.tau_a * (delta + delta2) + a.wing_incidence_rad
    cl, cd = wing_coefficients(alpha_e, a.wing_lift_slope_per_rad, a.wing_cl0, a.wing_cl_max, a.wing_cl_min, a.wing_cd0,
                               a.wing_k, a.wing_cd_flat_plate)
    qs = 0.5 * a.air_density_kg_m3 * (u_w * u_w + vn * vn) * a.wing_area_m2
    lift = qs * cl
    drag = qs * cd
    sa, ca = np.sin(alpha), np.cos(alpha)
    fx = lift * sa - drag * ca
    fperp = -lift * ca - drag * sa
    f_w = np.stack([fx, fperp * a.wing_ny, fperp * a.wing_nz], axis=-1)  # (B, Nw, 3)
    return _Wings(alpha, alpha_e, cl, cd, qs, lift, drag, sa, ca, f_w)


def numpy_loads(a: ModelArrays, rs: RotorSet, uc, theta, phi, speed, yaw_rate, *, omega_guess=None,
                newton_iterations: int = 8) -> NumpyLoads:
    """Forces, moments and accelerations of a batch of cases in numpy (the arithmetic of fdm-spec §1.3–1.7).

    Parameters as :meth:`Dynamics.state`; ``a`` and ``rs`` are the aircraft's
    :class:`ModelArrays` and :class:`~aircraftverse.physics.propulsion.RotorSet`.
    """
    uc = np.asarray(uc, dtype=float)
    fr = body_frame(np.asarray(theta, dtype=float), np.asarray(phi, dtype=float), np.asarray(speed, dtype=float),
                np.asarray(yaw_rate, dtype=float))
    v_b, om = fr.v_body, fr.rates
    # rotors
    uc_p = uc[:, rs.channel]
    v_ax = matmul(v_b, a.axis.T)                               # (B, Np)
    op = motor_operating_point(rs, uc_p, v_ax, a.rotor_voltage_V, a.esc_efficiency, omega_guess=omega_guess,
                               iterations=newton_iterations)
    force = matmul(op.thrust_N, a.axis)
    moment = matmul(op.thrust_N, a.r_cross_axis_m) - matmul(a.spin * op.torque_Nm, a.axis)
    if fr.rotating:
        h_rotor = matmul(a.rotor_inertia_kg_m2 * a.spin * op.omega_rad_s, a.axis)  # (B, 3) rotor momentum
        moment -= _cross(om, h_rotor)
    # body drag
    if fr.rotating:
        # the flow at two points r_fuse ± k, each with half the drag areas
        rp = a.r_drag_points_m
        f_a = 0.5 * body_drag(v_b + _cross(om, rp[0][None, :]), a.drag_areas_m2, a.air_density_kg_m3)
        f_b = 0.5 * body_drag(v_b + _cross(om, rp[1][None, :]), a.drag_areas_m2, a.air_density_kg_m3)
        f_body = f_a + f_b
        moment = moment + _cross(rp[0][None, :], f_a) + _cross(rp[1][None, :], f_b)
    else:
        f_body = body_drag(v_b, a.drag_areas_m2, a.air_density_kg_m3)
        moment = moment + _cross(a.r_drag_m, f_body)
    force = force + f_body
    wings = None
    if a.r_wing_m.shape[0]:
        wings = _wing_loads(a, uc, fr)
        force = force + wings.force.sum(axis=1)
        moment = moment + _cross(a.r_wing_m[None, :, :], wings.force).sum(axis=1)
    # rigid body
    g_b = a.gravity_m_s2 * fr.c_z
    p, q, rr = om[:, 0], om[:, 1], om[:, 2]
    u, v, w = v_b[:, 0], v_b[:, 1], v_b[:, 2]
    lin = g_b + force / a.mass_kg
    if fr.rotating:
        lin = lin + np.stack([rr * v - q * w, p * w - rr * u, q * u - p * v], axis=-1)
        moment = moment - _cross(om, matmul(om, a.inertia_kg_m2.T))
    ang = matmul(moment, a.inertia_inv.T)
    return NumpyLoads(fr, uc_p, op, f_body, wings, np.concatenate([lin, ang], axis=-1))


def _flight_state(a: ModelArrays, ld: NumpyLoads) -> FlightState:
    op, b = ld.rotors, ld.acc.shape[0]
    drag_vec = ld.body_drag
    lift_vec = np.zeros_like(drag_vec)
    if ld.wings is not None:
        wg = ld.wings
        lift, drag, sa, ca = wg.lift, wg.drag, wg.sin_alpha, wg.cos_alpha
        lv = np.stack([lift * sa, -lift * ca * a.wing_ny, -lift * ca * a.wing_nz], axis=-1)
        dv = np.stack([-drag * ca, -drag * sa * a.wing_ny, -drag * sa * a.wing_nz], axis=-1)
        lift_vec = lv.sum(axis=1)
        drag_vec = drag_vec + dv.sum(axis=1)
        alpha, wl, wd = wg.alpha, lift, drag
    else:
        alpha = wl = wd = np.zeros((b, 0))
    return FlightState(
        acc=ld.acc, v_body_m_s=ld.frame.v_body, rates_rad_s=ld.frame.rates, omega_rad_s=op.omega_rad_s,
        motor_thrust_N=op.thrust_N, motor_current_A=op.current_A, motor_voltage_V=op.voltage_V,
        motor_power_W=op.power_W,
        shaft_power_W=op.shaft_power_W, battery_current_A=matmul(op.current_A / a.esc_efficiency, a.rotor_batteries),
        total_power_W=op.power_W.sum(axis=1), thrust_vec_N=matmul(op.thrust_N, a.axis), lift_vec_N=lift_vec,
        drag_vec_N=drag_vec, wing_alpha_rad=alpha, wing_lift_N=wl, wing_drag_N=wd,
    )


# ---------------------------------------------------------------------- the front end


def dynamics_of(model, cls=None) -> "Dynamics":
    """The (cached) :class:`Dynamics` (or subclass ``cls``) of an :class:`~.model.AircraftModel`."""
    cls = cls or Dynamics
    key = "dynamics" if cls is Dynamics else f"dynamics:{cls.__qualname__}"
    dyn = model._cache.get(key)
    if dyn is None:
        dyn = model._cache[key] = cls(model)
    return dyn


class Dynamics:
    """Vectorised evaluation of one aircraft's steady accelerations.

    Every evaluation takes a batch of B cases: ``uc`` (B, n_controls) control channels [-],
    ``theta`` and ``phi`` (B,) pitch and roll [rad], ``speed`` (B,) forward (north) speed [m/s]
    and ``yaw_rate`` (B,) world yaw rate R_w = V/radius [rad/s].

    Parameters
    ----------
    model
        The :class:`~aircraftverse.physics.model.AircraftModel`.
    """

    def __init__(self, model):
        s = model.settings
        self.model = model
        self.settings = s
        self.rotors = RotorSet(model.propellers, ct_scale=s.ct_scale, cp_scale=s.cp_scale, air_density=s.air_density)
        #: the constants of the kernel and the numpy path (:class:`ModelArrays`)
        self.arrays = model_arrays(model, self.rotors)
        #: the same, as the plain tuple the compiled kernels take (:func:`._kernels.flat`)
        self.kernel_arrays = _kernels.flat(self.arrays)
        self.n_controls = model.n_controls
        self.n_wings = len(model.wings)
        self.battery_capacity_mAh = np.array([b.capacity_mAh for b in model.batteries])
        self.battery_continuous_current_A = np.array([b.continuous_current_A for b in model.batteries])
        #: (Np,) voltage of each rotor's battery [V]
        self.rotor_voltage_V = self.arrays.rotor_voltage_V
        #: (Nw,) structural load limit of each wing [N]
        self.wing_max_load_N = np.array([w.max_load_N for w in model.wings])

    @property
    def use_kernel(self) -> bool:
        """Always True: the compiled kernel is the one implementation (see :mod:`.oracle` for numpy)."""
        return True

    @use_kernel.setter
    def use_kernel(self, value) -> None:
        raise AttributeError("Dynamics.use_kernel is gone: the compiled kernel is the only production path; run a "
                             "sweep on the numpy oracle with sweep(model, problem_type=aircraftverse.physics.oracle."
                             "NumpyTrimProblem)")

    def accelerations(self, uc, theta, phi, speed, yaw_rate, *, omega_guess=None,
                      newton_iterations: int = 8) -> Accelerations:
        """Accelerations, motor powers, speeds and currents of a batch of cases (compiled kernel).

        Parameters
        ----------
        uc, theta, phi, speed, yaw_rate
            The cases (see the class docstring).
        omega_guess
            Optional (B, Np) motor speeds to start the steady-speed Newton iteration from [rad/s].
        newton_iterations
            Newton steps of the motor-speed solve (2–3 suffice with a close ``omega_guess``).
        """
        return Accelerations(*_kernels.accelerations(self.kernel_arrays, uc, theta, phi, speed, yaw_rate, omega_guess,
                                                     newton_iterations))

    def linearisation(self, uc, theta, phi, speed, yaw_rate, *, omega_guess=None,
                      newton_iterations: int = 8) -> Linearisation:
        """:meth:`accelerations` and their analytic control derivatives (compiled kernel; :class:`Linearisation`)."""
        res = _kernels.linearisation(self.kernel_arrays, uc, theta, phi, speed, yaw_rate, omega_guess,
                                     newton_iterations)
        return Linearisation(*res)

    def state(self, uc, theta, phi, speed, yaw_rate, *, omega_guess=None, newton_iterations: int = 8) -> FlightState:
        """Every reported quantity of a batch of cases (numpy; see :class:`FlightState`)."""
        loads = numpy_loads(self.arrays, self.rotors, uc, theta, phi, speed, yaw_rate, omega_guess=omega_guess,
                            newton_iterations=newton_iterations)
        return _flight_state(self.arrays, loads)
