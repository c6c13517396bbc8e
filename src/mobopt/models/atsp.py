r"""Exact ATSP formulations in Pyomo: Dantzig–Fulkerson–Johnson (DFJ) and Miller–Tucker–Zemlin (MTZ).

The builders only declare models. The DFJ model has exponentially many subtour-elimination
constraints, so it is built with a given family of subsets and :mod:`mobopt.solvers.atsp` adds
the violated ones lazily; MTZ is compact and is what ``mobopt export`` writes.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from mobopt.core.lazy import lazy_import
from mobopt.instances.atsp import AtspInstance

pyo = lazy_import("pyomo.environ")

__all__ = ["build_atsp_dfj", "build_atsp_mtz", "add_subtour_cut", "arcs_of"]


def arcs_of(inst: AtspInstance) -> list[tuple[int, int]]:
    """All arcs (i, j), i != j, in row-major order."""
    n = inst.n
    return [(i, j) for i in range(n) for j in range(n) if i != j]


def _base(inst: AtspInstance, name: str, *, relax: bool = False) -> pyo.ConcreteModel:
    m = pyo.ConcreteModel(name=name)
    n = inst.n
    c = inst.cost
    m.V = pyo.Set(initialize=range(n), ordered=True)
    m.A = pyo.Set(initialize=arcs_of(inst), dimen=2, ordered=True)
    m.c = pyo.Param(
        m.A, initialize={(i, j): float(c[i, j]) for (i, j) in m.A}, within=pyo.NonNegativeReals
    )
    m.x = pyo.Var(m.A, within=pyo.UnitInterval if relax else pyo.Binary)

    @m.Objective(sense=pyo.minimize)
    def length(m):
        return pyo.quicksum(m.c[a] * m.x[a] for a in m.A)

    @m.Constraint(m.V)
    def out_degree(m, i):
        return pyo.quicksum(m.x[i, j] for j in m.V if j != i) == 1

    @m.Constraint(m.V)
    def in_degree(m, j):
        return pyo.quicksum(m.x[i, j] for i in m.V if i != j) == 1

    return m


def build_atsp_dfj(
    inst: AtspInstance, subsets: Iterable[Sequence[int]] = (), *, relax: bool = False
) -> pyo.ConcreteModel:
    r"""Dantzig–Fulkerson–Johnson model of the ATSP, with a given family of subtour cuts.

    .. math::

       \begin{aligned}
       \min\;& \textstyle\sum_{(i,j)\in A} c_{ij}\,x_{ij} && && \text{(length)}\\
       \text{s.t. }& \textstyle\sum_{j\ne i} x_{ij} = 1 && \forall i\in V && \text{(out\_degree)}\\
       & \textstyle\sum_{i\ne j} x_{ij} = 1 && \forall j\in V && \text{(in\_degree)}\\
       & \textstyle\sum_{i\in S}\sum_{j\in S\setminus\{i\}} x_{ij} \le |S|-1
           && \forall S\in\mathcal S && \text{(subtour)}\\
       & x\in\{0,1\}^{A}
       \end{aligned}

    where :math:`V=\{0,\dots,n-1\}` are the cities, :math:`A=\{(i,j)\in V^2: i\ne j\}` the arcs,
    :math:`c_{ij}\ge 0` the cost of arc :math:`i\to j`, :math:`x_{ij}=1` when the tour uses it, and
    :math:`\mathcal S` the family of subsets given in ``subsets``. With :math:`\mathcal S` equal to
    every :math:`S` with :math:`2\le|S|\le n-1` the model is exact; with
    :math:`\mathcal S=\emptyset` it is the assignment relaxation (a cycle cover). Under the degree
    equations, (subtour) for :math:`S` is equivalent to
    :math:`x(\delta^+(S))\ge 1` and to (subtour) for :math:`V\setminus S`, so a solver may always
    write the smaller side.

    Parameters
    ----------
    inst : AtspInstance
    subsets : iterable of sequences of cities
        The family :math:`\mathcal S` (each with 2 <= \|S\| <= n - 1).
    relax : bool
        Declare :math:`x\in[0,1]^A` (the subtour LP when :math:`\mathcal S` is complete).

    Returns
    -------
    pyomo.environ.ConcreteModel
        Components ``x, length, out_degree, in_degree, subtour`` (indexed by the position of the
        subset in ``subsets``) and ``S`` (that family, as tuples).

    Notes
    -----
    ``exact`` in :mod:`mobopt.solvers.atsp` solves this model by a cut loop: start from
    :math:`\mathcal S=\emptyset`, separate violated (subtour) constraints (strongly connected
    components of the support; a minimum cut for fractional points; every cycle of every integer
    solution), re-solve. For speed it builds the same rows in matrix form for highspy; the method
    ``dfj-pyomo`` runs the loop on this Pyomo model and a test checks both reach the same optima.
    Thesis ch. 4 (SVPP, step 1) solves this ATSP with the Frieze–Galbiati–Maffioli heuristic.

    References
    ----------
    .. [1] Dantzig, G., R. Fulkerson, and S. Johnson. 1954. "Solution of a Large-Scale
       Traveling-Salesman Problem." Journal of the Operations Research Society of America 2 (4):
       393-410. doi:10.1287/opre.2.4.393
    .. [2] Fischetti, M., A. Lodi, and P. Toth. 2002. "Exact Methods for the Asymmetric
       Traveling Salesman Problem." In The Traveling Salesman Problem and Its Variations,
       169-205. doi:10.1007/0-306-48213-4_4
    """
    m = _base(inst, f"atsp_dfj_{inst.name}", relax=relax)
    n = inst.n
    fam = []
    for s in subsets:
        S = tuple(sorted({int(v) for v in s}))
        if not 2 <= len(S) <= n - 1:
            raise ValueError(f"a subtour subset needs 2..{n - 1} cities, got {len(S)}")
        if S[0] < 0 or S[-1] >= n:
            raise ValueError(f"subset {S} has cities outside 0..{n - 1}")
        fam.append(S)
    m.S = fam
    m.K = pyo.Set(initialize=range(len(fam)), ordered=True)

    @m.Constraint(m.K)
    def subtour(m, k):
        S = m.S[k]
        return pyo.quicksum(m.x[i, j] for i in S for j in S if i != j) <= len(S) - 1

    return m


def add_subtour_cut(m: pyo.ConcreteModel, subset: Sequence[int]) -> None:
    """Append one (subtour) row for ``subset`` to a model from :func:`build_atsp_dfj`."""
    S = tuple(sorted({int(v) for v in subset}))
    k = len(m.S)
    m.S.append(S)
    m.K.add(k)
    m.subtour.add(k, pyo.quicksum(m.x[i, j] for i in S for j in S if i != j) <= len(S) - 1)


def build_atsp_mtz(inst: AtspInstance) -> pyo.ConcreteModel:
    r"""Miller–Tucker–Zemlin model of the ATSP (compact; for teaching and small n).

    .. math::

       \begin{aligned}
       \min\;& \textstyle\sum_{(i,j)\in A} c_{ij}\,x_{ij} && && \text{(length)}\\
       \text{s.t. }& \textstyle\sum_{j\ne i} x_{ij} = 1 && \forall i\in V && \text{(out\_degree)}\\
       & \textstyle\sum_{i\ne j} x_{ij} = 1 && \forall j\in V && \text{(in\_degree)}\\
       & u_i - u_j + (n-1)\,x_{ij} \le n-2 && \forall (i,j)\in A,\ i,j\ne 0 && \text{(order)}\\
       & 1\le u_i\le n-1 && \forall i\in V\setminus\{0\}\\
       & x\in\{0,1\}^{A}
       \end{aligned}

    with :math:`V, A, c, x` as in :func:`build_atsp_dfj` and :math:`u_i` the position of city
    :math:`i` in the tour that starts at city 0. (order) forces :math:`u_j\ge u_i+1` on every used
    arc not touching city 0, so every cycle passes through city 0: there is one tour.

    Parameters
    ----------
    inst : AtspInstance

    Returns
    -------
    pyomo.environ.ConcreteModel
        Components ``x, u, length, out_degree, in_degree, order``.

    Notes
    -----
    :math:`n^2` rows instead of :math:`2^n`, but its LP relaxation is much weaker than the
    subtour LP, so branch and bound works far harder: on this kind of machine ftv70 took over a
    minute where the DFJ cut loop took seconds (``docs/benchmarks/atsp.md``). This is the model ``mobopt export``
    writes, since it is exact on its own.

    References
    ----------
    .. [1] Miller, C. E., A. W. Tucker, and R. A. Zemlin. 1960. "Integer Programming Formulation of
       Traveling Salesman Problems." Journal of the ACM 7 (4): 326-329. doi:10.1145/321043.321046
    """
    m = _base(inst, f"atsp_mtz_{inst.name}")
    n = inst.n
    m.W = pyo.Set(initialize=range(1, n), ordered=True)
    m.u = pyo.Var(m.W, bounds=(1, max(1, n - 1)))
    m.A1 = pyo.Set(
        initialize=[(i, j) for (i, j) in m.A if i != 0 and j != 0], dimen=2, ordered=True
    )

    @m.Constraint(m.A1)
    def order(m, i, j):
        return m.u[i] - m.u[j] + (n - 1) * m.x[i, j] <= n - 2

    return m
