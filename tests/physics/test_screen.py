"""The physics screen (the surrogates' low-fidelity trim analysis): its records, its static propulsion and its
trim LP grid."""

from __future__ import annotations

import numpy as np
import pytest


@pytest.fixture(scope="module")
def designs(catalog):
    """Twelve generated designs, placed, with the flight models of their closed-form estimates."""
    from aircraftverse.design.compile import compile_netlist
    from aircraftverse.design.generator import Generator
    from aircraftverse.geometry.placement import place
    from aircraftverse.physics.screen import estimated_model

    gen = Generator(catalog=catalog)
    out = []
    for k in range(1, 13):
        netlist = compile_netlist(gen.design(0, k), catalog)
        asm = place(netlist, catalog)
        out.append((netlist, asm, estimated_model(asm, netlist, catalog)))
    return out


def test_the_screen_flies_the_estimated_model(designs, catalog):
    """The model carries the closed-form mass properties and drag; the screen's figures are consistent: margins
    ordered by tolerance, a hover allocation only when the margin reaches 1, level hover time only when the
    rotors lift the weight."""
    from aircraftverse.geometry.massprops import estimate
    from aircraftverse.physics.screen import NO_HOVER_FRACTION, screen

    flown = 0
    for netlist, asm, model in designs:
        if model is None:
            continue
        mp = estimate(asm, catalog)
        assert model.mass_kg == mp.mass_kg and np.array_equal(model.cg_m, mp.cg_m)
        s = screen(model)
        assert s.hover.margin_exact <= s.hover.margin + 1e-9 <= s.hover.margin_free + 2e-9
        assert (s.hover.alloc_current_A > 0) <= (s.hover.margin >= 1.0)
        assert (s.level_hover.time_s > 0) == (s.level_hover.thrust_fraction <= 1.0)
        assert s.level_hover.thrust_fraction <= NO_HOVER_FRACTION
        assert s.trim.fdm_margin_max <= s.trim.fdm_near_margin_max + 1e-9
        assert len(s.trim.margin_by_speed) == len(s.trim.fdm_margin_by_speed)
        flown += 1
    assert flown >= 10


def test_nothing_to_fly_gives_the_defaults():
    """Without a model (no propeller or battery) every figure is its documented default."""
    from aircraftverse.physics.screen import NO_BALANCE_SLACK, NO_HOVER_FRACTION, Screen, screen

    s = screen(None)
    assert s == Screen()
    assert s.level_hover.thrust_fraction == NO_HOVER_FRACTION and s.hover.moment_slack == NO_BALANCE_SLACK
    assert s.trim.root_slack_max == -1.0 and s.trim.max_distance_m == 0.0


def test_thrust_cap_uses_the_fdm_power_limit(catalog):
    """The cap keeps motor current x battery voltage within MAX_POWER (the FDM's warning), not V_motor x I."""
    from aircraftverse.physics import screen as S
    from aircraftverse.physics.designs import motor_model
    from aircraftverse.physics.model import Propeller

    motor_name = next(n for n, m in catalog.motors.items() if m.max_power_W > 0 and m.max_current_A > 0)
    motor = motor_model(catalog.motors[motor_name])
    prop = catalog.propellers[next(iter(catalog.propellers))]
    rotor = Propeller(name="p", position_m=np.zeros(3), axis=np.array([0.0, 0.0, -1.0]), spin=1,
                      diameter_m=prop.diameter_m, table=prop.table, motor=motor, channel=0, table_name="p")
    volt = 22.2
    s = S.static_curve(rotor, volt)
    t_cap, _q = S._capped_thrust(s, motor, volt)
    k = int(np.searchsorted(s.thrust, t_cap))  # the slowest shaft speed giving the capped thrust
    current = s.power[k] / max(s.omega[k], 1e-9) / motor.kt_Nm_per_A + motor.idle_current_A
    assert current <= motor.max_current_A + 1e-9 and current * volt <= motor.max_power_W + 1e-6
    assert t_cap <= s.thrust_max_N


