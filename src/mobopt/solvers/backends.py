"""Solvers other than HiGHS for the integer and linear programs of mobopt.

Every exact method that states its program as a Pyomo model (:func:`mobopt.solvers.highs.
solve_with_highs`) or as a ``highspy.HighsLp`` matrix (:func:`mobopt.solvers.highs.solve_matrix`)
can run on another solver: inside :func:`using` those two functions hand the program to
:func:`solve_lp` here instead of HiGHS. The program travels one way for every solver: as a
``HighsLp`` (a Pyomo model is first put into matrix form by Pyomo's HiGHS interface, which also
gives the variable-to-column map), written as a free MPS file in minimisation form with no
objective constant, read by the solver's own Python API (or, for CBC, its command line), and the
column values read back by name. The objective is recomputed from the returned point; a maximised
program's bound is the negated minimisation bound. The result is a
:class:`~mobopt.solvers.highs.MatrixRun` with the same meaning as HiGHS's: ``optimal`` only for a
gap closed to :data:`~mobopt.solvers.highs.OPTIMAL_GAP` (the closed-gap rule applies unchanged),
a time limit returns the incumbent and the solver's dual bound.

Solvers: ``highs`` (default), ``scip`` (PySCIPOpt), ``cbc`` (the binary PuLP ships, else ``cbc``
on PATH), ``gurobi`` (gurobipy), ``cplex`` (the cplex package), ``xpress`` (the xpress package).
The commercial ones work where their package and a licence are present (their PyPI wheels carry
size-limited licences; a model over the limit comes back as an ``error`` naming the limit).

Methods that keep one HiGHS object across many re-solves (the ATSP ``exact`` cut loop, basis
pursuit) are written against highspy; :data:`HIGHS_ONLY` names them and why.

Options: mobopt's ``time_limit``, ``mip_gap``, ``threads`` and ``seed`` mean the same on every
solver; of the raw HiGHS ``solver_options`` the methods pass, ``mip_rel_gap`` and
``mip_abs_gap`` are translated, the others concern HiGHS only and are listed in the message.
"""

from __future__ import annotations

import contextlib
import math
import os
import re
import shutil
import subprocess
import tempfile
import time
from collections.abc import Mapping
from typing import Any

import numpy as np

from mobopt.core.errors import InputError
from mobopt.core.results import Status, Stop

__all__ = [
    "SOLVERS",
    "HIGHS_ONLY",
    "installed",
    "check_solver",
    "using",
    "active",
    "solve_lp",
    "solve_pyomo",
    "record",
]

#: Every solver name ``--solver`` knows, in the order ``mobopt methods --solvers`` lists them.
SOLVERS = ("highs", "scip", "cbc", "gurobi", "cplex", "xpress")

#: Methods whose exact program is solved by a loop written against highspy itself.
HIGHS_ONLY = {
    ("atsp", "exact"): "its DFJ cut loop keeps one highspy model across LP and MIP re-solves; "
    "dfj-pyomo and mtz run on any solver",
    ("l1-recovery", "bp-highs"): "it is HiGHS's simplex column by column; bp-clarabel, socp and "
    "lasso use cvxpy",
}

_ACTIVE = "highs"
_RECORD: list[dict[str, Any]] | None = None


# ---------------------------------------------------------------------------------- discovery
def _cbc_path() -> str | None:
    try:
        import pulp

        path = pulp.PULP_CBC_CMD().path
        if path and os.path.isfile(path) and os.access(path, os.X_OK):
            return path
    except Exception:  # pulp missing or its binary unusable here
        pass
    return shutil.which("cbc")


def _version(name: str) -> str | None:
    """The solver's version when it can solve here, else None (never raises)."""
    try:
        if name == "highs":
            from mobopt.solvers.highs import highs_version

            v = highs_version()
            return None if v == "unavailable" else v
        if name == "scip":
            import pyscipopt

            return str(pyscipopt.Model().version())
        if name == "cbc":
            path = _cbc_path()
            if path is None:
                return None
            out = subprocess.run(
                [path, "-quit"],
                capture_output=True,
                text=True,
                timeout=20,
                stdin=subprocess.DEVNULL,
            ).stdout
            m = re.search(r"Version:\s*(\S+)", out)
            return m.group(1) if m else "unknown"
        if name == "gurobi":
            import gurobipy

            with gurobipy.Env(params={"OutputFlag": 0}):
                pass
            return ".".join(str(p) for p in gurobipy.gurobi.version())
        if name == "cplex":
            import cplex

            return str(cplex.Cplex().get_version())
        if name == "xpress":
            import warnings

            import xpress

            with warnings.catch_warnings():  # the community licence announces itself
                warnings.simplefilter("ignore")
                xpress.problem()
                return str(getattr(xpress, "getVersion", xpress.getversion)())
    except Exception:  # not installed, or no licence
        return None
    return None


