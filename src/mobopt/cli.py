"""The ``mobopt`` command line. It only parses arguments and calls public functions.

Exit status: 0 when a result was produced (whatever its status: infeasible, time-limited or
rejected by the evaluator included), 2 for bad input (one message naming the file and the field),
1 for an internal error (a method that failed with status ``error`` counts as one, in ``solve`` and
``compare`` alike).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Sequence
from typing import Any

from mobopt import __version__
from mobopt.core.errors import InputError, SolverUnavailableError


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse exits 2 on usage errors too; keep its message short
        self.print_usage(sys.stderr)
        self.exit(2, f"mobopt: error: {message}\n")


def _parse_value(text: str) -> Any:
    import yaml

    try:
        return yaml.safe_load(text)
    except yaml.YAMLError:
        return text


def _extra_options(items: Sequence[str], where: str) -> dict[str, Any]:
    """``--rows 60 --beta 95`` (or ``--option rows=60``) -> {"rows": 60, "beta": 95}."""
    out: dict[str, Any] = {}
    i = 0
    items = list(items)
    while i < len(items):
        tok = items[i]
        if not tok.startswith("--") or len(tok) <= 2:
            raise InputError(f"unexpected argument {tok!r}", where)
        key = tok[2:]
        if "=" in key:
            key, val = key.split("=", 1)
            i += 1
        elif i + 1 < len(items) and not items[i + 1].startswith("--"):
            val = items[i + 1]
            i += 2
        else:
            val = "true"
            i += 1
        out[key.replace("-", "_")] = _parse_value(val)
    return out


def _kv(items: Sequence[str] | None) -> dict[str, Any]:
    out = {}
    for item in items or []:
        if "=" not in item:
            raise InputError(f"expected KEY=VALUE, got {item!r}", "--option")
        k, v = item.split("=", 1)
        out[k.strip().replace("-", "_")] = _parse_value(v)
    return out


def _write_json(path: str, data: Any, what: str = "--json") -> None:
    from mobopt.core.files import keep_scratch, write_text

    write_text(path, json.dumps(data, indent=2) + "\n", what)
    keep_scratch()  # the result may name files in the scratch folders


def _check_outputs(*pairs: tuple[str | None, str]) -> None:
    """Refuse unwritable destinations (``(path, option)`` pairs) before any work starts."""
    from mobopt.core.files import check_output

    for path, what in pairs:
        if path:
            check_output(path, what)


def _evaluator(problem_id: str):
    from mobopt.problems import get_problem

    return get_problem(problem_id).evaluate


def _read_results(paths: Sequence[str] | None, inst) -> list:
    """The results in ``paths`` (``--result`` files), checked as strictly as an instance: the
    JSON fields (:meth:`Result.from_json` with ``strict=True``), the problem (it must be the
    instance's), and every id in the solution (the instance's evaluator must know it)."""
    from mobopt.core.results import Result, Status
    from mobopt.instances.schema import read_yaml

    results = []
    for path in paths or []:
        data = read_yaml(path)  # JSON is YAML
        items = data if isinstance(data, list) else [data]
        if not items:
            raise InputError("no result in the file", None, path)
        for i, d in enumerate(items):
            where = f"[{i}]" if isinstance(data, list) else ""
            res = Result.from_json(
                d, strict=True, problem=inst.problem, file=str(path), field=where
            )
            if res.solution is not None:
                field = f"{where}.solution" if where else "solution"
                try:
                    ev = _evaluator(inst.problem)(inst, res.solution)
                except InputError as exc:
                    raise InputError(
                        exc.message, f"{field}.{exc.field}" if exc.field else field, str(path)
                    ) from None
                except Exception as exc:  # a malformed solution the evaluator cannot read
                    raise InputError(
                        f"does not fit this instance ({exc.__class__.__name__}: {exc})",
                        field,
                        str(path),
                    ) from None
                unknown = [v for v in ev.violations if "unknown" in v]
                if unknown:
                    raise InputError(
                        f"{unknown[0]} (a result of another instance?)", field, str(path)
                    )
                # malformed or infeasible: neither drawn nor simulated, unless the method said so
                # itself (no_solution: a set kept for simulation, e.g. a selection below alpha)
                if not ev.feasible and res.status != Status.NO_SOLUTION:
                    first = ev.violations[0] if ev.violations else "infeasible"
                    raise InputError(
                        f"the evaluator rejects this solution: {first}", field, str(path)
                    )
            results.append(res)
    return results


def _fmt(v: Any, nd: int = 6) -> str:
    from mobopt.api import format_value

    return format_value(v, nd)


def format_table(results) -> str:
    """A fixed-width comparison table (:func:`mobopt.api.comparison_rows`) with its notes."""
    from mobopt.api import COMPARISON_HEADER, comparison_rows

    if not results:
        return "(no results)"
    body, foot = comparison_rows(results)
    rows = [list(COMPARISON_HEADER), *body]
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(row, widths)).rstrip() for row in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    sense = results[0].sense
    head = f"{results[0].problem} / {results[0].instance}  ({'maximise' if sense == 'max' else 'minimise'})"
    return "\n".join([head, *lines, *(["", *foot] if foot else [])])


def _progress(i: int, n: int, name: str | None) -> None:
    if name is not None:
        print(f"[{i + 1}/{n}] {name} ...", file=sys.stderr, flush=True)


class _Watch:
    """What an exact solve shows while it runs: on a terminal, a tqdm line per method with HiGHS's
    incumbent, bound and gap as they change (``[2/6] exact  incumbent=65 bound=66.2 gap=1.8%``);
    elsewhere the ``[i/n] name ...`` lines only. ``--log FILE`` appends HiGHS's own log."""

    def __init__(self, log_path: str | None, total: int):
        self.log = open(log_path, "a", encoding="utf-8") if log_path else None
        self.tty = bool(getattr(sys.stderr, "isatty", lambda: False)())
        self.total, self.bar, self.stream = total, None, None
        if (
            self.tty
        ):  # a copy of the terminal's descriptor: Pyomo's solve redirects fd 2 while HiGHS runs
            try:
                self.stream = os.fdopen(os.dup(sys.stderr.fileno()), "w", buffering=1)
            except (OSError, ValueError, AttributeError):
                self.tty = False

    def __enter__(self):
        from mobopt.solvers.highs import watching

        self._ctx = watching(log=self.log, progress=self._mip if self.tty else None)
        self._ctx.__enter__()
        return self

    def __exit__(self, *exc):
        self._ctx.__exit__(*exc)
        self._close_bar()
        for stream in (self.log, self.stream):
            if stream is not None:
                stream.close()
        return False

    def _close_bar(self):
        if self.bar is not None:
            self.bar.close()
            self.bar = None

    def method(self, i: int, n: int, name: str | None, lines: bool = True) -> None:
        self._close_bar()
        if name is None:
            return
        if self.log is not None:
            self.log.write(f"\n==== mobopt: method {name} ({i + 1}/{n})\n")
            self.log.flush()
        if not self.tty:
            if lines:
                _progress(i, n, name)
            return
        from tqdm import tqdm

        self.bar = tqdm(
            total=None,
            desc=f"[{i + 1}/{n}] {name}",
            file=self.stream,
            leave=False,
            bar_format="{desc}{postfix}  {elapsed}",
            dynamic_ncols=True,
        )

    def _mip(self, p: dict) -> None:
        if self.bar is not None:
            parts = [f"{k}={_fmt(p[k], 6)}" for k in ("incumbent", "bound") if p.get(k) is not None]
            if p.get("gap") is not None:
                parts.append(f"gap={100 * p['gap']:.3g}%")
            self.bar.set_postfix_str("  ".join(parts))


