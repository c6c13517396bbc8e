r"""An arc-aware lower bound for SVPP, valid for the problem itself (routes included).

A tour pays, for each leg :math:`e` (a route from :math:`C_i` to :math:`C_j`, any option of
:attr:`~mobopt.instances.svpp.SvppInstance.leg_options`), its length :math:`D_e`, and on each
circle :math:`j` the reading-adjusted arc :math:`\alpha_j(e_{in}, e_{out})` between the arrival
of the leg in and the departure of the leg out. Split every arc into shares
:math:`a_j(e_{in}) + b_j(e_{out}) \le \alpha_j(e_{in}, e_{out})` for all pairs of legs that can
meet at :math:`j`; then every tour costs at least

.. math:: \sum_{e\in\text{tour}} \bigl(D_e + b_{tail(e)}(e) + a_{head(e)}(e)\bigr)
          \;\ge\; \mathrm{ATSP}\bigl(c_{ij} = \min_{e: i\to j} D_e + b_i(e) + a_j(e)\bigr),

and any lower bound on that ATSP (exact, or its subtour LP) is a lower bound on SVPP. Three
splits are tried (half of the row and column minima; the row minima first, then what is left
per column; the column minima first) and the best bound kept.
"""

from __future__ import annotations

import math

import numpy as np

from mobopt.instances.svpp import SvppInstance, arc_cost

__all__ = [
    "arc_share_bound",
    "direction_bound",
    "leg_option_list",
    "prune_leg_slots",
    "transition_bound",
]

_FIRST = np.array([0, 0, 1, 1])
_SECOND = np.array([0, 1, 0, 1])


def leg_option_list(inst: SvppInstance, slots=None):
    """Every leg option as flat arrays ``(tail, head, pair, length, phi_out, phi_in)`` (of the
    slot table ``slots`` when given, e.g. from :func:`prune_leg_slots`)."""
    L, po, pi = inst.leg_slots(True) if slots is None else slots
    q, i, j = np.nonzero(np.isfinite(L))
    return i, j, q % 4, L[q, i, j], po[q, i, j], pi[q, i, j]


def _shares(inst, tail, head, pair, phi_out, phi_in, how):
    n = inst.n
    R = inst.R
    fixed = inst.start is not None
    a = np.full(len(tail), -np.inf)
    b = np.full(len(tail), -np.inf)
    for j in range(n):
        ins = np.flatnonzero(head == j)
        outs = np.flatnonzero(tail == j)
        if not len(ins) or not len(outs):
            continue
        d_in = _SECOND[pair[ins]]
        d_out = _FIRST[pair[outs]]
        A = arc_cost(
            R,
            float(inst.ell[j]),
            phi_in[ins][:, None],
            phi_out[outs][None, :],
            d_out[None, :],
            inst.start_angle if fixed else None,
            j == 0,
        )
        ok = d_in[:, None] == d_out[None, :]
        if n > 2:
            ok &= tail[ins][:, None] != head[outs][None, :]
        if fixed and j == 0:
            ok &= d_out[None, :] == (0 if inst.start_direction == 1 else 1)
        A = np.where(ok, A, np.inf)
        if how == "half":
            ra, cb = 0.5 * A.min(axis=1), 0.5 * A.min(axis=0)
        elif how == "rows":
            ra = A.min(axis=1)
            fin = np.where(np.isfinite(ra), ra, 0.0)
            cb = (A - fin[:, None]).min(axis=0)
        else:
            cb = A.min(axis=0)
            fin = np.where(np.isfinite(cb), cb, 0.0)
            ra = (A - fin[None, :]).min(axis=1)
        a[ins] = ra
        b[outs] = cb
    return a, b


