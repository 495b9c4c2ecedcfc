"""The fast trim solver's building blocks: analytic control Jacobian, limit round, saturated trims."""

from __future__ import annotations

import numpy as np
import pytest

from aircraftverse.physics import sweep
from aircraftverse.pipeline.reference import design_model
from aircraftverse.physics.constants import FAST_SOLVER
from aircraftverse.physics.dynamics import dynamics_of
from aircraftverse.physics.oracle import NumpyDynamics, NumpyTrimProblem
from aircraftverse.physics.trim import TrimProblem

from physref import DESIGNS, need


def _fd_controls(dyn, uc, th, ph, v, r, h=1e-6):
    """Central differences of (acc, power, current) in each control channel (converged motor solve)."""
    out = []
    for c in range(dyn.n_controls):
        e = np.zeros(dyn.n_controls)
        e[c] = h
        hi = dyn.state(uc + e, th, ph, v, r)
        lo = dyn.state(uc - e, th, ph, v, r)
        out.append([(getattr(hi, k) - getattr(lo, k)) / (2 * h) for k in ("acc", "motor_power_W", "motor_current_A")])
    return [np.stack([o[i] for o in out], axis=-1) for i in range(3)]


def _random_cases(dyn, rng, b, uc_low=0.2, uc_high=0.9):
    uc = rng.uniform(uc_low, uc_high, (b, dyn.n_controls))
    th = rng.uniform(-0.4, 1.5, b)
    ph = rng.uniform(-0.3, 0.3, b)
    v = rng.uniform(0.0, 40.0, b)
    r = v / rng.choice([500.0, -300.0, np.inf], b)
    return uc, th, ph, v, r


@pytest.mark.parametrize("oracle", [False, True], ids=["compiled", "numpy"])
def test_analytic_control_jacobian_matches_finite_differences(swri_model, oracle):
    """Throttle (implicit motor-speed derivative) and wing-flap columns, straight and turning,
    of the compiled kernel and of its numpy oracle."""
    dyn = NumpyDynamics(swri_model) if oracle else dynamics_of(swri_model)
    uc, th, ph, v, r = _random_cases(dyn, np.random.default_rng(3), 12)
    lin = dyn.linearisation(uc, th, ph, v, r, newton_iterations=30)
    fd_acc, fd_pow, fd_cur = _fd_controls(dyn, uc, th, ph, v, r)
    assert lin.dacc_duc == pytest.approx(fd_acc, abs=1e-5 * np.abs(fd_acc).max())
    assert lin.dpower_duc == pytest.approx(fd_pow, abs=1e-6 * np.abs(fd_pow).max())
    assert lin.dcurrent_duc == pytest.approx(fd_cur, abs=1e-6 * np.abs(fd_cur).max())
    plain = dyn.accelerations(uc, th, ph, v, r, newton_iterations=30)
    assert lin.acc == pytest.approx(plain.acc, abs=1e-9)
    assert lin.motor_power_W == pytest.approx(plain.motor_power_W, rel=1e-9)


@pytest.mark.parametrize("problem_type", [TrimProblem, NumpyTrimProblem], ids=["compiled", "numpy"])
def test_residual_jacobian_matches_finite_differences(swri_model, problem_type):
    """The LM's residual Jacobian (analytic control columns + forward-difference attitude)."""
    problem = problem_type(swri_model, radius_m=500.0)
    rng = np.random.default_rng(4)
    y = problem.start(6, 0.5, 1.2)
    y[:, : problem.n_ch] = rng.uniform(0.3, 0.8, (6, problem.n_ch))
    speeds = np.linspace(2.0, 30.0, 6)
    sw = FAST_SOLVER.surface_weight
    jt = problem.residual_jacobian(y, speeds, None, surface_weight=sw).jt
    for k in range(problem.n):
        e = np.zeros(problem.n)
        e[k] = 1e-6
        zp = problem.residual_jacobian(y + e, speeds, None, surface_weight=sw).z
        zm = problem.residual_jacobian(y - e, speeds, None, surface_weight=sw).z
        fd = (zp - zm) / 2e-6
        assert jt[:, k, :] == pytest.approx(fd, abs=2e-4 * (1 + np.abs(fd).max())), f"column {k}"