class _stdout_to_stderr:
    """While methods run, what C code (HiGHS) writes on file descriptor 1 goes to stderr: stdout
    carries the table alone, and a solver's messages cannot corrupt it."""

    def __enter__(self):
        self.saved = None
        try:
            fd = sys.stdout.fileno()
            err = sys.stderr.fileno()
        except (AttributeError, ValueError, OSError):  # no real descriptors (pytest, notebooks)
            return self
        sys.stdout.flush()
        self.fd, self.saved = fd, os.dup(fd)
        os.dup2(err, fd)
        return self

    def __exit__(self, *exc):
        if self.saved is not None:
            try:
                sys.stdout.flush()
            except (OSError, ValueError):
                pass
            os.dup2(self.saved, self.fd)
            os.close(self.saved)
        return False


def cmd_solve(args) -> int:
    from mobopt.core.limits import time_budget

    # --time-limit is the budget of the whole command (counted from the start of the process
    # when this is the process's command, from this call when main() runs inside a longer-lived
    # one): loading, the method (every HiGHS run inside it) and the evaluator share it
    with time_budget(args.time_limit, from_process_start=_PROCESS_COMMAND):
        return _solve(args)


def _solve(args) -> int:
    from mobopt import api

    _check_outputs((args.json, "--json"), (args.log, "--log"))
    solver = _solver(args)
    inst = api.load(args.instance)
    with _Watch(args.log, 1) as watch, _stdout_to_stderr():
        watch.method(0, 1, args.method or "exact", lines=False)
        res = api.solve(
            inst,
            args.method,
            time_limit=args.time_limit,
            seed=args.seed,
            solver=solver,
            **_kv(args.option),
        )
    if args.json:  # written before anything is printed, so a closed pipe cannot lose it
        _write_json(args.json, res.to_json())
    print(format_table([res]))
    if line := _solver_line([res], solver):
        print(line)
    if res.metrics:
        print(
            "metrics: "
            + ", ".join(
                f"{k}={_fmt(v, 5)}"
                for k, v in res.metrics.items()
                if not isinstance(v, (list, dict))
            )
        )
    per_slot = res.metrics.get("per_slot") if res.metrics else None
    if per_slot:
        keys = [k for k in per_slot[0] if k != "slot"]
        print("per slot: " + "  ".join(["slot", *keys]))
        for row in per_slot:
            print(
                "          " + "  ".join([str(row["slot"]), *(_fmt(row.get(k), 5) for k in keys)])
            )
    return 1 if res.status.value == "error" else 0


