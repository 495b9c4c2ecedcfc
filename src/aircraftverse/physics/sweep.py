"""Trim sweeps and their products: the trims table, the FDM metrics and ``output.json``.

:func:`sweep` runs the straight pass (V = 0…50 m/s) and optionally the two turning passes
(V = 1…50 m/s, the hover row copied from the straight pass) and returns a :class:`FlightReport`.
From it:

* :meth:`FlightReport.trims_array` — the 51 × 12 ``trims.npy`` table (fdm-spec §2; rounded as the
  FDM prints it, zero rows for speeds without a no-warning trim);
* :meth:`FlightReport.output_json` — the 16 AircraftVerse keys (fdm-spec §1.10–1.11: the metrics of
  the last pass that has a no-warning trim win, ``Hover_Time`` is always the straight hover);
* :meth:`FlightReport.record` — the project's richer JSON record (per-motor speed, current and
  power, controls, accelerations, warnings, per pass).
"""

from __future__ import annotations

import math
import sys
import types
from dataclasses import dataclass, field
from typing import NamedTuple, Optional

import numpy as np

from .outputs import (HOVER_TIME, INTERFERENCES, MASS, MAX_DISTANCE, MAX_SPEED, OUTPUT_KEYS, TRIMS_COLUMNS,
                      TRIMS_DECIMALS, TRIMS_SPEC, TRIMS_UNITS)
from .trim import TrimProblem, solve_problem

__all__ = [
    "TrimPoint",
    "TrimPass",
    "FlightReport",
    "sweep",
    "TRIMS_COLUMNS",  # the next three are described in .outputs, kept importable from here
    "TRIMS_UNITS",
    "OUTPUT_KEYS",
    "RECORD_SCHEMA_VERSION",
    "RECORD_POINT_KEYS",
]

RECORD_SCHEMA_VERSION = "aircraftverse.flight/1"


@dataclass
class TrimPoint:
    """Everything about one speed of one pass.

    Attributes (SI units with the unit after the name; angles in the ``_deg`` fields in degrees)
    ----------
    speed_m_s, roll_deg, pitch_deg
        Flight condition and attitude.
    controls
        (n_controls,) uc [-].
    acc
        (6,) U̇, V̇, Ẇ [m/s^2], Ṗ, Q̇, Ṙ [rad/s^2].
    converged
        max |acc| ≤ tolerance.
    warnings, cautions
        Lists of short codes: warnings exclude the speed (``not_trimmed``, ``motor_current``,
        ``motor_power``, ``wing_load``); cautions do not (``control_saturated``,
        ``battery_current``).
    omega_rad_s, motor_thrust_N, motor_current_A, motor_power_W
        Per motor; the current excludes the ESC loss, the power is V_m·I/η.
    battery_current_A
        Per battery, with the ESC loss.
    wing_load_N
        Per wing, |(L, D)|.
    thrust_N, lift_N, drag_N, current_A, total_power_W, flight_time_s, distance_m, max_uc, frac_amp,
    frac_pow, frac_current
        The summary-table quantities (fdm-spec §1.9), unrounded: magnitudes of the summed thrust,
        lift and drag vectors, the total battery current, the total motor power, the flight time
        and distance on the usable capacity, the largest control, and the largest ratios of motor
        current, motor power and battery current to their limits [-].
    """

    speed_m_s: float
    roll_deg: float
    pitch_deg: float
    controls: np.ndarray
    acc: np.ndarray
    converged: bool
    warnings: list
    cautions: list
    omega_rad_s: np.ndarray
    motor_thrust_N: np.ndarray
    motor_current_A: np.ndarray
    motor_power_W: np.ndarray
    battery_current_A: np.ndarray
    wing_load_N: np.ndarray
    thrust_N: float
    lift_N: float
    drag_N: float
    current_A: float
    total_power_W: float
    flight_time_s: float
    distance_m: float
    max_uc: float
    frac_amp: float
    frac_pow: float
    frac_current: float

    @property
    def is_valid(self) -> bool:
        """A no-warning trim (it appears in the summary table)."""
        return not self.warnings

    def summary_row(self) -> list:
        """The 12 ``trims.npy`` values, unrounded."""
        return [getattr(self, c.field) for c in TRIMS_SPEC]

    def to_dict(self) -> dict:
        """JSON-ready dict with the keys of schema ``aircraftverse.flight/1`` (:data:`RECORD_POINT_KEYS`)."""
        out = {}
        for k, v in self.__dict__.items():
            k = RECORD_POINT_KEYS.get(k, k)
            if isinstance(v, np.ndarray):
                out[k] = [_num(x) for x in v.tolist()]
            elif isinstance(v, (float, np.floating)):
                out[k] = _num(float(v))
            elif isinstance(v, (bool, np.bool_)):
                out[k] = bool(v)
            else:
                out[k] = v
        return out