def test_design_10_hovers_within_its_motor_limits():
    """Reference: design_10 hovers (142.67 A, frac_amp 0.821, Hover_Time 100.93 s) and trims 2 m/s.

    Our first pick of its trim family puts one motor at 1.22·I_max; the limit round finds a
    member within the limits, as the reference's own trim is (frac_amp 0.821 < 1: no sign of a
    current limiter being active).
    """
    dm = design_model(need(DESIGNS / "design_10"), fit_reference_drag=True)
    rep = sweep(dm.model, speeds=np.arange(0.0, 4.0))
    t = rep.trims_array()
    ref = dm.reference.trims
    for v in (0, 2):
        assert t[v].any(), f"design_10 trims {v} m/s in the reference"
        assert t[v, 9] <= 1.0 and t[v, 10] <= 1.0
        assert t[v, 7] == pytest.approx(ref[v, 7], rel=0.1)
    assert rep.output_json()["Hover_Time"] > 0


def test_design_2_saturated_trims_match_the_reference_set():
    """design_2 trims 0–4 m/s in the reference with max uc = 1.0; 4 m/s only with the pull to uc = 0.5 released."""
    dm = design_model(need(DESIGNS / "design_2"), fit_reference_drag=True)
    t = sweep(dm.model, speeds=np.arange(0.0, 8.0)).trims_array()
    ref = dm.reference.trims
    assert set(np.flatnonzero(t.any(axis=1))) == set(np.flatnonzero(ref[:8].any(axis=1))) == {0, 1, 2, 3, 4}
    for v in range(5):
        assert t[v, 7] == pytest.approx(ref[v, 7], rel=0.015)


def test_design_2_turning_passes_trim_from_the_straight_trims():
    """design_2 (saturated, θ ≈ 26°) trims its turns only from the straight trims (seeds) and,
    at 4 m/s, only with the minimax round (least squares stops at max|acc| 0.015–0.08 although
    0.004–0.006 is reachable). Reference: Max_Speed 5 from the last turning pass; our model's
    minimax optimum at 5 m/s is 0.027, so 4 is the most we trim."""
    model = design_model(need(DESIGNS / "design_2"), fit_reference_drag=True).model
    report = sweep(model, turns=True, speeds=np.arange(0.0, 7.0))
    for k in (1, 2):
        valid = [p.speed_m_s for p in report.passes[k].points if p.is_valid]
        assert valid == [0.0, 1.0, 2.0, 3.0, 4.0], (k, valid)
    assert report.output_json()["Max_Speed"] == 4.0


def test_single_point_rotating_drag_option(swri_model, swri_output):
    """settings.rotating_drag_points=False restores the one-point body drag under rotation (the
    printed turn trims then disagree by up to 0.25 rad/s², as before)."""
    import dataclasses
    import math

    from aircraftverse.physics.dynamics import Dynamics

    one = Dynamics(swri_model.with_changes(settings=dataclasses.replace(swri_model.settings,
                                                                        rotating_drag_points=False)))
    t = [t for t in swri_output[2]["trims"] if not t["warning"] and t["speed"] == 40.0][0]
    args = (np.array([t["controls"]]), np.radians([t["pitch_deg"]]), np.radians([t["roll_deg"]]), np.array([40.0]),
            np.array([40.0 / -300.0]))
    err_one = np.abs(one.accelerations(*args).acc[0] - t["acc"]).max()
    err_two = np.abs(Dynamics(swri_model).accelerations(*args).acc[0] - t["acc"]).max()
    assert err_two < 2e-5 < 0.1 < err_one
    straight = (args[0], args[1], np.zeros(1), args[3], np.zeros(1))
    assert np.array_equal(one.accelerations(*straight).acc, Dynamics(swri_model).accelerations(*straight).acc)
    assert math.isfinite(err_one)