def arc_share_bound(
    inst: SvppInstance,
    *,
    tsp: str = "subtour-lp",
    time_limit: float | None = None,
    splits=("half", "rows", "cols"),
) -> tuple[float, dict]:
    """The best of the arc-share ATSP bounds over ``splits`` (see the module docstring)."""
    from mobopt.instances.atsp import AtspInstance
    from mobopt.solvers.atsp import assignment_bound, solve_atsp, subtour_lp_bound

    tail, head, pair, D, po, pi = leg_option_list(inst)
    n = inst.n
    best, info = -math.inf, {}
    for how in splits:
        a, b = _shares(inst, tail, head, pair, po, pi, how)
        cost = D + a + b  # -inf shares would only come from legs no tour can use
        cost = np.where(np.isfinite(a) & np.isfinite(b), cost, np.inf)
        c = np.full((n, n), np.inf)
        np.minimum.at(c, (tail, head), cost)
        fin = np.isfinite(c)
        big = 10.0 * (float(np.abs(c[fin]).max()) + 1.0) if fin.any() else 1.0
        c[~fin] = big
        shift = min(0.0, float(c.min()))
        c = c - shift  # the ATSP code wants non-negative costs; every tour has n legs
        np.fill_diagonal(c, 0.0)
        at = AtspInstance(c, name="svpp-arc-share")
        if tsp == "subtour-lp":
            try:
                v = subtour_lp_bound(at, time_limit=time_limit)
            except RuntimeError:
                v = float(assignment_bound(at))
        else:
            r = solve_atsp(at, time_limit=time_limit, seed=0)
            v = float(r.bound if r.bound is not None else 0.0)
        v += n * shift
        info[f"split_{how}"] = v
        best = max(best, v)
    return best, info


def _pair_costs(inst, how="rows", near=None):
    r"""``c[p, i, j]`` = the least share-adjusted cost of a leg option i -> j of pair p.

    With ``near`` (a number k) only the legs to the k nearest circles are listed
    (:meth:`SvppInstance.near_leg_options`); every other leg is priced at its shortest route
    :attr:`SvppInstance.leg_min` plus shares that hold whatever its end points: with
    :math:`\lambda_j` the least arc on :math:`C_j` (:math:`\max(\ell_j, 0)`), :math:`A_j` /
    :math:`B_j` the largest arrival / departure share of a listed leg, an unlisted leg gets
    :math:`\min(\lambda_j - B_j, \lambda_j/2)` at its head and
    :math:`\min(\lambda_i - A_i, \lambda_i/2)` at its tail, and a listed leg that meets no
    listed leg of the right direction gets :math:`A_j` (:math:`B_j`). Every pair of shares then
    sums to at most the arc (each arc is at least :math:`\lambda_j`)."""
    n = inst.n
    if near is None:
        tail, head, pair, D, po, pi = leg_option_list(inst)
        a, b = _shares(inst, tail, head, pair, po, pi, how)
        cost = np.where(np.isfinite(a) & np.isfinite(b), D + a + b, np.inf)
        c = np.full((4, n, n), np.inf)
        np.minimum.at(c, (pair, tail, head), cost)
        return c
    (tail, head, pair, D, po, pi), mask = inst.near_leg_options(near)
    a, b = _shares(inst, tail, head, pair, po, pi, how)
    lam = np.maximum(inst.ell, 0.0)
    Amax = np.full(n, -np.inf)
    Bmax = np.full(n, -np.inf)
    fa, fb = np.isfinite(a), np.isfinite(b)
    np.maximum.at(Amax, head[fa], a[fa])
    np.maximum.at(Bmax, tail[fb], b[fb])
    a = np.where(fa, a, Amax[head])
    b = np.where(fb, b, Bmax[tail])
    a_u = np.minimum(lam - Bmax, lam / 2)
    b_u = np.minimum(lam - Amax, lam / 2)
    cost = D + a + b
    c = np.full((4, n, n), np.inf)
    ok = np.isfinite(cost)
    np.minimum.at(c, (pair[ok], tail[ok], head[ok]), cost[ok])
    other = ~mask
    np.fill_diagonal(other, False)
    lm = inst.leg_min
    far = lm + b_u[None, :, None] + a_u[None, None, :]
    c = np.where(other[None], far, c)
    return c


