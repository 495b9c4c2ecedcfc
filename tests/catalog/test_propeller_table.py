"""Tests of :mod:`aircraftverse.catalog.propeller_table`: PER3 reading and bilinear lookup."""

from __future__ import annotations

import math

import numpy as np
import pytest

from aircraftverse.catalog.propeller_table import (
    FDM_CP_SCALE,
    FDM_CT_SCALE,
    PropellerTable,
    read_per3,
)
from aircraftverse.errors import CatalogError


def _row(v, j, ct, cp):
    """One PER3 data row with APC's fixed 12-character fields (V, J, Pe, Ct, Cp, PWR, Q, T)."""
    pe = 0.0 if cp == 0 else ct * j / cp
    return f"{v:12.1f}{j:12.2f}{pe:12.4f}{ct:12.4f}{cp:12.4f}{0.0:12.3f}{0.0:12.3f}{0.0:12.3f}"


def _block(rpm, rows):
    """A PER3 'PROP RPM' block: header lines followed by the rows."""
    head = [
        f"         PROP RPM = {rpm:10d}",
        "",
        "         V          J           Pe         Ct          Cp          PWR         Torque      Thrust",
        "       (mph)     (Adv Ratio)                                       (Hp)        (In-Lbf)     (Lbf)",
    ]
    return "\n".join(head + rows) + "\n\n"


TINY = (
    "         9x9                     (9x9.dat)\n\n"
    + _block(1000, [_row(0.0, 0.0, 0.10, 0.05), _row(1.0, 0.5, 0.06, 0.04), _row(2.0, 1.0, 0.00, 0.02)])
    + _block(2000, [_row(0.0, 0.0, 0.12, 0.06), _row(1.0, 0.25, 0.11, 0.055), _row(3.0, 0.75, 0.03, 0.03)])
    + _block(
        3000,
        [_row(0.0, 0.0, 0.1, 0.1), _row(1.0, 0.5, 0.1, 0.1)]
        + ["       114.5        0.67-NaN        -NaN        -NaN        -NaN        -NaN        -NaN"],
    )
)


def test_read_tiny_text_by_hand():
    t = read_per3(TINY)
    np.testing.assert_array_equal(t.j, [0.0, 0.5, 1.0])
    np.testing.assert_allclose(t.omega_rad_s, [2 * math.pi * 1000 / 60, 2 * math.pi * 2000 / 60])
    assert t.shape == (2, 3)
    # block 1 used as is
    np.testing.assert_array_equal(t.ct[0], [0.10, 0.06, 0.00])
    # block 2 re-interpolated onto J = (0, .5, 1): J=.5 lies halfway between .25 and .75; J=1 clamps
    np.testing.assert_allclose(t.ct[1], [0.12, 0.07, 0.03])
    np.testing.assert_allclose(t.cp[1], [0.06, 0.0425, 0.03])


def test_read_whitespace_mode_matches_fixed_on_tiny():
    assert read_per3(TINY, columns="whitespace") == read_per3(TINY)


def test_nan_block_skipped_and_all_nan_is_error():
    assert read_per3(TINY).omega_rad_s.size == 2  # the 3000 rpm block has a NaN row
    bad = _block(1000, ["       114.5        0.67-NaN        -NaN        -NaN        -NaN        -NaN"])
    with pytest.raises(CatalogError, match="no valid"):
        read_per3(bad)


def test_missing_file_is_catalog_error(tmp_path):
    with pytest.raises(CatalogError, match="cannot read"):
        read_per3(tmp_path / "PER3_nothing.dat")


@pytest.fixture
def grid():
    return PropellerTable(
        j=[0.0, 0.5, 1.0],
        omega_rad_s=[100.0, 200.0],
        ct=[[0.10, 0.06, 0.00], [0.12, 0.08, 0.04]],
        cp=[[0.05, 0.04, 0.02], [0.07, 0.05, 0.01]],
    )