def test_lift_rolls_of_knife_edge_rotors():
    """Rotors that push sideways get rolled LPs (both signs when they lift alike, inside the FDM's ±90°);
    upward rotors get none."""
    from aircraftverse.physics.screen import _lift_rolls_rad

    assert _lift_rolls_rad(np.array([[0.0, 0.0, -1.0]] * 4), np.full(4, 10.0)) == ()
    both = _lift_rolls_rad(np.array([[0.0, 1.0, 0.0], [0.0, -1.0, 0.0]]), np.array([10.0, 10.0]))
    assert sorted(np.degrees(both).round(6)) == [-80.0, 80.0]
    one = _lift_rolls_rad(np.array([[0.0, 1.0, 0.0], [0.0, -1.0, 0.0]]), np.array([10.0, 4.0]))
    assert len(one) == 1 and abs(abs(np.degrees(one[0])) - 80.0) < 1e-9


def _four_rotor_grid(axes, speeds, roll_half_step_rad, rolls=None):
    """The trim LPs of four 20 N rotors on a 0.4 m square (spins alternating), 30 N of weight, no drag."""
    from types import SimpleNamespace

    from aircraftverse.physics.rotor_tables import THROTTLE_GRID, V_AXIAL_GRID_M_S, RotorTable
    from aircraftverse.physics.screen import _trim_grid

    k = len(V_AXIAL_GRID_M_S)
    thrust = np.tile(THROTTLE_GRID * 20.0, (k, 1))
    table = RotorTable(thrust, thrust, thrust, np.full(k, 20.0), 0.02 * thrust)
    arms = np.array([[0.2, 0.2, 0.0], [-0.2, 0.2, 0.0], [-0.2, -0.2, 0.0], [0.2, -0.2, 0.0]])
    speeds = np.asarray(speeds, dtype=float)
    return _trim_grid(SimpleNamespace(wings=()), 30.0, arms, np.asarray(axes, dtype=float),
                      np.array([1.0, -1.0, 1.0, -1.0]), np.full(4, 0.02), [table] * 4, np.zeros(3), np.zeros(3),
                      np.zeros(3), speeds, np.zeros(len(speeds)), 1e-7, rolls, roll_half_step_rad)


def test_level_turn_rows_fly_the_coordinated_bank_with_the_roll_free():
    """A forward-speed row without a roll of its own is the FDM's turning frame at the coordinated bank: no side
    force, weight x turn load along the body's z axis; its roll is free, the 0 m/s row (the straight pass's
    hover) stays level."""
    from aircraftverse.physics.screen import _TURN_RADIUS_M
    from aircraftverse.physics.constants import DEFAULT_SETTINGS

    assert _TURN_RADIUS_M == DEFAULT_SETTINGS.turn_radii_m[-1]
    speed, weight = 20.0, 30.0
    bank = np.arctan(speed**2 / (DEFAULT_SETTINGS.gravity * _TURN_RADIUS_M))  # negative: a left turn
    grid = _four_rotor_grid([[0.0, 0.0, -1.0]] * 4, [0.0, speed, speed], 0.0, np.array([0.0, 0.0, bank]))
    assert np.allclose(grid.roll_rad, [0.0, bank, bank])
    hover, level, rolled = grid.r
    assert np.allclose(level, rolled, atol=1e-9)
    assert abs(level[1]) < 1e-6
    assert np.isclose(-level[2], weight * np.hypot(1.0, speed**2 / (DEFAULT_SETTINGS.gravity * _TURN_RADIUS_M)))
    assert np.isclose(-hover[2], weight)
    free = _four_rotor_grid([[0.0, 0.0, -1.0]] * 4, [0.0, speed], np.radians(10.0))
    assert list(free.caps[:, 5]) == [0.0, pytest.approx(np.radians(20.0))]


def test_a_free_roll_trims_rotors_canted_sideways():
    """Rotors canted 5 degrees sideways push the body sideways in level flight; the turn's trim rolls the body
    against it (the FDM's turn passes trim the roll), so the LP with the roll free balances and the one at the
    fixed bank does not."""
    from aircraftverse.physics.lp import margin_lps

    cant = np.radians(5.0)
    axes = [[0.0, np.sin(cant), -np.cos(cant)]] * 4
    fixed = _four_rotor_grid(axes, [5.0], 0.0)
    free = _four_rotor_grid(axes, [5.0], np.radians(10.0))
    assert margin_lps(fixed.a, fixed.r, fixed.tol, fixed.caps, 2.0)[0] < 0.5
    assert margin_lps(free.a, free.r, free.tol, free.caps, 2.0)[0] >= 1.0
