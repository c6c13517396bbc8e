r"""ATSP methods: the DFJ cut loop (``exact``), MTZ, the thesis's FGM heuristic, patching,
nearest neighbour, direction-preserving local search, lower bounds, and optional peers.

Modules
-------
``common``        tour helpers, the Result builder, the brute force for tiny instances
``heuristics``    assignment, Karp patching, nearest neighbour, FGM (and their methods)
``local_search``  the full segment-swap neighbourhood (vectorised) and the ``local-search`` method
``or_opt``        Or-3opt with neighbour lists and don't-look bits, iterated by double-bridge kicks
``separation``    subtour separation (strong components, Stoer-Wagner minimum cuts)
``dfj``           the DFJ model on one highspy object and the cut loop that drives it
``exact``         the exact methods ``exact``, ``dfj-pyomo``, ``mtz``; subtour LP bound; model hooks
``peers``         OR-Tools and elkai (LKH-3), benchmark peers only

Everything public is re-exported here: ``from mobopt.solvers import atsp as S; S.fgm_tour``.

Which path ``exact`` takes
--------------------------
``exact`` builds the DFJ model of :func:`mobopt.models.atsp.build_atsp_dfj` *in matrix form* for
highspy (one column per arc, the degree rows, then subtour rows as they are separated), because a
cut loop re-solves the same model dozens of times and rebuilding it through Pyomo each time costs
more than the solves. ``dfj-pyomo`` runs the same loop on the declared Pyomo model (integer cuts
only, no arc fixing); ``tests/test_atsp_exact.py`` checks that both, and ``mtz``, reach the same
optima.

Never trusting the solver
-------------------------
Every tour that comes out of HiGHS is rebuilt from the arc values, checked to be a permutation
and re-measured on the matrix; the solver's objective value is used only as a lower bound. The
final status is ``optimal`` only when the evaluator's length of the returned tour equals the proven
bound. (``docs/problems/atsp.md`` records highspy 1.16 reporting a wrong "optimal" tour when arcs had been
fixed to 0 and a starting solution was passed in the same solve; here a MIP start is passed only
when none of its arcs is fixed, and the answer is checked either way.)
"""

from __future__ import annotations

from .common import normalise_tour
from .dfj import DfjCutLoop, DfjModel
from .exact import (
    dfj_pyomo_atsp,
    export_model,
    formulation_builders,
    mtz_atsp,
    solve_atsp,
    subtour_lp_bound,
)
from .heuristics import (
    assignment,
    assignment_bound,
    fgm_atsp,
    fgm_tour,
    karp_patch,
    nearest_neighbour_atsp,
    nearest_neighbour_tour,
    patching_atsp,
    patching_tour,
)
from .local_search import (
    OrientedLocalSearch,
    iterated_local_search_tour,
    local_search_atsp,
    local_search_tour,
)
from .or_opt import Or3opt, or_opt_ils, or_opt_tour
from .peers import elkai_atsp, installed, ortools_atsp
from .separation import arc_index, separate_subtours

__all__ = [
    "assignment",
    "assignment_bound",
    "subtour_lp_bound",
    "nearest_neighbour_tour",
    "patching_tour",
    "karp_patch",
    "fgm_tour",
    "OrientedLocalSearch",
    "local_search_tour",
    "iterated_local_search_tour",
    "solve_atsp",
    "dfj_pyomo_atsp",
    "mtz_atsp",
    "fgm_atsp",
    "patching_atsp",
    "nearest_neighbour_atsp",
    "local_search_atsp",
    "ortools_atsp",
    "elkai_atsp",
    "normalise_tour",
    "separate_subtours",
    "arc_index",
    "DfjCutLoop",
    "DfjModel",
    "export_model",
    "formulation_builders",
    "installed",
    "Or3opt",
    "or_opt_tour",
    "or_opt_ils",
]
