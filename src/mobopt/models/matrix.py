r"""A linear or mixed-integer program in matrix form, as a ``highspy.HighsLp``.

.. math:: \min / \max\ c^\top x \quad\text{s.t.}\quad r_\ell \le A x \le r_u,\quad
          \ell \le x \le u,\quad x_j \in \mathbb Z\ (j \in J)

Every matrix path of mobopt (the large coverage models, target selection, basis pursuit) builds
its program with :func:`highs_lp`, so there is one place where a matrix becomes a HiGHS model.
:mod:`mobopt.solvers.highs` solves it (``solve_matrix``) and re-exports this function.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["highs_lp"]


def highs_lp(
    a: Any,
    cost: Any,
    lower: Any,
    upper: Any,
    row_lower: Any,
    row_upper: Any,
    *,
    integer: int | Any | None = None,
    maximize: bool = False,
) -> Any:
    """The program ``row_lower <= a @ x <= row_upper``, ``lower <= x <= upper``, cost ``cost``.

    ``a`` is a scipy sparse matrix (stored column-wise as given, explicit zeros kept) or a dense
    array (every entry stored, column by column). ``integer`` is ``None`` (a linear program), a
    count (the first ``integer`` columns are integer) or a boolean mask over the columns.
    ``numpy.inf`` bounds are HiGHS's infinity.
    """
    import highspy

    # scipy is imported for a sparse matrix only: the TSPLIB path solves without it
    if not isinstance(a, (np.ndarray, list, tuple)):
        import scipy.sparse as sp

        csc = sp.csc_array(a)
        m, n = csc.shape
        start, index, value = csc.indptr, csc.indices, csc.data
    else:
        dense = np.atleast_2d(np.asarray(a, dtype=float))
        m, n = dense.shape
        start = np.arange(0, m * n + 1, max(m, 1)) if m else np.zeros(n + 1)
        index = np.tile(np.arange(m), n)
        value = dense.T.ravel()
    lp = highspy.HighsLp()
    lp.num_col_ = int(n)
    lp.num_row_ = int(m)
    lp.col_cost_ = np.asarray(cost, dtype=float)
    lp.col_lower_ = np.asarray(lower, dtype=float)
    lp.col_upper_ = np.asarray(upper, dtype=float)
    lp.row_lower_ = np.asarray(row_lower, dtype=float)
    lp.row_upper_ = np.asarray(row_upper, dtype=float)
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.num_col_ = int(n)
    lp.a_matrix_.num_row_ = int(m)
    lp.a_matrix_.start_ = np.asarray(start, dtype=np.int32)
    lp.a_matrix_.index_ = np.asarray(index, dtype=np.int32)
    lp.a_matrix_.value_ = np.asarray(value, dtype=float)
    lp.sense_ = highspy.ObjSense.kMaximize if maximize else highspy.ObjSense.kMinimize
    if integer is not None:
        if np.ndim(integer) == 0:
            mask = np.arange(n) < int(integer)
        else:
            mask = np.asarray(integer, dtype=bool)
            if mask.shape != (n,):
                raise ValueError(f"integer mask of shape {mask.shape} for {n} columns")
        kinds = (highspy.HighsVarType.kContinuous, highspy.HighsVarType.kInteger)
        lp.integrality_ = [kinds[int(b)] for b in mask]
    return lp
