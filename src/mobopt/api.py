"""Public entry points: load an instance, solve it with a method, compare methods.

Every result passes through the problem's independent evaluator here: the reported
``objective`` is the evaluator's value and ``verified`` says whether the method's own claim
(feasible, same objective) agreed with it.
"""

from __future__ import annotations

import importlib
import inspect
import math
import os
import re
import time
import traceback
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

from mobopt.core.errors import InstanceError, SolverUnavailableError
from mobopt.core.limits import budget_limit, remaining, time_budget
from mobopt.core.options import validate_run_options
from mobopt.core.problem import Instance, Method, Model
from mobopt.core.results import NO_GAP, Result, Results, Status, Stop, gap_to, table_bound
from mobopt.problems import REGISTRY, get_problem, load_instance
from mobopt.solvers import backends

__all__ = [
    "load",
    "instances",
    "solve",
    "compare",
    "verify",
    "formulation",
    "Formulation",
    "formulation_display",
    "build_model",
    "export_model",
    "method_options",
    "methods",
    "comparison_rows",
    "best_bound",
    "gap_to",
    "format_value",
    "COMPARISON_HEADER",
]


def load(path: str | os.PathLike[str]) -> Instance:
    """Read and validate an instance: a YAML file, the name of a bundled instance, or a native
    file format a problem declares (``.atsp`` for TSPLIB). Bad data raise
    :class:`~mobopt.core.errors.InputError` naming the file and the field.

    >>> inst = load("atsp-tiny6")  # a bundled instance, by name
    >>> inst.problem, inst.name, inst.n
    ('atsp', 'tiny6', 6)
    """
    return load_instance(path)


def instances(problem: str | None = None) -> list[dict[str, str]]:
    """The bundled instances (of ``problem`` when given): one dict each with ``name`` (what
    :func:`load` takes), ``problem``, ``size``, ``shows`` (what the instance is for) and
    ``file``. An unknown problem id raises :class:`InstanceError` with a "did you mean"."""
    from mobopt.instances.catalogue import bundled_instances

    if problem is None:
        return [b.as_dict() for b in bundled_instances()]
    if problem not in REGISTRY:
        get_problem(problem)  # raises, with the closest id
    found = bundled_instances(problem)
    if not found:  # an alias (``l1``) names its problem; only then is the declaration imported
        found = bundled_instances(get_problem(problem).id)
    return [b.as_dict() for b in found]


def methods(problem: str) -> dict[str, Method]:
    """The declared methods of a problem by name."""
    return get_problem(problem).method_map()


def method_options(problem: str, method: str | None, options: Mapping[str, Any]) -> dict[str, Any]:
    """Validate ``options`` against the declared options of one method (InstanceError otherwise)."""
    m = REGISTRY.method(problem, method)
    return m.options.validate(options, where=f"{problem}/{m.name}")


def _missing_requirement(m: Method) -> str | None:
    if not m.requires:
        return None
    import importlib.util

    try:
        found = importlib.util.find_spec(m.requires) is not None
    except (ImportError, ValueError):
        found = False
    return None if found else m.requires


def _accepts(func: Callable[..., Any], name: str) -> bool:
    sig = inspect.signature(func)
    return name in sig.parameters or any(p.kind == p.VAR_KEYWORD for p in sig.parameters.values())