def test_compiled_kernel_matches_the_numpy_oracle(swri_model):
    """The compiled kernel (physics._kernels) and its numpy oracle (physics.oracle) agree to
    rounding: accelerations, powers, motor speeds, currents and the analytic control Jacobian (the
    wing columns are a 1e-7 forward difference, so ~1e-9 relative there)."""
    dyn, oracle = dynamics_of(swri_model), NumpyDynamics(swri_model)
    uc, th, ph, v, r = _random_cases(dyn, np.random.default_rng(5), 30, 0.0, 1.0)
    uc[0, :4] = 0.0
    fields = ("acc", "motor_power_W", "omega_rad_s", "motor_current_A", "dacc_duc", "dpower_duc", "dcurrent_duc")
    for guess in (False, True):
        og = oracle.linearisation(uc, th, ph, v, r).omega_rad_s * 1.02 if guess else None
        its = 2 if guess else 8
        plain = oracle.linearisation(uc, th, ph, v, r, omega_guess=og, newton_iterations=its)
        fast = dyn.linearisation(uc, th, ph, v, r, omega_guess=og, newton_iterations=its)
        for k in fields:
            a, c = getattr(plain, k), getattr(fast, k)
            assert c == pytest.approx(a, abs=1e-8 * (1 + np.abs(a).max())), k
        assert np.array_equal(fast.omega_rad_s, plain.omega_rad_s)   # the motor-speed solve is the same arithmetic
        acc = dyn.accelerations(uc, th, ph, v, r, omega_guess=og, newton_iterations=its)
        for k in fields[:4]:
            assert np.array_equal(getattr(acc, k), getattr(fast, k)), k


def test_compiled_lm_matches_the_numpy_lm(swri_model):
    """The compiled Levenberg–Marquardt (one start at a time) and the batched numpy one stop at the
    same points from the same starts, with and without the limit hinge."""
    from aircraftverse.physics import _kernels

    if not _kernels.AVAILABLE:
        pytest.skip("numba not installed (or AIRCRAFTVERSE_NO_NUMBA set)")
    rng = np.random.default_rng(8)
    for radius in (None, 500.0):
        fast, plain = TrimProblem(swri_model, radius), NumpyTrimProblem(swri_model, radius)
        y0 = fast.start(12, 0.5, 0.0)
        y0[:, : fast.n_ch] = rng.uniform(0.3, 0.8, (12, fast.n_ch))
        speeds = np.linspace(0.0 if radius is None else 1.0, 40.0, 12)
        for limit in (None, FAST_SOLVER.limit_weight):
            a = fast.lm(y0, speeds, max_iter=FAST_SOLVER.first_iterations, limit_weight=limit)
            b = plain.lm(y0, speeds, max_iter=FAST_SOLVER.first_iterations, limit_weight=limit)
            conv_a, conv_b = np.abs(a.acc).max(axis=1) <= fast.tol, np.abs(b.acc).max(axis=1) <= fast.tol
            assert np.array_equal(conv_a, conv_b), (radius, limit)
            assert a.y[conv_a] == pytest.approx(b.y[conv_b], abs=1e-4), (radius, limit)


def test_compiled_solver_matches_the_numpy_solver(swri_model):
    """Whole fast passes on the compiled kernel and on the numpy oracle (NumpyTrimProblem) trim the
    same speeds to the same trims (to the solver's own precision), straight and turning."""
    from aircraftverse.physics import _kernels
    from aircraftverse.physics.trim import solve_pass

    if not _kernels.AVAILABLE:
        pytest.skip("numba not installed (or AIRCRAFTVERSE_NO_NUMBA set)")
    speeds = np.array([0.0, 5.0, 17.0, 30.0, 44.0])
    for radius in (None, -300.0):
        spd = speeds[speeds > 0] if radius else speeds
        plain = solve_pass(swri_model, spd, radius_m=radius, problem_type=NumpyTrimProblem)
        fast = solve_pass(swri_model, spd, radius_m=radius)
        assert np.array_equal(plain.converged, fast.converged), radius
        assert fast.y == pytest.approx(plain.y, abs=1e-4), radius