def direction_bound(
    inst: SvppInstance,
    *,
    integer: bool = False,
    time_limit: float | None = None,
    how: str = "rows",
    near: int | None = None,
) -> tuple[float, dict]:
    r"""The arc-share bound with the directions kept: binary (or, by default, continuous)
    :math:`x_{ijp}` per direction pair at the share-adjusted cost, one leg out of and into every
    circle, the same direction on both sides of a circle (:math:`y_i`), and subtour rows on the
    aggregated :math:`X_{ij}` added by the ATSP separation until none is violated (with
    ``integer``, also on the cycles of each integer point). Every tour is a feasible point, so
    the optimum (or the LP value, or HiGHS's bound when the time limit stops it) is a lower
    bound on SVPP. ``near``: list only the legs to that many nearest circles
    (:func:`_pair_costs`); the reduced costs are then not for :func:`prune_leg_slots`."""
    import time

    from scipy.optimize import Bounds, LinearConstraint, linprog, milp
    from scipy.sparse import coo_array, csr_array

    from mobopt.instances.atsp import cycles_of_successor
    from mobopt.solvers.atsp import separate_subtours

    t0 = time.perf_counter()
    c = _pair_costs(inst, how, near)
    n = inst.n
    p, i, j = np.nonzero(np.isfinite(c))
    keep = i != j
    p, i, j = p[keep], i[keep], j[keep]
    if inst.start is not None:
        s0 = 0 if inst.start_direction == 1 else 1
        ok = ~((i == 0) & (_FIRST[p] != s0)) & ~((j == 0) & (_SECOND[p] != s0))
        p, i, j = p[ok], i[ok], j[ok]
    m = len(p)
    cost = np.r_[c[p, i, j], np.zeros(n)]
    shift = min(0.0, float(cost.min()))
    nv = m + n
    cols = np.arange(m)
    rows = [i, n + j, 2 * n + i, 3 * n + j]
    vals = [np.ones(m), np.ones(m), (_FIRST[p] == 0).astype(float), (_SECOND[p] == 0).astype(float)]
    r_all = np.concatenate(rows + [2 * n + np.arange(n), 3 * n + np.arange(n)])
    c_all = np.concatenate([cols] * 4 + [m + np.arange(n)] * 2)
    v_all = np.concatenate(vals + [-np.ones(n), -np.ones(n)])
    A_eq = coo_array((v_all, (r_all, c_all)), shape=(4 * n, nv)).tocsr()
    b_eq = np.r_[np.ones(2 * n), np.zeros(2 * n)]
    lo = np.zeros(nv)
    hi = np.ones(nv)
    if inst.start is not None:
        lo[m] = hi[m] = 1.0 if inst.start_direction == 1 else 0.0
    else:
        # a tour reversed has the same length; the shares are not symmetric, so no fixing
        pass
    cuts = []
    value = -math.inf
    lp_rounds = 0
    reduced = None

    def cut_matrix():
        if not cuts:
            return None
        rr, cc = [], []
        for k, S in enumerate(cuts):
            inS = np.zeros(n, dtype=bool)
            inS[list(S)] = True
            sel = np.flatnonzero(inS[i] & inS[j])
            rr.append(np.full(len(sel), k))
            cc.append(sel)
        rr, cc = np.concatenate(rr), np.concatenate(cc)
        return csr_array((np.ones(len(rr)), (rr, cc)), shape=(len(cuts), nv))

    status = "lp"
    while True:
        if time_limit is not None and time.perf_counter() - t0 > time_limit:
            status = "time-limit"
            break
        Cm = cut_matrix()
        A_ub = Cm
        b_ub = np.array([len(S) - 1 for S in cuts], dtype=float) if cuts else None
        res = linprog(
            cost,
            A_ub=A_ub,
            b_ub=b_ub,
            A_eq=A_eq,
            b_eq=b_eq,
            bounds=np.stack([lo, hi], 1),
            method="highs",
        )
        lp_rounds += 1
        if res.status != 0:
            break
        value = float(res.fun)
        reduced = np.maximum(np.asarray(res.lower.marginals[:m], dtype=float), 0.0)
        X = res.x[:m]
        agg = {}
        for a_, b_, v in zip(i.tolist(), j.tolist(), X.tolist()):
            if v > 1e-9:
                agg[(a_, b_)] = agg.get((a_, b_), 0.0) + v
        keys = list(agg)
        sets = separate_subtours(
            n,
            np.array([k[0] for k in keys]),
            np.array([k[1] for k in keys]),
            np.array([agg[k] for k in keys]),
            min_cut=True,
        )
        if not sets:
            break
        cuts.extend(sets)
    if integer and status == "lp":
        status = "mip"
        while True:
            left = None if time_limit is None else time_limit - (time.perf_counter() - t0)
            if left is not None and left <= 0.05:
                status = "time-limit"
                break
            cons = [LinearConstraint(A_eq, b_eq, b_eq)]
            Cm = cut_matrix()
            if Cm is not None:
                cons.append(
                    LinearConstraint(Cm, -np.inf, np.array([len(S) - 1 for S in cuts], float))
                )
            integ = np.r_[np.ones(m), np.ones(n)]
            opts = {"disp": False}
            if left is not None:
                opts["time_limit"] = left
            res = milp(
                cost, constraints=cons, integrality=integ, bounds=Bounds(lo, hi), options=opts
            )
            mb = getattr(res, "mip_dual_bound", None)
            if res.x is None:
                if mb is not None and np.isfinite(mb):
                    value = max(value, float(mb))
                status = "time-limit"
                break
            if res.status != 0:
                if mb is not None and np.isfinite(mb):
                    value = max(value, float(mb))
                status = "time-limit"
                break
            X = res.x[:m]
            succ = -np.ones(n, dtype=np.int64)
            used = np.flatnonzero(X > 0.5)
            succ[i[used]] = j[used]
            cyc = cycles_of_successor(succ)
            value = max(value, float(res.fun))
            if len(cyc) == 1:
                break
            cuts.extend(frozenset(int(v) for v in cc) for cc in cyc)
    del shift
    rc = np.full((4, n, n), np.inf)
    lp_value = value if status != "mip" else None
    if reduced is not None:
        rc[p, i, j] = reduced
    return value, {
        "status": status,
        "lp_rounds": lp_rounds,
        "cuts": len(cuts),
        "seconds": time.perf_counter() - t0,
        "reduced_costs": rc,
        "pair_costs": c,
        "lp_value": lp_value,
        "how": how,
        "near": near,
    }


