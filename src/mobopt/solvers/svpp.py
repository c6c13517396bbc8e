r"""SVPP methods: the direction DP for a fixed order, the thesis pipeline, order local search,
Held–Karp, brute force, the compact MILP with lazy subtour cuts, and the lower bound.

Notation. Circles :math:`0..n-1` (0 the base), directions :math:`s_i\in\{+1,-1\}` (index
:math:`d = 0` for +1, 1 for −1). A *leg* :math:`i\to j` uses one of four directed tangents,
indexed by the pair :math:`p = 2 d_i + d_j` (:data:`~mobopt.geometry.tangents.DIRECTION_PAIRS`
order). The arc on circle :math:`j`, entered by a tangent ending at polar angle
:math:`\varphi^{in}` and left by one starting at :math:`\varphi^{out}`, is
:math:`a = R\,((s_j(\varphi^{out}-\varphi^{in}))\bmod 2\pi)`, then the reading rule adds whole
loops until :math:`a\ge\ell_j`. With a fixed start :math:`X_0` at polar angle :math:`\alpha_0` on
the base the base's arc is the part before :math:`X_0` plus the part after it,
:math:`R((s(\varphi^{out}-\alpha_0))\bmod 2\pi + (s(\alpha_0-\varphi^{in}))\bmod 2\pi)`, and
:math:`s_0` is the start heading's direction.

Legs: the direct tangent of a direction pair when it is clear, else the shortest heading-consistent
route round the blocking circles and obstacles (:attr:`SvppInstance.routes`). The exact methods
are exact for that leg set.

Every method here returns the order and directions; the path pieces are rebuilt from them by
:func:`build_path` with the same arithmetic, and :func:`mobopt.api.solve` hands the path to the
independent evaluator.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from mobopt.core.errors import InstanceError
from mobopt.core.results import Result, Status, Stop
from mobopt.geometry import Arc, Line, path_to_json
from mobopt.geometry.primitives import TWO_PI
from mobopt.instances.svpp import ANGLE_SNAP, OPTIONS_MAX_N, SvppInstance, arc_cost, reading_vec
from mobopt.instances.svpp import mod_angle as _mod

__all__ = [
    "Sub",
    "sub_arrays",
    "dp_order",
    "dp_batch",
    "build_path",
    "solution_of",
    "thesis_matrix",
    "thesis_order",
    "local_search_order",
    "held_karp",
    "brute_force",
    "lower_bound",
    "svpp_thesis",
    "svpp_thesis_exact_order",
    "svpp_local_search",
    "svpp_held_karp",
    "svpp_brute_force",
    "svpp_exact",
    "export_model",
    "formulation_builders",
    "ANGLE_SNAP",
]

PROBLEM = "svpp"
#: Wall-clock cap of the exact TSP inside the heuristics' lower bound (its proven bound is used).
BOUND_SECONDS = 10.0
#: Up to this many circles the heuristics' arc-share bound lists every leg (and the order's DP
#: chooses among all routes); beyond, only the legs to the ARC_BOUND_NEAR nearest circles.
ROUTE_POLISH_MAX_N = 15
ARC_BOUND_NEAR = 10
#: Up to this many circles ``exact`` first solves the arc-share LP bound and drops the legs no
#: tour shorter than the incumbent can use (reduced-cost fixing) before building the MILP.
PRUNE_MAX_N = 60
_FIRST = np.array([0, 0, 1, 1])  # direction index of the tail in pair p
_SECOND = np.array([0, 1, 0, 1])  # direction index of the head in pair p
_SIGN = np.array([1.0, -1.0])
COMPAT = _SECOND[:, None] == _FIRST[None, :]  # (pin, pout): the head of pin is the tail of pout


# ---------------------------------------------------------------------------------------------
# arrays of a node subset


class Sub:
    """Tangent data restricted to ``nodes`` (parent indices, ``nodes[0] = 0`` the base)."""

    def __init__(
        self, inst: SvppInstance, nodes: Sequence[int] | None = None, *, routes: bool = False
    ):
        nodes = list(range(inst.n)) if nodes is None else [int(v) for v in nodes]
        if nodes[0] != 0:
            raise ValueError("a node subset must start with the base (index 0)")
        self.inst = inst
        self.nodes = np.array(nodes, dtype=np.int64)
        Lt, po, pi = leg_table(inst, routes)
        ix = np.ix_(range(len(Lt)), self.nodes, self.nodes)
        self.L = Lt[ix]
        self.phi_out = po[ix]
        self.phi_in = pi[ix]
        self.Q = len(Lt)
        self.ell = inst.ell[self.nodes]
        self.R = inst.R
        self.m = len(nodes)
        self.start_dir = None if inst.start is None else (0 if inst.start_direction == 1 else 1)
        self.alpha0 = inst.start_angle

    def arc(self, j, phi_in, phi_out, d):
        """Reading-adjusted arc on local circle ``j`` (array-broadcast), direction index ``d``."""
        return arc_cost(
            self.R,
            self.ell[j],
            phi_in,
            phi_out,
            d,
            self.alpha0 if self.start_dir is not None else None,
            np.asarray(j) == 0,
        )


def sub_arrays(inst, nodes=None) -> Sub:
    return Sub(inst, nodes)


def leg_table(inst: SvppInstance, routes: bool = True):
    r"""``(length, phi_out, phi_in)`` of shape (Q, n, n) over leg *slots*: with ``routes`` and
    n <= :data:`~mobopt.instances.svpp.OPTIONS_MAX_N` every leg that can be part of an optimum
    (:attr:`SvppInstance.leg_options`, slot ``q`` = option ``q // 4`` of direction pair
    ``q % 4``); otherwise the four legs of :attr:`SvppInstance.tangents` (Q = 4)."""
    return inst.leg_slots(routes)


def routes_complete(inst: SvppInstance) -> bool:
    """Whether :func:`leg_table` holds every leg that can be part of an optimum (the exact
    methods are then exact for the problem itself)."""
    return inst.leg_options is not None


def _slot_dirs(Q):
    q = np.arange(Q) % 4
    return _FIRST[q], _SECOND[q]


# ---------------------------------------------------------------------------------------------
# the fixed-order direction DP


def _transitions(R, ell, L, phi_out, phi_in, start_dir, alpha0, pairs=None):
    r"""Step costs ``T[..., t, pin, pout]`` = arc on the t-th circle between leg t-1 (pair pin)
    and leg t (pair pout), plus the length of leg t. ``L, phi_*`` have shape (4, ..., n) (leg t
    from position t to t+1 mod n); ``ell`` (..., n)."""
    Q = L.shape[0]
    first, second = _slot_dirs(Q) if pairs is None else (_FIRST[pairs], _SECOND[pairs])
    compat = second[:, None] == first[None, :]
    Lp = np.moveaxis(L, 0, -1)  # (..., n, Q)
    po = np.moveaxis(phi_out, 0, -1)
    pi = np.moveaxis(np.roll(phi_in, 1, axis=-1), 0, -1)  # leg t-1 arrives at position t
    d = first[None, :]  # direction of circle t = tail of pout
    s = _SIGN[d]
    a = R * _mod(s * (po[..., None, :] - pi[..., :, None]))  # (..., n, 4, 4)
    if alpha0 is not None:
        fixed = R * (
            _mod(s * (po[..., 0:1, None, :] - alpha0)) + _mod(s * (alpha0 - pi[..., 0:1, :, None]))
        )
        a[..., 0:1, :, :] = fixed
    T = reading_vec(a, ell[..., None, None], R) + Lp[..., None, :]
    T = np.where(compat, T, np.inf)
    if start_dir is not None:
        bad = first != start_dir
        T[..., 0, :, bad] = np.inf
    return T


def _cycle_dp(T, backtrack=True):
    r"""Min-plus product of the cyclic chain ``T[..., 0] ⊗ ... ⊗ T[..., n-1]``; minimum trace.

    Returns ``cost (...)`` and, with ``backtrack``, the pairs ``p[..., t]`` of leg t. Short chains
    run left to right (vectorised over the leading batch axes); long ones (n > 64) as a balanced
    tree of 4 x 4 min-plus products, vectorised over each level, and the states are read back top
    down (the middle state of every product is kept).
    """
    n = T.shape[-3]
    if n > 64:
        return _cycle_dp_tree(T, backtrack)
    M = T[..., 0, :, :]
    args = []
    for t in range(1, n):
        X = M[..., :, :, None] + T[..., t, None, :, :]
        if backtrack:
            args.append(X.argmin(axis=-2))
        M = X.min(axis=-2)
    diag = np.diagonal(M, axis1=-2, axis2=-1)
    cost = diag.min(axis=-1)
    if not backtrack:
        return cost, None
    p_last = diag.argmin(axis=-1)
    pairs = np.zeros(T.shape[:-3] + (n,), dtype=np.int64)
    pairs[..., n - 1] = p_last
    first = p_last
    cur = p_last
    for t in range(n - 1, 0, -1):
        prev = np.take_along_axis(
            np.take_along_axis(args[t - 1], first[..., None, None], axis=-2)[..., 0, :],
            cur[..., None],
            axis=-1,
        )[..., 0]
        pairs[..., t - 1] = prev
        cur = prev
    return cost, pairs


def _cycle_dp_tree(T, backtrack=True):
    lead = T.shape[:-3]
    n = T.shape[-3]
    size = 1 << (n - 1).bit_length()
    Q = T.shape[-1]
    eye = np.full((Q, Q), np.inf)
    np.fill_diagonal(eye, 0.0)
    P = np.concatenate([T, np.broadcast_to(eye, lead + (size - n, Q, Q))], axis=-3)
    args = []
    while P.shape[-3] > 1:
        X = P[..., 0::2, :, :, None] + P[..., 1::2, None, :, :]  # (..., m, a, b, c)
        if backtrack:
            args.append(X.argmin(axis=-2))
        P = X.min(axis=-2)
    diag = np.diagonal(P[..., 0, :, :], axis1=-2, axis2=-1)
    cost = diag.min(axis=-1)
    if not backtrack:
        return cost, None
    q = diag.argmin(axis=-1)
    ins = q[..., None]
    outs = q[..., None]
    for arg in reversed(args):
        flat = arg.reshape(arg.shape[:-2] + (Q * Q,))
        mid = np.take_along_axis(flat, (ins * Q + outs)[..., None], axis=-1)[..., 0]
        new_in = np.stack([ins, mid], axis=-1).reshape(lead + (-1,))
        new_out = np.stack([mid, outs], axis=-1).reshape(lead + (-1,))
        ins, outs = new_in, new_out
    return cost, outs[..., :n].astype(np.int64)


def _leg_arrays(inst: SvppInstance, order: np.ndarray):
    """(L, phi_out, phi_in) of shape (4, n) for the legs of ``order`` (parent indices)."""
    nxt = np.roll(order, -1)
    if inst.n <= 600:
        t = inst.tangents
        return t.length[:, order, nxt], t.phi_out[:, order, nxt], t.phi_in[:, order, nxt], None
    legs = inst.legs(order, nxt)
    return legs.length, legs.phi_out, legs.phi_in, legs


def dp_order(inst: SvppInstance, order: Sequence[int]) -> tuple[float, list[int]]:
    r"""Exact direction choice for a fixed cyclic ``order`` (parent indices, base first).

    The thesis's Algorithm "Shortest Path Search" as a 4-state DP: the state is the tangent
    (pair of directions) of the current leg; a step adds the arc on the next circle (which
    depends on both neighbouring tangents) and the next tangent. Closing the cycle: the minimum
    over the 4 states of the diagonal of the min-plus product. O(16 n).

    Legs come from the all-pairs cache (routes round blocking elements included) up to 600
    circles; beyond, from :meth:`SvppInstance.legs` (direct tangents only, O(n log n)).

    Returns the length (``inf`` if no direction choice has clear legs) and the directions
    (+1/-1 per position).
    """
    order = np.asarray(order, dtype=np.int64)
    if len(order) == 1:
        return float(max(TWO_PI * inst.R, inst.ell[0])), [1 if inst.start_direction != -1 else -1]
    L, po, pi, _ = _leg_arrays(inst, order)
    T = _transitions(inst.R, inst.ell[order], L, po, pi, _start_dir(inst), inst.start_angle)
    cost, pairs = _cycle_dp(T)
    cost = float(cost)
    if not math.isfinite(cost):
        return math.inf, []
    dirs = [int(_SIGN[_FIRST[p]]) for p in pairs]
    return cost, dirs


def _start_dir(inst):
    return None if inst.start is None else (0 if inst.start_direction == 1 else 1)


def dp_order_routes(inst: SvppInstance, order: Sequence[int]) -> tuple[float, list[int], list[int]]:
    r"""As :func:`dp_order` over every leg slot of :func:`leg_table` (all the routes that can be
    part of an optimum): the state is the slot of the current leg (Q = 4K values), so directions
    and routes are chosen together, exactly. Returns the length, the directions and the slot of
    every leg (leg t from position t to t+1)."""
    order = np.asarray(order, dtype=np.int64)
    if len(order) == 1:
        c, d = dp_order(inst, order)
        return c, d, []
    Lt, po_t, pi_t = leg_table(inst, True)
    nxt = np.roll(order, -1)
    L, po, pi = Lt[:, order, nxt], po_t[:, order, nxt], pi_t[:, order, nxt]
    # drop slots no leg of this order uses (fewer DP states)
    used = np.flatnonzero(np.isfinite(L).any(axis=1) | (np.arange(len(L)) < 4))
    T = _transitions(
        inst.R,
        inst.ell[order],
        L[used],
        po[used],
        pi[used],
        _start_dir(inst),
        inst.start_angle,
        pairs=used % 4,
    )
    cost, pairs = _cycle_dp(T)
    cost = float(cost)
    if not math.isfinite(cost):
        return math.inf, [], []
    slots = [int(used[p]) for p in pairs]
    dirs = [int(_SIGN[_FIRST[q % 4]]) for q in slots]
    return cost, dirs, slots


def dp_batch(inst: SvppInstance, orders: np.ndarray, chunk: int = 2048) -> np.ndarray:
    """DP lengths of many orders at once (B, n) -> (B,), vectorised over the batch."""
    orders = np.asarray(orders, dtype=np.int64)
    t = inst.tangents
    out = np.empty(len(orders))
    sd, a0 = _start_dir(inst), inst.start_angle
    for lo in range(0, len(orders), chunk):
        o = orders[lo : lo + chunk]
        nx = np.roll(o, -1, axis=1)
        T = _transitions(
            inst.R, inst.ell[o], t.length[:, o, nx], t.phi_out[:, o, nx], t.phi_in[:, o, nx], sd, a0
        )
        out[lo : lo + chunk] = _cycle_dp(T, backtrack=False)[0]
    return out


def tour_cost(
    inst: SvppInstance,
    order: Sequence[int],
    dirs: Sequence[int],
    slots: Sequence[int] | None = None,
) -> float:
    """Length of the tour with the given order and directions (the sum the DP minimises); with
    ``slots``, leg t uses slot ``slots[t]`` of :func:`leg_table`."""
    order = np.asarray(order, dtype=np.int64)
    d = np.array([0 if s == 1 else 1 for s in dirs])
    if len(order) == 1:
        return dp_order(inst, order)[0]
    if slots is not None:
        Lt, po_t, pi_t = leg_table(inst, True)
        nx = np.roll(order, -1)
        L, po, pi = Lt[:, order, nx], po_t[:, order, nx], pi_t[:, order, nx]
        p = np.asarray(slots, dtype=np.int64)
    else:
        L, po, pi, _ = _leg_arrays(inst, order)
        p = 2 * d + np.roll(d, -1)
    T = _transitions(inst.R, inst.ell[order], L, po, pi, _start_dir(inst), inst.start_angle)
    n = len(order)
    return float(sum(T[t, p[t - 1], p[t]] for t in range(n)))


# ---------------------------------------------------------------------------------------------
# path pieces


def build_path(
    inst: SvppInstance,
    order: Sequence[int],
    dirs: Sequence[int],
    slots: Sequence[int] | None = None,
) -> list:
    r"""The pieces of the tour: for each circle the (reading-adjusted) arc, then the leg to the
    next (slot ``slots[t]`` of :func:`leg_table` when given, else the leg of the direction pair).
    Periodic: starts with the base's arc; fixed start: starts at :math:`X_0`, the base's loops
    (if any) come first, and the path ends at :math:`X_0`."""
    order = np.asarray(order, dtype=np.int64)
    c = inst.centers
    R = inst.R
    n = len(order)
    d = np.array([0 if s == 1 else 1 for s in dirs])
    if n == 1:
        a0 = inst.start_angle if inst.start is not None else 0.0
        total = float(reading_vec(TWO_PI * R, inst.ell[0], R))
        return [Arc(tuple(c[0]), R, a0, dirs[0] * total / R)]
    nxt = np.roll(order, -1)
    p = 2 * d + np.roll(d, -1)
    if slots is not None and any(int(q) >= 4 for q in slots):
        q = np.asarray(slots, dtype=np.int64)
        Lt, po_t, pi_t = leg_table(inst, True)
        po, pi = po_t[q, order, nxt], pi_t[q, order, nxt]
        legs = [inst.option_pieces(int(q[t]), int(order[t]), int(nxt[t])) for t in range(n)]
        return _assemble(inst, order, d, po, pi, lambda t: legs[t])
    if inst.n <= 600:
        tg = inst.tangents
        P1, P2 = tg.start[p, order, nxt], tg.end[p, order, nxt]
        po, pi = tg.phi_out[p, order, nxt], tg.phi_in[p, order, nxt]
        routes = inst.routes
    else:
        legs = inst.legs(order, nxt)
        cols = np.arange(n)
        P1, P2 = legs.start[p, cols], legs.end[p, cols]
        po, pi = legs.phi_out[p, cols], legs.phi_in[p, cols]
        routes = {}

    def leg_pieces(t):
        key = (int(p[t]), int(order[t]), int(nxt[t]))
        if key in routes:
            return inst.route_pieces(key)
        if float(np.hypot(*(P2[t] - P1[t]))) > 0:
            return [Line(tuple(P1[t]), tuple(P2[t]))]
        return []

    return _assemble(inst, order, d, po, pi, leg_pieces)


def _assemble(inst, order, d, po, pi, leg_pieces) -> list:
    """Arcs on the circles of ``order`` between the legs' end angles, the legs in between."""
    c = inst.centers
    R = inst.R
    n = len(order)
    tail = None
    pieces = []
    for t in range(n):
        j = int(order[t])
        s = 1 if d[t] == 0 else -1
        arr = float(pi[t - 1])
        dep = float(po[t])
        if t == 0 and inst.start is not None:
            al = inst.start_angle
            a1 = float(_mod(s * (dep - al)))
            a2 = float(_mod(s * (al - arr)))
            total = float(reading_vec(R * (a1 + a2), inst.ell[j], R))
            loops = round((total - R * (a1 + a2)) / (TWO_PI * R))
            sweep1 = s * (a1 + TWO_PI * loops)
            if abs(sweep1) > 0:
                pieces.append(Arc(tuple(c[j]), R, al, sweep1))
            tail = Arc(tuple(c[j]), R, arr, s * a2) if a2 > 0 else None
        else:
            a = float(_mod(s * (dep - arr)))
            total = float(reading_vec(R * a, inst.ell[j], R))
            loops = round((total - R * a) / (TWO_PI * R))
            sweep = s * (a + TWO_PI * loops)
            if abs(sweep) > 0:
                pieces.append(Arc(tuple(c[j]), R, arr, sweep))
        pieces.extend(leg_pieces(t))
    if inst.start is not None and tail is not None:
        pieces.append(tail)
    return pieces


