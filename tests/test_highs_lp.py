"""The one matrix builder of the HiGHS paths: what it stores is the matrix it was given, and the
programs built with it solve to their known optima."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from mobopt.core.results import Status
from mobopt.models.matrix import highs_lp

pytest.importorskip("highspy")


def _dense(lp) -> np.ndarray:
    """The constraint matrix HiGHS holds, back as a dense array (column-wise storage)."""
    m, n = lp.num_row_, lp.num_col_
    out = np.zeros((m, n))
    start, index, value = (
        np.asarray(x) for x in (lp.a_matrix_.start_, lp.a_matrix_.index_, lp.a_matrix_.value_)
    )
    for j in range(n):
        out[index[start[j] : start[j + 1]], j] += value[start[j] : start[j + 1]]
    return out


@pytest.mark.unit
@pytest.mark.parametrize("kind", ["dense", "csr", "csc"])
def test_the_stored_matrix_is_the_given_one(kind):
    rng = np.random.default_rng(3)
    a = rng.normal(size=(5, 7)) * (rng.random((5, 7)) < 0.5)
    given = {"dense": a, "csr": sp.csr_array(a), "csc": sp.csc_array(a)}[kind]
    lp = highs_lp(given, np.arange(7), np.zeros(7), np.ones(7), -np.ones(5), np.ones(5), integer=3)
    assert (lp.num_row_, lp.num_col_) == (5, 7)
    np.testing.assert_array_equal(_dense(lp), a)
    kinds = [str(t).rsplit(".", 1)[-1] for t in lp.integrality_]
    assert kinds == ["kInteger"] * 3 + ["kContinuous"] * 4
    mask = np.array([False, True, False, True, False, False, True])
    lp2 = highs_lp(
        given, np.ones(7), np.zeros(7), np.ones(7), np.zeros(5), np.ones(5), integer=mask
    )
    assert [str(t).endswith("kInteger") for t in lp2.integrality_] == mask.tolist()
    with pytest.raises(ValueError, match="mask"):
        highs_lp(
            given, np.ones(7), np.zeros(7), np.ones(7), np.zeros(5), np.ones(5), integer=mask[:3]
        )


@pytest.mark.solver
def test_a_small_lp_and_its_integer_version_reach_their_optima():
    from mobopt.solvers.highs import solve_matrix

    # max x + y  s.t.  x + 2y <= 4,  3x + y <= 6,  x, y >= 0: LP optimum (1.6, 1.2) = 2.8;
    # integer optimum 2 (at (1, 1) or (2, 0))
    a = np.array([[1.0, 2.0], [3.0, 1.0]])
    args = (a, [1.0, 1.0], [0.0, 0.0], [np.inf, np.inf], [-np.inf, -np.inf], [4.0, 6.0])
    lp = solve_matrix(highs_lp(*args, maximize=True))
    assert lp.status == Status.OPTIMAL and lp.objective == pytest.approx(2.8)
    np.testing.assert_allclose(lp.x, [1.6, 1.2], atol=1e-9)
    mip = solve_matrix(highs_lp(*args, integer=2, maximize=True))
    assert mip.status == Status.OPTIMAL and mip.objective == pytest.approx(2.0)
    assert np.allclose(mip.x, np.round(mip.x)) and np.all(a @ mip.x <= [4.0 + 1e-9, 6.0 + 1e-9])


@pytest.mark.unit
def test_the_basis_pursuit_lp_holds_a_and_minus_a():
    from mobopt.models.l1_recovery import basis_pursuit_lp

    rng = np.random.default_rng(0)
    a = rng.normal(size=(4, 6))
    y = rng.normal(size=4)
    lp = basis_pursuit_lp(a, y)
    np.testing.assert_array_equal(_dense(lp), np.hstack([a, -a]))
    np.testing.assert_array_equal(np.asarray(lp.row_lower_), y)
    np.testing.assert_array_equal(np.asarray(lp.row_upper_), y)
    assert np.all(np.asarray(lp.col_cost_) == 1.0) and np.all(np.isinf(lp.col_upper_))