def test_bilinear_by_hand(grid):
    # J = 0.25 (halfway in cell 0), omega = 175 (3/4 of the way up)
    lo = 0.5 * (0.10 + 0.06)
    hi = 0.5 * (0.12 + 0.08)
    expect = lo + 0.75 * (hi - lo)
    assert grid.ct_at(0.25, 175.0) == pytest.approx(expect, abs=1e-15)
    assert grid.ct_at(np.array([0.25]), np.array([175.0]))[0] == pytest.approx(expect, abs=1e-15)
    assert grid.cp_at(1.0, 200.0) == pytest.approx(0.01)
    assert grid.cp_at(0.5, 100.0) == pytest.approx(0.04)


def test_clamping(grid):
    assert grid.ct_at(-3.0, 10.0) == pytest.approx(0.10)
    assert grid.ct_at(9.0, 1e6) == pytest.approx(0.04)
    assert grid.ct_at(0.5, 1e6) == pytest.approx(0.08)
    assert grid.cp_at(2.0, 150.0) == pytest.approx(0.5 * (0.02 + 0.01))


def test_vector_broadcast_matches_scalar(grid):
    js = np.linspace(-0.2, 1.3, 17)
    ws = np.linspace(50.0, 260.0, 11)
    out = grid.ct_at(js[None, :], ws[:, None])
    assert out.shape == (11, 17)
    for a, w in enumerate(ws):
        for b, j in enumerate(js):
            assert out[a, b] == pytest.approx(grid.ct_at(float(j), float(w)), abs=1e-15)
    assert isinstance(grid.cp_at(np.float64(0.3), 120), float)
    assert grid.cp_at([0.1, 0.2], 150.0).shape == (2,)


def test_cell_and_bilinear_coefficients(grid):
    cell = grid.cell(0.25, 175.0)
    assert (cell.i_j, cell.i_omega) == (0, 0)
    assert cell.w_j == pytest.approx(0.5) and cell.w_omega == pytest.approx(0.75)
    assert not cell.j_clamped and not cell.omega_clamped
    for j, w in [(0.25, 175.0), (0.7, 120.0), (-1.0, 150.0), (0.8, 500.0), (2.0, 10.0)]:
        a, b, c, d = grid.bilinear_coefficients(j, w)
        assert a + b * j + c * w + d * j * w == pytest.approx(grid.cp_at(j, w), abs=1e-14)
        a, b, c, d = grid.bilinear_coefficients(j, w, "ct")
        assert a + b * j + c * w + d * j * w == pytest.approx(grid.ct_at(j, w), abs=1e-14)
    # the patch is valid over the whole cell, not just the point
    a, b, c, d = grid.bilinear_coefficients(0.6, 110.0)
    for j, w in [(0.5, 100.0), (1.0, 200.0), (0.9, 150.0)]:
        assert a + b * j + c * w + d * j * w == pytest.approx(grid.cp_at(j, w), abs=1e-14)
    clamped = grid.cell(2.0, 50.0)
    assert clamped.j_clamped and clamped.omega_clamped and clamped.i_j == 1 and clamped.w_j == 1.0
    a, b, c, d = grid.bilinear_coefficients(2.0, 50.0)
    assert b == c == d == 0.0


def test_scaled_and_immutable(grid):
    s = grid.scaled(FDM_CT_SCALE, FDM_CP_SCALE)
    np.testing.assert_allclose(s.ct, grid.ct * 0.9)
    np.testing.assert_allclose(s.cp, grid.cp * 1.1)
    assert s.ct_at(0.25, 175.0) == pytest.approx(0.9 * grid.ct_at(0.25, 175.0))
    with pytest.raises(ValueError):
        grid.ct[0, 0] = 1.0
    with pytest.raises(AttributeError):
        grid.j = np.zeros(3)
    assert grid == PropellerTable(grid.j, grid.omega_rad_s, grid.ct, grid.cp)
    assert hash(grid) == hash(PropellerTable(grid.j, grid.omega_rad_s, grid.ct, grid.cp))
    assert s != grid


