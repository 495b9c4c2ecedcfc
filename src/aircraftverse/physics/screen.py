"""The low-fidelity trim screen: static hover allocation, trim LPs over the speed grid and trim roots, in a few ms.

A sibling analysis of :func:`~.sweep.sweep` over the same :class:`~.model.AircraftModel`, built from the
closed-form mass and drag estimates (:func:`estimated_model`) instead of meshes, returning a typed
:class:`Screen`. The surrogates' physics features (:mod:`aircraftverse.learn.features`) are its columns.

* Static propulsion (:func:`static_curve`): each motor at full throttle on the propeller's J = 0 table row
  (the FDM's Ct x 0.9, Cp x 1.1), steady speed from the torque balance ``Kt(I − I0) = Cp·ρ·D⁵·ω²/(2π)³`` with
  ``I = (V − ω/Kv)/R``, thrust ``Ct·ρ·n²·D⁴``; the motor limits are the FDM's warnings (current ≤ MAX_CURRENT,
  current x battery voltage ≤ MAX_POWER).
* Level hover (:class:`LevelHover`): every upward rotor gives the same share λ of its static thrust,
  ``λ = m·g / Σ T_max·up``; time ``0.8 · capacity / current`` as the FDM counts it.
* Hover balance (:class:`HoverScreen`): LPs over the rotor thrusts (:func:`~.lp.margin_lp`) for the largest
  multiple of the weight held with the moments balanced, and the least-power balanced allocation.
* Trim (:class:`TrimScreen`): the (speed, pitch[, roll]) grid of trim LPs in the FDM's 300 m turn, with body
  drag, the wings' forces and control shares, the rotors' caps at their inflow (:mod:`.rotor_tables`); each
  speed's best LP is judged at the FDM's tolerance, and near-trims are solved for roots with the tabulated
  torque (:mod:`.roots`).
* Forward flight (:class:`ForwardFlightEstimate`): momentum theory with a drag area and the wings' lift.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from .. import _libm as libm
from .. import _linalg as la
from ..catalog import FDM_CP_SCALE, FDM_CT_SCALE
from .aero import body_drag, wing_coefficients
from .constants import DEFAULT_SETTINGS as FDM_SETTINGS
from .dynamics import _wing_arrays, body_frame
from .lp import margin_lp, margin_lps
from .roots import MAX_ROOT_VARIABLES, trim_roots
from .rotor_tables import prefetch_rotor_tables, rotor_tables

__all__ = ["HOVER_PITCHES_DEG", "NO_BALANCE_SLACK", "NO_HOVER_FRACTION", "SCREEN_SPEEDS", "ForwardFlightEstimate",
           "HoverScreen", "LevelHover", "Screen", "StaticCurve", "StaticThrust", "TrimScreen", "estimated_model",
           "prefetch_rotor_tables", "rotor_columns", "screen", "static_curve"]

#: ``hover_thrust_fraction`` cap, and its value without upward thrust [-]
NO_HOVER_FRACTION = 1000.0
#: ``moment_slack`` of a design whose rotors cannot hold its weight even with free moments [-]
NO_BALANCE_SLACK = 1000.0
#: shaft-speed grid points of a static curve between 0 and the no-load speed [-]
STATIC_SPEEDS = 256
#: a rotor counts as lifting when its axis is within 30° of up
_UP_COS = math.cos(math.radians(30.0))
#: body pitch of the tilted hover margins [deg] (the FDM's trims pitch the body; tilted rotors need it)
HOVER_PITCHES_DEG = (15.0, 30.0, 45.0)
#: tolerances of the hover LPs: sideways force [share of the weight], moments [share of weight x largest arm]
_FORCE_TOL, _MOMENT_TOL = 0.01, 0.01
#: forward-flight estimate: figure of merit of the rotors, propulsive efficiency, usable wing C_L share
_FIGURE_OF_MERIT, _PROPULSIVE_EFF, _WING_CL_SHARE = 0.6, 0.7, 0.7
#: fixed drag areas of the estimate: the cargo case (every design carries one) and each propulsor [m^2]
_CARGO_CASE_DRAG_M2, _PROPULSOR_DRAG_M2 = 0.036, 0.003
#: the trim LP's grid: forward speeds [m/s] and body pitch angles [deg] (negative = nose down)
SCREEN_SPEEDS = (0.0, 2.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0, 50.0)
_TRIM_PITCHES_DEG = tuple(float(d) for d in range(-90, 91, 10))
#: each LP may move the pitch by up to half the grid step (gravity linearised in the pitch) [deg]
_TRIM_PITCH_HALF_STEP_DEG = 5.0
#: pitch offsets [deg] of the finer search around each speed's best grid pitch (designs with wings), and the
#: half-width of each of its LPs' pitch intervals [deg]
_TRIM_REFINE_OFFSETS_DEG = (-7.5, -5.0, -2.5, 0.0, 2.5, 5.0, 7.5)
_TRIM_REFINE_HALF_STEP_DEG = 1.25
#: the finer search is made at the speeds whose grid margin is at least this [-]
_TRIM_REFINE_FROM = 0.5
#: body rolls [deg] searched for the rotors' strongest lift direction (the turn's trim has its roll free within
#: ±90°), and the share of thrust it must add over level flight to get LPs of its own
_ROLL_SEARCH_DEG = tuple(float(d) for d in range(-90, 91, 10))
_ROLL_GAIN = 1.1
#: every forward-speed LP may move the body roll by this much either way about its centre (the coordinated
#: bank, or a rolled LP's roll kept within the FDM's ±90°): the turn passes trim with the roll free [deg]
_ROLL_HALF_STEP_DEG = 10.0
#: the rolled LPs' pitch grid [deg] and the pitch half-step of each [deg]
_ROLL_PITCHES_DEG = tuple(float(d) for d in range(-80, 81, 20))
_ROLL_PITCH_HALF_STEP_DEG = 10.0
#: the looser tolerance of the near-FDM trim judgement [multiple of the FDM's] [-]
_FDM_TOL_NEAR = 10.0
#: the turn whose trims the labels' Max_Distance / Max_Speed come from (fdm-spec: the last sweep wins; signed:
#: negative is a left turn) [m]
_TURN_RADIUS_M = FDM_SETTINGS.turn_radii_m[-1]
#: the loose trim margin from which a speed's best LP is also solved for a root with the tabulated torque
_ROOT_FROM_MARGIN = 0.5


# --------------------------------------------------------------------------- the records


@dataclass(frozen=True)
class StaticCurve:
    """One motor + propeller at one battery voltage: full-throttle point and the (ω, T, P) curve."""

    omega: np.ndarray      # (n,) shaft speeds 0…ω_max [rad/s]
    thrust: np.ndarray     # (n,) static thrust [N], non-decreasing
    power: np.ndarray      # (n,) shaft power [W]
    thrust_max_N: float
    current_max_A: float   # motor current at full throttle [A]


@dataclass(frozen=True)
class StaticThrust:
    """The rotors at full throttle, standing still: thrust sums [N], battery current [A] and power [W], the
    largest motor current / MAX_CURRENT [-], and the CG's horizontal offset from the centre of upward thrust [m]."""

    thrust_N: float = 0.0
    thrust_up_N: float = 0.0
    thrust_horizontal_N: float = 0.0
    battery_current_A: float = 0.0
    power_W: float = 0.0
    motor_current_ratio_max: float = 0.0
    cg_thrust_offset_m: float = 0.0