_FOUND: dict[str, str | None] = {}


def _found(name: str) -> str | None:
    if name not in _FOUND:
        _FOUND[name] = _version(name)
    return _FOUND[name]


def installed() -> dict[str, str]:
    """The solvers usable in this environment, name -> version (each probed once a process)."""
    return {n: v for n in SOLVERS if (v := _found(n)) is not None}


def check_solver(name: str | None, field: str = "--solver") -> str:
    """``name`` in canonical form; an unknown or missing solver is an InputError naming it
    and the installed ones."""
    if name is None:
        return "highs"
    key = str(name).strip().lower()
    if key in SOLVERS and _found(key) is not None:
        return key  # only the asked solver is probed on the way in
    listed = ", ".join(installed()) or "none"
    if key not in SOLVERS:
        raise InputError(
            f"unknown solver {name!r} (known: {', '.join(SOLVERS)}; installed: {listed})", field
        )
    raise InputError(f"solver {key!r} is not installed here (installed: {listed})", field)


@contextlib.contextmanager
def using(name: str):
    """Within the block, :func:`mobopt.solvers.highs.solve_with_highs` and ``solve_matrix`` run
    on ``name``; every such solve is recorded (see :func:`record`)."""
    global _ACTIVE, _RECORD
    saved = (_ACTIVE, _RECORD)
    _ACTIVE, _RECORD = check_solver(name), []
    try:
        yield _RECORD
    finally:
        _ACTIVE, _RECORD = saved


def active() -> str:
    """The solver the program solves currently go to (``highs`` outside :func:`using`)."""
    return _ACTIVE


def record(entry: Mapping[str, Any]) -> None:
    """Note one solve in the active :func:`using` block (no-op outside one)."""
    if _RECORD is not None:
        _RECORD.append(dict(entry))


# ---------------------------------------------------------------------------------- MPS form
def _write_min_mps(lp, path: str) -> tuple[float, bool]:
    """Write ``lp`` to ``path`` as a minimisation with no constant; returns (sign, is_mip): the
    original objective is ``sign * (minimised objective) + lp.offset_``."""
    import highspy

    sign = -1.0 if lp.sense_ == highspy.ObjSense.kMaximize else 1.0
    h = highspy.Highs()  # not new_highs(): this one only writes the file
    h.setOptionValue("output_flag", False)
    h.passModel(lp)
    n = int(lp.num_col_)
    if sign < 0:
        h.changeColsCost(n, np.arange(n, dtype=np.int32), -np.asarray(lp.col_cost_, dtype=float))
    h.changeObjectiveSense(highspy.ObjSense.kMinimize)
    h.changeObjectiveOffset(0.0)
    names = [f"c{j}" for j in range(n)]
    for j, nm in enumerate(names):
        h.passColName(j, nm)
    for i in range(int(lp.num_row_)):
        h.passRowName(i, f"r{i}")
    if h.writeModel(path) == highspy.HighsStatus.kError:
        raise RuntimeError("HiGHS could not write the MPS file")
    integ = list(lp.integrality_) if len(lp.integrality_) else []
    is_mip = any(t != highspy.HighsVarType.kContinuous for t in integ)
    return sign, is_mip


def _gaps(mip_gap, solver_options) -> tuple[float, float | None, list[str]]:
    from mobopt.solvers.highs import OPTIMAL_GAP

    opts = dict(solver_options or {})
    rel = float(mip_gap) if mip_gap is not None else float(opts.pop("mip_rel_gap", OPTIMAL_GAP))
    opts.pop("mip_rel_gap", None)
    absg = opts.pop("mip_abs_gap", None)
    ignored = sorted(k for k in opts if k not in ("output_flag", "log_to_console"))
    return rel, (None if absg is None else float(absg)), ignored


class _Run:
    """What one backend produced, in minimisation form."""

    def __init__(self):
        self.x = None  # column values (ndarray) or None
        self.bound = None  # dual bound of the minimisation, or None
        self.status = Status.ERROR
        self.stop = Stop.ERROR
        self.message = ""
        self.version = ""


