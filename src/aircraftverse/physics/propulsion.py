"""Propellers, motors, ESCs and batteries: the steady electrical-mechanical model (fdm-spec §1.5–1.6).

The functions here are vectorised over a batch of operating points: arrays of shape ``(B, Np)``
(B cases, Np propellers). :class:`RotorSet` stacks the tables and constants of all propellers of
one aircraft so that a whole trim sweep is evaluated with a handful of numpy calls.

Model summary (SI units; ω in rad/s, n = ω/2π in rev/s):

* coefficient tables are scaled by Ct_scale, Cp_scale and looked up bilinearly in (J, ω) with
  clamping at the edges; J = V_ax/(n·D) with the axial inflow V_ax ≥ 0;
* ESC output voltage ``V_m = (V_batt − R_w·I0)·uc + R_w·I0``; the motor is off for uc ≤ 0;
* steady speed from the torque balance
  ``(Kt/R_w)·(V_m − ω/Kv − R_w·I0) = Cp(J(ω), ω)·ρ·D⁵·ω²/(2π)³``, solved by a quadratic start
  (Cp fixed at the first table entry) and safeguarded Newton steps;
* thrust ``T = Ct·ρ·n²·D⁴``, shaft power ``P = Cp·ρ·n³·D⁵`` (negative values set to 0), torque
  ``Q = P/ω``; motor current ``I = (V_m − ω/Kv)/R_w``, at least I0;
* battery current ``Σ I/η_ESC``; reported motor power ``V_m·I/η_ESC``.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .. import _libm as libm

__all__ = ["RotorSet", "CoefficientSlopes", "RotorOperatingPoint", "solve_motor_speed", "motor_operating_point"]

_TWO_PI = 2.0 * math.pi
_AXIS_OFFSET_J = 1.0e4   # separates the J axes of different propellers in one sorted array
_AXIS_OFFSET_W = 1.0e7   # same for the ω axes [rad/s]


class RotorSet:
    """All propellers of one aircraft as stacked arrays, with a vectorised table lookup.

    Parameters
    ----------
    propellers
        Sequence of :class:`~aircraftverse.physics.model.Propeller`.
    ct_scale, cp_scale
        Table factors [-].
    air_density
        ρ [kg/m^3].

    Notes
    -----
    Each propeller's table is padded to a common shape by repeating its edge values on extra
    axis points beyond its last node, so clamped lookup is unchanged; the axes of all propellers
    are concatenated with large offsets so that one ``searchsorted`` locates every query.
    """

    def __init__(self, propellers, *, ct_scale: float, cp_scale: float, air_density: float):
        tables = [p.table for p in propellers]
        self.n = len(propellers)
        nj = max(len(t.j) for t in tables)
        nw = max(len(t.omega_rad_s) for t in tables)
        nj = max(nj, 2)
        nw = max(nw, 2)
        self.nj, self.nw = nj, nw
        j_axes = np.empty((self.n, nj))
        w_axes = np.empty((self.n, nw))
        ct = np.empty((self.n, nw, nj))
        cp = np.empty((self.n, nw, nj))
        for i, t in enumerate(tables):
            j = np.asarray(t.j, dtype=float)
            w = np.asarray(t.omega_rad_s, dtype=float)
            c_t = np.asarray(t.ct, dtype=float) * ct_scale
            c_p = np.asarray(t.cp, dtype=float) * cp_scale
            kj, kw = len(j), len(w)
            j_axes[i, :kj] = j
            j_axes[i, kj:] = j[-1] + np.arange(1, nj - kj + 1)
            w_axes[i, :kw] = w
            w_axes[i, kw:] = w[-1] + 1000.0 * np.arange(1, nw - kw + 1)
            ct_i = np.empty((nw, nj))
            cp_i = np.empty((nw, nj))
            ct_i[:kw, :kj] = c_t
            cp_i[:kw, :kj] = c_p
            ct_i[:kw, kj:] = c_t[:, -1:]
            cp_i[:kw, kj:] = c_p[:, -1:]
            ct_i[kw:, :] = ct_i[kw - 1 : kw, :]
            cp_i[kw:, :] = cp_i[kw - 1 : kw, :]
            ct[i], cp[i] = ct_i, cp_i
        self.j_axes, self.w_axes = j_axes, w_axes
        self.ct, self.cp = ct.reshape(-1), cp.reshape(-1)
        idx = np.arange(self.n)
        self._j_flat = (j_axes + idx[:, None] * _AXIS_OFFSET_J).reshape(-1)
        self._w_flat = (w_axes + idx[:, None] * _AXIS_OFFSET_W).reshape(-1)
        self._j_raw = j_axes.reshape(-1)
        self._w_raw = w_axes.reshape(-1)
        self._j_off = idx * _AXIS_OFFSET_J
        self._w_off = idx * _AXIS_OFFSET_W
        self._j_start = idx * nj
        self._w_start = idx * nw
        self._cell_base = idx * nw * nj
        self.cp00 = cp[:, 0, 0].copy()  # Cp(1,1) of the FDM: first J, lowest ω (scaled)

        rho = air_density
        self.rho = rho
        self.diameter = np.array([p.diameter_m for p in propellers])
        self.position = np.array([p.position_m for p in propellers])
        self.axis = np.array([p.axis for p in propellers])
        self.spin = np.array([p.spin for p in propellers], dtype=float)
        self.rotor_inertia = np.array([p.rotor_inertia_kg_m2 for p in propellers])
        self.channel = np.array([p.channel for p in propellers], dtype=np.intp)
        self.battery = np.array([p.battery for p in propellers], dtype=np.intp)
        m = [p.motor for p in propellers]
        self.kv_rad_s_per_V = np.array([x.kv_rad_s_per_V for x in m])
        self.kt_Nm_per_A = np.array([x.kt_Nm_per_A for x in m])
        self.resistance_ohm = np.array([x.resistance_ohm for x in m])
        self.idle_current_A = np.array([x.idle_current_A for x in m])
        self.max_current_A = np.array([x.max_current_A for x in m])
        self.max_power_W = np.array([x.max_power_W for x in m])
        d = self.diameter
        self.k_thrust = rho * libm.power(d, 4) / _TWO_PI**2     # T = Ct * k_thrust * ω²
        self.k_power = rho * libm.power(d, 5) / libm.power(_TWO_PI, 3)      # P = Cp * k_power * ω³

    # ------------------------------------------------------------------ lookup
    def _locate(self, q, flat, raw, off, start, n):
        """Lower node index (into the flat axis) and weight of queries q (B, Np), clamped."""
        k = np.searchsorted(flat, q + off, side="right") - 1 - start
        np.clip(k, 0, n - 2, out=k)
        g = k + start
        x0 = raw[g]
        h = raw[g + 1] - x0
        t = (q - x0) / h
        inside = (t > 0.0) & (t < 1.0)
        np.clip(t, 0.0, 1.0, out=t)
        return k, t, h, inside

    def _cells(self, j, omega):
        kj, tj, hj, in_j = self._locate(j, self._j_flat, self._j_raw, self._j_off, self._j_start, self.nj)
        kw, tw, hw, in_w = self._locate(omega, self._w_flat, self._w_raw, self._w_off, self._w_start, self.nw)
        i00 = self._cell_base + kw * self.nj + kj
        i01 = i00 + 1
        i10 = i00 + self.nj
        i11 = i10 + 1
        cp = self.cp
        p00, p01, p10, p11 = cp[i00], cp[i01], cp[i10], cp[i11]
        a0 = p00 + tj * (p01 - p00)
        a1 = p10 + tj * (p11 - p10)
        cpv = a0 + tw * (a1 - a0)
        ct = self.ct
        c00, c01, c10, c11 = ct[i00], ct[i01], ct[i10], ct[i11]
        b0 = c00 + tj * (c01 - c00)
        b1 = c10 + tj * (c11 - c10)
        ctv = b0 + tw * (b1 - b0)
        return ctv, cpv, (tj, hj, in_j, tw, hw, in_w, p00, p01, p10, p11, a0, a1, c00, c01, c10, c11, b0, b1)

    def coefficients(self, j, omega):
        """Scaled ``(ct, cp)`` at (J, ω), bilinear with clamping.

        Parameters
        ----------
        j
            (B, Np) float advance ratio [-].
        omega
            (B, Np) float shaft speed [rad/s].

        Returns
        -------
        (ct, cp)
            Each (B, Np) [-].
        """
        ctv, cpv, _ = self._cells(j, omega)
        return ctv, cpv

    def cp_slopes(self, j, omega) -> tuple:
        """Scaled ``(cp, dcp_dj, dcp_domega)`` at (J, ω) (the slopes zero on a clamped side), each
        (B, Np); what the motor-speed Newton iteration needs."""
        _, cpv, cell = self._cells(j, omega)
        tj, hj, in_j, tw, hw, in_w, p00, p01, p10, p11, a0, a1 = cell[:12]
        return cpv, ((1.0 - tw) * (p01 - p00) + tw * (p11 - p10)) / hj * in_j, (a1 - a0) / hw * in_w

    def coefficient_slopes(self, j, omega) -> "CoefficientSlopes":
        """Scaled Ct, Cp and their partial derivatives in J and ω at (J, ω) (zero on a clamped side).

        Parameters and shapes as :meth:`coefficients`; see :class:`CoefficientSlopes`.
        """
        ctv, cpv, cell = self._cells(j, omega)
        tj, hj, in_j, tw, hw, in_w, p00, p01, p10, p11, a0, a1, c00, c01, c10, c11, b0, b1 = cell
        dj = ((1.0 - tw) * (p01 - p00) + tw * (p11 - p10)) / hj * in_j
        dw = (a1 - a0) / hw * in_w
        tdj = ((1.0 - tw) * (c01 - c00) + tw * (c11 - c10)) / hj * in_j
        tdw = (b1 - b0) / hw * in_w
        return CoefficientSlopes(ctv, cpv, dj, dw, tdj, tdw)


class CoefficientSlopes(NamedTuple):
    """Scaled propeller coefficients and their slopes at a batch of (J, ω), each (B, Np)."""

    ct: np.ndarray
    cp: np.ndarray
    dcp_dj: np.ndarray
    dcp_domega: np.ndarray      #: [s/rad]
    dct_dj: np.ndarray
    dct_domega: np.ndarray      #: [s/rad]


class RotorOperatingPoint(NamedTuple):
    """Everything about the rotors at given throttles and inflow (:func:`motor_operating_point`); each (B, Np)."""

    omega_rad_s: np.ndarray
    thrust_N: np.ndarray
    torque_Nm: np.ndarray
    shaft_power_W: np.ndarray
    current_A: np.ndarray       #: motor current, without the ESC loss
    voltage_V: np.ndarray       #: ESC output V_m
    power_W: np.ndarray         #: V_m·I/η_ESC
    j: np.ndarray               #: advance ratio [-]
    slopes: "CoefficientSlopes"  #: the scaled coefficients and their slopes at (J, max(ω, 1e-9))


def solve_motor_speed(rs: RotorSet, v_motor, v_axial, *, iterations: int = 8, omega_guess=None):
    """Steady motor speed from the torque balance (fdm-spec §1.6), vectorised.

    Parameters
    ----------
    rs
        The aircraft's :class:`RotorSet`.
    v_motor
        (B, Np) ESC output voltage V_m [V]; entries with ``V_m ≤ R_w·I0`` give ω = 0.
    v_axial
        (B, Np) axial inflow speed, already clipped at 0 [m/s].
    iterations
        Newton steps after the quadratic start.
    omega_guess
        Optional (B, Np) start values (e.g. from a nearby case) used instead of the quadratic
        start; 3 steps are then plenty.

    Returns
    -------
    (B, Np) float
        ω [rad/s].
    """
    kt, rw, kv = rs.kt_Nm_per_A, rs.resistance_ohm, rs.kv_rad_s_per_V
    a = kt / rw * (v_motor - rw * rs.idle_current_A)  # torque at ω = 0 [N*m]
    b = kt / (rw * kv)                                # back-EMF torque slope [N*m*s]
    kp = rs.k_power                                 # Q = Cp * kp * ω²
    on = a > 0.0
    a = np.where(on, a, 0.0)
    c0 = np.maximum(rs.cp00, 1e-6) * kp
    if omega_guess is None:
        omega = (-b + np.sqrt(b * b + 4.0 * c0 * a)) / (2.0 * c0)
    else:
        omega = np.where(omega_guess > 0.0, omega_guess, (-b + np.sqrt(b * b + 4.0 * c0 * a)) / (2.0 * c0))
    omega_free = a / b  # no-load speed; the root lies below it unless the rotor windmills
    hi = 4.0 * omega_free + 1.0
    lo = np.zeros_like(omega)
    vd = v_axial * _TWO_PI / rs.diameter
    for _ in range(iterations):
        w = np.maximum(omega, 1e-9)
        j = vd / w
        cp, dcp_dj, dcp_dw = rs.cp_slopes(j, w)
        f = a - b * w - cp * kp * w * w
        # d/dω [Cp(J(ω), ω)·ω²] with dJ/dω = −J/ω
        df = -b - kp * (2.0 * w * cp - w * j * dcp_dj + w * w * dcp_dw)
        pos = f > 0.0
        lo = np.where(pos, np.maximum(lo, w), lo)
        hi = np.where(pos, hi, np.minimum(hi, w))
        df = np.minimum(df, -0.1 * b)
        step = w - f / df
        bad = (step < lo) | (step > hi)
        omega = np.where(bad, 0.5 * (lo + hi), step)
    return np.where(on, omega, 0.0)


def motor_operating_point(rs: RotorSet, uc_prop, v_axial, battery_voltage, esc_efficiency: float, *, omega_guess=None,
                          iterations: int = 8) -> RotorOperatingPoint:
    """Everything about the rotors at given throttles and axial inflow.

    Parameters
    ----------
    rs
        :class:`RotorSet`.
    uc_prop
        (B, Np) throttle of each rotor's channel [-].
    v_axial
        (B, Np) air speed along each thrust axis (negative values are set to 0) [m/s].
    battery_voltage
        (Np,) voltage of each rotor's battery [V].
    esc_efficiency
        η_ESC [-].
    omega_guess, iterations
        Passed to :func:`solve_motor_speed`.

    Returns
    -------
    RotorOperatingPoint
        Motor speed [rad/s], thrust [N], torque [N*m], shaft power [W], motor current (without
        the ESC loss) [A], ESC output voltage V_m [V], electrical power V_m·I/η [W], the
        advance ratio [-], each (B, Np), and the table coefficients with their slopes there.
    """
    v_axial = np.maximum(v_axial, 0.0)
    bc = rs.resistance_ohm * rs.idle_current_A
    v_m = (battery_voltage - bc) * uc_prop + bc
    on = uc_prop > 0.0
    v_m = np.where(on, v_m, 0.0)
    omega = solve_motor_speed(rs, v_m, v_axial, iterations=iterations, omega_guess=omega_guess)
    w = np.maximum(omega, 1e-9)
    j = v_axial * _TWO_PI / (w * rs.diameter)
    slopes = rs.coefficient_slopes(j, w)
    ct, cp = slopes.ct, slopes.cp
    w2 = omega * omega
    thrust = np.maximum(ct, 0.0) * rs.k_thrust * w2
    shaft = np.maximum(cp, 0.0) * rs.k_power * w2 * omega
    torque = np.where(on, shaft / w, 0.0)
    current = np.maximum((v_m - omega / rs.kv_rad_s_per_V) / rs.resistance_ohm, rs.idle_current_A)
    current = np.where(on, current, 0.0)
    power = v_m * current / esc_efficiency
    return RotorOperatingPoint(omega, thrust, torque, shaft, current, v_m, power, j, slopes)