@dataclass(frozen=True)
class LevelHover:
    """Level hover with every upward rotor at the same share of its static thrust: the share (> 1: no static
    hover) [-], battery current [A], electrical power [W] (at full throttle when it cannot hover), time [s]."""

    thrust_fraction: float = NO_HOVER_FRACTION
    battery_current_A: float = 0.0
    power_W: float = 0.0
    time_s: float = 0.0


@dataclass(frozen=True)
class HoverScreen:
    """The hover LPs: margins (multiples of the weight held level; 1 = just hovers) with 1 % moment tolerance,
    exact balance and free moments, the smallest moment tolerance multiple that still holds the weight
    (:data:`NO_BALANCE_SLACK` when none), the pitched margins (:data:`HOVER_PITCHES_DEG`), and the least-power
    balanced allocation's power [W], battery current [A], time [s], largest motor current / MAX_CURRENT and
    battery current / continuous limit [-] (0 when the margin is below 1)."""

    margin: float = 0.0
    margin_exact: float = 0.0
    margin_free: float = 0.0
    moment_slack: float = NO_BALANCE_SLACK
    margin_pitched: tuple = (0.0,) * len(HOVER_PITCHES_DEG)
    alloc_power_W: float = 0.0
    alloc_current_A: float = 0.0
    alloc_time_s: float = 0.0
    alloc_motor_ratio_max: float = 0.0
    alloc_battery_ratio: float = 0.0


@dataclass(frozen=True)
class ForwardFlightEstimate:
    """Momentum-theory forward flight over 1-50 m/s: drag area [m^2], fastest holdable speed [m/s], best
    speed x endurance [m] and its speed [m/s], electrical power at 10 m/s [W] (0 when it cannot fly it)."""

    drag_area_m2: float = 0.0
    max_speed_m_s: float = 0.0
    max_distance_m: float = 0.0
    speed_at_max_distance_m_s: float = 0.0
    power_at_10_m_s_W: float = 0.0


@dataclass(frozen=True)
class TrimScreen:
    """The trim LPs over :data:`SCREEN_SPEEDS` in the FDM's turn (margins: multiples of the load the rotors and
    controls hold; ≥ 1 trims). Per speed, the loose margin at its best pitch (``margin_by_speed``) and the
    FDM-tolerance margin there (``fdm_margin_by_speed``); the trimmable speeds and the least-power trims'
    best distance, at the loose tolerance, the FDM's (``fdm_``) and 10 x it (``fdm_near_``); the rolled LPs
    (``roll_``); and the roots with the tabulated torque (``root_``; slack -1 when none solved)."""

    margin_by_speed: tuple = (0.0,) * len(SCREEN_SPEEDS)
    fdm_margin_by_speed: tuple = (0.0,) * len(SCREEN_SPEEDS)
    margin_max: float = 0.0
    n_speeds: float = 0.0
    min_speed_m_s: float = 0.0
    max_speed_m_s: float = 0.0
    max_distance_m: float = 0.0
    speed_at_max_distance_m_s: float = 0.0
    pitch_at_max_distance_deg: float = 0.0
    power_at_max_distance_W: float = 0.0
    time_at_max_distance_s: float = 0.0
    fdm_near_margin_v0: float = 0.0
    fdm_hover_time_s: float = 0.0
    roll_margin_max: float = 0.0
    roll_n_speeds: float = 0.0
    roll_fdm_margin_max: float = 0.0
    roll_fdm_n_speeds: float = 0.0
    roll_fdm_max_speed_m_s: float = 0.0
    fdm_margin_max: float = 0.0
    fdm_n_speeds: float = 0.0
    fdm_max_speed_m_s: float = 0.0
    fdm_max_distance_m: float = 0.0
    fdm_near_margin_max: float = 0.0
    fdm_near_n_speeds: float = 0.0
    fdm_near_max_speed_m_s: float = 0.0
    fdm_near_max_distance_m: float = 0.0
    root_n_speeds: float = 0.0
    root_slack_max: float = -1.0
    root_max_distance_m: float = 0.0


@dataclass(frozen=True)
class Screen:
    """The screen of one design (all defaults: a design that cannot be flown, without rotors or battery)."""

    static: StaticThrust = StaticThrust()
    level_hover: LevelHover = LevelHover()
    hover: HoverScreen = HoverScreen()
    forward: ForwardFlightEstimate = ForwardFlightEstimate()
    trim: TrimScreen = TrimScreen()


# --------------------------------------------------------------------------- the model


def estimated_model(asm, netlist, catalog, *, mass=None, drag=None):
    """The :class:`~.model.AircraftModel` of a placed design with the closed-form mass properties
    (:func:`aircraftverse.geometry.massprops.estimate`) and drag (:func:`aircraftverse.geometry.drag.
    estimate_drag_areas`), or those given (``mass``, ``drag``: already computed by the caller); None for a
    design without propellers or battery (nothing to fly)."""
    from ..geometry.drag import estimate_drag_areas
    from ..geometry.massprops import estimate
    from .designs import model_from_assembly

    if not asm.propulsors or not any(c.type == "Battery" for c in netlist.components):
        return None
    mp = estimate(asm, catalog) if mass is None else mass
    drag = estimate_drag_areas(asm, mp.cg_m) if drag is None else drag
    return model_from_assembly(asm, netlist, catalog, mass_kg=mp.mass_kg, cg_m=mp.cg_m,
                               inertia_kg_m2=mp.inertia_kg_m2,
                               drag_areas_m2=(drag.X_fuseuu, drag.Y_fusevv, drag.Z_fuseww),
                               drag_center_m=drag.center_m, source=str(asm.name))


# --------------------------------------------------------------------------- static propulsion

_STATIC_CURVES: dict = {}


