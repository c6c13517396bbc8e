"""The one place that talks to HiGHS: options, status, the closed-gap rule and MIP starts.

Two paths, one set of rules:

* :func:`solve_with_highs` solves a declared Pyomo model (``pyomo.contrib.solver``'s HiGHS
  interface; its ``time_limit`` reaches HiGHS, which a test checks);
* :func:`solve_matrix` solves the same kind of program handed over as a ``highspy.HighsLp``
  (built by :func:`highs_lp`, from :mod:`mobopt.models.matrix`)
  (the matrix paths of large coverage models and target selection), and :func:`new_highs` /
  :func:`apply_options` / :func:`model_status` serve the methods that keep one ``Highs`` object
  across many re-solves (the DFJ cut loop of the ATSP, basis pursuit column by column).

Here, and only here, mobopt's option vocabulary (``time_limit`` in float seconds, ``mip_gap``,
``threads``, ``seed``, raw ``solver_options``) becomes HiGHS option names
(:func:`highs_options`), a HiGHS model status becomes a two-axis :class:`Status` / :class:`Stop`
(:func:`model_status`: ``kInterrupt`` counts as a time limit, ``kUnboundedOrInfeasible`` as
infeasible because every mobopt program is bounded), and ``optimal`` is granted only for a
relative gap of at most :data:`OPTIMAL_GAP` (:func:`close_gap`). A run never raises because the
answer was not optimal: a time-limited MILP comes back with its incumbent (if any) and the bound.

Watching: inside :func:`watching` every HiGHS object created here appends its log to a file
(``mobopt solve --log FILE``) and/or reports its incumbent, bound and gap as the MIP runs
(the progress line of ``solve`` / ``compare`` on a terminal), through HiGHS's callbacks.

MIP starts: HiGHS 1.16 was seen to end "optimal" while handing back the start's column values
instead of the better incumbent it reported. Both paths check that the returned point has the
reported objective and otherwise solve again without the start.
"""

from __future__ import annotations

import contextlib
import functools
import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from mobopt.core.errors import SolverUnavailableError
from mobopt.core.results import Status, Stop
from mobopt.models.matrix import highs_lp

__all__ = [
    "HighsOutcome",
    "MatrixRun",
    "solve_with_highs",
    "solve_matrix",
    "highs_lp",
    "highs_version",
    "highs_options",
    "new_highs",
    "apply_options",
    "model_status",
    "close_gap",
    "OPTIMAL_GAP",
    "watching",
    "attach_watch",
]

#: ``optimal`` is reported only when the relative gap |bound - objective| / max(|objective|, 1e-9)
#: is at most this; HiGHS is asked for the same gap unless the caller sets a looser ``mip_gap``.
OPTIMAL_GAP = 1e-6


def _budgeted(time_limit: float | None) -> float | None:
    """``time_limit`` (seconds) clamped to what is left of the command's time budget
    (:func:`mobopt.core.limits.budget_limit`), at least 1 ms; None when neither applies."""
    from mobopt.core.limits import budget_limit

    t = budget_limit(None if time_limit is None else float(time_limit))
    return None if t is None else float(max(t, 1e-3))


def highs_options(
    *,
    time_limit: float | None = None,
    mip_gap: float | None = None,
    threads: int | None = None,
    seed: int | None = None,
    solver_options: Mapping[str, Any] | None = None,
    mip: bool = True,
) -> dict[str, Any]:
    """mobopt's option vocabulary as HiGHS options (raw ``solver_options`` are kept; named ones win)."""
    opts: dict[str, Any] = dict(solver_options or {})
    if mip:
        opts["mip_rel_gap"] = (
            float(mip_gap) if mip_gap is not None else float(opts.get("mip_rel_gap", OPTIMAL_GAP))
        )
    time_limit = _budgeted(time_limit)
    if time_limit is not None:
        opts["time_limit"] = time_limit
    if threads is not None:
        opts["threads"] = int(threads)
    if seed is not None:
        opts["random_seed"] = int(seed)
    return opts


@dataclass
class _Watch:
    log: Any = None  # a text stream: HiGHS's log lines are appended to it
    progress: Any = None  # callable(dict): incumbent, bound, gap, time_s
    every: float = 0.5  # seconds between two progress calls
    last: float = field(default=-math.inf)


_WATCH: _Watch | None = None