def test_constructor_validates():
    with pytest.raises(ValueError, match="shape"):
        PropellerTable(j=[0, 1], omega_rad_s=[1.0], ct=[[0, 0, 0]], cp=[[0, 0]])
    with pytest.raises(ValueError, match="increasing"):
        PropellerTable(j=[1, 0], omega_rad_s=[1.0], ct=[[0, 0]], cp=[[0, 0]])


def test_single_row_table():
    t = PropellerTable(j=[0.0, 1.0], omega_rad_s=[100.0], ct=[[0.1, 0.0]], cp=[[0.04, 0.02]])
    assert t.ct_at(0.5, 5000.0) == pytest.approx(0.05)
    assert t.ct_at(np.array([0.5]), 1.0)[0] == pytest.approx(0.05)


# ---------------------------------------------------------------- real PER3 files

REAL = ["PER3_18x8.dat", "PER3_10x10.dat", "PER3_10x46SF.dat", "PER3_10x7E.dat"]


@pytest.mark.parametrize("name", REAL)
def test_real_files_fixed_equals_whitespace(shared_data, name):
    path = shared_data / "apc_per3" / name
    t = read_per3(path)
    assert t == read_per3(path, columns="whitespace")
    assert t.j[0] == 0.0 and np.all(np.diff(t.j) > 0) and np.all(np.diff(t.omega_rad_s) > 0)
    assert np.isfinite(t.ct).all() and np.isfinite(t.cp).all()
    assert read_per3(str(path)) == t and read_per3(path.read_text()) == t


def test_real_18x8_values(shared_data):
    t = read_per3(shared_data / "apc_per3" / "PER3_18x8.dat")
    # first block (1000 rpm) row 1 and 3: J 0.00 Ct 0.0779 Cp 0.0283; J 0.05 Ct 0.0767 Cp 0.0291
    assert t.omega_rad_s[0] == pytest.approx(2 * math.pi * 1000 / 60)
    assert (t.j[0], t.ct[0, 0], t.cp[0, 0]) == (0.0, 0.0779, 0.0283)
    assert (t.j[2], t.ct[0, 2], t.cp[0, 2]) == (0.05, 0.0767, 0.0291)
    assert t.ct_at(0.05, t.omega_rad_s[0]) == pytest.approx(0.0767)


def test_real_nan_blocks_are_dropped(shared_data):
    path = shared_data / "apc_per3" / "PER3_10x10.dat"
    text = path.read_text()
    n_blocks = text.count("PROP RPM")
    t = read_per3(path)
    assert 0 < t.omega_rad_s.size < n_blocks


# ---------------------------------------------------------------- properties

from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

_finite = st.floats(-5.0, 5.0, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(j=_finite, w=st.floats(0.0, 400.0, allow_nan=False))
def test_lookup_bounded_by_cell_corners_and_consistent(grid_table, j, w):
    t = grid_table
    v = t.ct_at(j, w)
    c = t.cell(j, w)
    corners = t.ct[c.i_omega : c.i_omega + 2, c.i_j : c.i_j + 2]
    assert corners.min() - 1e-15 <= v <= corners.max() + 1e-15
    assert v == pytest.approx(float(t.ct_at(np.array(j), np.array(w))), abs=1e-15)
    a, b, cc, d = t.bilinear_coefficients(j, w, "ct")
    assert a + b * j + cc * w + d * j * w == pytest.approx(v, abs=1e-13)


@pytest.fixture(scope="module")
def grid_table():
    rng = np.random.default_rng(0)
    return PropellerTable(
        j=np.cumsum(rng.uniform(0.05, 0.2, 7)) - 0.05,
        omega_rad_s=np.cumsum(rng.uniform(10.0, 60.0, 5)) + 50.0,
        ct=rng.uniform(-0.02, 0.15, (5, 7)),
        cp=rng.uniform(0.0, 0.08, (5, 7)),
    )


def test_doctests():
    import doctest

    import aircraftverse.catalog.propeller_table as module

    assert doctest.testmod(module).failed == 0
