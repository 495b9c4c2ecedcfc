"""Validation against the original SwRI FDM output for the 8-propeller example."""

from __future__ import annotations

import math

import numpy as np
import pytest

from aircraftverse.physics.dynamics import dynamics_of


def _trim_points(swri_output, k):
    p = swri_output[k]
    return p, [t for t in p["trims"] if not t["warning"]]


def test_model_reproduces_the_printed_trim_states(swri_model, swri_output):
    """At the original's own trim (controls, attitude) every printed quantity is reproduced."""
    dyn = dynamics_of(swri_model)
    p, trims = _trim_points(swri_output, 0)
    for t in trims:
        out = dyn.state(np.array([t["controls"]]), np.array([math.radians(t["pitch_deg"])]), np.zeros(1),
                        np.array([t["speed"]]), np.zeros(1))
        case = f"straight V = {t['speed']:g} m/s"
        rpm = out.omega_rad_s[0] * 60 / (2 * math.pi)
        assert rpm == pytest.approx(np.array(t["rpm"]), rel=2e-5), case
        assert out.motor_thrust_N[0] == pytest.approx(np.array(t["thrust"]), rel=1e-4, abs=1e-4), case
        assert out.motor_current_A[0] / 0.95 == pytest.approx(np.array(t["motor_amps"]), rel=1e-4), case
        assert out.battery_current_A[0].sum() == pytest.approx(t["battery_current"], abs=2e-3), case
        assert out.total_power_W[0] == pytest.approx(t["motor_power"], abs=2e-3), case
        assert out.wing_load_N[0] == pytest.approx(np.array(t["wing_load"]), abs=1e-4), case
        # accelerations at the printed (rounded) state agree to 2e-4 m/s^2 (and rad/s^2)
        assert np.abs(out.acc[0] - np.array(t["acc"])).max() < 2e-4, case


def test_straight_sweep_matches_the_original_table(swri_report, swri_output):
    """Straight flight: every speed the original trimmed is trimmed; current, power, thrust, time close."""
    ref = swri_output[0]["summary"]
    ours = {p.speed_m_s: p for p in swri_report.straight.points if p.is_valid}
    assert set(ref) <= set(ours), f"speeds trimmed by the original but not by us: {sorted(set(ref) - set(ours))}"
    errors = {}
    for v, r in ref.items():
        p = ours[v]
        errors[v] = max(abs(p.current_A / r[7] - 1), abs(p.total_power_W / r[8] - 1), abs(p.thrust_N / r[4] - 1),
                        abs(p.flight_time_s / r[1] - 1))
    within_1pct = [v for v, e in errors.items() if e <= 0.01]
    # measured: 41 of 43 speeds within 1 %; 31 m/s (near wing stall) and 36 m/s (an outlier
    # of the original's own table, see its frac_amp) within 3 %
    assert len(within_1pct) >= 40, {v: round(100 * e, 2) for v, e in errors.items() if e > 0.01}
    assert max(errors.values()) < 0.03, {v: round(100 * e, 2) for v, e in errors.items() if e > 0.01}
    hover = ours[0.0]
    assert hover.flight_time_s == pytest.approx(731.932617, rel=1e-5)
    assert hover.current_A == pytest.approx(90.50, abs=0.01) and hover.total_power_W == pytest.approx(1112.96, abs=0.01)


def test_turning_passes_trim_what_the_original_trimmed(swri_report, swri_output):
    for k in (1, 2):
        ref = swri_output[k]["summary"]
        ours = {p.speed_m_s for p in swri_report.passes[k].points if p.is_valid}
        missing = set(ref) - ours
        assert len(missing) <= 3, (k, sorted(missing))


def test_output_json_follows_the_last_pass(swri_report):
    out = swri_report.output_json()
    assert len(out) == 16
    assert out["Hover_Time"] == pytest.approx(731.932617, rel=1e-5)
    last = swri_report.metrics()[-1]
    assert out["Max_Speed"] == last["Max_Speed"] and out["Max_Distance"] == last["Max_Distance"]


def test_model_reproduces_the_printed_turning_trim_accelerations(swri_model, swri_output):
    """Turning passes: at the original's printed turn trims (controls, roll, pitch, V, R) the six
    accelerations are reproduced like in straight flight (measured 2e-6). This needs the body
    drag under rotation at two half-area points r_fuse ± radii of gyration; with the drag at one
    point the angular accelerations were off by up to 0.25 rad/s²."""
    dyn = dynamics_of(swri_model)
    for k in (1, 2):
        p, trims = _trim_points(swri_output, k)
        r = p["radius_m"]
        uc = np.array([t["controls"] for t in trims])
        theta = np.radians([t["pitch_deg"] for t in trims])
        phi = np.radians([t["roll_deg"] for t in trims])
        v = np.array([t["speed"] for t in trims])
        out = dyn.state(uc, theta, phi, v, v / r)
        err = np.abs(out.acc - np.array([t["acc"] for t in trims]))
        assert err.max() < 2e-5, (r, err.max(axis=0))
        rpm = out.omega_rad_s * 60 / (2 * math.pi)
        assert rpm == pytest.approx(np.array([t["rpm"] for t in trims]), rel=2e-5)


def test_turning_sweep_matches_the_original_tables(swri_report, swri_output):
    """Turning passes (the summary has a roll column, so current/power/thrust sit one column on)."""
    within, medians = [], []
    for k in (1, 2):
        ref = swri_output[k]["summary"]
        ours = {p.speed_m_s: p for p in swri_report.passes[k].points if p.is_valid}
        errs = []
        for v, r in ref.items():
            if v in ours:
                p = ours[v]
                errs.append(max(abs(p.current_A / r[8] - 1), abs(p.total_power_W / r[9] - 1),
                                abs(p.thrust_N / r[5] - 1), abs(p.flight_time_s / r[1] - 1)))
        within.append(sum(e <= 0.01 for e in errs) / len(ref))
        medians.append(float(np.median(errs)))
    # measured: R = +500 m 42/43 within 1 % (max 1.01 %); R = -300 m 29/40 (the original's own
    # table jumps between roll branches, and from 34 m/s we are on the phi ~ -62 deg branch)
    assert within[0] >= 0.95 and within[1] >= 0.65, within
    assert max(medians) < 0.005, medians