def static_curve(rotor, voltage_V: float) -> StaticCurve:
    """Full-throttle static operating point and thrust curve of a rotor (:class:`~.model.Propeller`) at a battery
    voltage; cached by motor, propeller table, diameter and voltage."""
    key = (rotor.motor, rotor.table_name, rotor.diameter_m, float(voltage_V))
    hit = _STATIC_CURVES.get(key)
    if hit is None:
        if len(_STATIC_CURVES) > 4096:
            _STATIC_CURVES.clear()
        hit = _STATIC_CURVES[key] = _static_curve(rotor.motor, rotor.table, rotor.diameter_m, float(voltage_V))
    return hit


def _kv_rad_s_per_V(motor) -> float:
    """Kv in SI rounded as the catalog records it, ``KV·2π/60`` (:attr:`~.model.Motor.kv_rad_s_per_V`,
    ``KV·(2π/60)``, differs in the last bit for half the motors: the shipped predictors were fitted on these)."""
    return motor.kv_rpm_per_V * 2.0 * math.pi / 60.0


def _static_curve(m, table, d: float, voltage_V: float) -> StaticCurve:
    rho = FDM_SETTINGS.air_density
    kv, kt, r, i0 = _kv_rad_s_per_V(m), m.kt_Nm_per_A, max(m.resistance_ohm, 1e-9), m.idle_current_A
    w_nl = max(kv * (voltage_V - r * i0), 1e-6)
    w = np.linspace(0.0, w_nl, STATIC_SPEEDS)
    cp = np.maximum(np.asarray(table.cp_at(0.0, w)) * FDM_CP_SCALE, 0.0)
    n = w / (2.0 * math.pi)
    load = cp * rho * libm.power(d, 5) * n**2 / (2.0 * math.pi)     # Q = P/ω [N*m]
    drive = kt / r * (voltage_V - w / kv - r * i0)       # Kt (I − I0) [N*m]
    f = drive - load
    k = int(np.argmax(f < 0)) if np.any(f < 0) else len(w) - 1
    if k == 0:
        w_max = 0.0
    else:
        w_max = float(w[k - 1] + (w[k] - w[k - 1]) * f[k - 1] / (f[k - 1] - f[k])) if f[k] < 0 else float(w[k])
    grid = np.linspace(0.0, w_max, STATIC_SPEEDS)
    ct_g = np.maximum(np.asarray(table.ct_at(0.0, grid)) * FDM_CT_SCALE, 0.0)
    cp_g = np.maximum(np.asarray(table.cp_at(0.0, grid)) * FDM_CP_SCALE, 0.0)
    ng = grid / (2.0 * math.pi)
    thrust = ct_g * rho * ng**2 * libm.power(d, 4)
    power = cp_g * rho * libm.power(ng, 3) * libm.power(d, 5)
    thrust = np.maximum.accumulate(thrust)  # monotone for the hover inversion
    current = max((voltage_V - w_max / kv) / r, i0)
    for a in (grid, thrust, power):
        a.setflags(write=False)
    return StaticCurve(grid, thrust, power, float(thrust[-1]), float(current))


def _hover_point(s: StaticCurve, thrust_N: float, motor) -> tuple[float, float]:
    """(motor current [A], electrical power [W]) of one propeller giving ``thrust_N`` statically."""
    if s.thrust_max_N <= 0.0:
        return motor.idle_current_A, 0.0
    w = float(np.interp(thrust_N, s.thrust, s.omega))
    power = float(np.interp(w, s.omega, s.power))
    torque = power / w if w > 0 else 0.0
    current = torque / motor.kt_Nm_per_A + motor.idle_current_A
    v_m = w / _kv_rad_s_per_V(motor) + current * motor.resistance_ohm
    return current, v_m * current


def _capped_thrust(s: StaticCurve, motor, voltage_V: float) -> tuple[float, float]:
    """(largest static thrust within the motor's current and power limits [N], torque per thrust near hover [m]).

    The limits are the FDM's warnings: motor current ≤ MAX_CURRENT and current × battery voltage ≤ MAX_POWER
    (the battery's voltage, not the motor's: fdm-spec §1.8).
    """
    if s.thrust_max_N <= 0.0:
        return 0.0, 0.0
    w = np.maximum(s.omega, 1e-9)
    torque = s.power / w
    current = torque / motor.kt_Nm_per_A + motor.idle_current_A
    ok = (current <= motor.max_current_A) & (current * voltage_V <= motor.max_power_W
                                              if motor.max_power_W > 0 else True)
    last = int(np.flatnonzero(ok)[-1]) if ok.any() else 0
    t_cap = float(s.thrust[last])
    half = int(np.searchsorted(s.thrust, 0.5 * max(t_cap, 1e-9)))
    half = min(max(half, 1), len(s.thrust) - 1)
    q_t = float(torque[half] / s.thrust[half]) if s.thrust[half] > 0 else 0.0
    return t_cap, q_t


# --------------------------------------------------------------------------- the screen


@dataclass(frozen=True)
class _Rotors:
    """The rotor arrays the screen's sections share (CG-relative arms [m], unit axes, spin, static curves)."""

    arms: np.ndarray
    axes: np.ndarray
    spin: np.ndarray
    up: np.ndarray
    motors: tuple
    statics: tuple
    t_max: np.ndarray       # static thrust [N]
    t_cap: np.ndarray       # static thrust within the motor limits [N]
    q_per_t: np.ndarray     # reaction torque per thrust near hover [m]


def screen(model, *, frontal_area_m2: float = 0.0) -> Screen:
    """The :class:`Screen` of an aircraft (an :class:`~.model.AircraftModel`, typically :func:`estimated_model`'s;
    None gives the defaults). ``frontal_area_m2``: the fuselage's, for the forward-flight drag estimate."""
    if model is None:
        return Screen()
    props = model.propellers
    volt = float(model.batteries[0].voltage_V)
    capacity_Ah = model.batteries[0].capacity_mAh / 1000.0
    cg = model.cg_m
    centres = np.array([p.position_m for p in props], dtype=float)
    axes = np.array([p.axis for p in props], dtype=float)
    up = -axes[:, 2]
    up[np.abs(up) < 1e-9] = 0.0  # rounding noise of horizontal axes
    statics = tuple(static_curve(p, volt) for p in props)
    motors = tuple(p.motor for p in props)
    caps = [_capped_thrust(s, m, volt) for s, m in zip(statics, motors)]
    rotors = _Rotors(centres - cg, axes, np.array([p.spin for p in props], dtype=float), up, motors, statics,
                     np.array([s.thrust_max_N for s in statics]), np.array([c[0] for c in caps]),
                     np.array([c[1] for c in caps]))
    weight = model.mass_kg * FDM_SETTINGS.gravity
    static = _static_thrust(rotors, centres, cg, volt, weight)
    cont = model.batteries[0].continuous_current_A
    tables = rotor_tables(props, volt)
    fdm_tol = _fdm_tolerances(model.mass_kg, np.diag(model.inertia_kg_m2))
    energy = FDM_SETTINGS.usable_capacity_fraction * capacity_Ah * 3600.0   # [A s]
    return Screen(static=static, level_hover=_level_hover(rotors, static, weight, capacity_Ah),
                  hover=_hover(rotors, weight, capacity_Ah, cont),
                  forward=_forward_flight(model, rotors.t_cap, weight, frontal_area_m2),
                  trim=_trim(model, rotors, weight, tables, energy, fdm_tol))