def test_minimax_step_solves_the_chebyshev_lp():
    """The minimax round's small LP (min max |a + J d| in a box) agrees with HiGHS at every scale, degenerate cases
    included."""
    from scipy.optimize import linprog

    from aircraftverse.physics._kernels import minimax_step

    rng = np.random.default_rng(7)
    for trial in range(400):
        n = int(rng.integers(2, 14))
        # real Jacobians reach entries of a few hundred; columns differ in scale
        jac = rng.normal(size=(6, n)) * 10 ** rng.uniform(-3, 4) * 10 ** rng.uniform(-1, 1, n)
        acc = 0.1 * rng.normal(size=6)
        if trial % 3 == 0:
            jac[:, :2] = 0.0                    # dead channels
        if trial % 4 == 0:
            jac[3:] = jac[:3]                   # repeated rows
        lo, hi = -rng.uniform(0, 0.05, n), rng.uniform(0, 0.05, n)
        if trial % 5 == 0:
            lo[:2] = 0.0                        # a variable on its bound
        if trial % 7 == 0:
            lo[-2:] = hi[-2:] = 0.0             # a fixed variable
        d, t = minimax_step(jac, acc, lo, hi)
        a_ub = np.block([[jac, -np.ones((6, 1))], [-jac, -np.ones((6, 1))]])
        ref = linprog(np.r_[np.zeros(n), 1.0], A_ub=a_ub, b_ub=np.r_[-acc, acc], bounds=list(zip(lo, hi)) + [(0, None)],
                      method="highs-ds")
        assert t == pytest.approx(ref.fun, rel=1e-7, abs=1e-9), trial
        assert np.abs(acc + jac @ d).max() == pytest.approx(t, rel=1e-9, abs=1e-12 * (1 + np.abs(jac).sum())), trial
        assert np.all(d >= lo) and np.all(d <= hi), trial


def test_fast_solver_trims_where_least_squares_stalls_in_a_trim_family():
    """design_12 at 18–19 m/s: from the 17 m/s trim (four rotors at uc ≈ 0.5) least squares with the
    pull towards 0.5 stops at max |acc| 0.5–1.2; the reference solver trims 18 m/s. The fast solver
    drops the pull for such starts and compares every start by the same score."""
    model = design_model(need(DESIGNS / "design_12"), fit_reference_drag=True).model
    report = sweep(model, turns=True, speeds=np.arange(0.0, 21.0))
    for k in range(3):
        valid = {p.speed_m_s for p in report.passes[k].points if p.is_valid}
        assert {17.0, 18.0, 19.0} <= valid, (k, sorted(valid))


def test_restarts_find_an_island_far_from_the_first_trims():
    """Generated design 81 of seed 0: the first round trims only 35–36 m/s; restarts from the
    original's start points far from that island (every 4th open speed) find the hover branch,
    and continuation fills in 0–34 m/s. Restarting only near the first trims lost them all."""
    from aircraftverse.catalog import Catalog
    from aircraftverse.design import Generator, compile_netlist
    from aircraftverse.geometry.stage import build_geometry
    from aircraftverse.physics.designs import model_from_assembly

    cat = Catalog.load()
    netlist = compile_netlist(Generator(catalog=cat).design(0, 81), cat)
    geo = build_geometry(netlist, cat, n_points=10)
    d = geo.drag
    model = model_from_assembly(geo.assembly, netlist, cat, mass_kg=geo.mass.mass_kg, cg_m=geo.mass.cg_m,
                                inertia_kg_m2=geo.mass.inertia_kg_m2,
                                drag_areas_m2=(d.X_fuseuu, d.Y_fusevv, d.Z_fuseww), drag_center_m=d.center_m)
    valid = {p.speed_m_s for p in sweep(model).straight.points if p.is_valid}
    assert set(np.arange(0.0, 35.0)) <= valid, sorted(valid)