def prune_leg_slots(inst: SvppInstance, upper: float, value: float, info: dict, keep=()):
    r"""The leg slots of :meth:`SvppInstance.leg_slots` without the legs no tour shorter than
    ``upper`` can use (``length`` set to ``inf``; the slots ``keep``, triples ``(q, i, j)`` of
    the incumbent, always stay, so the model keeps a feasible point): a tour through option :math:`e` of
    :math:`(i, j, p)` costs at least the LP value of :func:`direction_bound` plus the reduced
    cost of :math:`x_{ijp}` plus :math:`c_e - c_{ijp}` (its share-adjusted cost above the
    least one of its pair). ``value``, ``info`` come from :func:`direction_bound` (LP run).
    Returns the triple and how many legs were dropped."""
    L, po, pi = inst.leg_slots(True)
    tail, head, pair, D, po_e, pi_e = leg_option_list(inst)
    a, b = _shares(inst, tail, head, pair, po_e, pi_e, info["how"])
    ce = np.where(np.isfinite(a) & np.isfinite(b), D + a + b, np.inf)
    c = info["pair_costs"]
    rc = info["reduced_costs"]
    with np.errstate(invalid="ignore"):  # inf - inf: a leg no tour can use, dropped below
        lb_e = value + rc[pair, tail, head] + (ce - c[pair, tail, head])
    slack = 1e-6 * max(1.0, abs(upper))
    drop = ~(lb_e <= upper + slack)
    q, i, j = np.nonzero(np.isfinite(L))
    L2 = L.copy()
    L2[q[drop], i[drop], j[drop]] = np.inf
    for qq, ii, jj in keep:
        L2[qq, ii, jj] = L[qq, ii, jj]
    return (L2, po, pi), int(drop.sum())