@contextlib.contextmanager
def watching(log=None, progress=None, every: float = 0.5):
    """Within the block, HiGHS objects made by this module log to ``log`` (a writable text
    stream) and call ``progress({"incumbent", "bound", "gap", "time_s"})`` at most every
    ``every`` seconds while a MIP runs. Either may be ``None``; nothing is attached when both are."""
    global _WATCH
    saved = _WATCH
    _WATCH = _Watch(log, progress, every) if (log is not None or progress is not None) else None
    try:
        yield
    finally:
        _WATCH = saved


def _finite(v) -> float | None:
    v = float(v)
    return v if math.isfinite(v) and abs(v) < 1e30 else None


def attach_watch(h) -> bool:
    """Attach the active :func:`watching` log and progress to a ``highspy.Highs``; returns
    whether a log is attached (the caller then leaves ``output_flag`` on)."""
    w = _WATCH
    if w is None:
        return False
    if w.log is not None:
        h.setOptionValue("output_flag", True)
        h.setOptionValue("log_to_console", False)

        def _log(e, _w=w):
            _w.log.write(e.message)

        h.cbLogging += _log
    if w.progress is not None:

        def _mip(e, _w=w):
            now = time.perf_counter()
            if now - _w.last < _w.every:
                return
            _w.last = now
            d = e.data_out
            _w.progress(
                {
                    "incumbent": _finite(d.mip_primal_bound),
                    "bound": _finite(d.mip_dual_bound),
                    "gap": _finite(d.mip_gap),
                    "time_s": float(d.running_time),
                }
            )

        h.cbMipInterrupt += _mip
    return w.log is not None


def new_highs():
    """A silent ``highspy.Highs`` (HiGHS's once-per-process banner on fd 1 is swallowed); inside
    :func:`watching` it logs and reports progress as asked."""
    try:
        import highspy
    except ImportError as exc:  # pragma: no cover
        raise SolverUnavailableError(f"highspy is not installed: {exc}") from None
    with _quiet_stdout():
        h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    attach_watch(h)
    from mobopt.solvers import backends

    backends.record({"solver": "highs", "direct": True})
    return h


def apply_options(h, options: Mapping[str, Any]) -> None:
    """Set HiGHS options with their types; an option HiGHS rejects is a ValueError naming it."""
    import highspy

    options = dict(options)
    if options.get("time_limit") is not None:  # never beyond the command's time budget
        options["time_limit"] = _budgeted(options["time_limit"])
    for key, value in options.items():
        if isinstance(value, bool):
            st = h.setOptionValue(key, value)
        elif isinstance(value, int):
            st = h.setOptionValue(key, int(value))
        elif isinstance(value, float):
            st = h.setOptionValue(key, float(value))
        else:
            st = h.setOptionValue(key, str(value))
        if st != highspy.HighsStatus.kOk:
            raise ValueError(f"HiGHS rejected option {key}={value!r}")


def model_status(ms, has_solution: bool) -> tuple[Status, Stop]:
    """A HiGHS model status as (Status, Stop); the only such mapping in mobopt."""
    import highspy

    M = highspy.HighsModelStatus
    if ms == M.kOptimal:
        return (Status.OPTIMAL if has_solution else Status.NO_SOLUTION), Stop.CONVERGED
    if ms in (M.kTimeLimit, M.kInterrupt):
        return (Status.FEASIBLE if has_solution else Status.NO_SOLUTION), Stop.TIME_LIMIT
    if ms in (M.kIterationLimit, M.kSolutionLimit, M.kObjectiveBound, M.kObjectiveTarget):
        return (Status.FEASIBLE if has_solution else Status.NO_SOLUTION), Stop.ITERATION_LIMIT
    if ms in (M.kInfeasible, M.kUnboundedOrInfeasible):
        return Status.INFEASIBLE, Stop.CONVERGED
    if ms == M.kUnbounded:
        return Status.UNBOUNDED, Stop.CONVERGED
    return (Status.FEASIBLE if has_solution else Status.ERROR), Stop.ERROR


def close_gap(
    status: Status, objective: float | None, bound: float | None, sense: str
) -> tuple[Status, float | None]:
    """The closed-gap rule: ``optimal`` needs |bound - objective| <= OPTIMAL_GAP * max(|objective|, 1e-9).

    A bound that the (recomputed) objective beats by less than that tolerance is moved onto the
    objective; an optimal status without a bound takes the objective as its bound.
    """
    if objective is None:
        return status, bound
    if bound is not None:
        tol = OPTIMAL_GAP * max(1.0, abs(objective))
        beats = objective > bound if sense == "max" else objective < bound
        if beats and abs(objective - bound) <= tol:
            bound = objective
    if status == Status.OPTIMAL:
        if bound is None:
            bound = objective
        if abs(bound - objective) / max(abs(objective), 1e-9) > OPTIMAL_GAP + 1e-12:
            status = Status.FEASIBLE
    return status, bound


