"""Each rotor's thrust and motor current in forward flight: the FDM's own motor and propeller model
(:func:`aircraftverse.physics.propulsion.motor_operating_point`) tabulated over axial inflow and throttle.

The trim LPs of the screen (:mod:`.screen`) read their thrust caps and the current of a trim's
thrusts from these tables, so a rotor that unloads in the inflow (it spins faster and, within its motor's
limits, may give more thrust than statically) is judged as the FDM judges it. One table per (motor,
propeller, battery voltage), cached across designs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .constants import DEFAULT_SETTINGS as FDM_SETTINGS

__all__ = ["THROTTLE_GRID", "V_AXIAL_GRID_M_S", "RotorTable", "inflow_bracket", "prefetch_rotor_tables",
           "rotor_tables"]

#: the tables' axial inflow speeds [m/s] (the trims' forward speeds reach 50 m/s)
V_AXIAL_GRID_M_S = np.linspace(0.0, 50.0, 11)
#: the tables' throttle settings uc [-]
THROTTLE_GRID = np.linspace(0.0, 1.0, 26)


@dataclass(frozen=True)
class RotorTable:
    """One rotor's thrust [N], motor current [A] (without the ESC loss) and reaction torque [N m] on the
    (inflow, throttle) grid, and its largest thrust within the FDM's motor limits at each inflow."""

    thrust_N: np.ndarray      # (K, J), non-decreasing along the throttle
    current_A: np.ndarray     # (K, J)
    power_W: np.ndarray       # (K, J): electrical power V_m·I at the motor (without the ESC loss)
    cap_N: np.ndarray         # (K,): largest thrust with current ≤ MAX_CURRENT and current × V_batt ≤ MAX_POWER
    torque_Nm: np.ndarray     # (K, J): the propeller's torque

    def cap_at(self, v_axial_m_s) -> np.ndarray:
        """Largest thrust within the limits [N] at axial inflows (any shape; negative inflow counts as 0)."""
        return np.interp(np.clip(v_axial_m_s, 0.0, None), V_AXIAL_GRID_M_S, self.cap_N)

    def electric_at(self, v_axial_m_s: float, thrust_N: float) -> tuple[float, float]:
        """(motor current [A], electrical power [W]) giving ``thrust_N`` at one axial inflow (the thrust clipped
        into the table)."""
        k, w = inflow_bracket(float(v_axial_m_s))
        k, w = int(k), float(w)
        thrust = (1.0 - w) * self.thrust_N[k] + w * self.thrust_N[k + 1]
        current = (1.0 - w) * self.current_A[k] + w * self.current_A[k + 1]
        power = (1.0 - w) * self.power_W[k] + w * self.power_W[k + 1]
        return float(np.interp(thrust_N, thrust, current)), float(np.interp(thrust_N, thrust, power))


def inflow_bracket(v_axial_m_s):
    """(k, w): the tables' inflow row below each axial inflow and its weight towards row k + 1 (the inflow
    clipped into 0-50 m/s); any shape."""
    g = V_AXIAL_GRID_M_S
    v = np.clip(v_axial_m_s, 0.0, g[-1])
    k = np.minimum(np.searchsorted(g, v, side="right") - 1, len(g) - 2)
    return k, (v - g[k]) / (g[k + 1] - g[k])


#: tables computed so far, by (motor, propeller table, diameter, voltage); cleared when it would pass 4,096
_TABLES: dict = {}
_MAX_TABLES = 4096


def _key(rotor, voltage_V: float) -> tuple:
    """What a rotor's table depends on: its motor, propeller table and diameter, and the battery voltage."""
    return rotor.motor, rotor.table_name, rotor.diameter_m, float(voltage_V)