def _static_thrust(r: _Rotors, centres, cg, volt: float, weight: float) -> StaticThrust:
    horiz = np.sqrt(np.clip(1.0 - r.up**2, 0.0, 1.0))
    i_max = np.array([s.current_max_A for s in r.statics])
    i_batt = float(i_max.sum()) / FDM_SETTINGS.esc_efficiency
    ratios = [i / m.max_current_A for i, m in zip(i_max, r.motors) if m.max_current_A > 0]
    wt = r.t_max * np.clip(r.up, 0.0, None)
    offset = 0.0
    if wt.sum() > 0:
        tc = np.sum(wt[:, None] * centres, axis=0) / wt.sum()
        offset = float(np.hypot(*(cg - tc)[:2]))
    return StaticThrust(float(r.t_max.sum()), float(np.sum(r.t_max * np.clip(r.up, 0.0, None))),
                        float(np.sum(r.t_max * horiz)), i_batt, volt * i_batt, float(max(ratios, default=0.0)), offset)


def _level_hover(r: _Rotors, static: StaticThrust, weight: float, capacity_Ah: float) -> LevelHover:
    s = FDM_SETTINGS
    thrust_up = static.thrust_up_N
    lam = weight / thrust_up if thrust_up > 0 else 0.0
    fraction = min(lam, NO_HOVER_FRACTION) if thrust_up > 0 else NO_HOVER_FRACTION
    if not (thrust_up > 0 and lam <= 1.0):
        return LevelHover(fraction, static.battery_current_A, static.power_W, 0.0)
    cur = pw = 0.0
    for st, motor, u in zip(r.statics, r.motors, r.up):
        if u > 0:
            i_m, p_m = _hover_point(st, lam * st.thrust_max_N, motor)
            cur += i_m
            pw += p_m
    hover_i = cur / s.esc_efficiency
    return LevelHover(fraction, hover_i, pw / s.esc_efficiency,
                      s.usable_capacity_fraction * capacity_Ah * 3600.0 / hover_i if hover_i > 0 else 0.0)


def _hover(r: _Rotors, weight: float, capacity_Ah: float, cont_A: float) -> HoverScreen:
    """Hover margin (LP) and the least-power balanced allocation of rotor thrusts (level hover, CAD z down)."""
    t_cap, arms = r.t_cap, r.arms
    if len(t_cap) == 0 or weight <= 0 or not np.any(t_cap > 0):
        return HoverScreen()
    a_full = rotor_columns(arms, r.axes, r.spin, r.q_per_t)
    target = np.array([0.0, 0.0, -weight, 0.0, 0.0, 0.0])        # thrust balances the weight (z down)
    # the force components and the moments within a small tolerance (the CG is an estimate, and the
    # FDM's trim accepts small residual accelerations)
    tol = _tolerances(weight, arms)
    free = a_full.copy()
    free[3:] = 0.0

    def margin(a, rhs, tol_):
        alpha, _x = margin_lp(a, rhs, tol_, t_cap, 10.0)
        return alpha if np.isfinite(alpha) else 0.0

    exact, loose, free_margin = margin(a_full, target, np.zeros(6)), margin(a_full, target, tol), margin(free, target,
                                                                                                          tol)
    pitched = []
    for deg in HOVER_PITCHES_DEG:
        tilt = math.radians(deg)
        pitched.append(max(margin(a_full, np.r_[weight * np.array([sg * math.sin(tilt), 0.0, -math.cos(tilt)]),
                                                0, 0, 0], tol)
                           for sg in (-1.0, 1.0)))
    slack = NO_BALANCE_SLACK
    if free_margin >= 1.0 and margin(a_full, target, np.r_[tol[:3], tol[3:] * 10.0**2.0]) >= 1.0:
        # the smallest moment tolerance (a multiple of the one above) at which the rotors still hold the weight
        lo, hi = -2.0, 2.0                                          # log10 of the multiple
        for _ in range(8):
            mid = 0.5 * (lo + hi)
            lo, hi = (lo, mid) if margin(a_full, target, np.r_[tol[:3], tol[3:] * 10.0**mid]) >= 1.0 else (mid, hi)
        slack = 10.0**hi
    out = HoverScreen(loose, exact, free_margin, slack, tuple(pitched))
    if loose < 1.0:
        return out
    thrusts = _least_power(a_full, target, np.r_[tol[:2], 0.0, tol[3:]], t_cap, r.statics)
    if thrusts is None:
        return out
    cur, pw, ratio = _electric(thrusts, r.statics, r.motors)
    s = FDM_SETTINGS
    i_batt = cur / s.esc_efficiency
    return HoverScreen(loose, exact, free_margin, slack, tuple(pitched), pw / s.esc_efficiency, i_batt,
                       s.usable_capacity_fraction * capacity_Ah * 3600.0 / i_batt if i_batt else 0.0, ratio,
                       i_batt / cont_A if cont_A > 0 else 0.0)


def rotor_columns(arms, axes, spin, q_per_t) -> np.ndarray:
    """(6, n) force and moment about the CG per newton of each rotor's thrust (with its reaction torque)."""
    return np.vstack([axes.T, np.cross(arms, axes).T - (spin * q_per_t)[None, :] * axes.T])


def _tolerances(weight, arms) -> np.ndarray:
    """Accepted residual force [N] and moment [N m] of the balance LPs."""
    arm = max(float(np.abs(arms).max()) if len(arms) else 0.0, 0.05)
    return np.r_[_FORCE_TOL * weight * np.ones(3), _MOMENT_TOL * weight * arm * np.ones(3)]


def _fdm_tolerances(mass, inertia) -> np.ndarray:
    """The FDM's trim tolerance as LP residuals: every body acceleration within 0.01 → force [N], moment [N m]."""
    acc = FDM_SETTINGS.acceleration_tolerance
    return np.r_[acc * mass * np.ones(3), acc * np.maximum(np.asarray(inertia, dtype=float), 1e-4)]