@dataclass
class MatrixRun:
    """What :func:`solve_matrix` produced: ``x`` holds the column values when there is a solution."""

    status: Status
    stop: Stop
    x: Any
    objective: float | None
    bound: float | None
    message: str
    options: dict[str, Any]
    version: str
    run_time: float


def solve_matrix(
    lp,
    *,
    time_limit: float | None = None,
    mip_gap: float | None = None,
    threads: int | None = None,
    seed: int | None = None,
    start=None,
    solver_options: Mapping[str, Any] | None = None,
) -> MatrixRun:
    """Solve a ``highspy.HighsLp`` (a MIP when it has integrality) under mobopt's rules.

    ``start`` is a full column-value vector handed to HiGHS as a MIP start. The objective in the
    result is recomputed from the returned point (``c @ x + offset``).
    """
    from mobopt.solvers import backends

    if backends.active() != "highs":  # inside backends.using(): another solver
        return backends.solve_lp(
            lp,
            time_limit=time_limit,
            mip_gap=mip_gap,
            threads=threads,
            seed=seed,
            start=start,
            solver_options=solver_options,
        )
    import highspy
    import numpy as np

    sense = "max" if lp.sense_ == highspy.ObjSense.kMaximize else "min"
    opts = highs_options(
        time_limit=time_limit,
        mip_gap=mip_gap,
        threads=threads,
        seed=seed,
        solver_options=solver_options,
    )
    h = new_highs()
    apply_options(h, opts)
    if h.passModel(lp) == highspy.HighsStatus.kError:
        return MatrixRun(
            Status.ERROR,
            Stop.ERROR,
            None,
            None,
            None,
            "HiGHS rejected the model",
            opts,
            highs_version(),
            0.0,
        )
    if start is not None:
        sol = highspy.HighsSolution()
        sol.col_value = np.asarray(start, dtype=float)
        sol.value_valid = True
        h.setSolution(sol)
    t_run = time.perf_counter()
    h.run()
    ms = h.getModelStatus()
    info = h.getInfo()
    has_sol = int(info.primal_solution_status) == 2  # kSolutionStatusFeasible
    x = np.asarray(h.getSolution().col_value, dtype=float) if has_sol else None
    objective = None
    if x is not None:
        objective = float(np.dot(np.asarray(lp.col_cost_, dtype=float), x) + float(lp.offset_))
        if start is not None and not math.isclose(
            objective, float(info.objective_function_value), rel_tol=1e-7, abs_tol=1e-6
        ):
            left = (
                None
                if time_limit is None
                else max(float(time_limit) - (time.perf_counter() - t_run), 1e-3)
            )
            again = solve_matrix(
                lp,
                time_limit=left,
                mip_gap=mip_gap,
                threads=threads,
                seed=seed,
                start=None,
                solver_options=solver_options,
            )
            again.message += (
                f"; re-solved without the MIP start (HiGHS returned a point of value {objective:g})"
            )
            again.run_time += float(h.getRunTime())
            return again
    bound = float(info.mip_dual_bound) if lp.integrality_ else float(info.objective_function_value)
    if not math.isfinite(bound):
        bound = None
    status, stop = model_status(ms, has_sol)
    if status == Status.INFEASIBLE:
        x, objective, bound = None, None, None
    status, bound = close_gap(status, objective, bound, sense)
    return MatrixRun(
        status,
        stop,
        x,
        objective,
        bound,
        h.modelStatusToString(ms),
        opts,
        highs_version(),
        float(h.getRunTime()),
    )


@contextlib.contextmanager
def _quiet_stdout():
    """Swallow what C code writes on fd 1 (HiGHS prints a banner at its first ``Highs()``)."""
    import os
    import sys

    try:
        fd = sys.stdout.fileno()
    except (AttributeError, ValueError, OSError):  # no real stdout (pytest capture, notebooks)
        yield
        return
    sys.stdout.flush()
    saved = os.dup(fd)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), fd)
        yield
    finally:
        os.dup2(saved, fd)
        os.close(saved)