#: :class:`TrimPoint` fields whose key in the flight record (``flight.json``, schema
#: ``aircraftverse.flight/1``) is the earlier spelling; the other fields are written under their own name.
RECORD_POINT_KEYS = {
    "motor_thrust_N": "thrust_n", "motor_current_A": "motor_current_a", "motor_power_W": "motor_power_w",
    "battery_current_A": "battery_current_a", "wing_load_N": "wing_load_n", "thrust_N": "thrust", "lift_N": "lift",
    "drag_N": "drag", "current_A": "current", "total_power_W": "total_power", "flight_time_s": "flight_time",
    "distance_m": "distance",
}


def _num(x):
    x = float(x)
    return x if math.isfinite(x) else None


@dataclass
class TrimPass:
    """One pass: straight flight (``radius_m`` None) or a turn."""

    radius_m: Optional[float]
    points: list  # TrimPoint per speed (index = speed for the straight pass)
    solver: str
    evaluations: int = 0

    @property
    def valid_points(self) -> list:
        """The no-warning trims."""
        return [p for p in self.points if p.is_valid]

    def metrics(self, hover: Optional[TrimPoint]) -> Optional[dict]:
        """The FDM's ``#Metrics`` block of this pass (fdm-spec §1.10), or None without any trim.

        Keys use the AircraftVerse names (``Hover_Time``, ``Max_Speed``, ``Max_Distance``, …).
        """
        valid = self.valid_points
        if not valid:
            return None
        mfd = max(valid, key=lambda p: (p.distance_m, -p.speed_m_s))
        mxs = max(valid, key=lambda p: p.speed_m_s)
        return {
            HOVER_TIME: hover.flight_time_s if hover is not None and hover.is_valid else 0.0,
            MAX_SPEED: mxs.speed_m_s,
            MAX_DISTANCE: mfd.distance_m,
            "Speed_MFD": mfd.speed_m_s,
            "Max_uc_at_MFD": mfd.max_uc,
            "Power_MFD": mfd.total_power_W,
            "Mot_amps_ratio_MFD": mfd.frac_amp,
            "Mot_power_ratio_MFD": mfd.frac_pow,
            "Batt_amps_ratio_MFD": mfd.frac_current,
            "Distance_MxSpd": mxs.distance_m,
            "Power_MxSpd": mxs.total_power_W,
            "Mot_amps_ratio_MxSpd": mxs.frac_amp,
            "Mot_power_ratio_MxSpd": mxs.frac_pow,
            "Batt_amps_ratio_MxSpd": mxs.frac_current,
        }


