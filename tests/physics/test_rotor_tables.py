"""The rotor tables of the trim LPs agree with the FDM's motor model they tabulate."""

from __future__ import annotations

import numpy as np
import pytest

from aircraftverse.physics.rotor_tables import THROTTLE_GRID, V_AXIAL_GRID_M_S, rotor_tables

VOLTAGE_V = 22.2


@pytest.fixture(scope="module")
def pair(catalog):
    """A (motor, propeller) pair whose motor has both limits, its rotor and its FDM rotor set."""
    from aircraftverse.physics.constants import DEFAULT_SETTINGS as S
    from aircraftverse.physics.designs import motor_model
    from aircraftverse.physics.model import Propeller
    from aircraftverse.physics.propulsion import RotorSet

    motor = next(n for n, m in catalog.motors.items() if m.max_power_W > 0 and m.max_current_A > 0)
    prop = sorted(catalog.propellers)[len(catalog.propellers) // 2]
    p = catalog.propellers[prop]
    rotor = Propeller(name=prop, position_m=np.zeros(3), axis=np.array([0.0, 0.0, -1.0]), spin=1,
                      diameter_m=p.diameter_m, table=p.table, motor=motor_model(catalog.motors[motor]), channel=0)
    return motor, rotor, RotorSet([rotor], ct_scale=S.ct_scale, cp_scale=S.cp_scale, air_density=S.air_density)


def _operating_point(rs, uc, v_axial):
    from aircraftverse.physics.constants import DEFAULT_SETTINGS as S
    from aircraftverse.physics.propulsion import motor_operating_point

    return motor_operating_point(rs, np.array([[uc]]), np.array([[v_axial]]), np.array([VOLTAGE_V]), S.esc_efficiency)


def test_table_is_the_fdm_motor_model(catalog, pair):
    """Grid entries are motor_operating_point's thrust and current at that throttle and inflow."""
    motor, rotor, rs = pair
    table = rotor_tables([rotor], VOLTAGE_V)[0]
    for k, j in ((0, len(THROTTLE_GRID) - 1), (3, 10), (len(V_AXIAL_GRID_M_S) - 1, 20)):
        op = _operating_point(rs, THROTTLE_GRID[j], V_AXIAL_GRID_M_S[k])
        assert table.current_A[k, j] == pytest.approx(float(op.current_A[0, 0]), rel=1e-9)
        assert table.thrust_N[k, j] >= float(op.thrust_N[0, 0]) - 1e-9   # made non-decreasing in the throttle


def test_cap_keeps_the_motor_within_its_limits(catalog, pair):
    """At every inflow the capped thrust needs no more than MAX_CURRENT and MAX_POWER (a grid step's slack)."""
    motor, rotor, _rs = pair
    m = catalog.motors[motor]
    table = rotor_tables([rotor], VOLTAGE_V)[0]
    assert np.all(table.cap_N >= 0) and np.all(table.cap_N <= table.thrust_N[:, -1] + 1e-9)
    for v in V_AXIAL_GRID_M_S[::2]:
        cap = float(table.cap_at(v))
        if cap <= 0:
            continue
        current, _power = table.electric_at(v, cap)
        assert current <= m.max_current_A * 1.02
        assert current * VOLTAGE_V <= m.max_power_W * 1.02


def test_electric_at_inverts_the_thrust(catalog, pair):
    """The current of a thrust found in the table gives that thrust back through the FDM's motor model."""
    motor, rotor, rs = pair
    table = rotor_tables([rotor], VOLTAGE_V)[0]
    for v, uc in ((0.0, 0.63), (10.0, 0.81)):    # throttles between grid settings
        op = _operating_point(rs, uc, v)
        current, power = table.electric_at(v, float(op.thrust_N[0, 0]))
        assert current == pytest.approx(float(op.current_A[0, 0]), rel=0.03)
        assert power == pytest.approx(float(op.voltage_V[0, 0] * op.current_A[0, 0]), rel=0.03)
    assert table.cap_at(-5.0) == table.cap_at(0.0)


def _rotors(catalog, motors, props):
    from aircraftverse.physics.designs import motor_model
    from aircraftverse.physics.model import Propeller

    return [Propeller(name=p, position_m=np.zeros(3), axis=np.array([0.0, 0.0, -1.0]), spin=1,
                      diameter_m=catalog.propellers[p].diameter_m, table=catalog.propellers[p].table,
                      motor=motor_model(catalog.motors[m]), channel=0, table_name=p) for m in motors for p in props]


def test_tables_do_not_depend_on_the_batch(catalog):
    """A rotor's table is the same computed alone or with others (so a design's features never depend on
    which designs were computed before it)."""
    from aircraftverse.physics.rotor_tables import _compute_tables

    rotors = _rotors(catalog, sorted(catalog.motors)[:30:10], sorted(catalog.propellers)[5:200:60])
    for rotor, table in zip(rotors, _compute_tables(rotors, VOLTAGE_V)):
        alone = _compute_tables([rotor], VOLTAGE_V)[0]
        assert np.array_equal(alone.thrust_N, table.thrust_N) and np.array_equal(alone.cap_N, table.cap_N)
        assert np.array_equal(alone.current_A, table.current_A) and np.array_equal(alone.power_W, table.power_W)


def test_a_full_cache_starts_again(catalog, monkeypatch):
    """When the table cache is full it is emptied, and the tables asked for are still all returned."""
    from aircraftverse.physics import rotor_tables as rt

    monkeypatch.setattr(rt, "_MAX_TABLES", 3)
    monkeypatch.setattr(rt, "_TABLES", {})
    r = _rotors(catalog, [sorted(catalog.motors)[3]], sorted(catalog.propellers)[10:14])
    first = rt.rotor_tables([r[0], r[1]], VOLTAGE_V)
    again = rt.rotor_tables([r[0], r[2], r[3]], VOLTAGE_V)
    assert len(again) == 3 and np.array_equal(again[0].cap_N, first[0].cap_N)
    assert len(rt._TABLES) == 3