@dataclass
class HighsOutcome:
    """What a HiGHS run produced; variable values are loaded into the model when present."""

    status: Status
    stop: Stop
    objective: float | None
    bound: float | None
    has_solution: bool
    wall_time: float
    solver_version: str
    options: dict[str, Any] = field(default_factory=dict)
    message: str = ""
    highs: Any = None  # the underlying highspy.Highs object (for inspection in tests)


@functools.cache
def highs_version() -> str:
    """HiGHS version of the installed highspy, from its version constants (no banner, and no
    import of ``importlib.metadata``, which costs an ATSP process about 50 ms), else from the
    package metadata."""
    try:
        import highspy

        return f"{highspy.HIGHS_VERSION_MAJOR}.{highspy.HIGHS_VERSION_MINOR}.{highspy.HIGHS_VERSION_PATCH}"
    except (ImportError, AttributeError):
        pass
    try:
        from importlib.metadata import version

        return version("highspy")
    except Exception:  # pragma: no cover - highspy missing
        return "unavailable"


def _interface():
    try:
        from pyomo.contrib.solver.solvers.highs import Highs
    except ImportError as exc:  # pragma: no cover
        raise SolverUnavailableError(
            "Pyomo's HiGHS interface is not available: " + str(exc)
        ) from exc
    opt = Highs()
    if not opt.available():
        raise SolverUnavailableError("highspy is not installed (pip install highspy)")
    return opt


def solve_with_highs(
    model,
    *,
    time_limit: float | None = None,
    mip_gap: float | None = None,
    threads: int | None = None,
    seed: int | None = None,
    warm_start: Mapping[Any, float] | None = None,
    solver_options: Mapping[str, Any] | None = None,
    tee: bool = False,
) -> HighsOutcome:
    """Solve ``model`` (a Pyomo ConcreteModel with one active objective) with HiGHS.

    Parameters
    ----------
    model : pyomo.environ.ConcreteModel
    time_limit : float, optional
        Wall-clock seconds for HiGHS (passed as a float).
    mip_gap : float, optional
        Relative MIP gap at which HiGHS may stop (default: HiGHS's own, 1e-4).
    threads : int, optional
    seed : int, optional
        HiGHS ``random_seed``.
    warm_start : mapping of Pyomo VarData -> value, optional
        A feasible point handed to HiGHS as a MIP start (variables not listed start at 0).
    solver_options : mapping, optional
        Raw HiGHS options, e.g. ``{"mip_lp_solver": "ipm"}``.

    Returns
    -------
    HighsOutcome
        ``status`` is OPTIMAL only when HiGHS closed the gap within its tolerance.
    """
    from mobopt.solvers import backends

    if backends.active() != "highs":  # inside backends.using(): another solver
        return backends.solve_pyomo(
            model,
            time_limit=time_limit,
            mip_gap=mip_gap,
            threads=threads,
            seed=seed,
            warm_start=warm_start,
            solver_options=solver_options,
        )
    opt = _interface()
    # "optimal" must mean a closed gap: HiGHS's default 1e-4 relative gap is tightened unless
    # the caller asks for a looser one (then the result is reported as feasible + bound).
    # time_limit and threads go through the Pyomo interface's own fields (it sets them on HiGHS).
    options = highs_options(mip_gap=mip_gap, seed=seed, solver_options=solver_options)
    t0 = time.perf_counter()
    out = _solve_once(opt, model, time_limit, threads, options, warm_start, tee, t0)
    if warm_start and out.has_solution:
        # HiGHS 1.16 can end "optimal" while handing back the MIP start's column values instead of
        # the better incumbent it reports (seen on a partial set cover with presolve on). The loaded
        # point must reproduce the reported objective; otherwise solve again without the start.
        loaded = _loaded_objective(model)
        if loaded is None or not math.isclose(loaded, out.objective, rel_tol=1e-7, abs_tol=1e-6):
            left = (
                None
                if time_limit is None
                else max(float(time_limit) - (time.perf_counter() - t0), 1e-3)
            )
            out = _solve_once(opt, model, left, threads, options, None, tee, t0)
            out.message += (
                f"; re-solved without the MIP start (HiGHS returned a point of value {loaded} "
                f"for a reported incumbent)"
            )
    return out


def _loaded_objective(model) -> float | None:
    import pyomo.environ as pyo

    for obj in model.component_data_objects(pyo.Objective, active=True):
        try:
            return float(pyo.value(obj, exception=False))
        except (TypeError, ValueError):
            return None
    return None