def verify(inst: Instance, result: Result, *, rel_tol: float = 1e-6) -> Result:
    """Judge ``result`` with the instance's evaluator and return the updated result.

    The objective becomes the evaluator's value. ``verified`` is True when the solution is
    feasible and the method's own objective (if it gave one) agrees within ``rel_tol``.
    A bound that the evaluated objective beats (beyond tolerance) also fails verification.
    A solution the evaluator finds infeasible gets the status ``invalid``.
    """
    spec = get_problem(inst.problem)
    claimed_nan = isinstance(result.objective, float) and math.isnan(result.objective)
    if claimed_nan and result.status in (Status.OPTIMAL, Status.FEASIBLE):
        # a method whose own arithmetic failed (0/0) is an error, not a solution to judge:
        # ``invalid`` stays for solutions the evaluator rejects
        return result.replace(
            status=Status.ERROR,
            stop=Stop.ERROR,
            verified=None,
            sense=spec.sense,
            message=(result.message + "; " if result.message else "")
            + "the method's own objective is NaN (its arithmetic failed)",
        )
    if result.solution is None or result.status not in (Status.OPTIMAL, Status.FEASIBLE):
        return result.replace(verified=None if result.solution is None else False, sense=spec.sense)
    ev = spec.evaluate(inst, result.solution)
    claimed = result.objective
    ok = bool(ev.feasible)
    if ok and claimed is not None and ev.objective is not None:
        ok = math.isclose(claimed, ev.objective, rel_tol=rel_tol, abs_tol=1e-6)
    bound = result.bound
    if ok and bound is not None and ev.objective is not None:
        tol = 1e-6 * max(1.0, abs(bound))
        ok = ev.objective <= bound + tol if spec.sense == "max" else ev.objective >= bound - tol
    msg = result.message
    if not ev.feasible:
        msg = (msg + "; " if msg else "") + "evaluator: " + "; ".join(ev.violations[:3])
    elif not ok:
        msg = (
            msg + "; " if msg else ""
        ) + f"evaluator objective {ev.objective} differs from claimed {claimed}"
    status: Status = result.status
    if not ev.feasible:
        status = Status.INVALID  # a solution the evaluator rejects is never reported as feasible
    elif status == Status.OPTIMAL and not ok:
        status = Status.FEASIBLE
    metrics = dict(result.metrics)
    metrics.update(ev.metrics)
    return result.replace(
        objective=ev.objective,
        verified=ok,
        metrics=metrics,
        message=msg,
        sense=spec.sense,
        status=status,
    )


def _error_result(
    inst: Instance, m: Method, message: str, seed: int | None, runtime: float = 0.0
) -> Result:
    """The row of a method that could not run or failed: status ``error``, ``message`` why."""
    return Result(
        inst.problem,
        inst.name,
        m.name,
        Status.ERROR,
        Stop.ERROR,
        None,
        None,
        None,
        runtime,
        sense=get_problem(inst.problem).sense,
        seed=seed,
        message=message,
    )


def _with_defaults(m: Method, kwargs: Mapping[str, Any]) -> dict[str, Any]:
    """The method's options as it will run: the declared defaults, then the given values."""
    return {**{o.name: o.default for o in m.options.items}, **kwargs}


def _preload(m: Method, kwargs: Mapping[str, Any]) -> tuple[str, ...]:
    """The libraries to import before ``m`` starts: its declared ones, and Pyomo whenever a
    ``backend`` option asks for the declared Pyomo model."""
    extra = ("pyomo.environ",) if kwargs.get("backend") == "pyomo" else ()
    return tuple(m.preload) + extra


def _method_budget(time_limit: float | None) -> float | None:
    """The method's share of the time: its ``time_limit``, clamped (inside a command's
    :func:`~mobopt.core.limits.time_budget`, e.g. ``mobopt solve --time-limit``) to what is left
    after keeping a reserve for the evaluator and the output files."""
    left = remaining()
    if left is None:
        return time_limit
    reserve = min(0.1 * left, 0.25 + 0.03 * left)
    return budget_limit(time_limit, reserve=reserve)