def _solver(args) -> str | None:
    """``--solver`` checked before the instance is read (exit 2 naming the installed ones)."""
    if getattr(args, "solver", None) is None:
        return None
    from mobopt.solvers.backends import check_solver

    return check_solver(args.solver, "--solver")


def _solver_line(results, solver: str | None) -> str | None:
    """With ``--solver``: which solver solved each method's programs (heuristics left out)."""
    if solver is None:
        return None
    parts = []
    for r in results:
        n = (r.metrics or {}).get("solver_solves")
        if n:
            parts.append(f"{r.method}: {r.solver} {r.solver_version} ({n} solve{'s' * (n > 1)})")
        elif "ran on HiGHS" in (r.message or ""):
            parts.append(f"{r.method}: highs {r.solver_version} (HiGHS only)")
    return "programs solved by " + ("; ".join(parts) if parts else f"none ({solver} unused)")


def _exit_of(results) -> int:
    return 1 if any(r.status.value == "error" for r in results) else 0


def cmd_compare(args) -> int:
    from mobopt import api
    from mobopt.core.files import OutputGroup

    _check_outputs(
        (args.json, "--json"), (args.plot, "--plot"), (args.html, "--html"), (args.log, "--log")
    )
    if args.plot:
        from mobopt.plotting import pyplot

        pyplot()  # matplotlib missing: say so before the methods run
    if args.html:
        from mobopt.compare_page import render_compare_html
    solver = _solver(args)
    inst = api.load(args.instance)
    names = [m.strip() for m in args.methods.split(",") if m.strip()] if args.methods else None
    with _Watch(args.log, len(names or ())) as watch, _stdout_to_stderr():
        results = api.compare(
            inst,
            names,
            time_limit=args.time_limit,
            seed=args.seed,
            progress=watch.method,
            solver=solver,
            **_kv(args.option),
        )
    with OutputGroup() as out:  # the JSON, the plot and the page: all or none
        if args.json:
            from mobopt.core.files import keep_scratch

            out.write_text(
                args.json, json.dumps([r.to_json() for r in results], indent=2) + "\n", "--json"
            )
            keep_scratch()  # the results may name files in the scratch folders
        picture = None
        if args.plot:
            from mobopt.problems import plot

            with out.path(args.plot, "--plot") as tmp:
                plot(inst, results, tmp)
            with open(tmp, "rb") as fh:  # the page embeds the same picture
                picture = fh.read()
        if args.html:
            run = {"time_limit": args.time_limit, "seed": args.seed, "options": _kv(args.option)}
            out.write_text(
                args.html, render_compare_html(inst, results, picture=picture, run=run), "--html"
            )
    print(format_table(results))
    if line := _solver_line(results, solver):
        print(line)
    if args.plot:
        print(f"plot written to {args.plot}")
    if args.html:
        print(f"page written to {args.html}")
    return _exit_of(results)


