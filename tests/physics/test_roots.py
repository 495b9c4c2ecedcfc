"""The torque-exact trim roots: a quadrotor whose roll and yaw are collinear under the LPs' fixed torque share."""

import numpy as np

from aircraftverse.physics.lp import margin_lps
from aircraftverse.physics.roots import trim_roots
from aircraftverse.physics.rotor_tables import THROTTLE_GRID, V_AXIAL_GRID_M_S, RotorTable
from aircraftverse.physics.screen import rotor_columns

# front-left, back-left, front-right, back-right; each side's two rotors spin the same way
ARMS = np.array([[0.2, -0.2, 0.0], [-0.2, -0.2, 0.0], [0.2, 0.2, 0.0], [-0.2, 0.2, 0.0]])
AXES = np.tile([0.0, 0.0, -1.0], (4, 1))
SPIN = np.array([1.0, 1.0, -1.0, -1.0])
Q_PER_T = np.full(4, 0.02)
WEIGHT_N, YAW_NM = 20.0, 0.098


def _table(curvature):
    thrust = np.tile(THROTTLE_GRID * 20.0, (len(V_AXIAL_GRID_M_S), 1))
    return RotorTable(thrust, thrust, thrust, np.full(len(V_AXIAL_GRID_M_S), 20.0),
                      0.02 * thrust + curvature * thrust**2)


def _problem():
    a = rotor_columns(ARMS, AXES, SPIN, Q_PER_T)[None]
    r = np.array([[0.0, 0.0, -WEIGHT_N, 0.0, 0.0, YAW_NM]])
    return a, r, np.full((1, 4), 20.0), np.zeros((1, 4)), np.full(6, 1e-3)


def test_a_curved_torque_trims_what_the_fixed_share_cannot():
    """Yaw from the front-left rotor's torque curve alone: the LP misses the balance, the root is [7, 3, 3, 7] N."""
    a, r, caps, v_axial, tol = _problem()
    assert margin_lps(a, r, tol, caps, 2.0)[0] < 1.0
    tables = [_table(0.002)] + [_table(0.0)] * 3
    roots = trim_roots(a, r, caps, v_axial, tol, AXES, SPIN, Q_PER_T, tables)
    assert roots.residual[0] <= 1.0
    assert roots.slack[0] > 0.1
    np.testing.assert_allclose(roots.thrust_N[0], [7.0, 3.0, 3.0, 7.0], atol=0.05)


def test_without_the_curve_there_is_no_root():
    a, r, caps, v_axial, tol = _problem()
    roots = trim_roots(a, r, caps, v_axial, tol, AXES, SPIN, Q_PER_T, [_table(0.0)] * 4)
    assert roots.residual[0] > 1.0
