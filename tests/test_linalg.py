"""The fixed-order linear algebra (``aircraftverse._linalg``): numpy's results to rounding, one summation order."""

from __future__ import annotations

import numpy as np
import pytest

from aircraftverse import _linalg as la


@pytest.mark.parametrize("sa,sb", [((3, 3), (3,)), ((3,), (3, 3)), ((5, 3), (3, 3)), ((7, 4), (4, 3)),
                                   ((2, 5, 3), (3, 2)), ((3,), (3,)), ((6, 0), (0, 2))])
def test_matmul_is_numpys_to_rounding(sa, sb):
    rng = np.random.default_rng(3)
    a, b = rng.normal(size=sa), rng.normal(size=sb)
    got, want = la.matmul(a, b), a @ b
    assert np.shape(got) == np.shape(want)
    np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-14)


def test_matmul_sums_in_index_order():
    # (1e16 + 1) - 1e16 is 0 in index order; a pairwise or fused sum may give 2
    a = np.array([[1e16, 1.0, -1e16, 1.0]])
    b = np.ones((4, 1))
    assert la.matmul(a, b)[0, 0] == ((1e16 + 1.0) + -1e16) + 1.0
    assert la.dot(a[0], b[:, 0]) == ((1e16 + 1.0) + -1e16) + 1.0


def test_matmul_refuses_misaligned_shapes():
    with pytest.raises(ValueError, match="do not align"):
        la.matmul(np.ones((2, 3)), np.ones((2, 3)))


def test_norm_unit_det_inverse():
    rng = np.random.default_rng(5)
    v = rng.normal(size=3)
    assert la.norm(v) == pytest.approx(np.linalg.norm(v), rel=1e-15)
    np.testing.assert_allclose(la.unit(v), v / np.linalg.norm(v), rtol=1e-15)
    with pytest.raises(ValueError, match="zero vector"):
        la.unit(np.zeros(3))
    m = rng.normal(size=(3, 3)) + 3 * np.eye(3)
    assert la.det3(m) == pytest.approx(np.linalg.det(m), rel=1e-13)
    np.testing.assert_allclose(la.inv3(m), np.linalg.inv(m), rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(la.matmul(la.inv3(m), m), np.eye(3), atol=1e-14)
    with pytest.raises(ValueError, match="singular"):
        la.inv3(np.ones((3, 3)))


def test_least_squares_is_lstsqs():
    rng = np.random.default_rng(7)
    a, y = rng.normal(size=(9, 2)), rng.normal(size=9)
    np.testing.assert_allclose(la.solve_least_squares(a, y), np.linalg.lstsq(a, y, rcond=None)[0], rtol=1e-12)
    exact = la.solve_least_squares(np.array([[1.0, 0.0], [0.0, 2.0], [1.0, 1.0]]), np.array([1.0, 4.0, 3.0]))
    np.testing.assert_allclose(exact, [1.0, 2.0], rtol=1e-14)
    with pytest.raises(ValueError, match="rank deficient"):
        la.solve_least_squares(np.ones((4, 2)), np.ones(4))


def test_vecmat_is_matmul_bit_for_bit():
    rng = np.random.default_rng(4)
    for n, m in [(1, 1), (7, 3), (128, 384), (160, 128), (1000, 2), (1000, 1), (3, 1000)]:
        b = rng.normal(size=(n, m)) * rng.choice([1e-8, 1.0, 1e8], size=(n, m))
        x = rng.normal(size=n)
        assert np.array_equal(la.vecmat(x, b), la.matmul(x, b))
        assert np.array_equal(la.vecmat(x, np.asfortranarray(b)), la.matmul(x, b))
    assert la.vecmat(np.zeros(0), np.zeros((0, 2))).tolist() == [0.0, 0.0]
    with pytest.raises(ValueError, match="vecmat"):
        la.vecmat(np.zeros(2), np.zeros((3, 2)))