def _scip(path, n, is_mip, *, time_limit, rel, absg, seed, start) -> _Run:
    import pyscipopt

    r = _Run()
    m = pyscipopt.Model()
    m.hideOutput()
    r.version = str(m.version())
    m.readProblem(path)
    if time_limit is not None:
        m.setParam("limits/time", max(float(time_limit), 1e-3))
    m.setParam("limits/gap", rel)
    if absg is not None:
        m.setParam("limits/absgap", absg)
    if seed is not None:
        m.setParam("randomization/randomseedshift", int(seed) % 2**31)
    by_name = {v.name: v for v in m.getVars()}
    cols = [by_name.get(f"c{j}") for j in range(n)]
    if start is not None and is_mip:
        sol = m.createPartialSol()
        for j, v in enumerate(cols):
            if v is not None:
                m.setSolVal(sol, v, float(start[j]))
        m.addSol(sol)
    m.optimize()
    st = m.getStatus()
    r.message = f"SCIP {st}"
    if m.getNSols() > 0:
        best = m.getBestSol()
        r.x = np.array([m.getSolVal(best, v) if v is not None else 0.0 for v in cols])
    if st in ("optimal", "gaplimit"):
        r.status, r.stop = (
            (Status.OPTIMAL if r.x is not None else Status.NO_SOLUTION),
            (Stop.CONVERGED),
        )
    elif st in ("timelimit", "userinterrupt"):
        r.status, r.stop = (
            (Status.FEASIBLE if r.x is not None else Status.NO_SOLUTION),
            (Stop.TIME_LIMIT),
        )
    elif st in ("nodelimit", "totalnodelimit", "stallnodelimit", "sollimit", "bestsollimit"):
        r.status, r.stop = (
            (Status.FEASIBLE if r.x is not None else Status.NO_SOLUTION),
            (Stop.ITERATION_LIMIT),
        )
    elif st in ("infeasible", "inforunbd"):
        r.status, r.stop = Status.INFEASIBLE, Stop.CONVERGED
    elif st == "unbounded":
        r.status, r.stop = Status.UNBOUNDED, Stop.CONVERGED
    if r.status not in (Status.INFEASIBLE, Status.UNBOUNDED, Status.ERROR):
        b = float(m.getDualbound())
        r.bound = b if math.isfinite(b) and abs(b) < 1e19 else None
    return r


_CBC_HEAD = re.compile(r"^\s*(.*?)\s*-\s*objective value\s*(\S+)", re.I)


def _cbc(path, n, is_mip, *, time_limit, rel, absg, seed, start, threads) -> _Run:
    r = _Run()
    exe = _cbc_path()
    if exe is None:  # pragma: no cover - checked by check_solver
        r.message = "CBC is not installed"
        return r
    r.version = _FOUND.get("cbc") or ""
    with tempfile.TemporaryDirectory(prefix="mobopt-cbc-") as tmp:
        sol = os.path.join(tmp, "x.sol")
        cmd = [exe, path]
        if time_limit is not None:
            cmd += ["-sec", repr(max(float(time_limit), 1e-3))]
        if is_mip:
            cmd += ["-ratio", repr(rel)]
            if absg is not None:
                cmd += ["-allow", repr(absg)]
        if seed is not None:
            cmd += ["-randomCbcSeed", str(int(seed) % 2**31 or 1)]
        cmd += ["-threads", str(int(threads or 1))]
        cmd += ["-solve" if is_mip else "-primalS", "-printingOptions", "all", "-solution", sol]
        # CBC checks its time limit between phases only; a run far past it is stopped
        grace = None if time_limit is None else 1.5 * float(time_limit) + 10.0
        try:
            proc = subprocess.run(
                cmd, capture_output=True, text=True, timeout=grace, stdin=subprocess.DEVNULL
            )
        except subprocess.TimeoutExpired:
            r.status, r.stop = Status.NO_SOLUTION, Stop.TIME_LIMIT
            r.message = f"CBC was stopped {grace:.0f} s after it started (past its time limit)"
            return r
        log = proc.stdout
        if not os.path.isfile(sol):
            r.message = "CBC wrote no solution file: " + (log.strip().splitlines() or ["?"])[-1]
            return r
        with open(sol, encoding="utf-8", errors="replace") as fh:
            lines = fh.read().splitlines()
    head = _CBC_HEAD.match(lines[0]) if lines else None
    word = (head.group(1) if head else (lines[0] if lines else "")).lower()
    x = np.zeros(n)
    for line in lines[1:]:
        parts = line.replace("**", " ").split()
        if len(parts) >= 3 and parts[1].startswith("c") and parts[1][1:].isdigit():
            x[int(parts[1][1:])] = float(parts[2])
    r.message = "CBC " + (head.group(1) if head else word)
    found = "objective value" in (lines[0].lower() if lines else "")
    lower = re.search(r"Lower bound:\s*(\S+)", log)
    if word.startswith("optimal"):
        r.x, r.status, r.stop = x, Status.OPTIMAL, Stop.CONVERGED
        r.bound = float(head.group(2)) if head else None
        if lower and is_mip:
            r.bound = float(lower.group(1))
    elif "infeasible" in word and "integer" not in word or word.startswith("infeasible"):
        r.status, r.stop = Status.INFEASIBLE, Stop.CONVERGED
    elif "unbounded" in word:
        r.status, r.stop = Status.UNBOUNDED, Stop.CONVERGED
    elif "stopped on time" in word or "stopped on" in word:
        has = found and "no integer" not in word and "infeasible" not in word
        r.x = x if has else None
        r.status = Status.FEASIBLE if has else Status.NO_SOLUTION
        r.stop = Stop.TIME_LIMIT if "time" in word else Stop.ITERATION_LIMIT
        r.bound = float(lower.group(1)) if lower else None
    else:
        r.message = "CBC: " + (lines[0] if lines else "no status line")
    if r.x is not None and start is not None:
        r.message += "; CBC ran without the MIP start"
    return r


