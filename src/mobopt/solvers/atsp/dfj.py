r"""The DFJ cut loop behind ``exact``: the model in matrix form on one highspy object
(:class:`DfjModel`) and the loop that drives it (:class:`DfjCutLoop`).

The loop keeps three numbers and moves them towards each other until they meet:

* ``ub``, the length of the incumbent tour (always re-measured on the matrix);
* ``lb``, a proven lower bound (assignment, then the subtour LP, then MIP bounds);
* ``lp_bound``, the last LP value, used for reduced-cost arc fixing.

Each step is one method: :meth:`DfjCutLoop.lp_phase` (separate subtours on LP points until none is
violated), :meth:`DfjCutLoop.fix_arcs` (reduced-cost fixing against ``ub``),
:meth:`DfjCutLoop.probe` (LP probing: an arc whose forced-in LP exceeds ``ub`` is fixed to 0) and
:meth:`DfjCutLoop.mip_round` (one MIP re-solve with the current cuts; every integer point HiGHS met
adds a cut per cycle and is patched into a candidate tour). :meth:`DfjCutLoop.run` strings them
together. HiGHS is reached only through :mod:`mobopt.solvers.highs` (``new_highs``,
``apply_options``, ``highs_options``, ``model_status``) plus the model edits of highspy itself.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from mobopt.core.errors import InstanceError
from mobopt.core.results import Status, Stop
from mobopt.instances.atsp import AtspInstance, cycles_of_successor, tour_length

from .common import _brute_force, _ceil_bound, _successor_of, _tour_from_successor
from .heuristics import assignment, karp_patch
from .or_opt import or_opt_ils, or_opt_tour
from .separation import arc_index, separate_subtours

__all__ = ["DfjModel", "DfjCutLoop", "SEARCH_SHARE"]

#: the share of the time limit the iterated Or-3opt may take while the gap is open
SEARCH_SHARE = 0.25
#: its kick budget and its stall limit (kicks without a better tour), per city
SEARCH_KICKS_PER_CITY = 30
SEARCH_STALL_PER_CITY = 10

#: arc probing runs only while reduced-cost fixing has left at most this many arcs per city
#: (then most probes fix their arc and the LP over the rest often closes the gap; with more arcs
#: left, as on p43, ftv70 and ftv170, probing costs more than the MIP re-solves it saves)
PROBE_MAX_FREE_PER_CITY = 10
#: ... and while (unfixed arcs) x (cities) is at most this: there is one probe per unfixed arc and
#: each probe LP costs about O(n) simplex work (kro124p, n = 100, about 7 n arcs left: 0.9 s of
#: probing against a MIP of 0.4-1 s)
PROBE_MAX_WORK = 40_000
#: a probing pass stops once fewer than PROBE_MIN_HITS of its last PROBE_WINDOW probes fixed an arc
PROBE_WINDOW = 20
PROBE_MIN_HITS = 0.3
#: at most this many probing passes per call (a pass repeats only while it fixed a tenth of its arcs)
PROBE_PASSES = 3


def _add_arc_lp(h, n: int, tails: np.ndarray, heads: np.ndarray, cost: np.ndarray) -> None:
    """One column in [0, 1] per arc, then the out-degree rows (one per tail, in city order) and the
    in-degree rows (one per head), each = 1."""
    k = len(tails)
    h.addCols(
        k,
        cost,
        np.zeros(k),
        np.ones(k),
        0,
        np.zeros(0, dtype=np.int32),
        np.zeros(0, dtype=np.int32),
        np.zeros(0),
    )
    order_out = np.argsort(tails, kind="stable")
    order_in = np.argsort(heads, kind="stable")
    idx = np.concatenate([order_out, order_in]).astype(np.int32)
    counts = np.concatenate([np.bincount(tails, minlength=n), np.bincount(heads, minlength=n)])
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.int32)
    h.addRows(2 * n, np.ones(2 * n), np.ones(2 * n), len(idx), starts, idx, np.ones(len(idx)))


def _add_subtour_rows(
    h, hp, col: np.ndarray, sets: Iterable[frozenset[int]], *, skip_slack: bool = False
) -> int:
    """Add x(A(S)) <= |S| - 1 for each set, over the columns ``col[i, j] >= 0``; with ``skip_slack``
    a row with at most |S| - 1 columns (it cannot be violated) is left out. Returns the rows added."""
    starts, idx, up = [], [], []
    total = 0
    for S in sets:
        s = np.array(sorted(S), dtype=np.int64)
        block = col[np.ix_(s, s)]
        cols = block[block >= 0]
        if skip_slack and len(cols) <= len(s) - 1:
            continue
        starts.append(total)
        idx.append(cols)
        total += len(cols)
        up.append(len(s) - 1.0)
    if starts:
        h.addRows(
            len(starts),
            np.full(len(starts), -hp.kHighsInf),
            np.array(up),
            total,
            np.array(starts, dtype=np.int32),
            np.concatenate(idx).astype(np.int32),
            np.ones(total),
        )
    return len(starts)


class DfjModel:
    """The DFJ model in matrix form (one highspy model kept across all re-solves): one column per
    arc (row-major, i != j), the out- and in-degree rows, then subtour rows as they are added."""

    def __init__(self, inst: AtspInstance, *, threads=None, seed=None, solver_options=None):
        import highspy

        from mobopt.solvers.highs import apply_options, highs_options, new_highs

        self.hp = highspy
        self.inst = inst
        self.n = n = inst.n
        self.tails, self.heads, self.col = arc_index(n)
        self.m = m = len(self.tails)
        self.cost = inst.cost[self.tails, self.heads].astype(float)
        h = new_highs()
        apply_options(h, highs_options(threads=threads, seed=seed, solver_options=solver_options))
        _add_arc_lp(h, n, self.tails, self.heads, self.cost)
        self.h = h
        self.cuts: dict[frozenset[int], None] = {}
        self.fixed = np.zeros(m, dtype=bool)
        self.integer = False

    # -- model edits
    def add_cuts(self, sets: Iterable[frozenset[int]]) -> int:
        """Add the subtour rows x(A(S)) <= |S| - 1 not added yet; returns how many are new."""
        new = [S for S in sets if S not in self.cuts]
        for S in new:
            self.cuts[S] = None
        return _add_subtour_rows(self.h, self.hp, self.col, new)

    def set_integer(self, flag: bool) -> None:
        if flag == self.integer:
            return
        kind = self.hp.HighsVarType.kInteger if flag else self.hp.HighsVarType.kContinuous
        self.h.changeColsIntegrality(
            self.m, np.arange(self.m, dtype=np.int32), np.array([kind] * self.m)
        )
        self.integer = flag

    def fix_to_zero(self, mask: np.ndarray) -> int:
        new = mask & ~self.fixed
        k = int(new.sum())
        if k:
            cols = np.nonzero(new)[0].astype(np.int32)
            self.h.changeColsBounds(k, cols, np.zeros(k), np.zeros(k))
            self.fixed |= new
        return k

    def set_start(self, tour: Sequence[int]) -> None:
        """Hand ``tour`` to HiGHS as a MIP start."""
        xs = np.zeros(self.m)
        xs[self.col[np.arange(self.n), _successor_of(tour)]] = 1.0
        sol = self.hp.HighsSolution()
        sol.col_value = xs.tolist()
        sol.value_valid = True
        self.h.setSolution(sol)

    # -- solves
    def run(self, time_left: float | None, options: Mapping[str, Any] | None = None):
        """Solve with ``options`` for at most ``time_left`` seconds; returns (Status, Stop, HiGHS status)."""
        from mobopt.solvers.highs import apply_options, highs_options, model_status

        opts = highs_options(time_limit=time_left, mip=False)
        if time_left is None:
            opts["time_limit"] = float(self.hp.kHighsInf)
        opts.update(options or {})
        apply_options(self.h, opts)
        self.h.run()
        ms = self.h.getModelStatus()
        has_solution = int(self.h.getInfo().primal_solution_status) >= 2
        status, stop = model_status(ms, has_solution)
        return status, stop, ms

    def values(self) -> np.ndarray:
        return np.asarray(self.h.getSolution().col_value, dtype=float)

    def successor_from(self, x: np.ndarray) -> np.ndarray | None:
        """Successor array of an integral point, or None when x is not a cycle cover."""
        use = x > 0.5
        succ = -np.ones(self.n, dtype=np.int64)
        succ[self.tails[use]] = self.heads[use]
        if use.sum() != self.n or np.any(succ < 0) or len(set(succ.tolist())) != self.n:
            return None
        return succ


class _FreeArcLp:
    """The LP of a :class:`DfjModel` over its unfixed arcs only (the degree rows and every subtour
    row restricted to them), on a highspy object of its own, without presolve: the many small
    re-solves of arc probing run on it, each a few dual simplex iterations from the last basis."""

    def __init__(self, model: DfjModel, time_left: float | None):
        from mobopt.solvers.highs import apply_options, highs_options, new_highs

        hp = model.hp
        self.hp = hp
        n = model.n
        self.arcs = np.nonzero(~model.fixed)[0]
        k = len(self.arcs)
        self.tails, self.heads = model.tails[self.arcs], model.heads[self.arcs]
        self.pos = -np.ones((n, n), dtype=np.int64)
        self.pos[self.tails, self.heads] = np.arange(k)
        h = new_highs()
        opts = highs_options(time_limit=time_left, mip=False)
        if time_left is None:
            opts["time_limit"] = float(hp.kHighsInf)
        opts["presolve"] = "off"
        apply_options(h, opts)
        _add_arc_lp(h, n, self.tails, self.heads, model.cost[self.arcs])
        self.h = h
        self.add_cuts(model.cuts)

    def add_cuts(self, sets: Iterable[frozenset[int]]) -> None:
        """Add the subtour rows of ``sets`` over the unfixed arcs (a row with at most |S| - 1 of
        them cannot be violated and is left out)."""
        _add_subtour_rows(self.h, self.hp, self.pos, sets, skip_slack=True)

    def set_bounds(self, j: int, lo: float, up: float) -> None:
        self.h.changeColsBounds(1, np.array([j], dtype=np.int32), np.array([lo]), np.array([up]))

    def solve(self):
        """The HiGHS model status and objective value of the LP as it stands."""
        self.h.run()
        return self.h.getModelStatus(), float(self.h.getInfo().objective_function_value)

    def values(self) -> np.ndarray:
        return np.asarray(self.h.getSolution().col_value, dtype=float)


def _incumbent_from_cover(
    c: np.ndarray, succ: np.ndarray, kicks: int = 0, seed=0, target: float | None = None
) -> list[int]:
    """Patch an integer cycle cover into a tour and improve it (a short iterated Or-3opt)."""
    t = karp_patch(c, succ)
    if len(t) >= 4:
        t, _ = or_opt_ils(c, t, seed=seed, kicks=kicks, target=target)
    return t


def _cycle_sets(n: int, cycles: Iterable[Sequence[int]]) -> list[frozenset[int]]:
    """One subtour set per cycle, each given as its smaller side."""
    out = []
    for cyc in cycles:
        S = set(int(v) for v in cyc)
        if len(S) > n // 2:
            S = set(range(n)) - S
        out.append(frozenset(S))
    return out


class DfjCutLoop:
    """One run of the DFJ cut loop on ``inst``; :meth:`run` returns the dict ``exact`` reports.

    ``info`` collects the counters that end up in the result's metrics.
    """

    def __init__(
        self,
        inst: AtspInstance,
        *,
        time_limit=None,
        seed=None,
        threads=None,
        start=None,
        heuristic_kicks: int | None = None,
        arc_fixing: bool = True,
        mip_start: bool = True,
        min_cut: bool = True,
        solver_options=None,
        log: Callable[[str], None] | None = None,
    ):
        self.t0 = time.perf_counter()
        self.time_limit = None if time_limit is None else float(time_limit)
        self.deadline = None if time_limit is None else self.t0 + float(time_limit)
        self.inst, self.c, self.n, self.integral = inst, inst.cost, inst.n, inst.integral
        self.seed, self.threads, self.solver_options = seed, threads, solver_options
        self.start, self.heuristic_kicks = start, heuristic_kicks
        self.arc_fixing, self.mip_start, self.min_cut = arc_fixing, mip_start, min_cut
        self.log = log
        self.info: dict[str, Any] = {
            "lp_rounds": 0,
            "mip_solves": 0,
            "arcs_fixed": 0,
            "cuts": 0,
            "mip_starts": 0,
        }
        self.tour: list[int] | None = None
        self.ub = math.inf
        self.lb = -math.inf
        self.lp_bound: float | None = None
        self.model: DfjModel | None = None
        self._probed_at = math.inf  # the incumbent length at the last probing

    # -- clock and gap
    def time_left(self) -> float | None:
        return None if self.deadline is None else max(self.deadline - time.perf_counter(), 0.0)

    def out_of_time(self) -> bool:
        tl = self.time_left()
        return tl is not None and tl <= 0

    def closed(self) -> bool:
        """The bound meets the incumbent (integer costs: rounded up)."""
        if self.integral:
            return _ceil_bound(self.lb, True) >= self.ub
        return self.lb >= self.ub - 1e-9 * max(1.0, abs(self.ub))

    def offer(self, tour: Sequence[int]) -> bool:
        """Keep ``tour`` when it is shorter than the incumbent (measured on the matrix)."""
        v = tour_length(self.c, tour)
        if v < self.ub:
            self.tour, self.ub = [int(x) for x in tour], v
            return True
        return False

    # -- steps
    def _step(self, name: str, t_start: float, bound_from: str | None = None) -> bool:
        """Record how long step ``name`` took and, the first time the gap is closed, that it closed it."""
        self.info[f"{name}_s"] = time.perf_counter() - t_start
        if bound_from is not None:
            self.info["bound_from"] = bound_from
        if self.closed() and "closed_by" not in self.info:
            self.info["closed_by"] = name
        return self.closed()

    def cheap_bound_and_tour(self) -> bool:
        """Step 1: the assignment bound and its patched tour (or the given start tour); step 2: one
        Or-3opt descent. True when the gap is closed already (rbg*: the assignment is the optimum)."""
        c, n = self.c, self.n
        ts = time.perf_counter()
        succ, ap = assignment(c)
        self.lb = ap
        self.info["assignment_bound"] = ap
        if self.start is not None:
            try:
                tour = [int(v) for v in self.start]
            except (TypeError, ValueError):
                raise InstanceError(
                    f"expected a tour (list of city indices), got {self.start!r}", "start"
                ) from None
            if sorted(tour) != list(range(n)):
                raise InstanceError(f"a start tour must be a permutation of 0..{n - 1}", "start")
            self.offer(tour)
        else:
            self.offer(karp_patch(c, succ))
        self.info["patching_length"] = self.ub
        if self._step("assignment", ts, "assignment"):
            return True
        if n >= 4:
            ts = time.perf_counter()
            self.offer(or_opt_tour(c, self.tour)[0])
            self.info["or_opt_length"] = self.ub
            if self._step("or_opt", ts):
                return True
        return False

    def local_search(self) -> bool:
        """Step 4, only while the gap is open: iterated Or-3opt aimed at the rounded-up bound, within
        :data:`SEARCH_SHARE` of the time limit; ``heuristic_kicks`` kicks (default 30 n, and it stops
        after 10 n kicks without a better tour; on p43 a better incumbent saves most MIP time)."""
        n = self.n
        if n < 5 or self.start is not None and self.heuristic_kicks is None:
            return self.closed()
        ts = time.perf_counter()
        kicks = (
            SEARCH_KICKS_PER_CITY * n if self.heuristic_kicks is None else int(self.heuristic_kicks)
        )
        share = None if self.deadline is None else self.t0 + SEARCH_SHARE * self.time_limit
        target = _ceil_bound(self.lb, self.integral)
        tour, counts = or_opt_ils(
            self.c,
            self.tour,
            seed=0 if self.seed is None else self.seed,
            kicks=kicks,
            deadline=share,
            target=target,
            stall=None if self.heuristic_kicks else SEARCH_STALL_PER_CITY * n,
        )
        self.offer(tour)
        self.info["search_kicks"] = counts["kicks"]
        return self._step("local_search", ts)

    def build_model(self) -> DfjModel:
        if self.model is None:
            self.model = DfjModel(
                self.inst, threads=self.threads, seed=self.seed, solver_options=self.solver_options
            )
        return self.model

    def lp_phase(self) -> bool:
        """Cut loop on the LP; True when it converged (no violated subtour constraint, or no cycle
        cover avoids the fixed arcs: then the gap is closed)."""
        model = self.build_model()
        model.set_integer(False)
        while True:
            if self.out_of_time():
                return False
            status, _, ms = model.run(self.time_left())
            if ms == model.hp.HighsModelStatus.kInfeasible and model.fixed.any():
                # no cycle cover avoids the fixed arcs, and every tour using one costs at least ub
                self.lb = max(self.lb, self.ub)
                return True
            if status != Status.OPTIMAL:
                return False
            self.info["lp_rounds"] += 1
            z = float(model.h.getInfo().objective_function_value)
            if self.log:
                self.log(
                    f"LP {self.info['lp_rounds']}: z {z}, cuts {len(model.cuts)}, ub {self.ub}"
                )
            self.lp_bound = z
            # with arcs fixed the LP is over the remaining arcs: it bounds only the tours that
            # avoid them, and the others cost at least ub
            self.lb = max(self.lb, min(self.ub, z))
            cuts = separate_subtours(
                self.n, model.tails, model.heads, model.values(), min_cut=self.min_cut, shrink=True
            )
            if not cuts:
                return True
            self.info["cuts"] += model.add_cuts(cuts)

    def fix_arcs(self) -> None:
        """Reduced-cost fixing: an arc at 0 whose reduced cost exceeds ``ub - z_LP`` (minus 1 for
        integer costs) is in no better tour; fix it to 0."""
        if not self.arc_fixing or self.lp_bound is None or self.closed():
            return
        model = self.model
        sol = model.h.getSolution()
        d = np.asarray(sol.col_dual, dtype=float)
        x = np.asarray(sol.col_value, dtype=float)
        slack = self.ub - self.lp_bound - (1.0 if self.integral else 0.0)
        eps = 1e-6 * max(1.0, abs(self.ub))
        self.info["arcs_fixed"] += model.fix_to_zero((x < 1e-9) & (d > slack + eps))

    def _probe_cutoff(self) -> float:
        """An LP value above this shows that no tour shorter than the incumbent is in that LP's
        region (integer costs: no tour of at most ub - 1)."""
        eps = 1e-6 * max(1.0, abs(self.ub))
        return self.ub - 1.0 + eps if self.integral else self.ub + eps

    def probe(self) -> bool:
        """Arc probing. For each unfixed arc below 1 in the LP, largest reduced cost first, solve the
        LP with the arc forced to 1 (on :class:`_FreeArcLp`), adding the strongly-connected-component
        subtour cuts of its points until none is violated; when that LP is infeasible or above
        :meth:`_probe_cutoff`, no tour shorter than the incumbent uses the arc, and it is fixed to 0
        (every such tour avoids the arcs fixed before, so the fixings add up). A pass stops early
        when the recent probes rarely fix (:data:`PROBE_WINDOW`, :data:`PROBE_MIN_HITS`); passes
        repeat (:data:`PROBE_PASSES`) while one fixes a tenth of its arcs. Each pass ends with the
        LP cut loop on the model, which closes the gap when the LP over the remaining arcs reaches
        the incumbent or has no cycle cover; then reduced-cost fixing. Runs only with
        ``arc_fixing``, an incumbent and a converged LP, and while few arcs are unfixed
        (:data:`PROBE_MAX_FREE_PER_CITY`, :data:`PROBE_MAX_WORK`). True when the gap is closed."""
        model = self.model
        if (
            not self.arc_fixing
            or model is None
            or self.lp_bound is None
            or not math.isfinite(self.ub)
            or self.closed()
        ):
            return self.closed()
        free = int((~model.fixed).sum())
        if free > PROBE_MAX_FREE_PER_CITY * self.n or free * self.n > PROBE_MAX_WORK:
            return False
        self._probed_at = self.ub
        ts = time.perf_counter()
        M = model.hp.HighsModelStatus
        model.set_integer(False)
        cutoff = self._probe_cutoff()
        lps = fixed_here = 0
        converged = False  # whether the model's LP solution is optimal for its current bounds
        for _ in range(PROBE_PASSES):
            if self.out_of_time():
                break
            sol = model.h.getSolution()
            x0 = np.asarray(sol.col_value, dtype=float)
            d0 = np.asarray(sol.col_dual, dtype=float)
            if (
                len(x0) != model.m or len(d0) != model.m
            ):  # only the order of the probes depends on them
                x0, d0 = np.zeros(model.m), np.zeros(model.m)
            lp = _FreeArcLp(model, self.time_left())
            ms, _ = lp.solve()
            if ms != M.kOptimal:
                converged = self.lp_phase()
                break
            cand = np.nonzero(x0[lp.arcs] < 1.0 - 1e-6)[0]
            cand = cand[np.argsort(-d0[lp.arcs[cand]], kind="stable")]
            fixed_pass = 0
            hits: list[int] = []
            recent: list[bool] = []
            for j in cand:
                if self.out_of_time():
                    break
                lp.set_bounds(int(j), 1.0, 1.0)
                hit = False
                while True:
                    ms, z = lp.solve()
                    lps += 1
                    if ms == M.kInfeasible or (ms == M.kOptimal and z > cutoff):
                        hit = True
                        break
                    if ms != M.kOptimal:
                        break
                    cuts = separate_subtours(self.n, lp.tails, lp.heads, lp.values(), min_cut=False)
                    if not cuts:
                        break
                    self.info["cuts"] += model.add_cuts(cuts)
                    lp.add_cuts(cuts)
                if hit:
                    lp.set_bounds(int(j), 0.0, 0.0)
                    hits.append(int(lp.arcs[j]))
                    fixed_pass += 1
                else:
                    lp.set_bounds(int(j), 0.0, 1.0)
                recent.append(hit)
                if (
                    len(recent) >= PROBE_WINDOW
                    and sum(recent[-PROBE_WINDOW:]) < PROBE_MIN_HITS * PROBE_WINDOW
                ):
                    break
            if hits:  # on the model once per pass (the probe LP has them at 0 already)
                mask = np.zeros(model.m, dtype=bool)
                mask[hits] = True
                model.fix_to_zero(mask)
            fixed_here += fixed_pass
            # the LP over the remaining arcs: the bound, and the next pass's reduced costs
            converged = self.lp_phase()
            if not converged or self.closed() or fixed_pass < 0.1 * max(1, len(cand)):
                break
        self.info["probe_lps"] = self.info.get("probe_lps", 0) + lps
        self.info["arcs_probed_out"] = self.info.get("arcs_probed_out", 0) + fixed_here
        self.info["probe_s"] = self.info.get("probe_s", 0.0) + time.perf_counter() - ts
        if self.log:
            self.log(
                f"probe: {lps} LPs, {fixed_here} arcs fixed, {int(model.fixed.sum())}/{model.m} fixed, "
                f"lp {self.lp_bound}, ub {self.ub}, {time.perf_counter() - ts:.2f} s"
            )
        if converged:
            self.fix_arcs()
        if self.closed() and "closed_by" not in self.info:
            self.info["closed_by"] = "probe"
            self.info["bound_from"] = "LP after probing"
        return self.closed()

    def _mip_options(self, no_presolve: bool) -> dict[str, Any]:
        opts: dict[str, Any] = {"mip_improving_solution_save": True}
        if self.integral:
            # integer costs: a gap below 1 is closed. (No cutoff at ub - 1: HiGHS 1.16 ignores
            # ``objective_bound`` in the MIP solver, with a warning, and keeps it for the LP
            # re-solves that follow, which it can then stop early.)
            opts.update(mip_rel_gap=0.0, mip_abs_gap=1.0 - 1e-6)
        else:
            opts.update(mip_rel_gap=1e-10, mip_abs_gap=1e-9 * max(1.0, abs(self.ub)))
        opts["presolve"] = "off" if no_presolve else "choose"
        return opts

    def _integer_points(self, has_final: bool) -> list[np.ndarray]:
        """Every integer point HiGHS met in the last MIP solve: its improving solutions, then the final one."""
        model = self.model
        points = []
        for sv in model.h.getSavedMipSolutions():
            xv = np.asarray(sv.col_value, dtype=float)
            if len(xv) == model.m:
                points.append(xv)
        if has_final:
            points.append(model.values())
        return points

    def _trusted(self, final: np.ndarray | None, reported: float) -> bool:
        """Trust HiGHS's bound only when its reported objective is that of the point it returned,
        and that point is a cycle cover avoiding the fixed arcs."""
        model = self.model
        return (
            final is not None
            and model.successor_from(final) is not None
            and abs(float(model.cost @ final) - reported) <= 1e-6 * max(1.0, abs(reported))
            and float(final[model.fixed].sum()) < 0.5
        )

    def _harvest(self, points: list[np.ndarray], round_no: int) -> list[frozenset[int]]:
        """Tours become incumbents; cycle covers give one cut per cycle and a patched tour."""
        model, n = self.model, self.n
        cover_kicks = (
            2 * n if self.heuristic_kicks is None else min(int(self.heuristic_kicks), 2 * n)
        )
        target = _ceil_bound(self.lb, self.integral)
        cuts: list[frozenset[int]] = []
        for xv in points:
            succ = model.successor_from(xv)
            if succ is None:
                continue
            cycles = cycles_of_successor(succ)
            if len(cycles) == 1:
                self.offer(_tour_from_successor(succ))  # the evaluator's length, never the solver's
            else:
                cuts += _cycle_sets(n, cycles)
                self.offer(
                    _incumbent_from_cover(
                        self.c, succ, kicks=cover_kicks, seed=round_no, target=target
                    )
                )
        return cuts

    def mip_round(self, no_presolve: bool) -> tuple[str, str]:
        """One MIP re-solve with the current cuts. Returns (outcome, HiGHS status text), outcome one of
        "infeasible" (every tour uses a fixed arc), "closed", "time", "stuck" (no new cut, no
        better tour) or "progress"."""
        model = self.model
        model.set_integer(True)
        # A MIP start only while no arc is fixed: highspy 1.16 was seen to return a wrong
        # "optimal" value when both were present (``docs/problems/atsp.md``; reproduced on ftv55).
        passed_start = False
        if self.mip_start and not model.fixed.any():
            model.set_start(self.tour)
            passed_start = True
            self.info["mip_starts"] += 1
        tm = time.perf_counter()
        status, stop, ms = model.run(self.time_left(), self._mip_options(no_presolve))
        self.info["mip_solves"] += 1
        hinfo = model.h.getInfo()
        reported = float(hinfo.objective_function_value)
        mip_bound = float(hinfo.mip_dual_bound)
        text = model.h.modelStatusToString(ms)
        if self.log:
            self.log(
                f"MIP {self.info['mip_solves']}: {text} in {time.perf_counter() - tm:.2f} s, "
                f"obj {reported}, bound {mip_bound}, ub {self.ub}, fixed {int(model.fixed.sum())}/{model.m}, "
                f"cuts {len(model.cuts)}, start {passed_start}"
            )
        if status == Status.INFEASIBLE:
            # no cycle cover below the cutoff with the unfixed arcs and the current cuts: every tour
            # uses a fixed arc or costs at least ub
            self.lb = max(self.lb, self.ub)
            return "infeasible", text
        has_final = hinfo.primal_solution_status >= 2
        points = self._integer_points(has_final)
        final = points[-1] if has_final else None
        from mobopt.solvers.highs import apply_options

        apply_options(model.h, {"mip_improving_solution_save": False, "presolve": "choose"})
        if not self._trusted(final, reported):
            self.info["distrusted_mip_answers"] = self.info.get("distrusted_mip_answers", 0) + 1
        elif math.isfinite(mip_bound):
            self.lb = max(self.lb, min(self.ub, mip_bound))
        old_ub = self.ub
        new_cuts = self._harvest(points, self.info["mip_solves"])
        self.info["integer_points"] = self.info.get("integer_points", 0) + len(points)
        added = model.add_cuts(new_cuts)
        self.info["cuts"] += added
        if self.closed():
            return "closed", text
        if stop == Stop.TIME_LIMIT:
            return "time", text
        if added == 0 and self.ub >= old_ub:
            return "stuck", f"{text}, reported {reported}, bound {mip_bound}"
        return "progress", text

    def strengthen(self) -> None:
        """After a MIP round: fractional separation again, then refix with the (maybe better)
        incumbent, and probe again when the incumbent improved since the last probing."""
        if self.min_cut:
            if self.lp_phase():
                self.fix_arcs()
        elif self.arc_fixing:
            self.fix_arcs()
        if self.ub < self._probed_at and not self.closed():
            self.probe()

    def result(self, stop: Stop, proved: bool) -> dict[str, Any]:
        self.info.update(
            tour=self.tour,
            length=tour_length(self.c, self.tour),
            bound=_ceil_bound(self.lb, self.integral),
            lp_bound=self.lp_bound,
            stop=Stop.CONVERGED if proved else stop,
            proved=proved,
        )
        return self.info

    # -- the whole loop
    def run(self, lp_only: bool = False) -> dict[str, Any]:
        """Cheap bound and tours first; the root LP; the expensive search only while the gap is
        open; then arc fixing, arc probing and MIP re-solves until the bound meets the incumbent
        (probing is part of the ``mip`` step: its time is in ``mip_s`` as well as in ``probe_s``;
        a gap that probing closes, before or between the MIP re-solves, is closed by ``probe``)."""
        if self.n <= 3:  # two or three cities: enumerate
            best = _brute_force(self.c)
            v = tour_length(self.c, best)
            self.info.update(
                tour=best,
                length=v,
                bound=v,
                lp_bound=v,
                stop=Stop.CONVERGED,
                proved=True,
                closed_by="enumeration",
            )
            return self.info
        if self.cheap_bound_and_tour() and not lp_only:
            return self.result(Stop.CONVERGED, True)
        ts = time.perf_counter()
        converged = self.lp_phase()
        if self.lp_bound is not None and converged:
            self.info["subtour_lp_bound"] = self.lp_bound
        closed = self._step("root_lp", ts, "subtour LP" if converged else None)
        if lp_only:
            self.info["lp_converged"] = converged
            return self.result(Stop.CONVERGED if converged else Stop.TIME_LIMIT, False)
        if not closed and not self.out_of_time():
            closed = self.local_search()
        self.info["heuristic_length"] = self.ub
        self.info["heuristic_s"] = time.perf_counter() - self.t0
        if closed:
            return self.result(Stop.CONVERGED, True)
        if converged:
            self.fix_arcs()
        stuck = 0
        ts = time.perf_counter()
        if converged:
            self.probe()
        while not self.closed():
            if self.out_of_time():
                return self.result(Stop.TIME_LIMIT, False)
            outcome, text = self.mip_round(no_presolve=stuck > 0)
            if outcome in ("infeasible", "closed"):
                break
            if outcome == "time":
                return self.result(Stop.TIME_LIMIT, False)
            if outcome == "stuck":
                # no new cut, no better tour, gap open: retry once without presolve, then give up
                stuck += 1
                if stuck > 1:
                    self.info["message"] = (
                        f"MIP re-solve made no progress (HiGHS: {text}); gap left open"
                    )
                    return self.result(Stop.ERROR, False)
                continue
            stuck = 0
            self.strengthen()
        self._step(
            "mip",
            ts,
            "MIP" if self.info["mip_solves"] and self.info.get("closed_by") != "probe" else None,
        )
        return self.result(Stop.CONVERGED, self.closed())