def _least_power(a, r, tol, cap, statics):
    """Rotor thrusts [N] of the cheapest allocation meeting ``a x = r`` within ``tol`` (None if none).

    ``cap`` bounds every column of ``a``: the rotors first (one per entry of ``statics``), then any
    free variables (pitch, wing controls), which cost nothing. The cost per newton is taken near half
    thrust (power grows faster than thrust: spread the load); it enters the LP scaled so far down
    that meeting the balance (α = 1) always comes first.
    """
    n = len(statics)
    cost = np.zeros(a.shape[1])
    for i, (s, t) in enumerate(zip(statics, cap[:n])):
        cost[i] = (float(np.interp(0.5 * t, s.thrust, s.power)) / max(0.5 * t, 1e-9)
                   if s is not None and t > 0 else 1e6)
    norm = float(np.sum(cost[:n] * cap[:n])) or 1.0
    alpha, x = margin_lp(a, r, tol, cap, 1.0, cost * (1e-6 / norm))
    if not np.isfinite(alpha) or alpha < 1.0 - 1e-6:
        return None
    return x[:n]


def _electric(thrusts, statics, motors) -> tuple[float, float, float]:
    """(motor current sum [A], electrical power [W], largest motor current / MAX_CURRENT) of static thrusts."""
    cur = pw = ratio = 0.0
    for s, motor, t in zip(statics, motors, thrusts):
        i_m, p_m = _hover_point(s, float(t), motor) if t > 1e-9 else (motor.idle_current_A, 0.0)
        cur, pw = cur + i_m, pw + p_m
        ratio = max(ratio, i_m / motor.max_current_A if motor.max_current_A > 0 else 0.0)
    return cur, pw, ratio


def _trim(model, r: _Rotors, weight: float, tables, energy: float, fdm_tol) -> TrimScreen:
    """Forward-flight trim LPs: over a (speed, pitch) grid, can the rotors and the wings' controls balance
    weight (with the turn's centripetal load), body drag and wing forces, moments included?

    Body drag: the model's drag areas acting at its drag centre. Rotor thrust caps and the current of a trim's
    thrusts come from each rotor's table at its axial inflow (:mod:`.rotor_tables`: the FDM's motor model). The
    grid's LPs use the loose tolerances of the hover LPs; at each speed's best pitch the LP is solved again as
    the FDM judges a trim (``fdm_tol``: every acceleration within 0.01) and at 10 x that tolerance.
    """
    arms, axes, spin, t_cap, q_per_t, statics = r.arms, r.axes, r.spin, r.t_cap, r.q_per_t, r.statics
    if len(t_cap) == 0 or weight <= 0 or not np.any(t_cap > 0):
        return TrimScreen()
    cg = model.cg_m
    drag_areas, drag_arm = model.drag_areas_m2, model.drag_center_m - cg
    out = {f.name: f.default for f in fields(TrimScreen)}
    rolls = _lift_rolls_rad(axes, t_cap)
    roll_half = math.radians(_ROLL_HALF_STEP_DEG)

    def grid(speeds, pitches_rad, half_step_rad, rolls_rad=None):
        return _trim_grid(model, weight, arms, axes, spin, q_per_t, tables, cg, drag_areas, drag_arm, speeds,
                          pitches_rad, half_step_rad, rolls_rad, roll_half)

    n_s, n_p = len(SCREEN_SPEEDS), len(_TRIM_PITCHES_DEG)
    pitch_grid = np.radians(_TRIM_PITCHES_DEG)
    speeds = np.asarray(SCREEN_SPEEDS)
    moving = np.flatnonzero(speeds > 0)
    n_m = len(moving)
    # the level grid, then one block per roll for the forward speeds on a coarser pitch grid: rotors that
    # lift best with the body rolled (knife-edge designs) may roll in the turns' trims, not in the straight
    # pass (and so the hover)
    roll_pitches = np.radians(_ROLL_PITCHES_DEG)
    n_r = len(roll_pitches)
    n_level = n_s * n_p
    coarse = grid(np.concatenate([np.repeat(speeds, n_p)] + [np.repeat(speeds[moving], n_r)] * len(rolls)),
                  np.concatenate([np.tile(pitch_grid, n_s)] + [np.tile(roll_pitches, n_m)] * len(rolls)),
                  np.repeat([math.radians(_TRIM_PITCH_HALF_STEP_DEG), math.radians(_ROLL_PITCH_HALF_STEP_DEG)],
                            [n_level, n_m * n_r * len(rolls)]),
                  np.concatenate([np.zeros(n_level)] + [np.full(n_m * n_r, roll) for roll in rolls]))
    margins = np.nan_to_num(margin_lps(coarse.a, coarse.r, coarse.tol, coarse.caps, 2.0))
    level = margins[:n_level].reshape(n_s, n_p)
    chosen = np.arange(n_s) * n_p + np.argmax(level, axis=1)     # the level rows ``best`` starts from
    best, top = coarse.take(chosen), level.max(axis=1)
    refined = np.zeros(n_s, dtype=bool)
    if rolls:
        # the rolled blocks give features of their own; the level ones keep the level grid (a rolled row's
        # least-power estimates would mislead the range and speed regressors: 5-fold R² of the range
        # 0.849 -> 0.843 when the rolled rows replaced the level ones)
        flat = margins[n_level:].reshape(len(rolls), n_m, n_r).transpose(1, 0, 2).reshape(n_m, -1)
        roll_block, pitch = np.divmod(np.argmax(flat, axis=1), n_r)
        rolled = coarse.take(n_level + (roll_block * n_m + np.arange(n_m)) * n_r + pitch)
        top_roll = flat.max(axis=1)
        strict_roll = np.nan_to_num(margin_lps(rolled.a, rolled.r, fdm_tol, rolled.caps, 2.0))
        out["roll_margin_max"], out["roll_n_speeds"] = float(top_roll.max()), float(np.sum(top_roll >= 1.0))
        out["roll_fdm_margin_max"] = float(strict_roll.max())
        out["roll_fdm_n_speeds"] = float(np.sum(strict_roll >= 1.0))
        out["roll_fdm_max_speed_m_s"] = float(speeds[moving][strict_roll >= 1.0].max(initial=0.0))
    near = np.flatnonzero((top >= _TRIM_REFINE_FROM) & (speeds > 0))
    if model.wings and len(near):
        # wing lift is far from linear over a grid step: search finer pitches around the best of each speed
        # that is near a trim
        offsets = np.radians(_TRIM_REFINE_OFFSETS_DEG)
        n_o = len(offsets)
        lim = FDM_SETTINGS.max_pitch_rad
        fine = grid(np.repeat(speeds[near], n_o), np.clip(np.repeat(best.pitch_rad[near], n_o)
                                                          + np.tile(offsets, len(near)), -lim, lim),
                    math.radians(_TRIM_REFINE_HALF_STEP_DEG))
        m_fine = np.nan_to_num(margin_lps(fine.a, fine.r, fine.tol, fine.caps, 2.0)).reshape(len(near), n_o)
        better = np.flatnonzero(m_fine.max(axis=1) > top[near])
        if len(better):
            best = best.replace(near[better], fine.take(better * n_o + np.argmax(m_fine[better], axis=1)))
            refined[near[better]] = True
            top[near] = np.maximum(top[near], m_fine.max(axis=1))
    _trim_readout(out, best, top, fdm_tol, energy, statics, tables)
    # the root solves: each speed's best LP and every other level-grid pitch near a trim
    near_rows = np.setdiff1d(np.flatnonzero((margins[:n_level] >= _ROOT_FROM_MARGIN) & (np.repeat(speeds, n_p) > 0)),
                             chosen[~refined])
    _trim_root_readout(out, best.concat(coarse.take(near_rows)), np.r_[top, margins[near_rows]], fdm_tol, energy,
                       axes, spin, q_per_t, tables)
    return TrimScreen(**out)