def _gurobi(path, n, is_mip, *, time_limit, rel, absg, seed, start, threads) -> _Run:
    import gurobipy

    r = _Run()
    r.version = ".".join(str(p) for p in gurobipy.gurobi.version())
    G = gurobipy.GRB
    with gurobipy.Env(params={"OutputFlag": 0}) as env:
        try:
            m = gurobipy.read(path, env=env)
            if time_limit is not None:
                m.Params.TimeLimit = max(float(time_limit), 1e-3)
            m.Params.MIPGap = rel
            if absg is not None:
                m.Params.MIPGapAbs = absg
            if seed is not None:
                m.Params.Seed = int(seed) % 2**31
            m.Params.Threads = int(threads or 1)
            cols = [m.getVarByName(f"c{j}") for j in range(n)]
            if start is not None and is_mip:
                for j, v in enumerate(cols):
                    if v is not None:
                        v.Start = float(start[j])
            m.optimize()
        except gurobipy.GurobiError as exc:
            r.message = f"Gurobi: {exc}"
            return r
        st = m.Status
        has = m.SolCount > 0
        if has:
            r.x = np.array([v.X if v is not None else 0.0 for v in cols])
        r.message = f"Gurobi status {st}"
        if st == G.OPTIMAL:
            r.status, r.stop = (Status.OPTIMAL if has else Status.NO_SOLUTION), Stop.CONVERGED
        elif st in (G.TIME_LIMIT, G.INTERRUPTED):
            r.status, r.stop = (Status.FEASIBLE if has else Status.NO_SOLUTION), Stop.TIME_LIMIT
        elif st in (G.NODE_LIMIT, G.ITERATION_LIMIT, G.SOLUTION_LIMIT):
            r.status, r.stop = (
                (Status.FEASIBLE if has else Status.NO_SOLUTION),
                (Stop.ITERATION_LIMIT),
            )
        elif st in (G.INFEASIBLE, G.INF_OR_UNBD):
            r.status, r.stop = Status.INFEASIBLE, Stop.CONVERGED
        elif st == G.UNBOUNDED:
            r.status, r.stop = Status.UNBOUNDED, Stop.CONVERGED
        if r.status in (Status.OPTIMAL, Status.FEASIBLE, Status.NO_SOLUTION):
            try:
                b = float(m.ObjBound) if is_mip else float(m.ObjVal)
                r.bound = b if math.isfinite(b) and abs(b) < 1e30 else None
            except (AttributeError, gurobipy.GurobiError):
                r.bound = None
        m.dispose()
    return r