def solution_of(
    inst: SvppInstance,
    order: Sequence[int],
    dirs: Sequence[int],
    slots: Sequence[int] | None = None,
) -> dict:
    """The CONTRACT solution of a tour (order of parent indices, directions, leg slots)."""
    pieces = build_path(inst, order, dirs, slots)
    length = float(sum(p.length for p in pieces))
    return {
        "order": [inst.ids[int(i)] for i in order],
        "directions": [int(s) for s in dirs],
        "length": length,
        "path": path_to_json(pieces),
    }


def _result(
    inst,
    method,
    status,
    stop,
    tour,
    bound,
    t0,
    *,
    params=None,
    metrics=None,
    message="",
    solver="mobopt",
    version="",
) -> Result:
    solution = objective = None
    if tour is not None:
        solution = solution_of(inst, *tour)
        objective = solution["length"]
    elif status in (Status.OPTIMAL, Status.FEASIBLE):
        status = Status.NO_SOLUTION
    if bound is not None and objective is not None and bound > objective * (1 + 1e-9) + 1e-9:
        message = (
            message + "; " if message else ""
        ) + f"bound {bound} above the tour length {objective}: dropped"
        bound = None
        if status == Status.OPTIMAL:
            status = Status.FEASIBLE
    return Result(
        inst.problem,
        inst.name,
        method,
        status,
        stop,
        objective,
        bound,
        solution,
        time.perf_counter() - t0,
        sense="min",
        solver=solver,
        solver_version=version,
        params=dict(params or {}),
        metrics=dict(metrics or {}),
        message=message,
    )


