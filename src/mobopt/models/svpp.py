r"""Exact SVPP formulations: the compact MILP (Pyomo) and the fixed-order direction DP.

The builders only declare. :mod:`mobopt.solvers.svpp` solves the MILP with subtour cuts added
lazily (the ATSP separation on the aggregated arc values) and runs the DP vectorised; the plain
loops of :func:`fixed_order_dp` are the reference the tests compare the fast DP with.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np
import pyomo.environ as pyo

from mobopt.geometry.primitives import TWO_PI
from mobopt.instances.svpp import SvppInstance, arc_cost, reading_vec

__all__ = [
    "build_svpp_milp",
    "add_subtour_cut",
    "tour_values",
    "fixed_order_dp",
    "tangent_data",
    "SNAP",
]

SNAP = 1e-9
_FIRST = (0, 0, 1, 1)
_SECOND = (0, 1, 0, 1)


def _mod(x: float) -> float:
    m = math.fmod(x, TWO_PI)
    if m < 0:
        m += TWO_PI
    return 0.0 if (m < SNAP or m > TWO_PI - SNAP) else m


def tangent_data(inst: SvppInstance, routes: bool = False, slots=None):
    r"""The legs ``(i, j, q)`` (slot ``q`` of :meth:`SvppInstance.leg_slots`: with ``routes``
    every leg that can be part of an optimum, else the four legs of the direction pairs,
    ``q = p``) with their length and the angles
    :math:`\psi^{out} = (s_i\varphi^{out}) \bmod 2\pi` on the tail and
    :math:`\psi^{in} = (s_j\varphi^{in}) \bmod 2\pi` on the head (and, with a fixed start,
    the base's parts :math:`A_t` before and :math:`B_t` after :math:`X_0`)."""
    length, phi_out, phi_in = inst.leg_slots(routes) if slots is None else slots
    sd = inst.start_direction
    a0 = inst.start_angle
    T, L, psi_out, psi_in, A, B = [], {}, {}, {}, {}, {}
    for q in range(len(length)):
        si = 1 - 2 * _FIRST[q % 4]
        sj = 1 - 2 * _SECOND[q % 4]
        for i, j in zip(*np.nonzero(np.isfinite(length[q]))):
            i, j = int(i), int(j)
            if i == j:
                continue
            if sd is not None and ((i == 0 and si != sd) or (j == 0 and sj != sd)):
                continue
            key = (i, j, q)
            T.append(key)
            L[key] = float(length[q, i, j])
            po, pi = float(phi_out[q, i, j]), float(phi_in[q, i, j])
            psi_out[key] = _mod(si * po)
            psi_in[key] = _mod(sj * pi)
            if sd is not None:
                if i == 0:
                    A[key] = _mod(si * (po - a0))
                if j == 0:
                    B[key] = _mod(sj * (a0 - pi))
    return T, L, psi_out, psi_in, A, B


def transition_data(inst: SvppInstance, T, routes: bool = False, slots=None):
    r"""The transitions :math:`(i, j, k, p_{in}, p_{out})` through each circle :math:`j` (tangent
    :math:`(i,j,p_{in})` in, :math:`(j,k,p_{out})` out, same direction at :math:`j`, :math:`i\ne k`
    unless :math:`n=2`) with their reading-adjusted arc length on :math:`C_j`."""
    _, phi_out, phi_in = inst.leg_slots(routes) if slots is None else slots
    n = inst.n
    into = {j: [] for j in range(n)}
    out_of = {j: [] for j in range(n)}
    for i, j, p in T:
        into[j].append((i, p))
        out_of[i].append((j, p))
    keys, cin, cout, jj, dd = [], [], [], [], []
    for j in range(n):
        for i, pin in into[j]:
            for k, pout in out_of[j]:
                if _SECOND[pin % 4] != _FIRST[pout % 4] or (i == k and n > 2):
                    continue
                keys.append((i, j, k, pin, pout))
                cin.append(phi_in[pin, i, j])
                cout.append(phi_out[pout, j, k])
                jj.append(j)
                dd.append(_FIRST[pout % 4])
    jj = np.array(jj, dtype=np.int64)
    fixed = inst.start is not None
    cost = arc_cost(
        inst.R,
        inst.ell[jj],
        np.array(cin),
        np.array(cout),
        np.array(dd, dtype=np.int64),
        inst.start_angle if fixed else None,
        jj == 0,
    )
    return keys, {k: float(c) for k, c in zip(keys, cost)}


def build_svpp_milp(
    inst: SvppInstance,
    subsets: Iterable[Sequence[int]] = (),
    *,
    strengthen: bool = True,
    mtz: bool = False,
    formulation: str = "transition",
    symmetry: bool = True,
    routes: bool = False,
    slots=None,
) -> pyo.ConcreteModel:
    r"""The compact MILP of SVPP (periodic or fixed start), with a given family of subtour cuts.

    .. math::

       \begin{aligned}
       \min\;& \textstyle\sum_{t\in T} L_t x_t + \sum_{j\in V} a_j && && \text{(length)}\\
       \text{s.t. }& \textstyle\sum_{t\in\delta^+(i)} x_t = 1,\quad \sum_{t\in\delta^-(i)} x_t = 1
          && \forall i && \text{(out\_degree, in\_degree)}\\
       & \textstyle\sum_{t\in\delta^+(i):\,s^{tail}_t=+1} x_t = y_i = \sum_{t\in\delta^-(i):\,s^{head}_t=+1} x_t
          && \forall i && \text{(dir\_out, dir\_in)}\\
       & a_j = R\Bigl(\textstyle\sum_{t\in\delta^+(j)}\psi^{out}_t x_t - \sum_{t\in\delta^-(j)}\psi^{in}_t x_t\Bigr)
           + 2\pi R\, z_j && \forall j && \text{(arc)}\\
       & a_j \ge 0,\quad a_j \ge \ell_j && \forall j && \text{(arc\_nonneg, reading)}\\
       & \textstyle\sum_{i\in S}\sum_{j\in S}\sum_{p} x_{ijp} \le |S|-1 && \forall S\in\mathcal S && \text{(subtour)}\\
       & x\in\{0,1\}^T,\ y\in\{0,1\}^V,\ z\in\mathbb Z_{\ge 0}^V
       \end{aligned}

    :math:`T` holds the directed legs :math:`t=(i,j,p)` from :math:`C_i` to :math:`C_j` with
    direction pair :math:`p=(s_i,s_j)`: the direct tangent when it enters no other visiting circle
    and no obstacle, else the shortest heading-consistent route round them
    (:attr:`~mobopt.instances.svpp.SvppInstance.routes`); :math:`L_t` its length, :math:`\psi^{out}_t=(s_i\varphi^{out}_t)
    \bmod 2\pi` and :math:`\psi^{in}_t=(s_j\varphi^{in}_t)\bmod 2\pi` its tangent points' polar
    angles measured in the travel direction, :math:`y_i=1` when :math:`C_i` is travelled
    counter-clockwise. With exactly one tangent in and one out, :math:`R(\psi^{out}-\psi^{in})`
    is the arc up to a multiple of :math:`2\pi R`; the integer :math:`z_j` adds one turn when the
    arc wraps past angle 0 and the reading loops, so the least feasible :math:`a_j` is exactly
    the thesis's reading-adjusted arc :math:`a+2\pi R\max(0,\lceil(\ell_j-a)/2\pi R\rceil)`.

    Fixed start :math:`X_0` (polar angle :math:`\alpha_0` on the base, direction :math:`s_0`):
    :math:`y_0` is fixed, tangents with the other direction at the base are left out, and the
    base's arc is the part before :math:`X_0` plus the part after it,
    :math:`a_0 = R(\sum_{t\in\delta^+(0)}A_t x_t + \sum_{t\in\delta^-(0)}B_t x_t) + 2\pi R z_0`
    with :math:`A_t = (s_0(\varphi^{out}_t-\alpha_0))\bmod 2\pi`,
    :math:`B_t=(s_0(\alpha_0-\varphi^{in}_t))\bmod 2\pi` (exactly linear; :math:`z_0` counts loops).

    Strengthening (``strengthen``; all valid for every tour):

    .. math::

       \begin{aligned}
       & z_j \ge x_t + \textstyle\sum_{t'\in\delta^+(j):\,s_{t'}=s_t,\ \psi^{out}_{t'}<\psi^{in}_t} x_{t'} - 1
          && \forall t\in\delta^-(j) && \text{(wrap\_in)}\\
       & z_j \ge x_{t'} + \textstyle\sum_{t\in\delta^-(j):\,s_t=s_{t'},\ \psi^{in}_t>\psi^{out}_{t'}} x_t - 1
          && \forall t'\in\delta^+(j) && \text{(wrap\_out)}\\
       & \textstyle\sum_{i}\sum_{j}\sum_p (x_{ijp}+x_{jip}) \le 1 \text{ per pair } i<j,\ n\ge 3 && && \text{(two\_cycle)}\\
       & \textstyle\sum_j a_j \ge 2\pi R && && \text{(total\_turn)}
       \end{aligned}

    (wrap rows: an arrival and a departure on the same circle whose angles wrap force a turn
    past 0; total_turn: Fenchel, a closed curve turns by at least :math:`2\pi`, added only when
    every leg is a direct tangent: a routed leg does part of its turning round another element).

    ``formulation="transition"`` (the default, and what ``exact`` solves) replaces the arc rows
    by a continuous flow through every circle: for each transition :math:`\tau=(i,j,k,p_{in},
    p_{out})` (in by :math:`(i,j,p_{in})`, out by :math:`(j,k,p_{out})`, one direction at
    :math:`j`) a variable :math:`w_\tau\ge 0` of cost :math:`c_\tau`, the exact reading-adjusted
    arc on :math:`C_j` (or the base's split arc with a fixed start):

    .. math::

       \begin{aligned}
       \min\;& \textstyle\sum_t L_t x_t + \sum_\tau c_\tau w_\tau && && \text{(length)}\\
       & \textstyle\sum_{k,p_{out}} w_{ijkp_{in}p_{out}} = x_{ijp_{in}},\quad
         \sum_{i,p_{in}} w_{ijkp_{in}p_{out}} = x_{jkp_{out}} && \forall\text{ tangents} && \text{(flow\_in, flow\_out)}
       \end{aligned}

    with the degree, direction and subtour rows above (:math:`i\to j\to i` transitions are left
    out for :math:`n\ge 3`). For binary :math:`x` the flow rows force :math:`w` to the one
    transition used at each circle, so the models agree; the LP relaxation is far tighter, since
    the arc is priced exactly instead of through :math:`z_j`.

    ``symmetry`` (periodic start): :math:`y_0 = 1`. Reversing a tour flips every direction and
    gives the same curve backwards, and the leg set is closed under that reversal (a routed leg's
    reverse is the same route backwards), so some optimal tour rides the base counter-clockwise.

    ``mtz`` adds Miller–Tucker–Zemlin order rows on the aggregated arcs
    :math:`X_{ij}=\sum_p x_{ijp}`, :math:`u_i-u_j+(n-1)X_{ij}\le n-2`, :math:`1\le u_i\le n-1`
    (:math:`i,j\ne 0`), so the exported model is exact without cuts.

    ``routes``: :math:`T` holds every leg slot of :meth:`SvppInstance.leg_slots` (parallel legs
    per direction pair: every route that can be part of an optimum,
    :attr:`~mobopt.instances.svpp.SvppInstance.leg_options`); the model is then exact for the
    problem itself. The route slots are not paired up under reversal, so ``symmetry`` is not
    applied with more than four slots. ``slots`` overrides the leg table (a triple ``(length,
    phi_out, phi_in)`` of that layout, e.g. with the legs no better tour can use removed).

    Returns a ``ConcreteModel`` with ``T, x, y, z, arc, length`` and the rows named above;
    ``subtour`` is a ``ConstraintList`` (see :func:`add_subtour_cut`).
    """
    T, L, psi_out, psi_in, A, B = tangent_data(inst, routes, slots)
    if len((inst.leg_slots(routes) if slots is None else slots)[0]) > 4:
        symmetry = False
    n = inst.n
    R = inst.R
    fixed = inst.start is not None
    m = pyo.ConcreteModel(name=f"svpp-{inst.name}")
    m.V = pyo.Set(initialize=range(n), ordered=True)
    m.T = pyo.Set(initialize=T, dimen=3, ordered=True)
    out_of = {i: [] for i in range(n)}
    into = {i: [] for i in range(n)}
    for t in T:
        out_of[t[0]].append(t)
        into[t[1]].append(t)
    m.x = pyo.Var(m.T, within=pyo.Binary, bounds=(0, 1))
    m.y = pyo.Var(m.V, within=pyo.Binary, bounds=(0, 1))
    if formulation not in ("transition", "compact"):
        raise ValueError(f"formulation must be 'transition' or 'compact', got {formulation!r}")
    m.formulation = formulation
    zub = {j: int(math.ceil(float(inst.ell[j]) / (TWO_PI * R))) + 2 for j in range(n)}
    m.z = pyo.Var(m.V, within=pyo.NonNegativeIntegers, bounds=lambda m, j: (0, zub[j]))
    if fixed:
        m.y[0].fix(1 if inst.start_direction == 1 else 0)
    elif symmetry:
        m.y[0].fix(1)  # a tour reversed (every direction flipped) has the same length

    @m.Expression(m.V)
    def arc(m, j):
        if fixed and j == 0:
            return (
                R * (sum(A[t] * m.x[t] for t in out_of[0]) + sum(B[t] * m.x[t] for t in into[0]))
                + TWO_PI * R * m.z[0]
            )
        return (
            R
            * (
                sum(psi_out[t] * m.x[t] for t in out_of[j])
                - sum(psi_in[t] * m.x[t] for t in into[j])
            )
            + TWO_PI * R * m.z[j]
        )

    if formulation == "transition":
        keys, cost = transition_data(inst, T, routes, slots)
        m.W = pyo.Set(initialize=keys, dimen=5, ordered=True)
        m.w = pyo.Var(m.W, bounds=(0, 1))
        w_in = {t: [] for t in T}
        w_out = {t: [] for t in T}
        for key in keys:
            i, j, k, pin, pout = key
            w_in[(i, j, pin)].append(key)
            w_out[(j, k, pout)].append(key)

        @m.Constraint(m.T)
        def flow_in(m, i, j, p):
            return pyo.quicksum(m.w[key] for key in w_in[(i, j, p)]) == m.x[i, j, p]

        @m.Constraint(m.T)
        def flow_out(m, i, j, p):
            return pyo.quicksum(m.w[key] for key in w_out[(i, j, p)]) == m.x[i, j, p]

        @m.Objective(sense=pyo.minimize)
        def length(m):
            return pyo.quicksum(L[t] * m.x[t] for t in m.T) + pyo.quicksum(
                cost[key] * m.w[key] for key in m.W
            )
    else:

        @m.Objective(sense=pyo.minimize)
        def length(m):
            return pyo.quicksum(L[t] * m.x[t] for t in m.T) + pyo.quicksum(m.arc[j] for j in m.V)

    @m.Constraint(m.V)
    def out_degree(m, i):
        if not out_of[i]:
            return pyo.Constraint.Infeasible
        return pyo.quicksum(m.x[t] for t in out_of[i]) == 1

    @m.Constraint(m.V)
    def in_degree(m, i):
        if not into[i]:
            return pyo.Constraint.Infeasible
        return pyo.quicksum(m.x[t] for t in into[i]) == 1

    @m.Constraint(m.V)
    def dir_out(m, i):
        return pyo.quicksum(m.x[t] for t in out_of[i] if _FIRST[t[2] % 4] == 0) == m.y[i]

    @m.Constraint(m.V)
    def dir_in(m, i):
        return pyo.quicksum(m.x[t] for t in into[i] if _SECOND[t[2] % 4] == 0) == m.y[i]

    compact = formulation == "compact"

    @m.Constraint(m.V)
    def arc_nonneg(m, j):
        if not compact:
            return pyo.Constraint.Skip
        return m.arc[j] >= 0

    @m.Constraint(m.V)
    def reading(m, j):
        if inst.ell[j] <= 0 or not compact:
            return pyo.Constraint.Skip
        return m.arc[j] >= float(inst.ell[j])

    if strengthen and compact:
        wrap_in_rows = [t for t in T if not (fixed and t[1] == 0)]
        wrap_out_rows = [t for t in T if not (fixed and t[0] == 0)]

        @m.Constraint(wrap_in_rows)
        def wrap_in(m, i, j, p):
            t = (i, j, p)
            b = _SECOND[p % 4]
            w = [u for u in out_of[j] if _FIRST[u[2] % 4] == b and psi_out[u] < psi_in[t] - SNAP]
            if not w:
                return pyo.Constraint.Skip
            return m.z[j] >= m.x[t] + pyo.quicksum(m.x[u] for u in w) - 1

        @m.Constraint(wrap_out_rows)
        def wrap_out(m, i, j, p):
            t = (i, j, p)
            b = _FIRST[p % 4]
            w = [u for u in into[i] if _SECOND[u[2] % 4] == b and psi_in[u] > psi_out[t] + SNAP]
            if not w:
                return pyo.Constraint.Skip
            return m.z[i] >= m.x[t] + pyo.quicksum(m.x[u] for u in w) - 1

    if strengthen:
        pairs = [(i, j) for i in range(n) for j in range(i + 1, n)] if n >= 3 else []
        between = {}
        for t in T:
            between.setdefault((min(t[0], t[1]), max(t[0], t[1])), []).append(t)

        @m.Constraint(pairs)
        def two_cycle(m, i, j):
            ts = between.get((i, j), [])
            if not ts:
                return pyo.Constraint.Skip
            return pyo.quicksum(m.x[t] for t in ts) <= 1

        # Fenchel holds for the arcs on the circles only when no leg turns on its way (every leg
        # a direct tangent); a routed leg does part of the turning round another element
        direct_only = len(T) == 0 or (max(t[2] for t in T) < 4 and not inst.routes)

        @m.Constraint()
        def total_turn(m):
            if not direct_only:
                return pyo.Constraint.Skip
            if compact:
                return pyo.quicksum(m.arc[j] for j in m.V) >= TWO_PI * R
            return pyo.quicksum(cost[key] * m.w[key] for key in m.W) >= TWO_PI * R

    m.subtour = pyo.ConstraintList()
    for S in subsets:
        add_subtour_cut(m, S)
    if mtz and n >= 3:
        m.u = pyo.Var(range(1, n), bounds=(1, n - 1))
        agg = {}
        for t in T:
            agg.setdefault((t[0], t[1]), []).append(t)
        arcs = [(i, j) for (i, j) in agg if i != 0 and j != 0]

        @m.Constraint(arcs)
        def mtz_order(m, i, j):
            return m.u[i] - m.u[j] + (n - 1) * pyo.quicksum(m.x[t] for t in agg[(i, j)]) <= n - 2

    m._inst_name = inst.name
    return m


def add_subtour_cut(m: pyo.ConcreteModel, S: Iterable[int]) -> None:
    r"""Add :math:`\sum_{i,j\in S}\sum_p x_{ijp}\le|S|-1` to ``m.subtour``."""
    S = set(int(v) for v in S)
    terms = [m.x[t] for t in m.T if t[0] in S and t[1] in S]
    if terms:
        m.subtour.add(pyo.quicksum(terms) <= len(S) - 1)


def tour_values(
    inst: SvppInstance,
    order: Sequence[int],
    dirs: Sequence[int],
    slots: Sequence[int] | None = None,
) -> dict:
    """The MILP point of a tour: ``x`` (the used legs; slot ``slots[t]`` of leg t when given,
    then the model built with ``routes``), ``y`` and ``z``."""
    n = inst.n
    R = inst.R
    _, _, psi_out, psi_in, A, B = tangent_data(inst, slots is not None)
    d = {int(order[k]): (0 if dirs[k] == 1 else 1) for k in range(len(order))}
    x = {}
    used = []
    for k in range(len(order)):
        i, j = int(order[k]), int(order[(k + 1) % len(order)])
        t = (i, j, 2 * d[i] + d[j] if slots is None else int(slots[k]))
        x[t] = 1.0
        used.append(t)
    y = {i: 1.0 if d[i] == 0 else 0.0 for i in range(n)}
    w = [
        (used[k - 1][0], int(order[k]), used[k][1], used[k - 1][2], used[k][2])
        for k in range(len(order))
    ]
    z = {}
    for k in range(len(order)):
        j = int(order[k])
        tin, tout = used[k - 1], used[k]
        if inst.start is not None and j == 0:
            base = R * (A.get(tout, 0.0) + B.get(tin, 0.0))
        else:
            base = R * (psi_out.get(tout, 0.0) - psi_in.get(tin, 0.0))
        a = max(base, 0.0) if base >= -SNAP * max(R, 1.0) else base + TWO_PI * R
        total = float(reading_vec(a, inst.ell[j], R))
        z[j] = float(round((total - base) / (TWO_PI * R)))
    return {"x": x, "y": y, "z": z, "w": w}


def fixed_order_dp(inst: SvppInstance, order: Sequence[int]) -> tuple[float, list[int]]:
    r"""The direction choice for a fixed cyclic order (thesis Alg. "Shortest Path Search"), exact.

    For the order :math:`\sigma_0=0,\sigma_1,\dots,\sigma_{n-1}` let :math:`p_t=(s_{\sigma_t},
    s_{\sigma_{t+1}})` be the tangent pair of leg :math:`t` (indices mod n). The tour length is

    .. math::

       \sum_{t=0}^{n-1} \Bigl( L_t(p_t) + a_{\sigma_t}(p_{t-1}, p_t) \Bigr),

    with :math:`a_j(p_{in},p_{out})` the reading-adjusted arc on :math:`C_j` between the arrival
    point of tangent :math:`p_{in}` and the departure point of :math:`p_{out}` (:math:`+\infty`
    unless both give :math:`C_j` the same direction, or when a tangent is not clear). With the
    state :math:`p_t` (4 values) the recursion

    .. math::

       F_t(q, p) = \min_{p'} \bigl( F_{t-1}(q, p') + a_{\sigma_t}(p', p) + L_t(p) \bigr),\qquad
       F_0(q, p) = a_{0}(q, p) + L_0(p),

    over :math:`t=1..n-1` and the closure :math:`\min_q F_{n-1}(q, q)` give the optimum in
    :math:`O(16n)`; the choices are read back from the argmins. (The thesis's tree of
    :math:`2^{n-1}` paths is this DP with the state kept implicit.)

    This is the plain-loop reference (mobopt.solvers.svpp runs the same recursion vectorised).
    """
    t = inst.tangents
    R = inst.R
    n = len(order)
    o = [int(v) for v in order]
    sd = inst.start_direction
    a0 = inst.start_angle

    def arc(pos, pin, pout):
        if _SECOND[pin] != _FIRST[pout]:
            return math.inf
        j, prv, nxt = o[pos], o[pos - 1], o[(pos + 1) % n]
        s = 1 - 2 * _FIRST[pout]
        if pos == 0 and sd is not None and s != sd:
            return math.inf
        phi_in = float(t.phi_in[pin, prv, j])
        phi_out = float(t.phi_out[pout, j, nxt])
        if pos == 0 and sd is not None:
            a = R * (_mod(s * (phi_out - a0)) + _mod(s * (a0 - phi_in)))
        else:
            a = R * _mod(s * (phi_out - phi_in))
        return float(reading_vec(a, inst.ell[j], R))

    def leg(pos, p):
        return float(t.length[p, o[pos], o[(pos + 1) % n]])

    best, best_dirs = math.inf, []
    for q in range(4):
        F = {p: arc(0, q, p) + leg(0, p) for p in range(4)}
        back = []
        for pos in range(1, n):
            G, arg = {}, {}
            for p in range(4):
                vals = [(F[pp] + arc(pos, pp, p) + leg(pos, p), pp) for pp in range(4)]
                G[p], arg[p] = min(vals)
            F = G
            back.append(arg)
        if F[q] < best:
            best = F[q]
            pairs = [q]
            for arg in reversed(back):
                pairs.append(arg[pairs[-1]])
            pairs = pairs[::-1]  # p_0 .. p_{n-1}
            best_dirs = [1 - 2 * _FIRST[p] for p in pairs]
    return best, best_dirs