def cmd_methods(args) -> int:
    from mobopt.problems import get_problem, problems

    if args.solvers:
        from mobopt.solvers.backends import SOLVERS, installed

        have = installed()
        for name in SOLVERS:
            print(f"{name:<8} {have[name] if name in have else 'not installed'}")
        return 0
    from mobopt.solvers.backends import HIGHS_ONLY

    specs = [get_problem(args.problem)] if args.problem else list(problems().values())
    for spec in specs:
        desc = f" - {spec.description}" if spec.description else ""
        print(f"{spec.id}{desc}")
        for m in spec.methods:
            star = " (default)" if m.default else ""
            needs = f" [needs {m.requires}]" if m.requires else ""
            if (spec.id, m.name) in HIGHS_ONLY:
                needs += " [HiGHS only]"
            print(f"  {m.name:<18} {m.kind:<9} {m.summary}{star}{needs}")
            if args.options:
                lines = m.options.describe(indent="      ")
                print(
                    "\n".join(lines) if lines else "      (no options besides time_limit and seed)"
                )
        if args.options and spec.generator is not None:
            print(f"  generator: {spec.generator.summary}")
            print("\n".join(spec.generator.options.describe(indent="      ")))
    if args.options:
        print(
            "\nevery method also takes time_limit (seconds, > 0) and seed (integer >= 0); "
            "give options as --option NAME=VALUE"
        )
    return 0


def cmd_instances(args) -> int:
    from mobopt import api

    rows = api.instances(args.problem)
    if args.json:
        _write_json(args.json, rows)
    head = ("name", "problem", "size", "shows")
    table = [head, *[tuple(r[k] for k in head) for r in rows]]
    widths = [max(len(row[i]) for row in table) for i in range(3)]
    for j, row in enumerate(table):
        print("  ".join([*(c.ljust(w) for c, w in zip(row, widths)), row[3]]).rstrip())
        if j == 0:
            print("  ".join("-" * w for w in [*widths, 5]))
    print(f"\n{len(rows)} bundled instance(s); name one instead of a path: mobopt compare NAME")
    return 0


def cmd_show(args) -> int:
    from mobopt import api
    from mobopt.problems import get_problem

    inst = api.load(args.instance)
    spec = get_problem(inst.problem)
    print(
        f"problem: {inst.problem}   name: {inst.name}   sense: {'maximise' if spec.sense == 'max' else 'minimise'}"
    )
    if spec.summary:
        print(spec.summary(inst))
    if args.formulation or args.latex or args.markdown:
        form = api.formulation_display(inst)
        print()
        print(form.latex() if args.latex else form.markdown() if args.markdown else str(form))
    return 0


def cmd_export(args) -> int:
    from mobopt import api
    from mobopt.core.files import OutputGroup

    if not (args.lp or args.mps):
        raise InputError("give --lp OUT.lp or --mps OUT.mps", "export")
    _check_outputs((args.lp, "--lp"), (args.mps, "--mps"))
    inst = api.load(args.instance)
    wanted = [(path, opt) for path, opt in ((args.lp, "--lp"), (args.mps, "--mps")) if path]
    with OutputGroup() as out:  # both files or neither
        for path, opt in wanted:
            with out.path(path, opt) as tmp:
                api.export_model(inst, tmp)
    for path, _ in wanted:
        print(f"wrote {path}")
    return 0