def _solve_once(opt, model, time_limit, threads, options, warm_start, tee, t0) -> HighsOutcome:
    opt.set_instance(model)
    hs = opt._solver_model
    if attach_watch(hs):
        options = {**options, "output_flag": True, "log_to_console": bool(tee)}
    if warm_start:
        import numpy as np

        col_value = np.zeros(hs.getNumCol())
        index = opt._pyomo_var_to_solver_var_map
        for var, value in warm_start.items():
            col = index.get(id(var))
            if col is not None:
                col_value[col] = value
        import highspy

        sol = highspy.HighsSolution()
        sol.col_value = col_value.tolist()
        sol.value_valid = True
        hs.setSolution(sol)
    kwargs: dict[str, Any] = dict(
        load_solutions=False,
        raise_exception_on_nonoptimal_result=False,
        tee=tee,
        solver_options=options,
    )
    time_limit = _budgeted(time_limit)
    if time_limit is not None:
        kwargs["time_limit"] = time_limit
    if threads is not None:
        kwargs["threads"] = int(threads)
    try:
        res = opt.solve(model, **kwargs)
    except Exception as exc:  # solver-side failure: report, do not raise
        return HighsOutcome(
            Status.ERROR,
            Stop.ERROR,
            None,
            None,
            False,
            time.perf_counter() - t0,
            highs_version(),
            options,
            message=f"HiGHS failed: {exc}",
            highs=hs,
        )
    wall = time.perf_counter() - t0
    from pyomo.contrib.solver.common.results import SolutionStatus
    from pyomo.contrib.solver.common.results import TerminationCondition as TC

    tc = res.termination_condition
    has_sol = res.solution_status in (SolutionStatus.optimal, SolutionStatus.feasible)
    if has_sol:
        res.solution_loader.load_vars()
    objective = res.incumbent_objective if has_sol else None
    bound = res.objective_bound
    if bound is not None and not math.isfinite(bound):
        bound = None
    if tc == TC.convergenceCriteriaSatisfied:
        status, stop = (Status.OPTIMAL if has_sol else Status.NO_SOLUTION), Stop.CONVERGED
        if has_sol and bound is None:
            bound = objective
    elif tc == TC.maxTimeLimit:
        status, stop = (Status.FEASIBLE if has_sol else Status.NO_SOLUTION), Stop.TIME_LIMIT
    elif tc in (TC.iterationLimit, TC.objectiveLimit, TC.minStepLength):
        status, stop = (Status.FEASIBLE if has_sol else Status.NO_SOLUTION), Stop.ITERATION_LIMIT
    elif tc in (TC.provenInfeasible, TC.locallyInfeasible):
        status, stop, bound = Status.INFEASIBLE, Stop.CONVERGED, None
    elif tc == TC.infeasibleOrUnbounded:
        status, stop = Status.INFEASIBLE, Stop.CONVERGED
    elif tc == TC.unbounded:
        status, stop = Status.UNBOUNDED, Stop.CONVERGED
    elif tc == TC.interrupted:
        status, stop = (Status.FEASIBLE if has_sol else Status.NO_SOLUTION), Stop.TIME_LIMIT
    else:
        status, stop = (Status.FEASIBLE if has_sol else Status.ERROR), Stop.ERROR
    if status == Status.OPTIMAL and bound is not None and objective is not None:
        # HiGHS stops at mip_rel_gap (1e-4 by default); report optimal only for a closed gap
        if abs(bound - objective) / max(abs(objective), 1e-9) > OPTIMAL_GAP + 1e-12:
            status = Status.FEASIBLE
    return HighsOutcome(
        status,
        stop,
        objective,
        bound,
        has_sol,
        wall,
        highs_version(),
        options,
        message=str(tc.name),
        highs=hs,
    )


def check_solver_options(options: Mapping[str, Any] | None, field: str = "solver_options") -> None:
    """Refuse (InstanceError, exit status 2) raw HiGHS options that HiGHS does not know or whose
    value it rejects, before any model is built: tried on a throwaway ``Highs`` object."""
    from mobopt.core.errors import InstanceError

    if not options:
        return
    if not isinstance(options, Mapping):
        raise InstanceError(f"expected a mapping of HiGHS options, got {options!r}", field)
    try:
        h = new_highs()
    except SolverUnavailableError:
        return  # the method says so itself
    for key, value in options.items():
        if not isinstance(key, str):
            raise InstanceError(f"option names are strings, got {key!r}", field)
        try:
            apply_options(h, {key: value})
        except (ValueError, TypeError):
            raise InstanceError(
                f"HiGHS has no option {key!r} or rejects the value {value!r}", f"{field}.{key}"
            ) from None