@dataclass
class FlightReport:
    """The result of :func:`sweep`: the straight pass and (optionally) two turning passes."""

    model_name: str
    mass_kg: float
    passes: list
    interferences: int = 0
    timings_s: dict = field(default_factory=dict)

    @property
    def straight(self) -> TrimPass:
        """The straight-flight pass."""
        return self.passes[0]

    @property
    def hover(self) -> Optional[TrimPoint]:
        """The V = 0 point of the straight pass."""
        pts = [p for p in self.straight.points if p.speed_m_s == 0]
        return pts[0] if pts else None

    def trims_array(self) -> np.ndarray:
        """(51, 12) float64 ``trims.npy``: straight-pass summary rows, rounded as printed."""
        speeds = [p.speed_m_s for p in self.straight.points]
        n_rows = int(max(speeds)) + 1 if speeds else 51
        out = np.zeros((max(n_rows, 51), len(TRIMS_SPEC)))
        for p in self.straight.points:
            if p.is_valid and float(p.speed_m_s).is_integer():
                out[int(p.speed_m_s)] = [round(v, d) for v, d in zip(p.summary_row(), TRIMS_DECIMALS)]
        return out

    def metrics(self) -> list:
        """The metrics block of each pass (None for a pass without any trim)."""
        return [p.metrics(self.hover) for p in self.passes]

    def output_json(self) -> dict:
        """The 16 AircraftVerse ``output.json`` keys.

        The SwRI driver overwrites the metric values block by block, so the last pass with a
        ``#Metrics`` block wins (fdm-spec §1.11). With no trim in any pass every metric is the
        integer 0 (the dataset's "no trim conditions" encoding); when only the hover fails,
        ``Hover_Time`` is 0 and the other metrics come from the passes that trimmed.
        """
        merged = None
        for block in self.metrics():
            if block is not None:
                merged = dict(block)
        out = {INTERFERENCES: int(self.interferences), MASS: float(self.mass_kg)}
        for key in OUTPUT_KEYS[2:]:
            out[key] = 0 if merged is None else float(merged[key])
        return out

    def record(self) -> dict:
        """The project's JSON record of the whole analysis (schema ``aircraftverse.flight/1``)."""
        return {
            "schema": RECORD_SCHEMA_VERSION,
            "model": self.model_name,
            "mass_kg": self.mass_kg,
            "units": "SI (m, s, kg, N, W, A, rad/s); *_deg in degrees",
            "trims_columns": list(TRIMS_COLUMNS),
            "output": self.output_json(),
            "timings_s": self.timings_s,
            "passes": [
                {
                    "radius_m": p.radius_m,
                    "solver": p.solver,
                    "evaluations": p.evaluations,
                    "metrics": p.metrics(self.hover),
                    "points": [pt.to_dict() for pt in p.points],
                }
                for p in self.passes
            ],
        }

    def table_text(self, pass_index: int = 0) -> str:
        """A readable trims table of one pass (one line per speed; excluded speeds say why)."""
        p = self.passes[pass_index]
        turning = p.radius_m is not None
        head = (f"{'V':>4} {'dist':>9} {'time':>8} {'pitch':>7}" + (f" {'roll':>7}" if turning else "")
                + f" {'max_uc':>6} {'thrust':>7} {'lift':>7} {'drag':>7} {'current':>8} {'power':>8}"
                f" {'f_amp':>6} {'f_pow':>6} {'f_cur':>6}")
        title = "straight flight" if not turning else f"turn, radius {p.radius_m:g} m"
        lines = [f"# {title} ({p.solver} solver)", head]
        for pt in p.points:
            if pt.is_valid:
                lines.append(
                    f"{pt.speed_m_s:4.0f} {pt.distance_m:9.2f} {pt.flight_time_s:8.2f} {pt.pitch_deg:7.2f}"
                    + (f" {pt.roll_deg:7.2f}" if turning else "")
                    + f" {pt.max_uc:6.2f} {pt.thrust_N:7.2f} {pt.lift_N:7.2f} {pt.drag_N:7.2f} {pt.current_A:8.2f}"
                    f" {pt.total_power_W:8.2f} {pt.frac_amp:6.3f} {pt.frac_pow:6.3f} {pt.frac_current:6.3f}"
                    + (f"  caution: {', '.join(pt.cautions)}" if pt.cautions else "")
                )
            else:
                lines.append(f"{pt.speed_m_s:4.0f}  -- excluded: {', '.join(pt.warnings)} "
                             f"(max |acc| {np.abs(pt.acc).max():.3g})")
        return "\n".join(lines)


class _PointQuantities(NamedTuple):
    """Per-speed quantities of :func:`_points`, each with the speeds on the first axis."""

    uc: np.ndarray
    roll: np.ndarray            # [deg]
    pitch: np.ndarray           # [deg]
    wing_load: np.ndarray       # [N]
    t: np.ndarray               # flight time [s]
    frac_amp: np.ndarray
    frac_pow: np.ndarray
    frac_cur: np.ndarray
    conv: np.ndarray
    over_i: np.ndarray
    over_w: np.ndarray
    sat: np.ndarray
    thrust: np.ndarray          # |Σ thrust| [N]
    lift: np.ndarray            # [N]
    drag: np.ndarray            # [N]
    current: np.ndarray         # total battery current [A]
    max_uc: np.ndarray