def _generator_help(problem: str) -> str:
    from mobopt.problems import REGISTRY

    g = REGISTRY.generator(problem)
    lines = [
        f"usage: mobopt generate {problem} [--NAME VALUE | --option NAME=VALUE ...] --seed N -o OUT.yaml",
        "",
        g.summary,
        "",
        "options:",
        "  --seed N                 seed of every random choice (default 0)",
        "  -o, --output OUT.yaml    where the instance is written",
        "  --format auto|yaml|npz   street graphs of 20,000 points or more (auto), or always (npz), go to",
        "                           OUT.npz beside OUT.yaml; yaml: everything inline",
    ]
    lines += g.options.describe(indent="  --")
    return "\n".join(lines)


def cmd_generate(args, extra) -> int:
    from mobopt.core.options import SEED
    from mobopt.problems import REGISTRY, dump_instance, instance_from_dict

    if args.help:
        if not args.problem:
            print(
                "usage: mobopt generate PROBLEM [options] --seed N -o OUT.yaml\n\nproblems with a generator: "
                + ", ".join(p.id for p in REGISTRY if p.generator is not None)
            )
        else:
            print(_generator_help(args.problem))
        return 0
    if not args.problem:
        raise InputError(
            "name the problem to generate (mobopt generate PROBLEM --help lists its options)",
            "generate",
        )
    if not args.output:
        raise InputError("give -o OUT.yaml", "generate")
    gen = REGISTRY.generator(args.problem)
    given = _extra_options(extra, "generate")
    for k, v in _kv(args.option).items():
        if k in given:
            raise InputError(f"option {k!r} given twice", f"option {k}")
        given[k] = v
    opts = gen.options.validate(given, where=f"generate {args.problem}")
    seed = SEED.convert(args.seed, f"generate {args.problem}")
    _check_outputs((args.output, "-o"))  # before generating: a large instance takes minutes
    doc = gen.func(seed=seed, **opts)
    # validate before writing anything
    out_dir = os.path.dirname(os.path.abspath(args.output))
    instance_from_dict(doc, file=args.output, base_dir=out_dir)
    print("wrote " + ", ".join(dump_instance(doc, args.output, binary=args.format)))
    return 0


def cmd_plot(args) -> int:
    from mobopt import api
    from mobopt.problems import plot

    _check_outputs((args.output, "-o"))
    inst = api.load(args.instance)
    results = _read_results(args.result, inst)
    plot(inst, results, args.output)
    print(f"wrote {args.output}")
    return 0


def _check_action_options(func, options: dict, where: str) -> None:
    """An option the action does not take is bad input naming the known ones (an action that
    takes ``**options`` checks them itself)."""
    import inspect

    params = inspect.signature(func).parameters
    if any(p.kind == p.VAR_KEYWORD for p in params.values()):
        return
    known = [
        n
        for i, (n, p) in enumerate(params.items())
        if i >= 2  # the instance and the results
        and p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD)
        and n not in ("trials", "seed")
    ]
    for key in options:
        if key not in known:
            raise InputError(
                f"unknown option {key!r} for {where}; known: {', '.join(known) or 'none'}",
                f"option {key}",
            )


def cmd_simulate(args, extra) -> int:
    from mobopt import api
    from mobopt.problems import get_problem

    _check_outputs((args.json, "--json"))
    inst = api.load(args.instance)
    sim = get_problem(inst.problem).action("simulate")
    results = _read_results(args.result, inst)
    trials = args.trials if args.trials is not None else sim.default_trials
    if trials < 1:
        raise InputError(f"must be >= 1, got {trials}", "--trials")
    runs = max(len(results), 5)  # without --result the action simulates its default methods
    need = sim.seconds(inst, trials, runs)
    if need is not None:
        from mobopt.core.limits import check_time

        per_run = sim.estimate_seconds is None  # a rate: the runs multiply the trials
        check_time(
            need,
            f"simulating {trials:,} trials" + (f" x {runs} runs" if per_run else ""),
            "--trials",
        )
    sim_options = _extra_options(extra, "simulate")
    _check_action_options(getattr(sim, "func", sim), sim_options, f"simulate {inst.problem}")
    report = sim(inst, results, trials=trials, seed=args.seed, **sim_options)
    text = report.get("text") if isinstance(report, dict) else None
    print(text or json.dumps(report, indent=2, default=str))
    if args.json:
        from mobopt.core.results import json_safe

        _write_json(args.json, json_safe({k: v for k, v in report.items() if k != "text"}))
    return 0