# ---------------------------------------------------------------------------------------------
# the thesis pipeline


def thesis_matrix(inst: SvppInstance, nodes: Sequence[int] | None = None) -> np.ndarray:
    r"""The thesis's ATSP costs: :math:`c_{ij}` = mean length of the clear tangents from
    :math:`C_i` to :math:`C_j` plus :math:`\ell_j` (a pair without a clear tangent costs ten times
    the largest finite cost)."""
    S = Sub(inst, nodes)
    L = S.L
    fin = np.isfinite(L)
    cnt = fin.sum(0)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(fin, L, 0.0).sum(0) / cnt
    c = mean + S.ell[None, :]
    big = 10.0 * (np.nanmax(np.where(cnt > 0, c, np.nan)) if np.any(cnt > 0) else 1.0) + 1.0
    c = np.where(cnt > 0, c, big)
    np.fill_diagonal(c, 0.0)
    return c


def thesis_order(
    inst: SvppInstance,
    nodes: Sequence[int] | None = None,
    *,
    exact: bool = False,
    time_limit: float | None = None,
) -> list[int]:
    """Step 1 of SVPP: the order from the ATSP on :func:`thesis_matrix` (FGM, or exact DFJ)."""
    from mobopt.instances.atsp import AtspInstance
    from mobopt.solvers.atsp import fgm_tour, normalise_tour, solve_atsp

    nodes = list(range(inst.n)) if nodes is None else list(nodes)
    if len(nodes) <= 2:
        return nodes
    c = thesis_matrix(inst, nodes)
    if exact:
        res = solve_atsp(AtspInstance(c, name="svpp-order"), time_limit=time_limit, seed=0)
        tour = res.solution["tour"] if res.solution else fgm_tour(c)[0]
    else:
        tour = fgm_tour(c)[0]
    tour = normalise_tour(tour)
    return [nodes[i] for i in tour]


# ---------------------------------------------------------------------------------------------
# local search on the order with DP evaluation