def solve(
    inst: Instance,
    method: str | None = None,
    *,
    time_limit: float | None = None,
    seed: int | None = None,
    check: bool = True,
    solver: str | None = None,
    **options: Any,
) -> Result:
    """Run one method on an instance and return its verified :class:`Result`.

    Parameters
    ----------
    inst : instance object (from :func:`load`)
    method : str, optional
        Method name (``mobopt methods PROBLEM``); default (and ``"exact"``) the problem's exact method.
    time_limit : float, optional
        Seconds (> 0) for the method; exact methods return their incumbent and bound when it is
        hit. Inside a :func:`mobopt.core.limits.time_budget` (``mobopt solve --time-limit`` opens
        one for the whole command) the method gets what is left of it, minus a reserve for the
        evaluator and the output.
    seed : int, optional
        Seed (>= 0) of randomised methods (and of HiGHS).
    solver : str, optional
        The solver of the method's integer or linear programs: ``highs`` (default), ``scip``,
        ``cbc``, ``gurobi``, ``cplex``, ``xpress`` (:func:`mobopt.solvers.backends.installed`
        lists the usable ones). An unknown or missing solver, or one given to a method whose
        loop is written against HiGHS (``backends.HIGHS_ONLY``), raises InstanceError.
    **options
        The method's declared options (``mobopt methods PROBLEM --options``); an unknown name or a
        bad value raises :class:`~mobopt.core.errors.InputError` naming it.

    Examples
    --------
    >>> r = solve(load("atsp-tiny6"))  # the default exact method
    >>> r.method, r.status.value, r.objective, r.bound, r.verified
    ('exact', 'optimal', 9.0, 9.0, True)
    >>> solve(load("atsp-tiny6"), "nearest-neighbour").status.value  # a heuristic: no bound
    'feasible'
    """
    m: Method = REGISTRY.method(inst.problem, method)
    solver_name = _check_solver_for(inst.problem, m.name, solver)
    time_limit, seed = validate_run_options(time_limit, seed, f"{inst.problem}/{m.name}")
    kwargs = m.options.validate(options, where=f"{inst.problem}/{m.name}")
    if kwargs.get("solver_options"):  # raw HiGHS options: unknown names are bad input
        from mobopt.solvers.highs import check_solver_options

        check_solver_options(kwargs["solver_options"], "option solver_options")
    missing = _missing_requirement(m)
    if missing:
        raise SolverUnavailableError(
            f"method {m.name!r} needs the package {missing!r} (pip install 'mobopt[bench]')"
        )
    if seed is not None and _accepts(m.func, "seed"):
        kwargs["seed"] = seed
    for module in _preload(m, kwargs):
        importlib.import_module(module)
    budget = _method_budget(time_limit)  # after the imports: they count against the budget
    if budget is not None and _accepts(m.func, "time_limit"):
        kwargs["time_limit"] = budget
    t0 = time.perf_counter()
    solves: list = []
    try:
        # every HiGHS run inside stays within the method's share; programs go to the solver
        with time_budget(budget), backends.using(solver_name) as solves:
            result = m.func(inst, **kwargs)
    except InstanceError:
        raise
    except SolverUnavailableError:
        raise
    except Exception as exc:  # a method failing must not take `compare` down with it
        result = _error_result(
            inst,
            m,
            f"{exc.__class__.__name__}: {exc}\n{traceback.format_exc(limit=3)}",
            seed,
            time.perf_counter() - t0,
        )
    if solver_name != "highs":
        result = _note_solver(result, solver_name, solves)
    if result.method != m.name:
        result = result.replace(method=m.name)
    if result.seed is None and seed is not None:
        result = result.replace(seed=seed)
    return verify(inst, result) if check else result


def _check_solver_for(problem: str, method: str, solver: str | None) -> str:
    from mobopt.solvers import backends

    name = backends.check_solver(solver, "solver")
    why = backends.HIGHS_ONLY.get((problem, method))
    if name != "highs" and why:
        raise InstanceError(f"{problem}/{method} runs on HiGHS only: {why}", "solver")
    return name


def _note_solver(result: Result, name: str, solves: list) -> Result:
    """Name the solver that solved the method's programs; say what ran on HiGHS instead."""
    programs = [e for e in solves if not e.get("direct")]
    direct = len(solves) - len(programs)
    metrics = dict(result.metrics)
    metrics["solver_solves"] = len(programs)
    msg = result.message or ""
    changes: dict[str, Any] = {"metrics": metrics}
    if programs:
        changes["solver"] = name
        changes["solver_version"] = str(programs[-1].get("version", ""))
    if direct:
        msg = (msg + "; " if msg else "") + (
            f"{direct} auxiliary solve(s) of this method ran on HiGHS directly"
        )
    if not programs and not direct:
        msg = (msg + "; " if msg else "") + f"no program was solved, so {name} was not used"
    changes["message"] = msg
    return result.replace(**changes)