def transition_bound(
    inst: SvppInstance,
    *,
    near: int | None = None,
    time_limit: float | None = None,
    slots=None,
) -> tuple[float, dict]:
    r"""The LP of the transition model over every leg option, with subtour rows: the best bound
    any split of the arcs into shares can give (the shares are its duals).

    Columns: :math:`x_e` per leg option, :math:`w_\tau` per transition :math:`\tau=(e_{in},
    e_{out})` at a circle (same direction, not straight back) at its reading-adjusted arc,
    :math:`y_i`. Rows: one leg out of and into every circle, directions, flow
    :math:`\sum_{\tau\ni e} w_\tau = x_e` on both ends of every leg, subtour rows on the
    aggregated :math:`X_{ij}` by the ATSP separation until none is violated. With ``near`` only
    the options to the ``near`` nearest circles are listed; every other pair of circles gets one
    leg per direction pair at its shortest route (:attr:`SvppInstance.leg_min`) whose ends meet a
    *wild* transition slot at each circle, priced at the least arc :math:`\max(\ell_j, 0)`. Every
    tour maps to a feasible point of no larger cost, so the LP value is a lower bound on SVPP.
    ``slots``: a pruned slot table (:func:`prune_leg_slots` with an upper bound U); the value is
    then a lower bound on every tour shorter than U, so ``min(U, value)`` bounds SVPP."""
    import time

    from scipy.optimize import linprog
    from scipy.sparse import coo_array, csr_array

    from mobopt.solvers.atsp import separate_subtours

    t0 = time.perf_counter()
    n = inst.n
    R = inst.R
    fixed = inst.start is not None
    s0 = None if not fixed else (0 if inst.start_direction == 1 else 1)
    if near is None:
        tail, head, pair, D, po, pi = leg_option_list(inst, slots)
        ftail = fhead = fpair = np.zeros(0, dtype=np.int64)
        fD = np.zeros(0)
    else:
        (tail, head, pair, D, po, pi), mask = inst.near_leg_options(near)
        other = ~mask
        np.fill_diagonal(other, False)
        lm = inst.leg_min
        fpair, ftail, fhead = np.nonzero(other[None] & np.isfinite(lm))
        fD = lm[fpair, ftail, fhead]
    if fixed:
        ok = ~((tail == 0) & (_FIRST[pair] != s0)) & ~((head == 0) & (_SECOND[pair] != s0))
        tail, head, pair, D, po, pi = (x[ok] for x in (tail, head, pair, D, po, pi))
        ok = ~((ftail == 0) & (_FIRST[fpair] != s0)) & ~((fhead == 0) & (_SECOND[fpair] != s0))
        ftail, fhead, fpair, fD = (x[ok] for x in (ftail, fhead, fpair, fD))
    E, F = len(tail), len(ftail)
    lam = np.maximum(inst.ell, 0.0)
    # transitions: (in index, out index, cost); index E + j = wild in / wild out of circle j
    t_in, t_out, t_c = [], [], []
    wild = near is not None
    for j in range(n):
        ins = np.flatnonzero(head == j)
        outs = np.flatnonzero(tail == j)
        if len(ins) and len(outs):
            d_in = _SECOND[pair[ins]]
            d_out = _FIRST[pair[outs]]
            A = arc_cost(
                R,
                float(inst.ell[j]),
                pi[ins][:, None],
                po[outs][None, :],
                d_out[None, :],
                inst.start_angle if fixed else None,
                j == 0,
            )
            ok = d_in[:, None] == d_out[None, :]
            if n > 2:
                ok &= tail[ins][:, None] != head[outs][None, :]
            r_, c_ = np.nonzero(ok & np.isfinite(A))
            t_in.append(ins[r_])
            t_out.append(outs[c_])
            t_c.append(A[r_, c_])
        if wild:
            t_in.append(ins)
            t_out.append(np.full(len(ins), E + j))
            t_c.append(np.full(len(ins), lam[j]))
            t_in.append(np.full(len(outs), E + j))
            t_out.append(outs)
            t_c.append(np.full(len(outs), lam[j]))
            t_in.append(np.array([E + j]))
            t_out.append(np.array([E + j]))
            t_c.append(np.array([lam[j]]))
    t_in = np.concatenate(t_in) if t_in else np.zeros(0, dtype=np.int64)
    t_out = np.concatenate(t_out) if t_out else np.zeros(0, dtype=np.int64)
    t_c = np.concatenate(t_c) if t_c else np.zeros(0)
    T = len(t_in)
    # columns: x known [0, E), x far [E, E+F), w [E+F, E+F+T), y [.., +n)
    ox, of, ow, oy = 0, E, E + F, E + F + T
    nv = oy + n
    all_tail = np.r_[tail, ftail]
    all_head = np.r_[head, fhead]
    all_pair = np.r_[pair, fpair]
    X = np.arange(E + F)
    rows, cols, vals = [], [], []

    def add(r, c, v):
        rows.append(np.asarray(r, dtype=np.int64))
        cols.append(np.asarray(c, dtype=np.int64))
        vals.append(np.broadcast_to(np.asarray(v, dtype=float), np.shape(r)).copy())

    # degrees (rows 0..2n), directions (2n..4n)
    add(all_tail, X, 1.0)
    add(n + all_head, X, 1.0)
    plus_out = _FIRST[all_pair] == 0
    plus_in = _SECOND[all_pair] == 0
    add(2 * n + all_tail[plus_out], X[plus_out], 1.0)
    add(3 * n + all_head[plus_in], X[plus_in], 1.0)
    add(2 * n + np.arange(n), oy + np.arange(n), -1.0)
    add(3 * n + np.arange(n), oy + np.arange(n), -1.0)
    # flows: row 4n + e (arrival end of e), 4n + E + e (departure end); wild: 4n + 2E + j
    # (wild out of j: far legs out of j), 4n + 2E + n + j (wild in: far legs into j)
    base = 4 * n
    W = ow + np.arange(T)
    known_in = t_in < E
    add(base + t_in[known_in], W[known_in], 1.0)
    add(base + np.arange(E), ox + np.arange(E), -1.0)
    known_out = t_out < E
    add(base + E + t_out[known_out], W[known_out], 1.0)
    add(base + E + np.arange(E), ox + np.arange(E), -1.0)
    nrows = base + 2 * E
    if wild:
        wo = ~known_out
        add(base + 2 * E + (t_out[wo] - E), W[wo], 1.0)
        add(base + 2 * E + ftail, of + np.arange(F), -1.0)
        wi = ~known_in
        add(base + 2 * E + n + (t_in[wi] - E), W[wi], 1.0)
        add(base + 2 * E + n + fhead, of + np.arange(F), -1.0)
        nrows += 2 * n
    A_eq = coo_array(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(nrows, nv)
    ).tocsr()
    b_eq = np.zeros(nrows)
    b_eq[: 2 * n] = 1.0
    cost = np.r_[D, fD, t_c, np.zeros(n)]
    bounds = np.zeros((nv, 2))
    bounds[:, 1] = 1.0
    if fixed:
        bounds[oy, :] = 1.0 if s0 == 0 else 0.0
    cuts: list = []
    value = -math.inf
    rounds = 0
    status = "lp"
    while True:
        if time_limit is not None and time.perf_counter() - t0 > time_limit:
            status = "time-limit"
            break
        A_ub = b_ub = None
        if cuts:
            rr, cc = [], []
            for k, S in enumerate(cuts):
                inS = np.zeros(n, dtype=bool)
                inS[list(S)] = True
                sel = np.flatnonzero(inS[all_tail] & inS[all_head])
                rr.append(np.full(len(sel), k))
                cc.append(sel)
            rr, cc = np.concatenate(rr), np.concatenate(cc)
            A_ub = csr_array((np.ones(len(rr)), (rr, cc)), shape=(len(cuts), nv))
            b_ub = np.array([len(S) - 1 for S in cuts], dtype=float)
        opts = {}
        if time_limit is not None:
            opts["time_limit"] = max(time_limit - (time.perf_counter() - t0), 0.05)
        res = linprog(
            cost,
            A_ub=A_ub,
            b_ub=b_ub,
            A_eq=A_eq,
            b_eq=b_eq,
            bounds=bounds,
            method="highs",
            options=opts,
        )
        rounds += 1
        if res.status != 0:
            status = "time-limit" if res.status == 1 else f"lp status {res.status}"
            break
        value = float(res.fun)
        xv = res.x[: E + F]
        agg: dict = {}
        for a_, b_, v in zip(all_tail.tolist(), all_head.tolist(), xv.tolist()):
            if v > 1e-9:
                agg[(a_, b_)] = agg.get((a_, b_), 0.0) + v
        keys = list(agg)
        sets = separate_subtours(
            n,
            np.array([k[0] for k in keys]),
            np.array([k[1] for k in keys]),
            np.array([agg[k] for k in keys]),
            min_cut=True,
        )
        if not sets:
            break
        cuts.extend(sets)
    return value, {
        "status": status,
        "lp_rounds": rounds,
        "cuts": len(cuts),
        "legs": E + F,
        "transitions": T,
        "seconds": time.perf_counter() - t0,
    }