def _neighbours(order: np.ndarray, max_seg: int = 3) -> np.ndarray:
    """2-opt reversals and Or-opt moves (segments of 1..max_seg, either orientation) of the
    positions 1..n-1 (the base stays first)."""
    n = len(order)
    out = []
    pos = np.arange(n)
    for i in range(1, n - 1):
        for j in range(i + 1, n):
            q = pos.copy()
            q[i : j + 1] = q[i : j + 1][::-1]
            out.append(q)
    for L in range(1, max_seg + 1):
        for i in range(1, n - L + 1):
            seg = pos[i : i + L]
            rest = np.concatenate([pos[:i], pos[i + L :]])
            for k in range(1, len(rest) + 1):
                if k == i:
                    continue
                for sg in (seg,) if L == 1 else (seg, seg[::-1]):
                    out.append(np.concatenate([rest[:k], sg, rest[k:]]))
    if not out:
        return np.empty((0, n), dtype=np.int64)
    return order[np.array(out)]


def local_search_order(
    inst: SvppInstance,
    order: Sequence[int],
    *,
    deadline: float | None = None,
    max_rounds: int = 1000,
) -> tuple[list[int], float, int]:
    """Best-improvement descent over 2-opt and Or-opt neighbours, each scored by the exact DP."""
    cur = np.asarray(order, dtype=np.int64)
    best = float(dp_batch(inst, cur[None])[0])
    rounds = 0
    while rounds < max_rounds:
        if deadline is not None and time.perf_counter() > deadline:
            break
        nb = _neighbours(cur)
        if not len(nb):
            break
        improved = False
        for lo in range(0, len(nb), 4096):
            costs = dp_batch(inst, nb[lo : lo + 4096])
            k = int(np.argmin(costs))
            if costs[k] < best - 1e-9 * max(1.0, best):
                best = float(costs[k])
                cur = nb[lo + k]
                improved = True
                break
            if deadline is not None and time.perf_counter() > deadline:
                break
        rounds += 1
        if not improved:
            break
    return [int(v) for v in cur], best, rounds


# ---------------------------------------------------------------------------------------------
# exact enumerations


def _arc_table(S: Sub):
    """ARC[i, j, k, pin, pout]: arc on j entered from i by pin, left to k by pout (inf if the
    pairs disagree on j's direction)."""
    m = S.m
    first, second = _slot_dirs(S.Q)
    compat = second[:, None] == first[None, :]
    pi = np.moveaxis(S.phi_in, 0, -1)[:, :, None, :, None]  # (i, j, 1, pin, 1)
    po = np.moveaxis(S.phi_out, 0, -1)[None, :, :, None, :]  # (1, j, k, 1, pout)
    d = first[None, None, None, None, :]
    jj = np.arange(m)[None, :, None, None, None]
    A = arc_cost(S.R, S.ell[jj], pi, po, d, S.alpha0 if S.start_dir is not None else None, jj == 0)
    A = np.where(compat[None, None, None], A, np.inf)
    if S.start_dir is not None:
        bad = (first != S.start_dir)[None, None, None, None, :] & (jj == 0)
        A = np.where(bad, np.inf, A)
    return A


def held_karp(
    inst: SvppInstance,
    nodes: Sequence[int] | None = None,
    *,
    deadline: float | None = None,
    routes: bool = False,
) -> tuple:
    r"""Exact SVPP by dynamic programming over (set of visited circles, last tangent).

    The state is the visited set :math:`S`, the last leg :math:`i\to j` and its direction pair
    (which fixes :math:`\varphi^{in}` on :math:`j`), for each choice of the first leg out of the
    base (which fixes the base's departure angle). A step to :math:`k\notin S` adds the arc on
    :math:`j` and the tangent :math:`j\to k`; closing adds the leg into the base and the base's arc.
    :math:`O(2^n n^4)` time; predecessors are kept as int16 (n <= 12 or so).

    With ``routes`` the last leg runs over every slot of :func:`leg_table` (the tangent *and*
    route of the leg, all routes that can be part of an optimum) and the result is
    ``(length, order, dirs, complete, slots)``; otherwise over the four legs of the direction
    pairs, ``(length, order, dirs, complete)``.

    Returns ``(length, order, dirs, complete)``; ``complete`` is False when the deadline stopped it.
    """
    out = _held_karp(inst, nodes, deadline, routes)
    return out if routes else out[:4]