def compare(
    inst: Instance,
    methods: Iterable[str] | None = None,
    *,
    time_limit: float | None = None,
    seed: int | None = None,
    progress: Callable[[int, int, str | None], object] | None = None,
    solver: str | None = None,
    **options: Any,
) -> Results:
    """Run several methods (default: every method the problem runs in ``compare``) on one instance.

    ``options`` go to every method that declares them; an option that no chosen method declares is
    an error (nothing is silently dropped). Options, time limit and seed are checked for every
    method before the first one runs (bad input raises :class:`InstanceError`, nothing runs).
    ``solver`` (see :func:`solve`) goes to every method except those that run on HiGHS only,
    which run on HiGHS and say so in their message.

    ``compare`` never aborts once the methods start: a method that cannot run on the instance
    (outside its declared range, a missing package, input it refuses) or that fails gets a row
    with status ``error`` and the message why, and the others go on. Without ``methods``, the
    methods whose declared range (:attr:`Method.applies`) excludes the instance are left out;
    ``Results.skipped`` lists them with the reason, and the table's notes say so.

    >>> results = compare(load("atsp-tiny6"), ["exact", "nearest-neighbour", "fgm"])
    >>> [(r.method, r.status.value, r.verified) for r in results]
    [('exact', 'optimal', True), ('nearest-neighbour', 'feasible', True), ('fgm', 'feasible', True)]
    >>> all(r.objective >= results[0].bound for r in results)  # no tour beats the proven bound
    True
    """
    from mobopt.solvers import backends

    solver_name = backends.check_solver(solver, "solver")
    spec = get_problem(inst.problem)
    explicit = bool(methods)
    names = (
        list(methods)
        if methods
        else [m.name for m in spec.methods if m.in_compare and not _missing_requirement(m)]
    )
    chosen = [spec.method(n) for n in names]  # fail early on a typo
    validate_run_options(time_limit, seed, inst.problem)
    for key in options:
        if not any(key in m.options for m in chosen):
            from mobopt.core.options import unknown_option

            known = sorted({o.name for m in chosen for o in m.options})
            raise unknown_option(key, known, f"{inst.problem} ({', '.join(names)})")
    given = {}
    for m in chosen:  # every method's options checked before any method runs
        mine = {k: v for k, v in options.items() if k in m.options}
        given[m.name] = (mine, m.options.validate(mine, where=f"{inst.problem}/{m.name}"))
    runs, skipped = [], []
    for m in chosen:
        reason = m.out_of_range(inst, _with_defaults(m, given[m.name][1]))
        if reason is not None and not explicit:
            skipped.append((m.name, reason))
        else:
            runs.append((m, reason))
    out = Results(skipped=skipped, restricted={m.name for m in chosen if m.restricted})
    for i, (m, reason) in enumerate(runs):
        if progress:
            progress(i, len(runs), m.name)
        if reason is not None:
            out.append(_error_result(inst, m, f"not run: {reason}", seed))
            continue
        why = backends.HIGHS_ONLY.get((inst.problem, m.name)) if solver_name != "highs" else None
        try:
            r = solve(
                inst,
                m.name,
                time_limit=time_limit,
                seed=seed,
                solver=None if why else solver_name,
                **given[m.name][0],
            )
        except (InstanceError, SolverUnavailableError) as exc:  # refused: a row, not an abort
            out.append(_error_result(inst, m, f"not run: {exc}", seed))
            continue
        except Exception as exc:  # anything else (the evaluator of an odd solution, ...)
            out.append(
                _error_result(
                    inst,
                    m,
                    f"failed: {exc.__class__.__name__}: {exc}\n{traceback.format_exc(limit=3)}",
                    seed,
                )
            )
            continue
        if why:
            r = r.replace(message=(r.message + "; " if r.message else "") + f"ran on HiGHS: {why}")
        out.append(r)
    if progress:
        progress(len(runs), len(runs), None)
    return out


