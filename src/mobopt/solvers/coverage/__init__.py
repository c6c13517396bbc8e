r"""Solving sparse coverage problems: exact (HiGHS), greedy heuristics and upper bounds.

Two problems on a sparse 0/1 coverage matrix (conventions in :mod:`mobopt.models.coverage`):

* **max cover** -- at most (or exactly) k sites, maximise the covered weight, with optional
  conflicts, cliques and eligibility (kDD, EkDD, SDD, ``max-cover``);
* **partial cover** -- minimum-cost sites covering a share γ of the weight (MinDD, ``set-cover``).

Exact solving has two backends that build the *same* model:

``"pyomo"``
    the declared model of :func:`mobopt.models.coverage.build_max_cover` /
    :func:`~mobopt.models.coverage.build_partial_cover`, solved by
    :func:`mobopt.solvers.highs.solve_with_highs`;
``"highspy"``
    the same rows and columns assembled with numpy/scipy and passed to highspy in one
    ``passModel`` call (no Pyomo expressions), for instances where Pyomo's build dominates.

``backend="auto"`` (the default, and what the registered ``exact`` methods use) is the highspy
path: it is faster at every size, and it does not import Pyomo, which costs about a second per
process (the declared Pyomo model is what ``show --formulation`` and ``export`` use, and
``backend="pyomo"`` solves it). The tests check that both backends reach the same optimum on
shared instances, and ``tests/test_export_model.py`` that the exported model has the matrix
path's optimum.

Before HiGHS, exact max cover (coverage objective) fixes sites by a Lagrangian bound by default
(``reduction="auto"``, see :func:`solve_max_cover`): the MIP left is usually a small fraction of
the full one, and the proof still covers the full model.

Heuristics are plain numpy/scipy: :func:`greedy_max_cover`, :func:`greedy_partial_cover`
(both with a Minoux lazy variant of identical output), :func:`random_max_cover`,
:func:`swap_local_search`; bounds: :func:`submodular_bound`, :func:`lagrangian_bound`,
:func:`decomposed_bound` (the budget dualised, the rest split into independent components),
:func:`lp_bound_max_cover`.
"""

from __future__ import annotations

from mobopt.instances.coverage_data import TARGET_RTOL, CoverageData, coverage_data  # noqa: F401
from mobopt.solvers.coverage.build import (  # noqa: F401
    _choose_backend,
    _combinatorial_bound,
    _conflict_block,
    _finish,
    _highs_lp,
    _matrix_max_cover,
    _matrix_partial_cover,
    _matrix_start,
    _MatrixModel,
    _max_cover_value,
    _model_nnz,
    _pad,
    _pyomo_start,
    _run_highspy,
    _run_pyomo,
    _stack_rows,
)
from mobopt.solvers.coverage.common import (  # noqa: F401
    CERTIFICATE_ITERATIONS,
    MAX_COVER_DEFAULT_OPTIONS,
    MAX_COVER_REDUCED_OPTIONS,
    STALL_STEPS,
    CoverOutcome,
    _closed,
    harmonic,
)
from mobopt.solvers.coverage.greedy import (  # noqa: F401
    _check_variant,
    _Greedy,
    _ratio,
    _ratios,
    _row_gain,
    greedy_max_cover,
    greedy_partial_cover,
    random_max_cover,
    submodular_bound,
)
from mobopt.solvers.coverage.lagrangian import (  # noqa: F401
    ACTIVE_MAX,
    ACTIVE_MIN_SITES,
    ACTIVE_PERIOD,
    ACTIVE_SHARE,
    ACTIVE_WIDTH,
    LAMBDA_RANGE,
    PRUNE_LIMIT,
    DecomposedBound,
    LagrangianBound,
    _conflict_rows,
    _first_distinct_rows,
    _greedy_repair,
    _lagrangian_rows,
    _Region,
    decomposed_bound,
    lagrangian_bound,
)
from mobopt.solvers.coverage.local_search import (  # noqa: F401
    _point_sites,
    swap_local_search,
)
from mobopt.solvers.coverage.reduction import (  # noqa: F401
    DECOMPOSE_KEEP_SHARE,
    DECOMPOSE_MIN_SECONDS,
    DECOMPOSE_MIN_SITES,
    _guided_greedy,
    _reduced_max_cover,
    _restrict,
    _start_outcome,
    lp_bound_max_cover,
    partial_cover_lower_bound,
    solve_max_cover,
    solve_partial_cover,
)

__all__ = [
    "CoverOutcome",
    "solve_max_cover",
    "solve_partial_cover",
    "greedy_max_cover",
    "greedy_partial_cover",
    "random_max_cover",
    "submodular_bound",
    "lp_bound_max_cover",
    "harmonic",
    "LagrangianBound",
    "lagrangian_bound",
    "swap_local_search",
    "CERTIFICATE_ITERATIONS",
    "DecomposedBound",
    "decomposed_bound",
]