def _trim_root_readout(out, best: _TrimGrid, top, fdm_tol, energy, axes, spin, q_per_t, tables) -> None:
    """Fill the ``root_*`` entries of ``out``: the forward-speed LPs of ``best`` (row by row, with their
    loose margins ``top``) near a trim (margin ≥ ``_ROOT_FROM_MARGIN``) and with at most
    :data:`MAX_ROOT_VARIABLES` free variables, solved as a square system with the rotors' tabulated torque
    (:mod:`.roots`)."""
    n_free = (best.caps > 0).sum(axis=1)
    rows = np.flatnonzero((best.speed_m_s > 0) & (top >= _ROOT_FROM_MARGIN) & (n_free <= MAX_ROOT_VARIABLES))
    if len(rows) == 0 or not tables:
        return
    sub = best.take(rows)
    roots = trim_roots(sub.a, sub.r, sub.caps, sub.v_axial, fdm_tol, axes, spin, q_per_t, tables)
    solved = roots.residual <= 1.0
    if solved.any():
        out["root_slack_max"] = max(-1.0, float(roots.slack[solved].max()))
    ok = np.flatnonzero(solved & (roots.slack >= 0.0))
    out["root_n_speeds"] = float(len(np.unique(sub.speed_m_s[ok])))
    for k in ok:
        i_batt = _electric_at_speed(roots.thrust_N[k], sub.v_axial[k], tables)[0] / FDM_SETTINGS.esc_efficiency
        if i_batt > 0 and energy > 0:
            out["root_max_distance_m"] = max(out["root_max_distance_m"],
                                             float(sub.speed_m_s[k]) * energy / i_batt)