def _model(inst: Instance) -> Model:
    spec = get_problem(inst.problem)
    if spec.model is None:
        raise InstanceError(
            f"problem {inst.problem!r} has no declared exact model to show or export"
            + (f" ({spec.absent['model']})" if "model" in spec.absent else ""),
            "problem",
        )
    return spec.model


def build_model(inst: Instance) -> Any:
    """The declared exact model of the instance (a Pyomo model), as ``export`` writes it."""
    return _model(inst).build(inst)


def formulation(inst: Instance) -> str:
    """The formulation (docstring of the model builder) for this instance's variant."""
    return str(Formulation.of(inst))


def _one_line_roles(doc: str) -> str:
    """An inline ``:math:`...``` that runs over a line break, put on one line."""
    return re.sub(r":math:`([^`]*)`", lambda m: ":math:`" + " ".join(m.group(1).split()) + "`", doc)


class Formulation:
    """The formulation of an instance's exact model, for reading: ``str()`` is the plain text of
    :func:`formulation` (what ``mobopt show --formulation`` prints); :meth:`markdown` and
    :meth:`latex` give the same text with the math as ``$...$`` / ``$$...$$`` Markdown or as a
    LaTeX fragment (``show --formulation --markdown`` / ``--latex``); in Jupyter it renders as
    Markdown with the math typeset (``_repr_markdown_``), not as LaTeX source.

    Only the model is kept: the builders' sections about the Python function (parameters,
    return value, exceptions) are left out (:func:`mobopt.core.display.formulation_only`)."""

    def __init__(self, parts: list[tuple[str, str]]) -> None:
        self.parts = parts  # (builder's qualified name, docstring)

    @classmethod
    def of(cls, inst: Instance) -> Formulation:
        from mobopt.core.display import formulation_only

        return cls(
            [
                (
                    f"{f.__module__}.{f.__name__}",
                    formulation_only(inspect.getdoc(f) or "(no formulation text)"),
                )
                for f in _model(inst).builders(inst)
            ]
        )

    def __str__(self) -> str:
        return "\n\n".join(f"{name}\n\n{doc}" for name, doc in self.parts)

    def __repr__(self) -> str:
        return str(self)

    def markdown(self) -> str:
        """Markdown with ``$...$`` and ``$$...$$`` math (one ``###`` heading per builder)."""
        from mobopt.core.display import rst_to_markdown

        return "\n\n".join(
            f"### `{name}`\n\n{rst_to_markdown(_one_line_roles(doc))}" for name, doc in self.parts
        )

    def latex(self) -> str:
        """A LaTeX fragment (needs ``amsmath`` and ``amssymb``), one ``\\subsection*`` per
        builder."""
        from mobopt.core.display import _tex_text, rst_to_latex

        head = "% mobopt formulation; needs \\usepackage{amsmath,amssymb}\n"
        return head + "\n".join(
            f"\\subsection*{{\\texttt{{{_tex_text(name)}}}}}\n{rst_to_latex(_one_line_roles(doc))}"
            for name, doc in self.parts
        )

    def _repr_markdown_(self) -> str:
        from mobopt.core.display import rst_to_markdown

        return "\n\n".join(
            f"`{name}`\n\n{rst_to_markdown(_one_line_roles(doc))}" for name, doc in self.parts
        )


def formulation_display(inst: Instance) -> Formulation:
    """:class:`Formulation` of the instance (shows as typeset math in Jupyter)."""
    return Formulation.of(inst)