def _cplex(path, n, is_mip, *, time_limit, rel, absg, seed, start, threads) -> _Run:
    import cplex

    r = _Run()
    c = cplex.Cplex()
    for stream in (
        c.set_log_stream,
        c.set_results_stream,
        c.set_warning_stream,
        c.set_error_stream,
    ):
        stream(None)
    r.version = str(c.get_version())
    try:
        c.read(path)
        if time_limit is not None:
            c.parameters.timelimit.set(max(float(time_limit), 1e-3))
        c.parameters.mip.tolerances.mipgap.set(rel)
        # CPLEX's own absolute gap (1e-6) would stop small objectives early
        c.parameters.mip.tolerances.absmipgap.set(0.0 if absg is None else absg)
        if seed is not None:
            c.parameters.randomseed.set(int(seed) % 2**31)
        c.parameters.threads.set(int(threads or 1))
        names = [f"c{j}" for j in range(n)]
        if start is not None and is_mip:
            c.MIP_starts.add([names, [float(v) for v in start]], c.MIP_starts.effort_level.auto)
        c.solve()
    except cplex.exceptions.CplexError as exc:
        r.message = f"CPLEX: {exc}"
        return r
    sol = c.solution
    st = sol.get_status_string().lower()
    has = sol.is_primal_feasible() if hasattr(sol, "is_primal_feasible") else False
    if has:
        r.x = np.asarray(sol.get_values(names), dtype=float)
    r.message = f"CPLEX {st}"
    if "optimal" in st and "infeasible" not in st:
        r.status, r.stop = (Status.OPTIMAL if has else Status.NO_SOLUTION), Stop.CONVERGED
    elif "time limit" in st:
        r.status, r.stop = (Status.FEASIBLE if has else Status.NO_SOLUTION), Stop.TIME_LIMIT
    elif "infeasible" in st:
        r.status, r.stop = Status.INFEASIBLE, Stop.CONVERGED
    elif "unbounded" in st:
        r.status, r.stop = Status.UNBOUNDED, Stop.CONVERGED
    elif has:
        r.status, r.stop = Status.FEASIBLE, Stop.ITERATION_LIMIT
    if r.status in (Status.OPTIMAL, Status.FEASIBLE):
        try:
            r.bound = (
                float(sol.MIP.get_best_objective()) if is_mip else float(sol.get_objective_value())
            )
        except cplex.exceptions.CplexError:
            r.bound = None
    return r


def _xpress(path, n, is_mip, *, time_limit, rel, absg, seed, start, threads) -> _Run:
    import xpress

    r = _Run()
    r.version = _FOUND.get("xpress") or ""
    p = xpress.problem()
    try:
        p.setControl("outputlog", 0)
        p.read(path)
        if time_limit is not None:
            p.setControl("timelimit", max(float(time_limit), 1e-3))
        p.setControl("miprelstop", rel)
        p.setControl("mipabsstop", 0.0 if absg is None else absg)
        # Xpress cuts off anything less than 1e-5 better than the incumbent by default, which
        # leaves a gap of 1e-4 on objectives near 0.1 (target selection)
        p.setControl("mipaddcutoff", 0.0)
        if seed is not None:
            p.setControl("randomseed", int(seed) % 2**31)
        p.setControl("threads", int(threads or 1))
        cols = p.getVariable()
        by_name = {v.name: k for k, v in enumerate(cols)}
        if start is not None and is_mip:
            p.addmipsol(
                [float(start[j]) for j in range(n)], [cols[by_name[f"c{j}"]] for j in range(n)]
            )
        p.optimize()
    except Exception as exc:  # xpress.ModelError, xpress.SolverError, licence errors
        r.message = f"Xpress: {exc}"
        return r
    solve_status, sol_status = p.attributes.solvestatus, p.attributes.solstatus
    S = xpress.SolStatus
    has = sol_status in (S.OPTIMAL, S.FEASIBLE)
    if has:
        vals = p.getSolution()
        r.x = np.array([vals[by_name[f"c{j}"]] for j in range(n)], dtype=float)
    r.message = f"Xpress {solve_status} / {sol_status}"
    if sol_status == S.OPTIMAL:
        r.status, r.stop = Status.OPTIMAL, Stop.CONVERGED
    elif sol_status == S.INFEASIBLE:
        r.status, r.stop = Status.INFEASIBLE, Stop.CONVERGED
    elif sol_status == S.UNBOUNDED:
        r.status, r.stop = Status.UNBOUNDED, Stop.CONVERGED
    else:
        r.status = Status.FEASIBLE if has else Status.NO_SOLUTION
        r.stop = Stop.TIME_LIMIT
    if r.status in (Status.OPTIMAL, Status.FEASIBLE, Status.NO_SOLUTION):
        b = float(p.attributes.bestbound) if is_mip else float(p.attributes.lpobjval)
        r.bound = b if math.isfinite(b) and abs(b) < 1e30 else None
    return r


_BACKENDS = {"scip": _scip, "cbc": _cbc, "gurobi": _gurobi, "cplex": _cplex, "xpress": _xpress}