def _point_quantities(problem: TrimProblem, sol, out) -> _PointQuantities:
    """Per-speed summary quantities and limit checks, vectorised over the speeds (row-wise the
    same arithmetic as per point)."""
    s = problem.model.settings
    dyn = problem.dyn
    rs = dyn.rotors
    uc, theta, phi = problem.split(sol.y)
    cap = dyn.battery_capacity_mAh
    i_motor_all = out.motor_current_A
    i_batt_all = out.battery_current_A
    with np.errstate(divide="ignore"):
        t_b_all = np.where(i_batt_all > 0, s.usable_capacity_fraction * cap * 3.6 / np.maximum(i_batt_all, 1e-300),
                           np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        pw_all = np.where(rs.max_power_W > 0, i_motor_all * dyn.rotor_voltage_V / rs.max_power_W,
                          np.inf * (i_motor_all > 0))
    wing_load_all = out.wing_load_N
    n = len(sol.speeds)

    def norm(v):
        return np.sqrt(np.einsum("bi,bi->b", v, v))

    return _PointQuantities(
        uc=uc, roll=np.degrees(phi), pitch=np.degrees(theta), wing_load=wing_load_all,
        t=t_b_all.min(axis=1),
        frac_amp=np.max(i_motor_all / rs.max_current_A, axis=1),
        frac_pow=np.nan_to_num(np.max(pw_all, axis=1), nan=0.0),
        frac_cur=np.max(i_batt_all / dyn.battery_continuous_current_A, axis=1),
        conv=np.abs(sol.acc).max(axis=1) <= s.acceleration_tolerance,
        over_i=np.any(i_motor_all / rs.max_current_A > 1, axis=1),
        over_w=np.any(wing_load_all > dyn.wing_max_load_N, axis=1) if dyn.n_wings else np.zeros(n, dtype=bool),
        sat=np.any(uc <= 0, axis=1) | np.any(uc >= 1, axis=1),
        thrust=norm(out.thrust_vec_N), lift=norm(out.lift_vec_N), drag=norm(out.drag_vec_N),
        current=i_batt_all.sum(axis=1),
        max_uc=uc.max(axis=1) if uc.shape[1] else np.zeros(n),
    )


def _points(problem: TrimProblem, sol) -> list:
    """Build :class:`TrimPoint` records (warnings, cautions, summary quantities) from a solution."""
    out = problem.state(sol.y, sol.speeds)
    q = _point_quantities(problem, sol, out)
    points = []
    for i, v in enumerate(sol.speeds.tolist()):
        t = float(q.t[i])
        frac_pow = float(q.frac_pow[i])
        frac_cur = float(q.frac_cur[i])
        converged = bool(q.conv[i])
        warnings = []
        if not converged:
            warnings.append("not_trimmed")
        if q.over_i[i]:
            warnings.append("motor_current")
        if frac_pow > 1:
            warnings.append("motor_power")
        if q.over_w[i]:
            warnings.append("wing_load")
        cautions = []
        if q.sat[i]:
            cautions.append("control_saturated")
        if frac_cur > 1:
            cautions.append("battery_current")
        points.append(
            TrimPoint(
                speed_m_s=float(v),
                roll_deg=float(q.roll[i]),
                pitch_deg=float(q.pitch[i]),
                controls=q.uc[i].copy(),
                acc=sol.acc[i].copy(),
                converged=converged,
                warnings=warnings,
                cautions=cautions,
                omega_rad_s=out.omega_rad_s[i].copy(),
                motor_thrust_N=out.motor_thrust_N[i].copy(),
                motor_current_A=out.motor_current_A[i].copy(),
                motor_power_W=out.motor_power_W[i].copy(),
                battery_current_A=out.battery_current_A[i].copy(),
                wing_load_N=q.wing_load[i].copy(),
                thrust_N=float(q.thrust[i]),
                lift_N=float(q.lift[i]),
                drag_N=float(q.drag[i]),
                current_A=float(q.current[i]),
                total_power_W=float(out.total_power_W[i]),
                flight_time_s=t,
                distance_m=float(v) * t,
                max_uc=float(q.max_uc[i]),
                frac_amp=float(q.frac_amp[i]),
                frac_pow=frac_pow,
                frac_current=frac_cur,
            )
        )
    return points


def run_pass(model, speeds, *, radius_m=None, solver="fast", max_iter=2000, seeds=None, problem_type=None) -> TrimPass:
    """Solve one pass and build its :class:`TrimPass` (``seeds``, ``problem_type``: see
    :func:`~aircraftverse.physics.trim.solve_pass`)."""
    problem = (problem_type or TrimProblem)(model, radius_m)
    sol = solve_problem(problem, speeds, solver=solver, max_iter=max_iter, seeds=seeds)
    return TrimPass(radius_m=radius_m, points=_points(problem, sol), solver=solver, evaluations=sol.evaluations)


def sweep(model, *, turns: bool = False, solver="fast", radii=None, speeds=None, interferences: int = 0,
          max_iter: int = 2000, problem_type=None) -> FlightReport:
    """Trim ``model`` over the speed sweep: straight flight and optionally two turning passes.

    Parameters
    ----------
    model
        :class:`~aircraftverse.physics.model.AircraftModel`.
    turns
        Also run the two turning passes (speeds 1…50; the hover row is copied from the straight
        pass, as the FDM does).
    solver
        ``"fast"`` (batched Levenberg–Marquardt) or ``"reference"`` (the original Nelder–Mead).
    radii
        The two turn radii; default ``model.settings.turn_radii_m`` = (500, −300) [m].
    speeds
        Speeds of the sweep; default 0…50 [m/s].
    interferences
        Interference count to copy into ``output.json`` (not an FDM quantity) [-].
    max_iter
        Nelder–Mead iteration limit of the reference solver [-].
    problem_type
        The :class:`~aircraftverse.physics.trim.TrimProblem` class of every pass (default
        ``TrimProblem``; :class:`aircraftverse.physics.oracle.NumpyTrimProblem` runs the numpy oracle).

    Returns
    -------
    FlightReport
    """
    import time

    speeds = np.asarray(model.settings.speeds_m_s if speeds is None else speeds, dtype=float)
    radii = model.settings.turn_radii_m if radii is None else tuple(radii)
    timings = {}
    t0 = time.perf_counter()
    straight = run_pass(model, speeds, solver=solver, max_iter=max_iter, problem_type=problem_type)
    timings["straight"] = time.perf_counter() - t0
    passes = [straight]
    if turns:
        hover = [p for p in straight.points if p.speed_m_s == 0]
        moving = speeds[speeds > 0]
        # the valid straight trims (φ = 0) of the same speeds are extra starts of the turning
        # passes: a gentle turn is close to straight flight (design_2 trims its turns only from
        # there); an invalid one (not trimmed, or over a limit) is no canonical start
        by_speed = {p.speed_m_s: p for p in straight.points if p.is_valid}
        seeds = np.array([np.r_[by_speed[v].controls, math.radians(by_speed[v].pitch_deg), 0.0] if v in by_speed
                          else np.full(model.n_controls + 2, np.nan) for v in moving.tolist()])
        for k, r in enumerate(radii):
            t0 = time.perf_counter()
            tp = run_pass(model, moving, radius_m=float(r), solver=solver, max_iter=max_iter, seeds=seeds,
                          problem_type=problem_type)
            tp.points = hover + tp.points
            passes.append(tp)
            timings[f"turn_{k + 1}"] = time.perf_counter() - t0
    return FlightReport(model_name=model.name, mass_kg=model.mass_kg, passes=passes, interferences=interferences,
                        timings_s=timings)


class _SweepModule(types.ModuleType):
    """This module's type: calling the module calls :func:`sweep`.

    The package loads its submodules on first use, and the import system binds a loaded submodule as the
    package attribute of its name: after ``import aircraftverse.physics.sweep`` (or any ``from
    aircraftverse.physics.sweep import ...``), ``from aircraftverse.physics import sweep`` gives this module,
    not the function, and the pipeline's physics stage failed on every design with "'module' object is not
    callable". Either object now runs the sweep.
    """

    def __call__(self, *args, **kwargs) -> FlightReport:
        return sweep(*args, **kwargs)


sys.modules[__name__].__class__ = _SweepModule