def _lift_rolls_rad(axes, t_cap) -> tuple:
    """Centres [rad] of the rolled LPs: the body rolls within ±90° that turn the rotors' strongest thrust
    direction in the body's y-z plane upwards (both signs when they lift alike), each kept a half roll step
    inside the FDM's bound; none when level flight gives within ``_ROLL_GAIN`` of that thrust."""
    if len(axes) == 0:
        return ()
    psi = np.radians(_ROLL_SEARCH_DEG)
    up = np.stack([np.zeros_like(psi), -np.sin(psi), -np.cos(psi)], axis=1)   # "up" in the body at roll psi
    lift = (np.clip(la.matmul(up, np.asarray(axes, dtype=float).T), 0.0, None) * np.asarray(t_cap)[None, :]).sum(axis=1)
    k = int(np.argmax(lift))
    if not lift[k] > _ROLL_GAIN * float(lift[len(psi) // 2]):
        return ()
    edge = FDM_SETTINGS.max_roll_rad - math.radians(_ROLL_HALF_STEP_DEG)
    centre = float(np.clip(psi[k], -edge, edge))
    mirror = len(psi) - 1 - k      # the grid is symmetric about 0
    return (centre, -centre) if lift[mirror] >= 0.99 * lift[k] else (centre,)


@dataclass
class _TrimGrid:
    """The trim LPs of the whole (speed, pitch) grid, row g = speed-major: ``|a x − α r| ≤ tol``, ``0 ≤ x ≤ caps``.

    Variables: the rotor thrusts (capped at their inflow), the pitch offset within its grid step, the roll
    offset (0 wide at 0 m/s: the straight pass hovers level), one control-surface share per wing."""

    a: np.ndarray           # (G, 6, n + 1 [+ 1] + wings)
    r: np.ndarray           # (G, 6)
    tol: np.ndarray         # (6,)
    caps: np.ndarray        # (G, n + 1 [+ 1] + wings)
    v_axial: np.ndarray     # (G, n): each rotor's axial inflow [m/s]
    speed_m_s: np.ndarray   # (G,)
    pitch_rad: np.ndarray   # (G,): the centre of each LP's pitch interval
    roll_rad: np.ndarray    # (G,): the centre of each LP's body roll (a forward speed's level row: the bank)

    def take(self, rows) -> "_TrimGrid":
        """The LPs of some rows (the tolerances are shared)."""
        return _TrimGrid(self.a[rows], self.r[rows], self.tol, self.caps[rows], self.v_axial[rows],
                         self.speed_m_s[rows], self.pitch_rad[rows], self.roll_rad[rows])

    def concat(self, other: "_TrimGrid") -> "_TrimGrid":
        """The LPs of both (same columns and tolerances)."""
        return _TrimGrid(*(np.concatenate([getattr(self, k), getattr(other, k)]) if k != "tol" else self.tol
                           for k in ("a", "r", "tol", "caps", "v_axial", "speed_m_s", "pitch_rad", "roll_rad")))

    def replace(self, rows, other: "_TrimGrid") -> "_TrimGrid":
        """A copy with some rows replaced by the LPs of ``other`` (same columns)."""
        out = _TrimGrid(*(np.array(getattr(self, k)) for k in ("a", "r", "tol", "caps", "v_axial", "speed_m_s",
                                                                 "pitch_rad", "roll_rad")))
        for k in ("a", "r", "caps", "v_axial", "speed_m_s", "pitch_rad", "roll_rad"):
            getattr(out, k)[rows] = getattr(other, k)
        return out


def _trim_grid(model, weight, arms, axes, spin, q_per_t, tables, cg, drag_areas, drag_arm, speeds_m_s,
               pitches_rad, half_step_rad, rolls_rad=None, roll_half_step_rad=0.0) -> _TrimGrid:
    """The :class:`_TrimGrid` of a design at (speed, pitch) points; each LP may move the pitch by up to
    ``half_step_rad`` (one for all rows, or one per row) either way.

    The pitch offset moves gravity and the wings' forces linearly (their slopes over the interval); body
    drag and the rotors' inflow are taken at the interval's centre. Every forward-speed row is a trim of the
    turn in the FDM's turning frame (fdm-spec §1.8): the velocity, gravity and centripetal load as the turn's
    trim sees them at the row's body roll, the rotor gyroscopic and rotation-damping terms left out. A row
    without a roll (``rolls_rad`` 0) flies at the coordinated bank, where weight and turn load add up along
    the body's z axis. The turn passes trim (uc, φ, θ), so with ``roll_half_step_rad`` > 0 every
    forward-speed row has its roll free by up to that much either way (linearised); a 0 m/s row is the
    straight pass's level hover.
    """
    s_fdm = FDM_SETTINGS
    rho = s_fdm.air_density
    rot = rotor_columns(arms, axes, spin, q_per_t)
    tol = _tolerances(weight, arms)
    wings = model.wings
    v, th = np.asarray(speeds_m_s, dtype=float), np.asarray(pitches_rad, dtype=float)
    n_g = len(v)
    h = np.broadcast_to(np.asarray(half_step_rad, dtype=float), th.shape)
    phi = np.zeros(n_g) if rolls_rad is None else np.array(rolls_rad, dtype=float)
    level_turn = (phi == 0.0) & (v > 0)
    phi[level_turn] = libm.arctan(v[level_turn] ** 2 / (s_fdm.gravity * _TURN_RADIUS_M))   # the coordinated bank
    rolled = v > 0

    yaw_rate = v / _TURN_RADIUS_M

    def body_velocity(pitch):
        return body_frame(pitch, phi, v, yaw_rate).v_body

    def turn_load(pitch, roll):
        """Weight plus the turn's centripetal load [N] in the body frame of the turning rows (FDM frame)."""
        fr = body_frame(pitch, roll, v, yaw_rate)
        return weight * fr.c_z - (weight / s_fdm.gravity) * np.cross(fr.rates, fr.v_body)

    u = body_velocity(th)
    # gravity, linearised in the pitch: th - h + d with the pitch column's variable d in [0, 2h] (the level
    # hover rows; the turning rows below)
    fixed = np.stack([-weight * np.sin(th - h), np.zeros(n_g), weight * np.cos(th - h)], axis=1)
    pitch_col = np.zeros((n_g, 6, 1))
    pitch_col[:, 0, 0], pitch_col[:, 2, 0] = -weight * np.cos(th), -weight * np.sin(th)
    hr = roll_half_step_rad
    roll_col = np.zeros((n_g, 6, 1 if hr > 0 else 0))
    if rolled.any():
        lo, hi = turn_load(th - h, phi - hr), turn_load(th + h, phi - hr)
        fixed[rolled] = lo[rolled]
        pitch_col[rolled, :3, 0] = ((hi - lo) / (2.0 * h[:, None]))[rolled]
        if hr > 0:
            roll_col[rolled, :3, 0] = ((turn_load(th, phi + hr) - turn_load(th, phi - hr)) / (2.0 * hr))[rolled]
    drag = body_drag(u, np.asarray(drag_areas), rho)   # at the drag centre
    fixed += drag
    mom = np.cross(drag_arm[None, :], drag)
    cols = [np.broadcast_to(rot, (n_g, *rot.shape)), pitch_col, roll_col]
    if wings:
        wa = _wing_arrays(model, model.n_controls, cg, s_fdm.wing_tau_a, 0.0)
        w_ny, w_nz, w_inc, w_r = wa["wing_ny"], wa["wing_nz"], wa["wing_incidence_rad"], wa["r_wing_m"]
        area = wa["wing_area_m2"][None, :]
        coef = [wa[k] for k in ("wing_lift_slope_per_rad", "wing_cl0", "wing_cl_max", "wing_cl_min", "wing_cd0",
                                "wing_k", "wing_cd_flat_plate")]
        d_lo = math.radians(s_fdm.wing_delta_min_deg) * s_fdm.wing_tau_a
        d_hi = math.radians(s_fdm.wing_delta_max_deg) * s_fdm.wing_tau_a

        def angle_of_attack(pitch):
            uw = body_velocity(pitch)
            vn = uw[:, 2:3] * w_nz[None, :] + uw[:, 1:2] * w_ny[None, :]
            return uw, vn, libm.arctan2(vn, uw[:, 0:1])

        def wing_loads(pitch, delta):
            """(force (G, 3), moment about the CG (G, 3)) of all wings at a body pitch and control deflection."""
            uw, vn, alpha = angle_of_attack(pitch)
            qs = 0.5 * rho * (uw[:, 0:1] ** 2 + vn**2) * area
            sa, ca = np.sin(alpha), np.cos(alpha)
            cl, cd = wing_coefficients(alpha + delta + w_inc[None, :], *coef)
            lift, drag = qs * cl, qs * cd
            fperp = -lift * ca - drag * sa
            fw = np.stack([lift * sa - drag * ca, fperp * w_ny[None, :], fperp * w_nz[None, :]], axis=2)
            return fw, np.cross(w_r[None, :, :], fw)

        # the control share moves each wing's deflection over the part of its range where the lift stays
        # linear (a column between both ends of the range would average in the stalled end)
        slope, cl0, cl_max, cl_min = coef[0], coef[1], coef[2], coef[3]
        base = angle_of_attack(th)[2] + w_inc[None, :]
        d_a = np.clip((cl_min - cl0) / slope - base, d_lo, d_hi)
        d_b = np.clip((cl_max - cl0) / slope - base, d_lo, d_hi)
        # a wing stalled over its whole range (a flat plate to the flow) keeps the whole range: its force
        # still moves with the deflection, and a column of zero width would pin it at one end
        stalled = d_b - d_a < 1e-9
        d_a, d_b = np.where(stalled, d_lo, d_a), np.where(stalled, d_hi, d_b)
        f_lo, m_lo = wing_loads(th - h, d_a)
        f_hi, m_hi = wing_loads(th + h, d_a)
        fixed += f_lo.sum(axis=1)
        mom += m_lo.sum(axis=1)
        pitch_col[:, :3, 0] += (f_hi - f_lo).sum(axis=1) / (2.0 * h[:, None])
        pitch_col[:, 3:, 0] += (m_hi - m_lo).sum(axis=1) / (2.0 * h[:, None])
        f0, m0 = wing_loads(th, d_a)
        f1, m1 = wing_loads(th, d_b)
        cols.append(np.concatenate([f1 - f0, m1 - m0], axis=2).transpose(0, 2, 1))
    a_all = np.ascontiguousarray(np.concatenate(cols, axis=2))
    r_all = -np.concatenate([fixed, mom], axis=1)
    v_axial = np.clip(la.matmul(u, axes.T), 0.0, None)
    rotor_caps = np.stack([tb.cap_at(v_axial[:, i]) for i, tb in enumerate(tables)], axis=1)
    roll_cap = np.where(rolled, 2.0 * hr, 0.0)[:, None][:, : roll_col.shape[2]]
    caps = np.concatenate([rotor_caps, (2.0 * h)[:, None], roll_cap, np.ones((n_g, len(wings)))], axis=1)
    return _TrimGrid(a_all, r_all, tol, caps, v_axial, v, th, phi)


def _electric_at_speed(thrusts, v_axial, tables) -> tuple[float, float]:
    """(motor current sum [A], electrical power [W]) of rotor thrusts at their axial inflows (off when 0)."""
    cur = pw = 0.0
    for tb, t, va in zip(tables, thrusts, v_axial):
        if t > 1e-9:
            i_m, p_m = tb.electric_at(va, float(t))
            cur, pw = cur + i_m, pw + p_m
    return cur, pw


def _trim_readout(out, best: _TrimGrid, top, fdm_tol, energy, statics, tables) -> None:
    """Fill ``out`` from each speed's best LP (``best``, row k = ``SCREEN_SPEEDS[k]``) and its margin ``top``:
    trimmable speeds, the least-power trims' best distance, and the margins and distance within the FDM's
    tolerance (and 10 x it)."""
    esc = FDM_SETTINGS.esc_efficiency
    a_all, r_all, caps = best.a, best.r, best.caps

    def distance(k, tolerance):
        """(distance [m], flight time [s], battery power [W]) of the least-power trim of LP ``k`` (0s if none)."""
        thrusts = _least_power(a_all[k], r_all[k], tolerance, caps[k], statics)
        if thrusts is None or energy <= 0:
            return 0.0, 0.0, 0.0
        cur, pw = _electric_at_speed(thrusts, best.v_axial[k], tables)
        i_batt = cur / esc
        t_flight = energy / i_batt if i_batt > 0 else 0.0
        return SCREEN_SPEEDS[k] * t_flight, t_flight, pw / esc

    # the FDM's judgement at each speed's best pitch, and with 10 x its tolerance (the CG and drag centre
    # are estimates)
    strict = np.nan_to_num(margin_lps(a_all, r_all, fdm_tol, caps, 2.0))
    near = np.nan_to_num(margin_lps(a_all, r_all, _FDM_TOL_NEAR * fdm_tol, caps, 2.0))
    best_trim = {"distance": 0.0}
    speeds_ok, fdm_ok, near_ok = [], [], []
    out["fdm_margin_by_speed"] = tuple(float(m) for m in strict)
    out["margin_by_speed"] = tuple(float(m) for m in top)
    for k, speed in enumerate(SCREEN_SPEEDS):
        if speed == 0:
            # the hover as the FDM judges it: its straight pass trims V = 0 with the pitch free
            out["fdm_near_margin_v0"] = float(near[k])
            if strict[k] >= 1.0:
                out["fdm_hover_time_s"] = distance(k, fdm_tol)[1]
        else:
            out["fdm_near_margin_max"] = max(out["fdm_near_margin_max"], float(near[k]))
            out["fdm_margin_max"] = max(out["fdm_margin_max"], float(strict[k]))
            if strict[k] >= 1.0:
                fdm_ok.append(speed)
                out["fdm_max_distance_m"] = max(out["fdm_max_distance_m"], distance(k, fdm_tol)[0])
            if near[k] >= 1.0:
                near_ok.append(speed)
                out["fdm_near_max_distance_m"] = max(out["fdm_near_max_distance_m"],
                                                          distance(k, _FDM_TOL_NEAR * fdm_tol)[0])
        out["margin_max"] = max(out["margin_max"], float(top[k]))
        if top[k] < 1.0 or energy <= 0:
            continue
        speeds_ok.append(speed)
        dist, t_flight, power = distance(k, best.tol)
        if dist > best_trim["distance"]:
            best_trim = {"distance": dist, "speed": speed, "pitch": math.degrees(best.pitch_rad[k]), "power": power,
                         "time": t_flight}
    if fdm_ok:
        out["fdm_n_speeds"], out["fdm_max_speed_m_s"] = float(len(fdm_ok)), max(fdm_ok)
    if near_ok:
        out["fdm_near_n_speeds"], out["fdm_near_max_speed_m_s"] = float(len(near_ok)), max(near_ok)
    if speeds_ok:
        out["n_speeds"] = float(len(speeds_ok))
        out["min_speed_m_s"], out["max_speed_m_s"] = min(speeds_ok), max(speeds_ok)
    if best_trim["distance"] > 0:
        out["max_distance_m"] = best_trim["distance"]
        out["speed_at_max_distance_m_s"] = best_trim["speed"]
        out["pitch_at_max_distance_deg"] = best_trim["pitch"]
        out["power_at_max_distance_W"] = best_trim["power"]
        out["time_at_max_distance_s"] = best_trim["time"]


def _forward_flight(model, t_cap, weight: float, frontal_area_m2: float) -> ForwardFlightEstimate:
    """Speed, distance and power estimates over 1-50 m/s from momentum theory, a drag area and the wings' lift."""
    s = FDM_SETTINGS
    rho = s.air_density
    drag_area = 0.5 * frontal_area_m2 + _CARGO_CASE_DRAG_M2 + _PROPULSOR_DRAG_M2 * len(t_cap)
    thrust_avail = float(np.sum(t_cap))
    disc = max(float(np.sum(math.pi / 4.0 * np.array([p.diameter_m for p in model.propellers]) ** 2)), 1e-6)
    wing_cl_area = sum(_WING_CL_SHARE * w.cl_max * w.area_m2 for w in model.wings)
    battery = model.batteries[0]
    energy_J = s.usable_capacity_fraction * (battery.voltage_V * battery.capacity_mAh / 1000.0) * 3600.0
    if weight <= 0 or thrust_avail <= 0 or energy_J <= 0:
        return ForwardFlightEstimate(drag_area)
    v = np.arange(1.0, 51.0)
    q = 0.5 * rho * v * v
    drag = q * drag_area
    lift = np.minimum(q * wing_cl_area, weight)
    thrust = np.hypot(weight - lift, drag)
    vi = np.sqrt(thrust / (2.0 * rho * disc))                       # hover induced velocity, then Glauert
    for _ in range(20):
        vi = thrust / (2.0 * rho * disc * np.sqrt(v * v + vi * vi))
    power = (thrust * vi / _FIGURE_OF_MERIT + drag * v / _PROPULSIVE_EFF) / s.esc_efficiency
    ok = thrust <= thrust_avail
    if not ok.any():
        return ForwardFlightEstimate(drag_area)
    dist = np.where(ok, v * energy_J / power, 0.0)
    k = int(np.argmax(dist))
    best = (float(dist[k]), float(v[k])) if dist[k] > 0 else (0.0, 0.0)
    return ForwardFlightEstimate(drag_area, float(v[ok][-1]), *best, float(power[9]) if ok[9] else 0.0)
