"""Each physical sub-model against hand calculations (fdm-spec §1.3–1.6)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from aircraftverse.catalog import PropellerTable
from aircraftverse.physics import AircraftModel, Battery, Motor, Propeller, inertia_tensor, wing_induced_drag_factor
from aircraftverse.physics.aero import body_drag, wing_coefficients
from aircraftverse.physics.dynamics import dynamics_of
from aircraftverse.physics.propulsion import RotorSet, motor_operating_point

A = 0.101 * 180 / math.pi  # NACA 0012 lift slope [1/rad]


def test_wing_linear_range_and_induced_drag():
    cl, cd = wing_coefficients(math.radians(5.0), A, 0.0, 1.53, -1.53, 0.0083, 0.0605, 1.0)
    assert cl == pytest.approx(0.505, rel=1e-3)
    assert cd == pytest.approx(0.0083 + 0.0605 * 0.505**2, rel=1e-3)


def test_wing_stall_and_flat_plate():
    a_max = 1.53 / A
    # half-way between stall and 90 deg: C_L halves, separation drag = C_Dfp / 2
    mid = 0.5 * (a_max + math.pi / 2)
    cl, cd = wing_coefficients(mid, A, 0.0, 1.53, -1.53, 0.0, 0.0, 1.0)
    assert cl == pytest.approx(0.765, rel=1e-9)
    assert cd == pytest.approx(0.5, rel=1e-9)
    cl90, cd90 = wing_coefficients(math.pi / 2, A, 0.0, 1.53, -1.53, 0.0, 0.0, 1.0)
    assert abs(cl90) < 1e-12 and cd90 == pytest.approx(1.0)
    cl135, cd135 = wing_coefficients(math.radians(135), A, 0.0, 1.53, -1.53, 0.0, 0.0, 1.0)
    assert cl135 == pytest.approx(-1.0) and cd135 == pytest.approx(0.5)
    # odd symmetry for a symmetric airfoil
    clm, _ = wing_coefficients(-mid, A, 0.0, 1.53, -1.53, 0.0, 0.0, 1.0)
    assert clm == pytest.approx(-0.765)


def test_induced_drag_factor_of_swri_example():
    # the SwRI example: S = 23400 mm^2, k = 0.0605284 for a rectangular wing (TR = 1)
    span = 0.6  # 600 mm x 39 mm
    assert wing_induced_drag_factor(span, 0.0234, 1.0) > 0
    ar = span**2 / 0.0234
    h = 0.0524 - 0.15 + 0.1659 - 0.0706 + 0.0119
    assert wing_induced_drag_factor(span, 0.0234, 1.0) == pytest.approx((1 + h * ar) / (math.pi * ar))


def test_body_drag_is_axiswise_quadratic():
    f = body_drag(np.array([[20.0, -5.0, 3.0]]), np.array([0.05, 0.2, 0.1]), 1.225)[0]
    assert f == pytest.approx([-0.5 * 1.225 * 0.05 * 400, 0.5 * 1.225 * 0.2 * 25, -0.5 * 1.225 * 0.1 * 9])


def test_inertia_tensor_uses_entries_as_given():
    t = inertia_tensor(1.0, 2.0, 3.0, ixy=-0.1, ixz=0.2, iyz=0.3)
    assert t[0, 1] == t[1, 0] == -0.1 and t[0, 2] == 0.2 and t[1, 2] == 0.3


def _pair(cp=0.05, ct=0.1):
    table = PropellerTable(j=[0.0, 1.0], omega_rad_s=[100.0, 2000.0], ct=[[ct, ct], [ct, ct]], cp=[[cp, cp], [cp, cp]])
    motor = Motor("m", kv_rpm_per_V=500.0, kt_Nm_per_A=60 / (2 * math.pi * 500), resistance_ohm=0.05,
                  idle_current_A=1.0, max_current_A=40.0, max_power_W=800.0)
    prop = Propeller("p", [0, 0, 0], [0, 0, -1], 1, 0.3, table, motor, channel=0)
    return prop, table, motor


def test_single_motor_propeller_pair_at_hover_by_hand():
    """Constant coefficients: the torque balance is a quadratic we can solve by hand."""
    prop, table, motor = _pair()
    rho, d, cp, ct = 1.225, 0.3, 0.05 * 1.1, 0.1 * 0.9
    rs = RotorSet([prop], ct_scale=0.9, cp_scale=1.1, air_density=rho)
    v_batt, uc = 14.8, 0.6
    op = motor_operating_point(rs, np.array([[uc]]), np.array([[0.0]]), np.array([v_batt]), 0.95)
    kv = 500 * 2 * math.pi / 60
    rw, i0, kt = 0.05, 1.0, motor.kt_Nm_per_A
    v_m = (v_batt - rw * i0) * uc + rw * i0
    # (kt/rw)(v_m - w/kv - rw i0) = cp rho d^5 w^2 / (2 pi)^3
    a2 = cp * rho * d**5 / (2 * math.pi) ** 3
    b1 = kt / (rw * kv)
    c0 = kt / rw * (v_m - rw * i0)
    w = (-b1 + math.sqrt(b1**2 + 4 * a2 * c0)) / (2 * a2)
    assert op.omega_rad_s[0, 0] == pytest.approx(w, rel=1e-10)
    n = w / (2 * math.pi)
    assert op.thrust_N[0, 0] == pytest.approx(ct * rho * n**2 * d**4, rel=1e-10)
    i = (v_m - w / kv) / rw
    assert op.current_A[0, 0] == pytest.approx(i, rel=1e-10)
    assert op.power_W[0, 0] == pytest.approx(v_m * i / 0.95, rel=1e-10)
    # torque balance: motor torque equals shaft torque
    assert kt * (i - i0) == pytest.approx(op.torque_Nm[0, 0], rel=1e-8)


def test_motor_off_at_zero_throttle():
    prop, _, _ = _pair()
    rs = RotorSet([prop], ct_scale=0.9, cp_scale=1.1, air_density=1.225)
    op = motor_operating_point(rs, np.array([[0.0]]), np.array([[5.0]]), np.array([14.8]), 0.95)
    assert op.omega_rad_s[0, 0] == 0 and op.thrust_N[0, 0] == 0 and op.current_A[0, 0] == 0


def test_rotorset_lookup_matches_catalog_table_scaled():
    rng = np.random.default_rng(1)
    t1 = PropellerTable(j=[0.0, 0.3, 0.7, 1.2], omega_rad_s=[100.0, 300.0, 900.0],
                        ct=rng.random((3, 4)), cp=rng.random((3, 4)))
    t2 = PropellerTable(j=[0.0, 0.5, 1.0], omega_rad_s=[200.0, 400.0, 600.0, 1000.0],
                        ct=rng.random((4, 3)), cp=rng.random((4, 3)))
    prop, _, motor = _pair()
    props = [Propeller("a", [0, 0, 0], [0, 0, -1], 1, 0.3, t1, motor, 0),
             Propeller("b", [0, 0, 0], [0, 0, -1], 1, 0.3, t2, motor, 0)]
    rs = RotorSet(props, ct_scale=0.9, cp_scale=1.1, air_density=1.225)
    j = rng.uniform(-0.2, 1.6, (50, 2))
    w = rng.uniform(50, 1200, (50, 2))
    ct, cp = rs.coefficients(j, w)
    for k, t in enumerate((t1, t2)):
        s = t.scaled(0.9, 1.1)
        assert ct[:, k] == pytest.approx(s.ct_at(j[:, k], w[:, k]), abs=1e-12)
        assert cp[:, k] == pytest.approx(s.cp_at(j[:, k], w[:, k]), abs=1e-12)


def test_hover_force_balance_of_a_symmetric_quad():
    """Four equal rotors, uc chosen so that thrust = m·g: vertical acceleration vanishes."""
    prop, table, motor = _pair()
    props = [Propeller(f"p{i}", [x, y, -0.05], [0, 0, -1], s, 0.3, table, motor, channel=i)
             for i, (x, y, s) in enumerate([(0.3, 0.3, 1), (-0.3, 0.3, -1), (-0.3, -0.3, 1), (0.3, -0.3, -1)])]
    model = AircraftModel("quad", 2.0, [0, 0, 0], np.diag([0.05, 0.05, 0.09]), props,
                          batteries=[Battery("b", 14.8, 5000, 25)])
    dyn = dynamics_of(model)
    # find uc by bisection on the vertical acceleration
    lo, hi = 0.05, 1.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        acc = dyn.accelerations(np.full((1, 4), mid), np.zeros(1), np.zeros(1), np.zeros(1), np.zeros(1)).acc[0]
        lo, hi = (lo, mid) if acc[2] < 0 else (mid, hi)
    out = dyn.state(np.full((1, 4), mid), np.zeros(1), np.zeros(1), np.zeros(1), np.zeros(1))
    assert out.motor_thrust_N.sum() == pytest.approx(2.0 * 9.80, rel=1e-9)
    assert np.abs(out.acc[0]).max() < 1e-8  # symmetric: no moments either
    assert out.battery_current_A[0, 0] == pytest.approx(out.motor_current_A[0].sum() / 0.95)