def _held_karp(inst, nodes, deadline, routes):
    S = Sub(inst, nodes, routes=routes)
    m = S.m
    if m <= 2:
        order = list(S.nodes)
        if routes:
            c, d, q = dp_order_routes(inst, order)
            return c, order, d, True, q
        c, d = dp_order(inst, order)
        return c, order, d, True, [2 * (x == -1) + (y == -1) for x, y in zip(d, d[1:] + d[:1])]
    L = S.L
    Q = S.Q
    first, _ = _slot_dirs(Q)
    A = _arc_table(S)
    # periodic: reversing a tour flips every direction and keeps its length (the four legs are
    # closed under reversal), so the base may be taken counter-clockwise; the route slots are
    # not matched up under reversal, so with routes both directions are searched
    F = [
        (k, p)
        for k in range(1, m)
        for p in range(Q)
        if np.isfinite(L[p, 0, k]) and (S.start_dir is not None or first[p] == 0 or routes)
    ]
    nf = len(F)
    full = (1 << (m - 1)) - 1
    layer = {}
    pred = {}
    for f, (k, p) in enumerate(F):
        mask = 1 << (k - 1)
        D = layer.setdefault(mask, np.full((nf, m, m, Q), np.inf))
        if S.start_dir is None or first[p] == S.start_dir:
            D[f, 0, k, p] = L[p, 0, k]
    for _size in range(1, m - 1):
        nxt = {}
        for mask, D in layer.items():
            if deadline is not None and time.perf_counter() > deadline:
                return math.inf, None, None, False, None
            ins = [v for v in range(1, m) if mask >> (v - 1) & 1]
            outs = [v for v in range(1, m) if not mask >> (v - 1) & 1]
            I = [0] + ins
            X = D[np.ix_(range(nf), I, ins, range(Q))]  # (f, i, j, pin)
            Aij = A[np.ix_(I, ins, outs, range(Q), range(Q))]  # (i, j, k, pin, pout)
            Y = X[:, :, :, None, :, None] + Aij[None]  # (f, i, j, k, pin, pout)
            Y = Y.transpose(0, 2, 3, 5, 1, 4).reshape(nf, len(ins), len(outs), Q, -1)
            arg = Y.argmin(-1)
            val = np.take_along_axis(Y, arg[..., None], -1)[..., 0]  # (f, j, k, pout)
            val = val + np.moveaxis(L[np.ix_(range(Q), ins, outs)], 0, -1)[None]
            for b, k in enumerate(outs):
                nm = mask | 1 << (k - 1)
                Dn = nxt.get(nm)
                if Dn is None:
                    Dn = nxt[nm] = np.full((nf, m, m, Q), np.inf)
                    pred[nm] = np.full((nf, m, m, Q), -1, dtype=np.int32)
                cand = val[:, :, b, :]  # (f, j, pout)
                cur = Dn[:, ins, k, :]
                better = cand < cur
                if better.any():
                    Dn[:, ins, k, :] = np.where(better, cand, cur)
                    a = arg[:, :, b, :]
                    ii = np.array(I)[a // Q]
                    code = ii * Q + a % Q
                    P = pred[nm][:, ins, k, :]
                    pred[nm][:, ins, k, :] = np.where(better, code, P)
        layer = nxt
    # close
    D = layer[full]
    best, arg = math.inf, None
    allv = list(range(1, m))
    I = [0] + allv
    X = D[np.ix_(range(nf), I, allv, range(Q))]  # (f, i, j, pin)
    Ac = A[np.ix_(I, allv, [0], range(Q), range(Q))][:, :, 0]  # (i, j, pin, pclose)
    Lc = np.moveaxis(L[:, allv, 0], 0, -1)  # (j, pclose)
    # base arc: entered by pclose from j, left by the first leg f = (k0, p0)
    k0 = np.array([k for k, _ in F])
    p0 = np.array([p for _, p in F])
    Abase = A[
        np.array(allv)[None, :, None],
        0,
        k0[:, None, None],
        np.arange(Q)[None, None, :],
        p0[:, None, None],
    ]
    tot = X[:, :, :, :, None] + Ac[None] + Lc[None, None, :, None, :] + Abase[:, None, :, None, :]
    flat = int(np.argmin(tot))
    best = float(tot.reshape(-1)[flat])
    if not math.isfinite(best):
        return math.inf, None, None, True, None
    f, ii, jj, pin, pcl = np.unravel_index(flat, tot.shape)
    # backtrack
    seq_pairs = [pcl]
    cur_i, cur_j, cur_p = I[ii], allv[jj], pin
    mask = full
    order_rev = [cur_j]
    pairs_rev = [cur_p]
    while mask != (1 << (cur_j - 1)) or cur_i != 0:
        code = int(pred[mask][f, cur_i, cur_j, cur_p])
        prev_i, prev_p = code // Q, code % Q
        mask ^= 1 << (cur_j - 1)
        cur_j, cur_i, cur_p = cur_i, prev_i, prev_p
        order_rev.append(cur_j)
        pairs_rev.append(cur_p)
    order_local = [0] + order_rev[::-1]
    pairs = pairs_rev[::-1] + seq_pairs  # legs 0..m-1
    dirs = [int(_SIGN[first[p]]) for p in pairs]
    order = [int(S.nodes[v]) for v in order_local]
    return best, order, dirs, True, [int(p) for p in pairs]


def brute_force(
    inst: SvppInstance,
    nodes: Sequence[int] | None = None,
    *,
    deadline: float | None = None,
    routes: bool = False,
) -> tuple:
    """Every order (base first) times every direction vector, summed directly (no DP).

    With ``routes``: every order, each with the slot DP of :func:`dp_order_routes` (directions
    and routes chosen together), returning ``(length, order, dirs, complete, slots)``."""
    if routes:
        return _brute_force_routes(inst, nodes, deadline)
    S = Sub(inst, nodes)
    m = S.m
    rest = list(range(1, m))
    dvecs = np.array(list(itertools.product((0, 1), repeat=m)), dtype=np.int64)
    if S.start_dir is not None:
        dvecs = dvecs[dvecs[:, 0] == S.start_dir]
    best, arg = math.inf, None
    perms = itertools.permutations(rest)
    complete = True
    while True:
        chunk = list(itertools.islice(perms, 256))
        if not chunk:
            break
        if deadline is not None and time.perf_counter() > deadline:
            complete = False
            break
        o = np.array([[0, *p] for p in chunk], dtype=np.int64)  # (P, m)
        nx = np.roll(o, -1, axis=1)
        p = 2 * dvecs + np.roll(dvecs, -1, axis=1)  # (D, m) pair of leg t
        pprev = np.roll(p, 1, axis=1)
        Lg = S.L[p[None], o[:, None, :], nx[:, None, :]]  # (P, D, m)
        po = S.phi_out[p[None], o[:, None, :], nx[:, None, :]]
        prv = np.roll(o, 1, axis=1)
        pi = S.phi_in[pprev[None], prv[:, None, :], o[:, None, :]]
        d = np.broadcast_to(dvecs[None], Lg.shape)
        ar = S.arc(o[:, None, :], pi, po, d)
        tot = (Lg + ar).sum(-1)
        k = int(np.argmin(tot))
        if tot.reshape(-1)[k] < best:
            best = float(tot.reshape(-1)[k])
            a, b = np.unravel_index(k, tot.shape)
            arg = (o[a], dvecs[b])
    if arg is None:
        return math.inf, None, None, complete
    order = [int(S.nodes[v]) for v in arg[0]]
    dirs = [int(_SIGN[v]) for v in arg[1]]
    return best, order, dirs, complete


def _brute_force_routes(inst, nodes, deadline):
    S = Sub(inst, nodes, routes=True)
    m = S.m
    if m <= 2:
        order = list(S.nodes)
        c, d, q = dp_order_routes(inst, order)
        return c, order, d, True, q
    sd, a0 = _start_dir(inst), inst.start_angle
    best, arg, complete = math.inf, None, True
    perms = itertools.permutations(range(1, m))
    while True:
        chunk = list(itertools.islice(perms, 64))
        if not chunk:
            break
        if deadline is not None and time.perf_counter() > deadline:
            complete = False
            break
        o = np.array([[0, *p] for p in chunk], dtype=np.int64)
        nx = np.roll(o, -1, axis=1)
        T = _transitions(
            S.R, S.ell[o], S.L[:, o, nx], S.phi_out[:, o, nx], S.phi_in[:, o, nx], sd, a0
        )
        cost = _cycle_dp(T, backtrack=False)[0]
        k = int(np.argmin(cost))
        if cost[k] < best:
            best, arg = float(cost[k]), o[k]
    if arg is None:
        return math.inf, None, None, complete, None
    order = [int(S.nodes[v]) for v in arg]
    c, d, q = dp_order_routes(inst, order)
    return c, order, d, complete, q


# ---------------------------------------------------------------------------------------------
# lower bound


def lower_bound(
    inst: SvppInstance,
    nodes: Sequence[int] | None = None,
    *,
    time_limit: float | None = None,
    tsp: str = "exact",
) -> tuple[float, dict]:
    r"""A certified lower bound on every viable tour through ``nodes`` (the problem itself, not
    only the tours the heuristics build).

    Every leg of a tour, whatever route it takes, is at least :math:`m_{ij}` =
    :attr:`SvppInstance.leg_bound` (the shortest route of tangents and arcs from :math:`C_i` to
    :math:`C_j` over all direction pairs and end points, which can be shorter than the clear
    direct tangent), so the legs cost at least the TSP over :math:`m` (solved by the exact ATSP
    code; its proven bound is used if the time limit stops it; a pair without any leg gets a
    large cost, which only weakens the bound if the tour could use it, and it cannot). The tour's
    own arcs are at least :math:`\sum\ell_i`. (Fenchel's :math:`2\pi R` of total turning is not
    added: a leg may ride round other elements and do part of the turning there.)

    ``tsp="subtour-lp"`` replaces the exact TSP by its subtour LP bound (the LP cut loop only, no
    incumbent search and no MIP): a weaker but much cheaper certified bound (at n = 50 about
    1 % lower on the TSP part and 5-20 times faster; see ``docs/benchmarks/svpp.md``). If that
    loop does not converge within ``time_limit`` the assignment bound is used.
    """
    from mobopt.instances.atsp import AtspInstance
    from mobopt.solvers.atsp import assignment_bound, solve_atsp, subtour_lp_bound

    if tsp not in ("exact", "subtour-lp"):
        raise ValueError(f"tsp must be 'exact' or 'subtour-lp', got {tsp!r}")

    nodes = np.arange(inst.n) if nodes is None else np.asarray(nodes, dtype=np.int64)
    w_all = inst.leg_bound
    # the reading arcs are always the tour's own; Fenchel's 2 pi R is not used, because a leg may
    # ride round other elements and do part of the turning there
    arcs = float(inst.ell[nodes].sum())
    if len(nodes) == 1:
        return arcs, {"tsp_w": 0.0, "arcs": arcs}
    w = w_all[np.ix_(nodes, nodes)].copy()
    w[~np.isfinite(w)] = (
        10.0 * (float(np.max(w[np.isfinite(w)])) + 1.0) if np.isfinite(w).any() else 1.0
    )
    np.fill_diagonal(w, 0.0)
    if len(nodes) == 2:
        value = float(w[0, 1] + w[1, 0])
        exact = True
    elif tsp == "subtour-lp":
        a = AtspInstance(w, name="svpp-bound")
        try:
            value = subtour_lp_bound(a, time_limit=time_limit)
        except RuntimeError:
            value = float(assignment_bound(a))
        exact = False
    else:
        res = solve_atsp(
            AtspInstance(w, name="svpp-bound"),
            time_limit=time_limit,
            seed=0,
            heuristic_kicks=0 if len(nodes) > 200 else None,
        )
        value = float(res.bound if res.bound is not None else 0.0)
        exact = res.status == Status.OPTIMAL
    return value + arcs, {"tsp_w": value, "arcs": arcs, "tsp_w_optimal": exact, "bound_tsp": tsp}


# ---------------------------------------------------------------------------------------------
# methods


def _deadline(t0, time_limit):
    return None if time_limit is None else t0 + float(time_limit)


def _left(deadline):
    return None if deadline is None else max(deadline - time.perf_counter(), 0.05)


def _heuristic_result(
    inst,
    method,
    order,
    t0,
    deadline,
    *,
    with_bound=True,
    bound_tsp="exact",
    arcs=True,
    transitions=True,
    params=None,
    metrics=None,
    message="",
):
    cost, dirs = dp_order(inst, order)
    slots = None
    metrics = dict(metrics or {})
    metrics["routed_legs"] = len(inst.routes) if inst.n <= 600 else 0
    use_arcs = with_bound and arcs and inst.n <= OPTIONS_MAX_N
    if use_arcs and inst.n <= ROUTE_POLISH_MAX_N and math.isfinite(cost):
        # the leg slots are listed for the bound anyway: let the order's DP choose routes too
        c2, d2, q2 = dp_order_routes(inst, order)
        if c2 < cost - 1e-9 * max(1.0, cost):
            metrics["route_gain"] = cost - c2
            cost, dirs, slots = c2, d2, q2
    bound = None
    if with_bound:
        left = _left(deadline)
        bound, info = lower_bound(
            inst,
            time_limit=BOUND_SECONDS if left is None else min(left, BOUND_SECONDS),
            tsp=bound_tsp,
        )
        metrics.update({"lower_bound": bound, **info})
        ainfo = None
        if use_arcs:
            from mobopt.solvers.svpp_bound import direction_bound

            left = _left(deadline)
            ab, ainfo = direction_bound(
                inst,
                time_limit=BOUND_SECONDS if left is None else min(left, BOUND_SECONDS),
                near=None if inst.n <= ROUTE_POLISH_MAX_N else ARC_BOUND_NEAR,
            )
            metrics["arc_share_bound"] = ab
            metrics["arc_share_seconds"] = ainfo["seconds"]
            if math.isfinite(ab) and ab > bound:
                bound = ab
        if transitions and inst.n <= ROUTE_POLISH_MAX_N:
            from mobopt.solvers.svpp_bound import prune_leg_slots, transition_bound

            slots_tb = None
            if (
                ainfo is not None
                and ainfo["status"] == "lp"
                and ainfo["near"] is None
                and math.isfinite(cost)
                and math.isfinite(metrics["arc_share_bound"])
            ):
                # legs no tour shorter than this one can use are left out; the LP then bounds
                # every shorter tour, so min(length, LP) bounds the optimum
                slots_tb, dropped = prune_leg_slots(inst, cost, metrics["arc_share_bound"], ainfo)
                metrics["transition_pruned_legs"] = dropped
            left = _left(deadline)
            tb, tinfo = transition_bound(inst, time_limit=left, slots=slots_tb)
            if slots_tb is not None:
                tb = min(tb, cost)
            metrics["transition_bound"] = tb
            metrics["transition_seconds"] = tinfo["seconds"]
            if math.isfinite(tb) and tb > bound:
                bound = tb
    if not math.isfinite(cost):
        return _result(
            inst,
            method,
            Status.NO_SOLUTION,
            Stop.COMPLETED,
            None,
            bound,
            t0,
            params=params,
            metrics=metrics,
            message=(message + "; " if message else "")
            + "no direction choice gives clear tangents for this order",
        )
    return _result(
        inst,
        method,
        Status.FEASIBLE,
        Stop.COMPLETED,
        (order, dirs) if slots is None else (order, dirs, slots),
        bound,
        t0,
        params=params,
        metrics={**metrics, "dp_length": cost},
        message=message,
    )


def _obstacle_note(inst):
    return ""


def svpp_thesis(
    inst: SvppInstance,
    *,
    time_limit: float | None = None,
    bound: bool = True,
    bound_tsp: str = "exact",
    bound_arcs: bool = True,
    bound_transitions: bool = True,
) -> Result:
    r"""The thesis's SVPP as printed: ATSP order on the averaged tangent cost plus :math:`\ell_j`
    by Frieze–Galbiati–Maffioli, then the exact direction DP for that order. Carries the lower
    bound (``bound: false`` skips it; ``bound_tsp`` as in :func:`lower_bound`; ``bound_arcs``
    adds the arc-share bound of :func:`mobopt.solvers.svpp_bound.direction_bound` for n <= 60,
    and then, for n <= 15, the order's DP also chooses among the leg routes;
    ``bound_transitions`` adds the transition LP of
    :func:`mobopt.solvers.svpp_bound.transition_bound` for n <= 15, over the legs a tour
    shorter than this one can use)."""
    t0 = time.perf_counter()
    dl = _deadline(t0, time_limit)
    order = thesis_order(inst)
    t1 = time.perf_counter()
    return _heuristic_result(
        inst,
        "thesis",
        order,
        t0,
        dl,
        with_bound=bound,
        bound_tsp=bound_tsp,
        arcs=bound_arcs,
        transitions=bound_transitions,
        params={
            "bound": bound,
            "bound_tsp": bound_tsp,
            "bound_arcs": bound_arcs,
            "bound_transitions": bound_transitions,
        },
        metrics={"order_seconds": t1 - t0},
        message=_obstacle_note(inst),
    )


def svpp_thesis_exact_order(
    inst: SvppInstance,
    *,
    time_limit: float | None = None,
    bound: bool = True,
    bound_tsp: str = "exact",
    bound_arcs: bool = True,
    bound_transitions: bool = True,
) -> Result:
    """As ``thesis`` with the ATSP on the same matrix solved exactly (DFJ)."""
    t0 = time.perf_counter()
    dl = _deadline(t0, time_limit)
    order = thesis_order(inst, exact=True, time_limit=None if dl is None else 0.5 * (dl - t0))
    return _heuristic_result(
        inst,
        "thesis-exact-order",
        order,
        t0,
        dl,
        with_bound=bound,
        bound_tsp=bound_tsp,
        arcs=bound_arcs,
        transitions=bound_transitions,
        params={
            "bound": bound,
            "bound_tsp": bound_tsp,
            "bound_arcs": bound_arcs,
            "bound_transitions": bound_transitions,
        },
        message=_obstacle_note(inst),
    )


def svpp_local_search(
    inst: SvppInstance,
    *,
    time_limit: float | None = None,
    start: str = "best",
    max_rounds: int = 200,
    bound: bool = True,
    bound_tsp: str = "exact",
    bound_arcs: bool = True,
    bound_transitions: bool = True,
) -> Result:
    """Order local search (2-opt and Or-opt moves, best improvement) scored by the exact DP, from
    the FGM order, the exact-ATSP order or the better of both (``start``)."""
    t0 = time.perf_counter()
    dl = _deadline(t0, time_limit)
    cands = []
    if start in ("fgm", "best"):
        cands.append(thesis_order(inst))
    if start in ("atsp-exact", "best"):
        cands.append(
            thesis_order(inst, exact=True, time_limit=None if dl is None else 0.3 * (dl - t0))
        )
    costs = [dp_order(inst, o)[0] for o in cands]
    order = cands[int(np.argmin(costs))]
    ls_dl = None if dl is None else t0 + 0.8 * (dl - t0)
    order, cost, rounds = local_search_order(inst, order, deadline=ls_dl, max_rounds=max_rounds)
    return _heuristic_result(
        inst,
        "local-search",
        order,
        t0,
        dl,
        with_bound=bound,
        bound_tsp=bound_tsp,
        arcs=bound_arcs,
        transitions=bound_transitions,
        params={
            "bound_transitions": bound_transitions,
            "start": start,
            "max_rounds": max_rounds,
            "bound": bound,
            "bound_tsp": bound_tsp,
            "bound_arcs": bound_arcs,
        },
        metrics={"rounds": rounds, "start_length": float(min(costs))},
        message=_obstacle_note(inst),
    )


def _exact_enum(inst, method, func, time_limit, max_n):
    t0 = time.perf_counter()
    if inst.n > max_n:
        raise InstanceError(
            f"{method} is for small instances (n <= {max_n}; this one has {inst.n} circles); "
            f"raise max_n or use 'exact'",
            "method",
        )
    dl = _deadline(t0, time_limit)
    cost, order, dirs, complete, slots = func(inst, deadline=dl, routes=True)
    if not complete:
        b, _ = lower_bound(inst, time_limit=1.0)
        return _result(
            inst,
            method,
            Status.NO_SOLUTION,
            Stop.TIME_LIMIT,
            None,
            b,
            t0,
            message="time limit before the enumeration finished",
        )
    if order is None:
        return _result(
            inst,
            method,
            Status.INFEASIBLE,
            Stop.COMPLETED,
            None,
            None,
            t0,
            message="no order has clear tangents",
        )
    exact = routes_complete(inst)
    bound = cost if exact else lower_bound(inst, time_limit=1.0)[0]
    return _result(
        inst,
        method,
        Status.OPTIMAL if exact else Status.FEASIBLE,
        Stop.COMPLETED,
        (order, dirs, slots),
        bound,
        t0,
        params={"max_n": max_n},
        metrics={"enumerated_length": cost, "leg_slots": len(leg_table(inst)[0])},
    )


def svpp_held_karp(
    inst: SvppInstance, *, time_limit: float | None = None, max_n: int = 11
) -> Result:
    """Exact: Held–Karp over (visited set, last tangent), for each first leg out of the base."""
    return _exact_enum(inst, "held-karp", held_karp, time_limit, max_n)


def svpp_brute_force(
    inst: SvppInstance, *, time_limit: float | None = None, max_n: int = 8
) -> Result:
    """Exact: every order times every direction vector (tiny n; an oracle for the tests)."""
    return _exact_enum(inst, "brute-force", brute_force, time_limit, max_n)


# ---------------------------------------------------------------------------------------------
# MILP


def _cycles_from_x(model, n):
    succ = -np.ones(n, dtype=np.int64)
    for i, j, p in model.T:
        v = model.x[i, j, p].value
        if v is not None and v > 0.5:
            succ[i] = j
    if np.any(succ < 0):
        return None, succ
    from mobopt.instances.atsp import cycles_of_successor

    return cycles_of_successor(succ), succ


def _aggregate(model, n):
    """Arc values X_ij = sum_p x_ijp as (tails, heads, x) for the ATSP separation."""
    vals = {}
    for i, j, p in model.T:
        v = model.x[i, j, p].value or 0.0
        vals[(i, j)] = vals.get((i, j), 0.0) + v
    keys = list(vals)
    return (
        np.array([k[0] for k in keys], dtype=np.int64),
        np.array([k[1] for k in keys], dtype=np.int64),
        np.array([vals[k] for k in keys]),
    )


#: Seconds per binary to build the Pyomo MILP of :func:`svpp_exact` (about 1,500 binaries in 1.0
#: to 3.0 s at n = 20 on the 2-core test machine, quiet to loaded); with less time than that left
#: the MILP is not built.
MILP_BUILD_SECONDS_PER_BINARY = 1e-3


def svpp_exact(
    inst: SvppInstance,
    *,
    time_limit: float | None = None,
    seed: int | None = None,
    threads: int | None = None,
    warm_start: bool = True,
    lp_cuts: bool = True,
    strengthen: bool = True,
    formulation: str = "transition",
    solver_options: Mapping[str, Any] | None = None,
) -> Result:
    r"""Exact: the compact MILP of :func:`mobopt.models.svpp.build_svpp_milp`, subtour cuts added lazily.

    1. Start: local search on the order (its tour is the MIP start and the first incumbent).
    2. LP phase (``lp_cuts``): solve the relaxation, separate violated subtour constraints on the
       aggregated arc values :math:`X_{ij}=\sum_{p}x_{ijp}` with the ATSP separation (strong
       components, then minimum cuts), repeat until none is violated.
    3. MIP rounds: solve the MILP with the cuts so far; if the solution has several cycles, add a
       cut per cycle and re-solve; stop when it is one tour.

    The legs are every slot of :func:`leg_table`: for n <= ``OPTIONS_MAX_N`` every route that
    can be part of an optimum (:attr:`SvppInstance.leg_options`), so the model is exact for the
    problem itself; beyond, only the direct tangent or shortest route per direction pair, and the
    MILP is then a restriction: its tour is kept, its bound is not used, and the result is never
    ``optimal`` (the bound is :func:`lower_bound`).

    The tour is re-measured by the slot DP on its order (never trusting the solver's value);
    status ``optimal`` only when that length meets the MILP's bound. On a time limit: the best
    tour and the best bound (the lower bound of :func:`lower_bound` if larger).
    """
    import pyomo.environ as pyo

    from mobopt.models.svpp import add_subtour_cut, build_svpp_milp
    from mobopt.solvers.atsp import separate_subtours
    from mobopt.solvers.highs import highs_version, solve_with_highs

    t0 = time.perf_counter()
    dl = _deadline(t0, time_limit)
    n = inst.n
    params = {
        "threads": threads,
        "warm_start": warm_start,
        "lp_cuts": lp_cuts,
        "strengthen": strengthen,
        "formulation": formulation,
        "solver_options": dict(solver_options or {}),
    }
    if n <= 3:
        cost, order, dirs, _, slots = brute_force(inst, routes=True)
        return _result(
            inst,
            "exact",
            Status.OPTIMAL if order else Status.INFEASIBLE,
            Stop.COMPLETED,
            (order, dirs, slots) if order else None,
            cost if order else None,
            t0,
            params=params,
            message="n <= 3: solved by enumeration",
        )
    # the bound after a time-limited MIP gets the last part of the time (at most 5 s)
    lb_s = 5.0 if dl is None else min(5.0, max(0.1 * (dl - t0), 0.05))
    mip_dl = None if dl is None else dl - lb_s
    exact_model = routes_complete(inst)
    params["leg_slots"] = len(leg_table(inst)[0])
    heur_dl = None if dl is None else t0 + 0.15 * (dl - t0)
    start = thesis_order(inst)
    best_order, best_cost, _ = local_search_order(inst, start, deadline=heur_dl, max_rounds=50)
    best_dirs = best_slots = None
    if math.isfinite(best_cost):
        best_cost, best_dirs, best_slots = dp_order_routes(inst, best_order)
    if not math.isfinite(best_cost):
        best_order = None
    clear = inst.tangents.clear
    stuck = [i for i in range(n) if not clear[:, i, :].any() or not clear[:, :, i].any()]
    if stuck:
        return _result(
            inst,
            "exact",
            Status.NO_SOLUTION,
            Stop.COMPLETED,
            None,
            None,
            t0,
            params=params,
            message=f"sensor {inst.ids[stuck[0]]!r} has no clear tangent to any other circle "
            "(legs around obstacles are not modelled yet)",
        )
    build_s = MILP_BUILD_SECONDS_PER_BINARY * 4 * n * (n - 1)  # ~4 binaries per ordered pair
    if mip_dl is not None and mip_dl - time.perf_counter() < build_s:
        # the time left cannot even build the MILP: the local search's tour and the bound
        lb, _ = lower_bound(inst, time_limit=_left(dl))
        found = best_order is not None
        return _result(
            inst,
            "exact",
            Status.FEASIBLE if found else Status.NO_SOLUTION,
            Stop.TIME_LIMIT,
            (best_order, best_dirs, best_slots) if found else None,
            min(lb, best_cost) if found else lb,
            t0,
            params=params,
            metrics={"rounds": 0, "lp_rounds": 0, "cuts": 0, "milp_skipped": True},
            message=f"the time left is below the MILP's estimated build time (~{build_s:.1f} s): "
            "the local search's tour with the lower bound",
        )
    slots = None
    pre_bound = None
    if exact_model and best_order is not None and n <= PRUNE_MAX_N:
        # the arc-share LP bound; legs no tour shorter than the incumbent can use are dropped
        from mobopt.solvers.svpp_bound import direction_bound, prune_leg_slots

        lb, info = direction_bound(inst, time_limit=_left(mip_dl))
        if math.isfinite(lb):
            pre_bound = lb
            params["pruned_legs"] = 0
            if lb >= best_cost * (1 - 1e-9) - 1e-9:
                return _result(
                    inst,
                    "exact",
                    Status.OPTIMAL,
                    Stop.CONVERGED,
                    (best_order, best_dirs, best_slots),
                    best_cost,
                    t0,
                    params=params,
                    metrics={"arc_share_bound": lb},
                    message="the arc-share LP bound meets the incumbent",
                )
            if info["status"] == "lp":
                own = [
                    (int(q), int(best_order[t]), int(best_order[(t + 1) % n]))
                    for t, q in enumerate(best_slots)
                ]
                slots, dropped = prune_leg_slots(inst, best_cost, lb, info, keep=own)
                params["pruned_legs"] = dropped
    m = build_svpp_milp(
        inst, strengthen=strengthen, formulation=formulation, routes=True, slots=slots
    )
    symmetric = len(leg_table(inst)[0]) == 4
    rounds = lp_rounds = 0
    cuts = 0
    bound = None
    stop = Stop.COMPLETED
    proved = False
    msg = ""
    version = highs_version()
    if lp_cuts:
        ints = [(v, v.domain) for v in m.component_data_objects(pyo.Var) if v.is_integer()]
        for v, _ in ints:
            v.domain = pyo.Reals
        while mip_dl is None or time.perf_counter() < mip_dl:
            out = solve_with_highs(
                m,
                time_limit=_left(mip_dl),
                seed=seed,
                threads=threads,
                solver_options=solver_options,
            )
            lp_rounds += 1
            if not out.has_solution:
                break
            tails, heads, xv = _aggregate(m, n)
            sets = separate_subtours(n, tails, heads, xv, min_cut=True)
            if not sets:
                break
            for S in sets:
                add_subtour_cut(m, S)
                cuts += 1
        for v, dom in ints:
            v.domain = dom
    while True:
        if mip_dl is not None and time.perf_counter() >= mip_dl:
            stop = Stop.TIME_LIMIT
            break
        ws = None
        if warm_start and best_order is not None:
            o, d, q = best_order, best_dirs, best_slots
            if symmetric and inst.start is None and d[0] == -1:
                # the model rides the base counter-clockwise
                o, d = reverse_tour(o, d)
                q = None
            ws = _warm_values(m, inst, o, d, q)
        out = solve_with_highs(
            m,
            time_limit=_left(mip_dl),
            seed=seed,
            threads=threads,
            warm_start=ws,
            solver_options=solver_options,
        )
        rounds += 1
        if out.bound is not None:
            bound = out.bound if bound is None else max(bound, out.bound)
        if not out.has_solution:
            stop = out.stop
            msg = out.message
            if out.status == Status.INFEASIBLE:
                return _result(
                    inst,
                    "exact",
                    Status.INFEASIBLE,
                    Stop.COMPLETED,
                    None,
                    None,
                    t0,
                    params=params,
                    message="the MILP is infeasible: no tour with clear tangents",
                )
            break
        cycles, succ = _cycles_from_x(m, n)
        if cycles is None:
            stop, msg = Stop.ERROR, "the MILP point is not a cycle cover"
            break
        if len(cycles) == 1:
            order = [0]
            while len(order) < n:
                order.append(int(succ[order[-1]]))
            cost, dirs, slots = dp_order_routes(inst, order)
            if cost < best_cost:
                best_cost, best_order, best_dirs, best_slots = cost, order, dirs, slots
            proved = out.status == Status.OPTIMAL and exact_model
            stop = Stop.CONVERGED if proved else out.stop
            break
        for cyc in cycles:
            add_subtour_cut(m, cyc)
            cuts += 1
        if out.stop == Stop.TIME_LIMIT:
            stop = Stop.TIME_LIMIT
            break
    if not exact_model:
        # the MILP's legs are a subset of the real ones: its bound bounds only that restriction
        bound = None
        msg = (msg + "; " if msg else "") + (
            f"n > {OPTIONS_MAX_N}: the MILP uses one leg per direction pair, a restriction; "
            "the bound is the TSP bound"
        )
    if not proved:
        lb, _ = lower_bound(inst, time_limit=lb_s if dl is None else _left(dl))
        if pre_bound is not None:
            lb = max(lb, pre_bound)
        bound = lb if bound is None else max(bound, lb)
    metrics = {"rounds": rounds, "lp_rounds": lp_rounds, "cuts": cuts, "binaries": len(m.T)}
    if best_order is None:
        return _result(
            inst,
            "exact",
            Status.NO_SOLUTION,
            stop,
            None,
            bound,
            t0,
            params=params,
            metrics=metrics,
            message=msg,
            solver="highs",
            version=version,
        )
    b = min(bound, best_cost) if bound is not None else None
    certified = b is not None and best_cost <= b * (1 + 1e-6) + 1e-6
    status = Status.OPTIMAL if (proved and certified) else Status.FEASIBLE
    if status == Status.FEASIBLE and stop in (Stop.CONVERGED, Stop.COMPLETED):
        stop = Stop.TIME_LIMIT if dl is not None and time.perf_counter() >= dl else stop
    return _result(
        inst,
        "exact",
        status,
        Stop.CONVERGED if status == Status.OPTIMAL else stop,
        (best_order, best_dirs, best_slots),
        b,
        t0,
        params=params,
        metrics=metrics,
        message=msg,
        solver="highs",
        version=version,
    )


def reverse_tour(order, dirs):
    """The same closed curve travelled backwards: reversed order (base first), directions flipped."""
    o = [order[0]] + list(order[1:])[::-1]
    d = [-dirs[0]] + [-s for s in list(dirs[1:])[::-1]]
    return o, d


def _warm_values(m, inst, order, dirs, slots=None):
    """The MIP start of a tour: x of its legs, y of its directions, z of its arcs."""
    from pyomo.common.collections import ComponentMap

    from mobopt.models.svpp import tour_values

    if slots is None:
        d = [0 if s == 1 else 1 for s in dirs]
        slots = [2 * d[t] + d[(t + 1) % len(d)] for t in range(len(d))]
    vals = tour_values(inst, order, dirs, slots)
    ws = ComponentMap()
    for key in m.T:
        ws[m.x[key]] = vals["x"].get(key, 0.0)
    for i in range(inst.n):
        ws[m.y[i]] = vals["y"][i]
        if m.formulation == "compact":
            ws[m.z[i]] = vals["z"][i]
    if m.formulation == "transition":
        used = set(vals["w"])
        for key in m.W:
            ws[m.w[key]] = 1.0 if key in used else 0.0
    return ws


def export_model(inst: SvppInstance):
    """The model ``export`` writes: the MILP with MTZ order rows (compact and exact)."""
    from mobopt.models.svpp import build_svpp_milp

    return build_svpp_milp(inst, mtz=True)


def formulation_builders(inst: SvppInstance):
    from mobopt.models.svpp import build_svpp_milp, fixed_order_dp

    return [build_svpp_milp, fixed_order_dp]