def export_model(inst: Instance, path: str) -> None:
    """Write the exact model as an LP or MPS file (chosen by the extension)."""
    from mobopt.core.files import check_output, output_path

    check_output(path, "path")
    model = build_model(inst)
    fmt = "mps" if str(path).lower().endswith(".mps") else "lp"
    with output_path(
        path, "path", suffix=f".{fmt}"
    ) as tmp:  # temp + rename; symlinks/FIFOs written through
        model.write(tmp, io_options={"symbolic_solver_labels": True})  # format from the extension


#: The columns of a comparison table (``compare``'s text table, its HTML page, notebooks).
COMPARISON_HEADER = (
    "method",
    "kind",
    "status",
    "stop",
    "objective",
    "bound",
    "gap",
    "vs best",
    "verified",
    "time (s)",
)


def format_value(v: Any, digits: int = 6) -> str:
    """A table cell: ``-`` for missing, ``yes`` / ``NO`` for booleans, ``digits`` significant
    digits for floats (``inf`` as ``∞``)."""
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "NO"
    if isinstance(v, float):
        if math.isinf(v):
            return "∞" if v > 0 else "-∞"
        return f"{v:.{digits}g}"
    return str(v)


def best_bound(results: Sequence[Result]) -> tuple[float | None, str | None]:
    """The best bound proven for the problem among ``results`` and the method that proved it,
    leaving out exact methods of a restricted model (:attr:`Method.restricted`)."""
    if not results:
        return None, None
    ms = get_problem(results[0].problem).method_map()
    return table_bound(results, {n for n, m in ms.items() if m.restricted})


def comparison_rows(results: Sequence[Result]) -> tuple[list[list[str]], list[str]]:
    """The rows of a comparison table (one per result, the columns of :data:`COMPARISON_HEADER`)
    and the lines under it.

    ``gap`` is each objective's gap to the *best proven bound of the table*
    (:func:`best_bound`), so a heuristic is measured against the tightest bound any method
    proved, not its own weaker one (the result JSON keeps each run's gap to its own bound);
    ``∞`` marks an objective of 0 below a positive bound, ``-`` a gap that is undefined (no
    bound, or a row whose solution is missing or was rejected by the evaluator). ``vs
    best`` is the objective over the best verified one. An exact method of a restricted model
    shows its kind as ``exact*`` and a note says for which model its status and bound hold.
    The notes: the best verified objective, the best proven bound and where it comes from, the
    methods left out (outside their declared range), and the first line of the message of every
    run that failed, found nothing, or was refuted by the evaluator."""
    if not results:
        return [], []
    sense = results[0].sense
    objs = [r.objective for r in results if r.objective is not None and r.verified]
    best = (max(objs) if sense == "max" else min(objs)) if objs else None
    bound, bound_of = best_bound(results)
    ms = get_problem(results[0].problem).method_map()
    rows = []
    for r in results:
        m = ms.get(r.method)
        ratio = r.objective / best if best not in (None, 0) and r.objective is not None else None
        gap = None if r.status.value in NO_GAP else gap_to(r.objective, bound, sense)
        kind = "?" if m is None else m.kind + ("*" if m.restricted else "")
        rows.append(
            [
                r.method,
                kind,
                r.status.value,
                r.stop.value,
                format_value(r.objective),
                format_value(r.bound),
                format_value(gap, 3),
                format_value(ratio, 4),
                format_value(r.verified),
                f"{r.runtime_s:.3f}",
            ]
        )
    notes = []
    if best is not None:
        notes.append(f"best verified objective: {format_value(best)}")
    if bound is not None:
        notes.append(f"best proven bound: {format_value(bound)} ({bound_of}); gap is to this bound")
    for r in results:
        m = ms.get(r.method)
        if m is not None and m.restricted:
            notes.append(
                f"{r.method} (exact*): its status and bound hold for a restricted model "
                f"({m.restricted}), not for the problem"
            )
    for name, reason in getattr(results, "skipped", ()):
        notes.append(f"{name}: left out ({reason})")
    for r in results:
        if r.message and (
            r.status.value in ("error", "no_solution", "infeasible") or r.verified is False
        ):
            notes.append(f"{r.method}: {r.message.splitlines()[0]}")
    return rows, notes