def rotor_tables(rotors, voltage_V: float) -> list[RotorTable]:
    """The :class:`RotorTable` of each rotor (:class:`~.model.Propeller`) on one battery voltage; the rotors not
    seen before are computed together (one call of the FDM's motor model) and kept for later designs."""
    keys = [_key(p, voltage_V) for p in rotors]
    missing = {k: p for k, p in zip(keys, rotors) if k not in _TABLES}
    if missing:
        if len(_TABLES) + len(missing) > _MAX_TABLES:
            _TABLES.clear()
            missing = dict(zip(keys, rotors))
        for key, table in zip(missing, _compute_tables(list(missing.values()), float(voltage_V))):
            _TABLES[key] = table
    return [_TABLES[k] for k in keys]


def prefetch_rotor_tables(wanted) -> None:
    """Compute the tables of many designs at once: ``wanted`` holds (rotor, voltage) pairs; the ones not
    cached yet are computed in one call of the motor model per voltage (a batch pays the model's fixed cost a
    few times instead of once per design)."""
    by_voltage: dict[float, list] = {}
    for rotor, volt in wanted:
        if volt > 0 and _key(rotor, volt) not in _TABLES:
            by_voltage.setdefault(float(volt), []).append(rotor)
    for volt, rotors in by_voltage.items():
        rotor_tables(rotors, volt)


def _compute_tables(rotors, voltage_V: float) -> list[RotorTable]:
    from .model import Propeller
    from .propulsion import RotorSet, motor_operating_point

    s = FDM_SETTINGS
    # the same rotor on a neutral mount: the table depends only on the motor, the propeller and the voltage
    mounted = [Propeller(name=p.name, position_m=np.zeros(3), axis=np.array([0.0, 0.0, -1.0]), spin=1,
                         diameter_m=p.diameter_m, table=p.table, motor=p.motor, channel=0) for p in rotors]
    rs = RotorSet(mounted, ct_scale=s.ct_scale, cp_scale=s.cp_scale, air_density=s.air_density)
    k, j, n = len(V_AXIAL_GRID_M_S), len(THROTTLE_GRID), len(rotors)
    uc = np.repeat(np.tile(THROTTLE_GRID, k)[:, None], n, axis=1)
    v_ax = np.repeat(np.repeat(V_AXIAL_GRID_M_S, j)[:, None], n, axis=1)
    op = motor_operating_point(rs, uc, v_ax, np.full(n, voltage_V), s.esc_efficiency)
    out = []
    for i, p in enumerate(rotors):
        thrust = np.maximum.accumulate(op.thrust_N[:, i].reshape(k, j), axis=1)
        current = op.current_A[:, i].reshape(k, j)
        power = (op.voltage_V[:, i] * op.current_A[:, i]).reshape(k, j)
        cap = _cap(thrust, current, p.motor, voltage_V)
        torque = op.torque_Nm[:, i].reshape(k, j)
        for a in (thrust, current, power, cap, torque):
            a.setflags(write=False)
        out.append(RotorTable(thrust, current, power, cap, torque))
    return out


def _cap(thrust, current, motor, voltage_V: float) -> np.ndarray:
    """Largest thrust at each inflow within the FDM's warnings (fdm-spec §1.8): motor current over
    MAX_CURRENT, current x battery voltage over MAX_POWER."""
    def load(i):
        out = i / max(motor.max_current_A, 1e-9)
        return np.maximum(out, i * voltage_V / motor.max_power_W) if motor.max_power_W > 0 else out

    j = thrust.shape[1]
    over = load(current) > 1.0
    first = np.where(over.any(axis=1), np.argmax(over, axis=1), j)
    cap = np.where(first == j, thrust[:, -1], 0.0)
    rows = np.flatnonzero((first < j) & (first > 0))
    # the thrust where the first limit is reached, interpolated between the bracketing throttle settings
    hi = first[rows]
    lo = hi - 1
    lo_load, hi_load = load(current[rows, lo]), load(current[rows, hi])
    t = (1.0 - lo_load) / np.maximum(hi_load - lo_load, 1e-12)
    cap[rows] = thrust[rows, lo] + t * (thrust[rows, hi] - thrust[rows, lo])
    return cap