def cmd_bench(args, extra) -> int:
    try:
        from mobopt.benchmarks.runner import main as bench_main
    except ImportError:
        raise InputError("the benchmark harness is not available in this build", "bench") from None
    return bench_main(args, _extra_options(extra, "bench"))


def cmd_reproduce(args) -> int:
    from mobopt.reproduce.run import main as reproduce_main

    return reproduce_main(args)


def cmd_report(args) -> int:
    from mobopt.benchmarks.html_report import write_html_report

    print(f"wrote {write_html_report(args.run_dir, args.output)}")
    return 0


#: The options ``mobopt bench`` passes on to the benchmark runner (mobopt.benchmarks.runner.main).
BENCH_EXTRA_HELP = """more options (read by the benchmark runner):
  --time-limit SECONDS   override every run's time limit
  --methods a,b          only these methods
  --problems p,q         only these problems
  --runs r1,r2           only these runs of the suite
  --retry-errors         run again the tasks that ended with status error
  --report-only          rebuild the report from the results already in the output directory
  --no-plots             no figures in the report
  --quiet                no progress bar
  --isolation MODE       forkserver, subprocess or inline (default auto)
  --solutions N          save the solutions of the first N instances of every run (pictures)
  --solver NAME          the MILP solver of every run that takes one (as solve --solver)
"""


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(
        prog="mobopt",
        description="Exact models and heuristics for mobility problems in wireless networks.",
    )
    p.add_argument("--version", action="version", version=f"mobopt {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    def common(sp, limit=True):
        sp.add_argument("instance", help="instance YAML file (or the name of a bundled instance)")
        if limit:
            sp.add_argument(
                "--time-limit",
                type=float,
                default=None,
                metavar="SECONDS",
                help="seconds (> 0) per method; an exact method then returns its incumbent and "
                "bound (status feasible, stop time_limit)",
            )
            sp.add_argument(
                "--seed", type=int, default=0, help="seed of every random choice (default 0)"
            )
            sp.add_argument(
                "--json",
                default=None,
                metavar="OUT.json",
                help="also write the result(s) as JSON (docs/contract.md lists the fields)",
            )
            sp.add_argument(
                "--option",
                action="append",
                metavar="KEY=VALUE",
                help="method option (mobopt methods PROBLEM --options lists them), e.g. --option reduction=none",
            )
            sp.add_argument(
                "--log",
                default=None,
                metavar="FILE",
                help="append HiGHS's log of every solve to FILE",
            )
            sp.add_argument(
                "--solver",
                default=None,
                metavar="NAME",
                help="solver of the integer and linear programs: highs (default), scip, cbc, "
                "gurobi, cplex, xpress (mobopt methods --solvers lists the installed ones)",
            )

    s = sub.add_parser(
        "solve",
        help="solve an instance with one method",
        description="Solve an instance with one method; every solution is checked by the "
        "problem's independent evaluator. Exit status 0 whatever the result's status, 1 when the "
        "method failed (status error), 2 for bad input.",
    )
    common(s)
    s.add_argument(
        "--method",
        default=None,
        help="method name (mobopt methods PROBLEM lists them); default: the exact method",
    )
    c = sub.add_parser(
        "compare",
        help="run several methods and tabulate them",
        description="Run several methods on one instance and tabulate them. A method that "
        "cannot run on the instance or fails gets a row with status error and the others go "
        "on; without --methods, methods whose declared range excludes the instance are left "
        "out, with a line saying why. The gap column is each objective's gap to the best bound "
        "proven in the table.",
    )
    common(c)
    c.add_argument(
        "--methods",
        default=None,
        help="comma-separated method names (default: every method the problem runs in compare)",
    )
    c.add_argument(
        "--plot", default=None, metavar="OUT.png", help="also draw the instance and the solutions"
    )
    c.add_argument(
        "--html",
        default=None,
        metavar="OUT.html",
        help="also write one self-contained HTML page: the table, the instance, the model, the picture",
    )
    m = sub.add_parser("methods", help="list problems and their methods")
    m.add_argument("problem", nargs="?")
    m.add_argument(
        "--options", action="store_true", help="also list every method's and generator's options"
    )
    m.add_argument(
        "--solvers", action="store_true", help="list the solvers --solver accepts here, then stop"
    )
    ins = sub.add_parser(
        "instances", help="list the bundled instances (name, problem, size, what each shows)"
    )
    ins.add_argument("problem", nargs="?", help="only this problem's instances")
    ins.add_argument("--json", default=None, metavar="OUT.json", help="also write the list")
    sh = sub.add_parser("show", help="summary of an instance; the model in math")
    common(sh, limit=False)
    sh.add_argument(
        "--formulation", action="store_true", help="print the exact model's formulation"
    )
    form_fmt = sh.add_mutually_exclusive_group()
    form_fmt.add_argument(
        "--latex", action="store_true", help="the formulation as a LaTeX fragment (amsmath)"
    )
    form_fmt.add_argument(
        "--markdown", action="store_true", help="the formulation as Markdown with $...$ math"
    )
    e = sub.add_parser("export", help="write the exact model as an LP or MPS file")
    common(e, limit=False)
    e.add_argument("--lp", default=None)
    e.add_argument("--mps", default=None)
    g = sub.add_parser(
        "generate",
        help="generate a seeded instance (mobopt generate PROBLEM --help lists options)",
        add_help=False,
    )
    g.add_argument("problem", nargs="?")
    g.add_argument("-h", "--help", action="store_true")
    g.add_argument("--seed", type=int, default=0)
    g.add_argument("-o", "--output", default=None)
    g.add_argument(
        "--format",
        choices=("auto", "yaml", "npz"),
        default="auto",
        help="auto: large street graphs go to OUT.npz beside OUT.yaml (mobopt.instances.binary)",
    )
    g.add_argument(
        "--option", action="append", metavar="KEY=VALUE", help="generator option (or --KEY VALUE)"
    )
    pl = sub.add_parser("plot", help="draw an instance and solutions")
    common(pl, limit=False)
    pl.add_argument("--result", action="append", metavar="RESULT.json")
    pl.add_argument("-o", "--output", required=True)
    si = sub.add_parser(
        "simulate", help="Monte-Carlo check of solutions (where the problem has one)"
    )
    common(si, limit=False)
    si.add_argument("--result", action="append", metavar="RESULT.json")
    si.add_argument(
        "--trials",
        type=int,
        default=None,
        help="Monte-Carlo trials (default: the action's own, 10000 unless it says otherwise)",
    )
    si.add_argument("--seed", type=int, default=0)
    si.add_argument("--json", default=None)
    b = sub.add_parser(
        "bench",
        help="run a benchmark suite",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog=BENCH_EXTRA_HELP,
    )
    b.add_argument("suite", nargs="?", help="suite YAML (or a bundled suite name)")
    b.add_argument("-o", "--output", default=None, metavar="REPORT_DIR")
    b.add_argument("--workers", type=int, default=1, help="runs at once (default 1)")
    b.add_argument(
        "--scheduler", default=None, metavar="ADDRESS", help="a running Dask scheduler to use"
    )
    b.add_argument("--dask", action="store_true", help="run on a local Dask cluster")
    b.add_argument(
        "--scale",
        type=float,
        default=1.0,
        help="multiply the suite's instance sizes and time limits (default 1)",
    )
    b.add_argument(
        "--all",
        action="store_true",
        help="run every bundled suite (one folder each under -o, default ./bench)",
    )
    b.add_argument(
        "--fresh", action="store_true", help="discard earlier results in the output directory"
    )
    b.add_argument(
        "--html", default=None, metavar="REPORT.html", help="also write the one-page HTML report"
    )
    rp = sub.add_parser(
        "reproduce",
        help="the reproduction atlas: the thesis's printed numbers beside mobopt's, with verdicts",
    )
    rp.add_argument(
        "chapters",
        nargs="*",
        metavar="CHAPTER",
        help="ch3 ch4 ch4-threat ch5 ch6 ch7 ch8 (default: all)",
    )
    rp.add_argument("-o", "--output", default=None, metavar="DIR", help="default: reproduction")
    rp.add_argument(
        "--html", default=None, metavar="FILE.html", help="one page: tables and figures"
    )
    rp.add_argument(
        "--quick", action="store_true", help="one or two seeds per point (into DIR/quick)"
    )
    rp.add_argument("--workers", type=int, default=1)
    rp.add_argument("--scheduler", default=None, metavar="ADDRESS", help="a Dask scheduler")
    rp.add_argument("--fresh", action="store_true", help="discard earlier results of the chapters")
    rp.add_argument("--quiet", action="store_true", help="no progress on stderr")
    rp.add_argument(
        "--report-only", action="store_true", help="run nothing; tables from the results so far"
    )
    r = sub.add_parser(
        "report", help="one self-contained HTML page of a benchmark results directory"
    )
    r.add_argument(
        "run_dir", metavar="RUN_DIR", help="a results directory (summary.md / results.csv)"
    )
    r.add_argument("-o", "--output", required=True, metavar="REPORT.html")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    args, extra = parser.parse_known_args(argv)
    try:
        # every output destination is checked before anything is imported, read or solved
        _check_outputs(
            *(
                (getattr(args, attr, None), opt)
                for attr, opt in (
                    ("json", "--json"),
                    ("plot", "--plot"),
                    ("lp", "--lp"),
                    ("mps", "--mps"),
                    ("html", "--html"),
                )
            ),
            (
                getattr(args, "output", None)
                if args.command in ("plot", "generate", "report")
                else None,
                "-o",
            ),
        )
        if args.command in ("generate", "simulate", "bench"):
            handler = {"generate": cmd_generate, "simulate": cmd_simulate, "bench": cmd_bench}[
                args.command
            ]
            return handler(args, extra)
        if extra:
            parser.error(f"unrecognized arguments: {' '.join(extra)}")
        return {
            "solve": cmd_solve,
            "compare": cmd_compare,
            "methods": cmd_methods,
            "instances": cmd_instances,
            "show": cmd_show,
            "export": cmd_export,
            "plot": cmd_plot,
            "report": cmd_report,
            "reproduce": cmd_reproduce,
        }[args.command](args)
    except InputError as exc:
        print(f"mobopt: error: {exc}", file=sys.stderr)
        return 2
    except SolverUnavailableError as exc:
        print(f"mobopt: solver unavailable: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("mobopt: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into `head` and the like
        try:
            sys.stdout = open(os.devnull, "w")
        except OSError:
            pass
        return 0
    except Exception as exc:  # internal error
        if os.environ.get("MOBOPT_DEBUG"):
            raise
        print(
            f"mobopt: internal error: {exc.__class__.__name__}: {exc} (set MOBOPT_DEBUG=1 for a traceback)",
            file=sys.stderr,
        )
        return 1


_PROCESS_COMMAND = False  # set by run(): this process exists to run one command


def run() -> None:  # pragma: no cover - exits the process
    """The console entry point: :func:`main`, then a quick exit. The output is flushed and the
    ``atexit`` handlers run (temporary folders are removed), but the interpreter does not tear
    down every object one by one: after a Pyomo model that teardown alone took over a second,
    which a ``--time-limit`` budget cannot give back."""
    import atexit

    global _PROCESS_COMMAND
    _PROCESS_COMMAND = True
    code = main()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # a closed pipe: nothing more can be said
            pass
    atexit._run_exitfuncs()
    os._exit(code)


if __name__ == "__main__":  # pragma: no cover
    run()