# ---------------------------------------------------------------------------------- entry points
def solve_lp(
    lp,
    *,
    solver: str | None = None,
    time_limit: float | None = None,
    mip_gap: float | None = None,
    threads: int | None = None,
    seed: int | None = None,
    start=None,
    solver_options: Mapping[str, Any] | None = None,
):
    """Solve a ``highspy.HighsLp`` on ``solver`` (default: the active one) under mobopt's rules;
    returns a :class:`~mobopt.solvers.highs.MatrixRun` (objective recomputed from the point)."""
    from mobopt.solvers.highs import MatrixRun, close_gap, solve_matrix

    name = check_solver(solver or active())
    if name == "highs":
        return solve_matrix(
            lp,
            time_limit=time_limit,
            mip_gap=mip_gap,
            threads=threads,
            seed=seed,
            start=start,
            solver_options=solver_options,
        )
    rel, absg, ignored = _gaps(mip_gap, solver_options)
    n = int(lp.num_col_)
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="mobopt-mps-") as tmp:
        path = os.path.join(tmp, "model.mps")
        sign, is_mip = _write_min_mps(lp, path)
        left = (
            None
            if time_limit is None
            else max(float(time_limit) - (time.perf_counter() - t0), 1e-3)
        )
        kwargs = dict(time_limit=left, rel=rel, absg=absg, seed=seed, start=start)
        if name != "scip":
            kwargs["threads"] = threads
        r = _BACKENDS[name](path, n, is_mip, **kwargs)
    run_time = time.perf_counter() - t0
    objective = bound = None
    x = r.x
    if x is not None:
        x = np.where(np.abs(x - np.round(x)) < 1e-9, np.round(x), x)
        objective = float(np.dot(np.asarray(lp.col_cost_, dtype=float), x) + float(lp.offset_))
    if r.bound is not None:
        bound = sign * r.bound + float(lp.offset_)
    status = r.status
    if status == Status.INFEASIBLE:
        x, objective, bound = None, None, None
    status, bound = close_gap(status, objective, bound, "max" if sign < 0 else "min")
    message = r.message
    if ignored:
        message += f"; HiGHS-only options not passed on: {', '.join(ignored)}"
    record({"solver": name, "version": r.version, "status": status.value, "time_s": run_time})
    opts = {"solver": name, "time_limit": time_limit, "mip_rel_gap": rel}
    if absg is not None:
        opts["mip_abs_gap"] = absg
    return MatrixRun(status, r.stop, x, objective, bound, message, opts, r.version, run_time)


def solve_pyomo(
    model,
    *,
    solver: str | None = None,
    time_limit: float | None = None,
    mip_gap: float | None = None,
    threads: int | None = None,
    seed: int | None = None,
    warm_start: Mapping[Any, float] | None = None,
    solver_options: Mapping[str, Any] | None = None,
):
    """Solve a Pyomo model on ``solver`` (default: the active one); returns a
    :class:`~mobopt.solvers.highs.HighsOutcome` with the variable values loaded into the model.

    The model is put into matrix form by Pyomo's HiGHS interface (nothing is solved by HiGHS),
    solved by :func:`solve_lp`, and the column values are written back to the Pyomo variables.
    """
    import pyomo.environ as pyo

    from mobopt.solvers.highs import HighsOutcome, _interface

    t0 = time.perf_counter()
    opt = _interface()
    opt.set_instance(model)
    hs = opt._solver_model
    lp = hs.getLp()
    index = opt._pyomo_var_to_solver_var_map
    start = None
    if warm_start:
        start = np.zeros(int(lp.num_col_))
        for var, value in warm_start.items():
            col = index.get(id(var))
            if col is not None:
                start[col] = value
    left = None if time_limit is None else max(float(time_limit) - (time.perf_counter() - t0), 1e-3)
    run = solve_lp(
        lp,
        solver=solver,
        time_limit=left,
        mip_gap=mip_gap,
        threads=threads,
        seed=seed,
        start=start,
        solver_options=solver_options,
    )
    has = run.x is not None
    if has:
        for v in model.component_data_objects(pyo.Var, descend_into=True):
            col = index.get(id(v))
            if col is not None and not v.fixed:
                v.set_value(float(run.x[col]), skip_validation=True)
    return HighsOutcome(
        run.status,
        run.stop,
        run.objective,
        run.bound,
        has,
        time.perf_counter() - t0,
        f"{run.options.get('solver')} {run.version}",
        run.options,
        message=run.message,
        highs=None,
    )
