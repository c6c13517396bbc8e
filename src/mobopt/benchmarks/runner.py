r"""``mobopt bench``: run a benchmark suite (instances x methods x seeds) and report on it.

A suite is a YAML file (``docs/contract.md``, "Benchmark suites")::

    suite: drones-small
    description: greedy against the exact ILP on grids
    plugins: [my_problems.py]          # optional: modules that register extra problems
    hard_timeout: {factor: 2.0, margin: 30.0, default: 600.0}
    runs:
      - problem: kdd
        name: grids                      # optional label (default: problem-index)
        instances: ["instances/*.yaml", "bundled:kdd-*.yaml"]   # files / globs / bundled names
        generate:                        # and/or generator grids (a mapping or a list of them)
          generator: kdd                 # optional, default the problem id
          family: grid                   # a scalar is passed as is
          rows: [8, 10]                  # a list is swept (the grid is the product of all lists)
          recharge_nodes: [[0, 17]]      # a list value is written as a one-element list
          seeds: [1, 2]                  # instance seeds (or a count: 3 -> 0, 1, 2)
        methods: [exact, greedy, {name: exact, label: exact-literal, options: {objective: thesis-literal}}]
        time_limit: 10.0
        repetitions: 1                   # method seeds 0..r-1 (or seeds: [..])
        options: {}                      # method options for every method of the run
        size: rows                       # what "size" is in time-vs-size plots (param or attribute)
        best_known: {ftv33: 1286}        # published values by instance name (or {objective, bound, source})
        scale: {rows: sqrt, seeds: count, time_limit: linear}   # how --scale X grows the run
        min_scale: 4                     # run only when --scale >= 4
    studies:                             # tables and plots of a quantity against a parameter
      - {title: "served ratio vs k", problem: kdd, x: k, y: metrics.served_ratio, by: method, facet: beta}

Each (instance, method, seed) is one task, run in its own process (see
:mod:`mobopt.benchmarks.executors`); its row is appended to ``results.csv`` the moment it
finishes, so a run that is interrupted loses nothing and a rerun into the same directory does only
the missing tasks. At the end the gap columns are filled and the report written
(:mod:`mobopt.benchmarks.report`).
"""

from __future__ import annotations

import copy
import difflib
import glob
import hashlib
import itertools
import json
import math
import os
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from mobopt.core.errors import InputError
from mobopt.instances.schema import (
    BUNDLED_DIR,
    Fields,
    read_yaml,
    resolve_bundled,
    write_text_atomic,
)

__all__ = [
    "SUITES_DIR",
    "Suite",
    "load_suite",
    "plan_tasks",
    "run_suite",
    "bundled_suites",
    "resolve_suite",
    "Progress",
    "main",
]

SUITES_DIR = Path(__file__).resolve().parent / "suites"
#: where ``mobopt bench --all`` puts its folders without ``-o``: under the current directory, beside
#: the ``bench/<suite>`` folder a single suite writes by default (so the two resume each other)
DEFAULT_ALL_DIR = Path("bench")
SCALE_RULES = ("linear", "sqrt", "count")
_GLOB_CHARS = set("*?[")


# ---------------------------------------------------------------------------------------------
# the suite file


@dataclass
class MethodSpec:
    name: str
    label: str
    options: dict[str, Any]
    time_limit: float | None
    seeds: list[int]


@dataclass
class RunSpec:
    name: str
    problem: str
    sources: list[
        dict[str, Any]
    ]  # {"file": path, "instance_id": ..} or {"generator", "params", "seed", ..}
    methods: list[MethodSpec]
    size_key: str | None
    best_known: dict[str, Any]


@dataclass
class Suite:
    name: str
    path: Path
    base_dir: Path
    description: str
    plugins: list[str]
    runs: list[RunSpec]
    studies: list[dict[str, Any]]
    hard_factor: float
    hard_margin: float
    hard_default: float
    scale: float
    doc: dict[str, Any] = field(default_factory=dict)
    title: str = ""


def bundled_suites() -> list[Path]:
    """The suites shipped with mobopt (``mobopt/benchmarks/suites/*.yaml``)."""
    return sorted(SUITES_DIR.glob("*.yaml"))


def resolve_suite(name: str | os.PathLike) -> Path:
    """A suite file as given, or a bundled suite by name (``drones`` -> suites/drones.yaml)."""
    p = Path(name)
    if p.is_file():
        return p
    for cand in (SUITES_DIR / p.name, SUITES_DIR / f"{p.name}.yaml"):
        if cand.is_file():
            return cand
    known = [s.stem for s in bundled_suites()]
    hint = difflib.get_close_matches(p.stem, known, n=1)
    msg = "suite file not found"
    msg += (
        f" (did you mean the bundled suite {hint[0]!r}?)"
        if hint
        else (f"; bundled suites: {', '.join(known)}" if known else "")
    )
    raise InputError(msg, None, str(name))


def _scaled_value(v: Any, rule: str, x: float) -> Any:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return v
    f = x if rule == "linear" else math.sqrt(x)
    out = v * f
    return max(1, int(round(out))) if isinstance(v, int) else float(out)


def _scaled_count(v: Any, x: float) -> Any:
    """``seeds``/``repetitions`` grown by ``x``: a count is multiplied, a list continued."""
    if isinstance(v, bool):
        return v
    if isinstance(v, int):
        return max(1, int(round(v * x)))
    if isinstance(v, list) and v and all(isinstance(s, int) and not isinstance(s, bool) for s in v):
        n = max(1, int(round(len(v) * x)))
        if n <= len(v):
            return v[:n]
        nxt = max(v) + 1
        return v + list(range(nxt, nxt + n - len(v)))
    return v


def _apply_scale(run: dict[str, Any], x: float, where: str, file: str) -> dict[str, Any]:
    rules = run.get("scale") or {}
    if not isinstance(rules, Mapping):
        raise InputError("expected a mapping of parameter: rule", f"{where}.scale", file)
    for key, rule in rules.items():
        if rule not in SCALE_RULES:
            raise InputError(
                f"scale rule must be one of {', '.join(SCALE_RULES)}; got {rule!r}",
                f"{where}.scale.{key}",
                file,
            )
    if x == 1.0 or not rules:
        return run
    run = copy.deepcopy(run)
    gens = run.get("generate")
    gen_list = gens if isinstance(gens, list) else ([gens] if isinstance(gens, Mapping) else [])
    for key, rule in rules.items():
        if key in ("time_limit",):
            if run.get(key) is not None:
                run[key] = _scaled_value(float(run[key]), rule, x) if rule != "count" else run[key]
            continue
        if key in ("repetitions", "seeds") and key in run:
            run[key] = _scaled_count(run[key], x) if rule == "count" else run[key]
        for g in gen_list:
            if key not in g:
                continue
            if rule == "count":
                g[key] = _scaled_count(g[key], x)
            elif isinstance(g[key], list):
                g[key] = [_scaled_value(v, rule, x) for v in g[key]]
            else:
                g[key] = _scaled_value(g[key], rule, x)
    return run


def _seed_list(value: Any, where: str, file: str) -> list[int]:
    if isinstance(value, bool):
        raise InputError(f"expected a list of integer seeds or a count, got {value!r}", where, file)
    if isinstance(value, int):
        if value < 1:
            raise InputError("a seed count must be >= 1", where, file)
        return list(range(value))
    if (
        isinstance(value, (list, tuple))
        and value
        and all(isinstance(s, int) and not isinstance(s, bool) for s in value)
    ):
        return list(value)
    raise InputError(f"expected a list of integer seeds or a count, got {value!r}", where, file)


def _fmt_param(v: Any) -> str:
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, (list, dict)):
        return json.dumps(v, separators=(",", ":"), sort_keys=True)
    return str(v)


def _expand_generate(block: Any, problem: str, where: str, file: str) -> list[dict[str, Any]]:
    from mobopt.problems import REGISTRY

    if not isinstance(block, Mapping):
        raise InputError(f"expected a mapping, got {type(block).__name__}", where, file)
    block = dict(block)
    gname = block.pop("generator", problem)
    try:
        gen = REGISTRY.generator(str(gname))
    except InputError as exc:
        raise InputError(exc.message, f"{where}.generator", file) from None
    seeds = _seed_list(block.pop("seeds", [0]), f"{where}.seeds", file)
    fixed = block.pop("fixed", {}) or {}
    if not isinstance(fixed, Mapping):
        raise InputError("expected a mapping", f"{where}.fixed", file)
    accepted = set(gen.options.names) | {a for o in gen.options for a in o.aliases}
    zipped = block.pop("zip", None) or []
    if isinstance(zipped, list) and zipped and all(isinstance(z, str) for z in zipped):
        zipped = [zipped]
    if not isinstance(zipped, list) or not all(isinstance(z, list) and len(z) >= 2 for z in zipped):
        raise InputError(
            "expected a list of parameter names swept together (or a list of such lists)",
            f"{where}.zip",
            file,
        )
    for key in list(block) + list(fixed):
        if key not in accepted:
            hint = difflib.get_close_matches(str(key), sorted(accepted), n=1)
            extra = (
                f" (did you mean {hint[0]!r}?)"
                if hint
                else f"; it takes: {', '.join(sorted(accepted))}"
            )
            raise InputError(
                f"generator {gname!r} has no option {key!r}{extra}", f"{where}.{key}", file
            )
        opt = gen.options.lookup(str(key))
        given = block[key] if key in block else fixed[key]
        for value in given if isinstance(given, list) and opt.type is not list else [given]:
            try:
                opt.convert(value)
            except InputError as exc:
                raise InputError(exc.message, f"{where}.{key}", file) from None
    keys = list(block)
    values = {k: (block[k] if isinstance(block[k], list) else [block[k]]) for k in keys}
    for k, ax in values.items():
        if not ax:
            raise InputError("an empty list sweeps nothing", f"{where}.{k}", file)
    # axes of the grid: single parameters, or groups of zipped parameters (equal-length lists)
    groups: list[list[str]] = []
    grouped = set()
    for z in zipped:
        for k in z:
            if k not in values:
                raise InputError(
                    f"{k!r} is not a swept parameter of this block", f"{where}.zip", file
                )
            if k in grouped:
                raise InputError(f"{k!r} is zipped twice", f"{where}.zip", file)
        if len({len(values[k]) for k in z}) != 1:
            raise InputError(
                f"zipped lists must have the same length: {', '.join(z)}", f"{where}.zip", file
            )
        grouped.update(z)
    for k in keys:
        if k in grouped:
            z = next(z for z in zipped if k in z)
            if z[0] == k:
                groups.append(list(z))
        else:
            groups.append([k])
    axes = [[tuple(values[k][i] for k in g) for i in range(len(values[g[0]]))] for g in groups]
    out = []
    for combo in itertools.product(*axes):
        flat = {k: v for g, vals in zip(groups, combo) for k, v in zip(g, vals)}
        params = {k: flat[k] for k in keys}
        params.update(fixed)
        for s in seeds:
            label = ",".join(f"{k}={_fmt_param(v)}" for k, v in params.items())
            name = f"{gname}[{label}]#{s}" if label else f"{gname}#{s}"
            out.append(
                {
                    "generator": str(gname),
                    "params": params,
                    "seed": s,
                    "instance_id": name,
                    "instance_name": name,
                }
            )
    return out


def _file_problem(path: Path) -> str | None:
    """The ``problem:`` of an instance file, read cheaply (the top-level key, else a full parse)."""
    try:
        with open(path, encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("problem:"):
                    return yaml.safe_load(line[len("problem:") :].strip() or "null")
    except (OSError, UnicodeDecodeError, yaml.YAMLError):
        return None
    doc = read_yaml(path)
    return doc.get("problem") if isinstance(doc, Mapping) else None


def _expand_files(
    patterns: Any, base_dir: Path, where: str, file: str, problem: str | None = None
) -> list[dict[str, Any]]:
    if isinstance(patterns, str):
        patterns = [patterns]
    if not isinstance(patterns, list):
        raise InputError("expected a list of files or globs", where, file)
    out, seen = [], set()
    for i, pat in enumerate(patterns):
        if not isinstance(pat, str) or not pat:
            raise InputError(f"expected a file name or glob, got {pat!r}", f"{where}[{i}]", file)
        if pat.startswith("bundled:"):
            rel = pat[len("bundled:") :]
            if not Path(rel).suffix and not (set(rel) & _GLOB_CHARS):
                rel += ".yaml"
            matches = sorted(glob.glob(str(BUNDLED_DIR / rel)))
        else:
            full = Path(pat) if Path(pat).is_absolute() else base_dir / pat
            if set(pat) & _GLOB_CHARS:
                matches = sorted(glob.glob(str(full)))
            elif full.is_file():
                matches = [str(full)]
            else:
                b = resolve_bundled(pat)
                matches = [str(b)] if b.is_file() else []
        if not matches:
            raise InputError(f"no instance file matches {pat!r}", f"{where}[{i}]", file)
        for m in matches:
            path = Path(m).resolve()
            if path in seen:
                continue
            seen.add(path)
            try:
                ident = "bundled:" + path.relative_to(BUNDLED_DIR.resolve()).as_posix()
            except ValueError:
                try:
                    ident = path.relative_to(base_dir.resolve()).as_posix()
                except ValueError:
                    ident = str(path)
            if problem is not None:
                from mobopt.problems import get_problem

                got = _file_problem(path)
                if (
                    got is None
                    or get_problem(str(got), file=str(path)).id != get_problem(problem).id
                ):
                    raise InputError(
                        f"{path.name} is a {got!r} instance, not {problem!r}", f"{where}[{i}]", file
                    )
            digest = hashlib.sha1(path.read_bytes()).hexdigest()[:12]
            out.append({"file": str(path), "instance_id": ident, "content": digest})
    return out


def _method_specs(
    value: Any, problem: str, run: Fields, time_limit, seeds, where, file
) -> list[MethodSpec]:
    from mobopt.problems import get_problem

    if value is None or value == "all":
        names = [m.name for m in get_problem(problem).methods if m.in_compare]
        if not names:
            raise InputError(f"problem {problem!r} has no methods yet", f"{where}.methods", file)
        value = names
    if not isinstance(value, list) or not value:
        raise InputError("expected a list of method names", f"{where}.methods", file)
    out, labels = [], set()
    for i, item in enumerate(value):
        here = f"{where}.methods[{i}]"
        if isinstance(item, str):
            name, label, opts, tl, ms = item, item, {}, time_limit, seeds
        elif isinstance(item, Mapping):
            f = Fields(item, here, file)
            name = f.req("name", str)
            label = f.opt("label", str, name)
            opts = dict(f.opt("options", dict, {}))
            tl = f.opt("time_limit", float, time_limit, min=0, min_exclusive=True)
            if f.has("seeds"):
                ms = _seed_list(f.raw("seeds"), f"{here}.seeds", file)
            elif f.has("repetitions"):
                ms = list(range(f.req("repetitions", int, min=1)))
            else:
                ms = seeds
            f.done()
        else:
            raise InputError(f"expected a method name or mapping, got {item!r}", here, file)
        try:
            get_problem(problem).method(name)
        except InputError as exc:
            raise InputError(exc.message, here, file) from None
        if label in labels:
            raise InputError(
                f"method label {label!r} appears twice; give one a 'label'", here, file
            )
        labels.add(label)
        out.append(MethodSpec(name, label, opts, tl, list(ms)))
    return out


def load_suite(path: str | os.PathLike, *, scale: float = 1.0) -> Suite:
    """Read and check a suite file (plugins are imported, problems, methods and generators looked up).

    Raises :class:`~mobopt.core.errors.InputError` naming the file and field on any problem, before
    anything runs.
    """
    from mobopt.benchmarks.tasks import import_plugins
    from mobopt.problems import get_problem

    p = resolve_suite(path)
    file = str(p)
    doc = read_yaml(p)
    if doc is None:
        raise InputError("file is empty", None, file)
    f = Fields(doc, "", file)
    name = f.req("suite", str)
    title = f.opt("title", str, "")
    description = f.opt("description", str, "")
    notes = f.opt("notes", str, "")
    base_dir = p.resolve().parent
    plugins = []
    for i, item in enumerate(f.opt("plugins", list, [])):
        if not isinstance(item, str):
            raise InputError("expected a module name or .py file", f"plugins[{i}]", file)
        if item.endswith(".py") or "/" in item:
            item = str((base_dir / item).resolve()) if not Path(item).is_absolute() else item
        plugins.append(item)
    try:
        import_plugins(plugins)
    except Exception as exc:
        raise InputError(
            f"cannot import plugin: {exc.__class__.__name__}: {exc}", "plugins", file
        ) from None
    ht = f.sub("hard_timeout", {})
    hard_factor = ht.opt("factor", float, 2.0, min=1.0)
    hard_margin = ht.opt("margin", float, 30.0, min=0.0)
    hard_default = ht.opt("default", float, 600.0, min=0.0, min_exclusive=True)
    ht.done()
    d_time = f.opt("time_limit", float, None, min=0, min_exclusive=True)
    d_reps = f.opt("repetitions", int, 1, min=1)
    studies = f.opt("studies", list, [])
    for i, st in enumerate(studies):
        sf = Fields(st, f"studies[{i}]", file)
        sf.req("x", str)
        sf.req("y", str)
        for key, typ in (
            ("title", str),
            ("problem", str),
            ("run", str),
            ("by", str),
            ("facet", str),
            ("xlabel", str),
            ("ylabel", str),
            ("description", str),
        ):
            sf.opt(key, typ, None)
        sf.opt(
            "agg",
            str,
            "mean",
            choices=("mean", "median", "max", "min", "sum", "share", "share_below", "share_above"),
        )
        sf.opt("threshold", float, None)
        sf.opt("logx", bool, False)
        sf.opt("logy", bool, False)
        sf.opt("methods", list, None)
        sf.opt("where", dict, None)
        sf.done()
    runs_raw = f.req("runs", list)
    if not runs_raw:
        raise InputError("a suite needs at least one run", "runs", file)
    f.done()

    runs: list[RunSpec] = []
    names = set()
    for i, raw in enumerate(runs_raw):
        where = f"runs[{i}]"
        if not isinstance(raw, Mapping):
            raise InputError(f"expected a mapping, got {type(raw).__name__}", where, file)
        min_scale = raw.get("min_scale")
        if min_scale is not None and (
            isinstance(min_scale, bool) or not isinstance(min_scale, (int, float))
        ):
            raise InputError(f"expected a number, got {min_scale!r}", f"{where}.min_scale", file)
        raw = _apply_scale(dict(raw), scale, where, file)
        rf = Fields(raw, where, file)
        problem = rf.req("problem", str)
        try:
            get_problem(problem)
        except InputError as exc:
            raise InputError(exc.message, f"{where}.problem", file) from None
        rname = rf.opt("name", str, f"{problem}-{i + 1}")
        if rname in names:
            raise InputError(f"run name {rname!r} appears twice", f"{where}.name", file)
        names.add(rname)
        rf.opt("min_scale", float, None)
        rf.raw("scale", None)
        tl = rf.opt("time_limit", float, d_time, min=0, min_exclusive=True)
        if rf.has("seeds"):
            seeds = _seed_list(rf.raw("seeds"), f"{where}.seeds", file)
        else:
            seeds = list(range(rf.opt("repetitions", int, d_reps, min=1)))
        run_opts = dict(rf.opt("options", dict, {}))
        size_key = rf.opt("size", str, None)
        best_known = dict(rf.opt("best_known", dict, {}))
        sources: list[dict[str, Any]] = []
        if rf.has("instances"):
            sources += _expand_files(
                rf.raw("instances"), base_dir, f"{where}.instances", file, problem
            )
        if rf.has("generate"):
            gens = rf.raw("generate")
            gen_list = gens if isinstance(gens, list) else [gens]
            for j, g in enumerate(gen_list):
                gw = f"{where}.generate" + (f"[{j}]" if isinstance(gens, list) else "")
                sources += _expand_generate(g, problem, gw, file)
        if not sources:
            raise InputError("a run needs 'instances' or 'generate'", where, file)
        unique: dict[str, dict[str, Any]] = {}
        for src in sources:  # overlapping grids (one-at-a-time sweeps through a common point)
            unique.setdefault(src["instance_id"], src)
        sources = list(unique.values())
        methods = _method_specs(rf.opt("methods", None, None), problem, rf, tl, seeds, where, file)
        for m in methods:
            m.options = {**run_opts, **m.options}
        rf.done()
        if min_scale is not None and scale < float(min_scale):
            continue
        runs.append(RunSpec(rname, problem, sources, methods, size_key, best_known))
    resolved = dict(doc)
    resolved["scale"] = scale
    return Suite(
        name,
        p,
        base_dir,
        (description + ("\n\n" + notes if notes else "")).strip(),
        plugins,
        runs,
        [dict(s) for s in studies],
        hard_factor,
        hard_margin,
        hard_default,
        scale,
        resolved,
        title,
    )


# ---------------------------------------------------------------------------------------------
# the plan: one task per (instance, method, seed)


def _best_known_for(run: RunSpec, src: Mapping[str, Any]) -> Any:
    if not run.best_known:
        return None
    keys = [src.get("instance_id"), src.get("instance_name")]
    if "file" in src:
        keys += [Path(src["file"]).stem, Path(src["file"]).name]
    for k in keys:
        if k is not None and k in run.best_known:
            return run.best_known[k]
    return None


def _digest(obj: Any) -> str:
    from mobopt.core.results import json_safe

    text = json.dumps(json_safe(obj), sort_keys=True, separators=(",", ":"))
    return hashlib.sha1(text.encode()).hexdigest()[:10]


def plan_tasks(
    suite: Suite,
    *,
    time_limit: float | None = None,
    methods: Sequence[str] | None = None,
    problems: Sequence[str] | None = None,
    runs: Sequence[str] | None = None,
    isolation: str | None = None,
    solver: str | None = None,
) -> list[dict[str, Any]]:
    """The tasks of a suite, in a stable order (run, instance, method, seed).

    ``solver`` (not ``highs``) goes to every method except those that run on HiGHS only
    (:data:`mobopt.solvers.backends.HIGHS_ONLY`), and into the task ids, so results of different
    solvers never stand in for each other."""
    from mobopt.benchmarks.executors import preload_modules
    from mobopt.problems import get_problem
    from mobopt.solvers.backends import HIGHS_ONLY

    preload = preload_modules()
    tasks = []
    for run in suite.runs:
        if problems and run.problem not in problems:
            continue
        if runs and run.name not in runs:
            continue
        sense = get_problem(run.problem).sense
        for src in run.sources:
            for m in run.methods:
                if methods and m.label not in methods and m.name not in methods:
                    continue
                tl = time_limit if time_limit is not None else m.time_limit
                kind = get_problem(run.problem).method(m.name).kind
                hard = (
                    (tl * suite.hard_factor + suite.hard_margin)
                    if tl is not None
                    else suite.hard_default
                )
                rule = (
                    f"time_limit {tl:g} s x {suite.hard_factor:g} + {suite.hard_margin:g} s"
                    if tl is not None
                    else "the suite's default hard timeout"
                )
                source = (
                    {"file": src["file"]}
                    if "file" in src
                    else {
                        "generator": src["generator"],
                        "params": src["params"],
                        "seed": src["seed"],
                    }
                )
                ident = {
                    k: src.get(k) for k in ("instance_id", "content", "generator", "params", "seed")
                }
                alt = solver if solver not in (None, "highs") else None
                if alt and (run.problem, m.name) in HIGHS_ONLY:
                    alt = None
                for seed in m.seeds:
                    key = {
                        "problem": run.problem,
                        "instance": ident,
                        "method": m.name,
                        "options": m.options,
                        "time_limit": tl,
                        "seed": seed,
                    }
                    cfg = _digest({**key, "solver": alt} if alt else key)
                    tasks.append(
                        {
                            "task_id": f"{run.name}|{src['instance_id']}|{m.label}|{seed}|{cfg}",
                            "suite": suite.name,
                            "run": run.name,
                            "problem": run.problem,
                            "sense": sense,
                            "instance_id": src["instance_id"],
                            "instance_name": src.get("instance_name"),
                            "instance_seed": src.get("seed"),
                            "instance_params": src.get("params") or {},
                            "source": source,
                            "base_dir": str(suite.base_dir),
                            "best_known": _best_known_for(run, src),
                            "size_key": run.size_key,
                            "method": m.label,
                            "method_name": m.name,
                            "kind": kind,
                            "options": m.options,
                            "seed": seed,
                            "time_limit": tl,
                            "hard_timeout": hard,
                            "hard_timeout_rule": rule,
                            "plugins": suite.plugins,
                            "preload": preload,
                            **({"solver": alt} if alt else {}),
                            **({"isolation": isolation} if isolation else {}),
                        }
                    )
    return tasks


# ---------------------------------------------------------------------------------------------
# progress bar


class Progress:
    """A tqdm bar on stderr: ``suite  75%|███  | 3/4 [00:35<00:12, errors=1]``.

    On a terminal the bar is redrawn in place; elsewhere (CI logs) at most every ``every`` seconds
    and at the end.
    """

    def __init__(
        self,
        total: int,
        done: int = 0,
        *,
        stream=None,
        enabled: bool = True,
        every: float = 15.0,
        label: str = "",
    ):
        from tqdm import tqdm

        stream = stream or sys.stderr
        tty = bool(getattr(stream, "isatty", lambda: False)())
        self.errors = 0
        self.bar = tqdm(
            total=total,
            initial=done,
            file=stream,
            disable=not enabled,
            desc=label.strip() or None,
            unit="task",
            mininterval=0.1 if tty else every,
            maxinterval=max(every, 10.0),
            dynamic_ncols=tty,
            ascii=not tty,
            leave=True,
        )

    @property
    def done(self) -> int:
        return int(self.bar.n)

    def show(self, force: bool = False) -> None:
        self.bar.refresh()

    def update(self, row: Mapping[str, Any]) -> None:
        if row.get("status") == "error":
            self.errors += 1
            self.bar.set_postfix(errors=self.errors, refresh=False)
        self.bar.update(1)
        if self.bar.n >= (self.bar.total or 0):
            self.bar.refresh()

    def close(self) -> None:
        self.bar.close()


# ---------------------------------------------------------------------------------------------
# running a suite


def default_output(suite: Suite) -> Path:
    tag = suite.name + (f"-x{suite.scale:g}" if suite.scale != 1.0 else "")
    return Path("bench") / tag


def run_suite(
    suite: Suite | str | os.PathLike,
    output: str | os.PathLike | None = None,
    *,
    workers: int = 1,
    scheduler: str | None = None,
    dask: bool = False,
    scale: float = 1.0,
    fresh: bool = False,
    retry_errors: bool = False,
    report_only: bool = False,
    time_limit: float | None = None,
    methods: Sequence[str] | None = None,
    problems: Sequence[str] | None = None,
    runs: Sequence[str] | None = None,
    isolation: str = "auto",
    plots: bool = True,
    progress: bool = True,
    on_row: Callable[[dict], None] | None = None,
    executor=None,
    solutions: int | None = None,
    solver: str | None = None,
) -> dict[str, Any]:
    """Run every task of ``suite`` not yet in ``output/results.csv``, then write the report.

    ``solutions``: save the result JSON of the tasks of the first N instances of every run, for
    the pictures of the report (``None``: the default of
    :func:`mobopt.benchmarks.solution_pictures.mark_tasks`; 0: none).

    Returns ``{"output", "tasks", "ran", "skipped", "rows", "summary", "interrupted"}``. Rows are
    appended as they finish; on ``KeyboardInterrupt`` the report is still written and the
    exception re-raised.
    """
    if not isinstance(suite, Suite):
        suite = load_suite(suite, scale=scale)
    out = Path(output) if output else default_output(suite)
    full = plan_tasks(suite, time_limit=time_limit, solver=solver)
    tasks = plan_tasks(
        suite, time_limit=time_limit, methods=methods, problems=problems, runs=runs, solver=solver
    )
    cache_dir = str((out / ".instances").resolve())
    files_dir = str((out / "files").resolve())
    for t in tasks:
        t["cache_dir"] = cache_dir
        t["files_dir"] = files_dir
    from mobopt.benchmarks.solution_pictures import mark_tasks

    mark_tasks(tasks, out, solutions)  # after the ids: saving a solution does not change a task
    if not tasks:
        raise InputError(
            "the suite selects no task (check --methods / --problems / min_scale)",
            None,
            str(suite.path),
        )
    from mobopt.core.files import check_output_dir

    check_output_dir(out, "-o")  # a file, or under a file, or read-only: exit 2 before any task
    _validate_sources(tasks)
    out.mkdir(parents=True, exist_ok=True)
    lock = _lock_folder(out)
    try:
        return _run_locked(
            suite,
            out,
            tasks,
            full,
            fresh=fresh,
            retry_errors=retry_errors,
            report_only=report_only,
            workers=workers,
            scheduler=scheduler,
            dask=dask,
            isolation=isolation,
            plots=plots,
            progress=progress,
            on_row=on_row,
            executor=executor,
        )
    finally:
        try:
            os.unlink(out / ".lock")
        except OSError:
            pass
        lock.close()


def _lock_folder(out: Path):
    """An exclusive lock on ``out`` for the run: two runs appending to one results.csv would mix.

    The lock is an ``flock`` on ``out/.lock`` (released by the kernel when its holder dies) and the
    file holds the holder's pid: a ``.lock`` left by a killed bench never blocks the next run,
    and when the lock is really held the message names the process holding it.
    """
    fh = open(out / ".lock", "a+")
    try:
        import fcntl

        fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except ImportError:  # pragma: no cover - not POSIX
        pass
    except OSError:
        fh.seek(0)
        holder = fh.read().strip()
        fh.close()
        alive = False
        if holder.isdigit():
            try:
                os.kill(int(holder), 0)
                alive = True
            except ProcessLookupError:
                alive = False
            except PermissionError:
                alive = True
        if alive or not holder.isdigit():
            who = f" (pid {holder})" if holder.isdigit() else ""
            raise InputError(
                f"another `mobopt bench`{who} is writing to this folder; wait for it or use "
                "another -o",
                None,
                str(out),
            ) from None
        fh = open(out / ".lock", "a+")  # the holder is gone (a lock server that kept a dead lock)
    fh.seek(0)
    fh.truncate()
    fh.write(f"{os.getpid()}\n")
    fh.flush()
    return fh


def _run_locked(
    suite: Suite,
    out: Path,
    tasks,
    full,
    *,
    fresh,
    retry_errors,
    report_only,
    workers,
    scheduler,
    dask,
    isolation,
    plots,
    progress,
    on_row,
    executor,
) -> dict[str, Any]:
    from mobopt.benchmarks import report
    from mobopt.benchmarks.executors import make_executor

    results = out / "results.csv"
    if fresh:
        for name in ("results.csv", "summary.md", "summary.csv", "run-info.json"):
            (out / name).unlink(missing_ok=True)
        for png in out.glob("*.png"):
            png.unlink()
        import shutil

        shutil.rmtree(out / ".instances", ignore_errors=True)
        shutil.rmtree(out / "solutions", ignore_errors=True)
    existing, clean = report.read_results(results)
    if retry_errors:
        kept = [r for r in existing if r.get("status") != "error"]
        clean = clean and len(kept) == len(existing)
        existing = kept
    if not clean:
        report.write_results(results, existing)
    done_ids = {r["task_id"] for r in existing}
    plan_ids = [t["task_id"] for t in full]  # the report covers the whole suite, filters or not
    known = set(plan_ids)
    stale = sum(1 for r in existing if r["task_id"] not in known)
    write_text_atomic(out / "plan.txt", "\n".join(plan_ids) + "\n")
    todo = [] if report_only else [t for t in tasks if t["task_id"] not in done_ids]
    doc = dict(suite.doc)
    write_text_atomic(
        out / "suite.yaml", yaml.safe_dump(doc, sort_keys=False, default_flow_style=None, width=100)
    )
    if progress:
        skipped = len(tasks) - len(todo)
        msg = f"mobopt bench: suite {suite.name}: {len(tasks)} tasks"
        if skipped:
            msg += f", {skipped} already in {results} (resuming)"
        if stale:
            msg += f"; {stale} rows from another configuration kept (use --fresh to start over)"
        print(msg, file=sys.stderr, flush=True)
    bar = Progress(
        len(tasks),
        len(tasks) - len([t for t in tasks if t["task_id"] not in done_ids]),
        enabled=progress,
        label=f"{suite.name} ",
    )
    ran = 0
    interrupted = False
    t0 = time.monotonic()

    def record(row):
        nonlocal ran
        report.append_row(results, row)
        ran += 1
        bar.update(row)
        if on_row is not None:
            on_row(row)

    ex = executor or make_executor(
        workers=workers, scheduler=scheduler, dask=dask, isolation=isolation
    )
    desc = ex.describe() if hasattr(ex, "describe") else type(ex).__name__
    try:
        if todo:
            with ex:
                bar.show(force=True)
                ex.run(todo, record)
    except KeyboardInterrupt:
        interrupted = True
        raise
    finally:
        bar.close()
        rows, _ = report.read_results(results)
        info = {
            "executor": desc,
            "scale": suite.scale,
            "wall_time_s": time.monotonic() - t0 if todo else None,
        }
        prev: dict = {}
        if existing:
            try:
                prev = json.loads((out / "run-info.json").read_text(encoding="utf-8"))
            except (OSError, ValueError):
                prev = {}
            prev = prev if isinstance(prev, dict) else {}
        if todo and existing:  # a resumed run: the record covers the whole run, not only this part
            info["wall_time_s"] += float(prev.get("wall_time_s") or 0.0)
            info["sessions"] = int(prev.get("sessions") or 1) + 1
            info["rows_run"] = int(prev.get("rows_run") or len(existing)) + ran
        elif todo:
            info.update(sessions=1, rows_run=ran)
        elif prev:  # nothing left to run (a report rebuilt): the record of the runs stands
            info.update({k: prev[k] for k in ("wall_time_s", "sessions", "rows_run") if k in prev})
        rep = report.write_report(out, rows, suite=doc, order=plan_ids, plots=plots, run_info=info)
        if not interrupted:  # the instance cache only serves the tasks of one run (and its resume)
            import shutil

            shutil.rmtree(out / ".instances", ignore_errors=True)
        if progress and interrupted:
            print(
                f"mobopt bench: interrupted; {ran} new rows kept in {results}; rerun to resume",
                file=sys.stderr,
            )
    return {
        "output": out,
        "tasks": len(tasks),
        "ran": ran,
        "skipped": len(tasks) - len(todo),
        "rows": rep["rows"],
        "summary": rep["summary"],
        "interrupted": interrupted,
    }


def _split(v: Any) -> list[str] | None:
    if v is None or v is False:
        return None
    if isinstance(v, str):
        return [s.strip() for s in v.split(",") if s.strip()]
    if isinstance(v, (list, tuple)):
        return [str(s) for s in v]
    return [str(v)]


_EXTRA = (
    "time_limit",
    "methods",
    "problems",
    "runs",
    "fresh",
    "retry_errors",
    "report_only",
    "no_plots",
    "quiet",
    "isolation",
    "all",
    "solutions",
    "solver",
)


def main(args, extra: Mapping[str, Any] | None = None) -> int:
    """``mobopt bench`` (called by the CLI with its parsed arguments and extra ``--key value`` options).

    Extra options: ``--time-limit S`` (override every run), ``--methods a,b``, ``--problems p,q``,
    ``--runs r1,r2`` (filters), ``--fresh`` (discard earlier results), ``--retry-errors``,
    ``--report-only`` (rebuild the report without running), ``--no-plots``, ``--quiet``,
    ``--isolation forkserver|subprocess|inline``, ``--solutions N`` (save the solutions of the
    first N instances of every run for the report's pictures; 0: none), ``--solver NAME`` (the
    solver of the exact methods' programs, see ``mobopt methods --solvers``).
    """
    from mobopt.benchmarks.report import summary_markdown

    opts = dict(extra or {})
    unknown = [k for k in opts if k not in _EXTRA]
    if unknown:
        hint = difflib.get_close_matches(unknown[0], _EXTRA, n=1)
        raise InputError(
            f"unknown option --{unknown[0].replace('_', '-')}"
            + (f" (did you mean --{hint[0].replace('_', '-')}?)" if hint else "")
        )
    tl = opts.get("time_limit")
    if tl is not None and (isinstance(tl, bool) or not isinstance(tl, (int, float)) or tl <= 0):
        raise InputError(f"--time-limit must be a positive number, got {tl!r}")
    solutions = opts.get("solutions")
    if solutions is not None and (
        isinstance(solutions, bool) or not isinstance(solutions, int) or solutions < 0
    ):
        raise InputError(
            f"--solutions must be an integer >= 0 (instances per run), got {solutions!r}",
            "--solutions",
        )
    from mobopt.solvers.backends import check_solver

    solver = check_solver(opts.get("solver"), "--solver")
    isolation = str(opts.get("isolation") or "auto")
    if isolation not in ("auto", "forkserver", "subprocess", "inline"):
        raise InputError(f"--isolation must be forkserver, subprocess or inline; got {isolation!r}")
    workers = getattr(args, "workers", 1)
    workers = 1 if workers is None else int(workers)
    if workers < 1:
        raise InputError(f"--workers must be >= 1, got {workers}", "--workers")
    scale = getattr(args, "scale", 1.0)
    scale = 1.0 if scale is None else float(scale)
    if not (math.isfinite(scale) and scale > 0):
        raise InputError(f"--scale must be a finite number > 0, got {scale!r}", "--scale")
    if getattr(args, "scheduler", None):
        _check_scheduler(str(args.scheduler))
    if getattr(args, "output", None):
        from mobopt.core.files import check_output_dir

        check_output_dir(args.output, "-o")  # before the suite is read or planned
    run_all = bool(getattr(args, "all", False) or opts.get("all"))
    if run_all and getattr(args, "html", None):
        raise InputError(
            "--html writes the page of one suite; with --all, run mobopt report on each folder",
            "--html",
        )
    fresh = bool(getattr(args, "fresh", False) or opts.get("fresh"))
    quiet = bool(opts.get("quiet"))
    kwargs = dict(
        workers=workers,
        scheduler=getattr(args, "scheduler", None),
        dask=bool(getattr(args, "dask", False)),
        scale=scale,
        fresh=fresh,
        retry_errors=bool(opts.get("retry_errors")),
        report_only=bool(opts.get("report_only")),
        time_limit=float(tl) if tl is not None else None,
        methods=_split(opts.get("methods")),
        problems=_split(opts.get("problems")),
        runs=_split(opts.get("runs")),
        isolation=isolation,
        plots=not opts.get("no_plots"),
        progress=not quiet,
        solutions=solutions,
        solver=solver,
    )
    suite_arg = getattr(args, "suite", None)
    if run_all:
        if suite_arg:
            raise InputError("give a suite or --all, not both")
        root = Path(args.output) if getattr(args, "output", None) else DEFAULT_ALL_DIR
        suites = [load_suite(p, scale=scale) for p in bundled_suites()]  # check them all first
        if not suites:
            raise InputError("no bundled suites")
        index = []
        for s in suites:
            out = root / (s.name + (f"-x{scale:g}" if scale != 1.0 else ""))
            res = run_suite(s, out, **kwargs)
            index.append((s, out, res))
            if not quiet:
                print(
                    f"{s.name}: {res['tasks']} tasks ({res['ran']} run now) -> {out / 'summary.md'}"
                )
        _write_index(root, index)
        return 0
    if not suite_arg:
        raise InputError("give a suite file (or a bundled suite name), or --all")
    res = run_suite(suite_arg, getattr(args, "output", None), **kwargs)
    if not quiet:
        print(summary_markdown(res["summary"]))
        print(
            f"\n{res['tasks']} tasks ({res['ran']} run now, {res['skipped']} already done); "
            f"report: {res['output'] / 'summary.md'}"
        )
    if getattr(args, "html", None):
        from mobopt.benchmarks.html_report import write_html_report

        write_html_report(res["output"], args.html)
        if not quiet:
            print(f"one-page report: {args.html}")
    return 0


def _check_scheduler(address: str, timeout: float = 3.0) -> None:
    """Refuse (exit 2, within ``timeout`` seconds) a Dask scheduler address that is malformed or
    that nothing answers at, before any result file is written."""
    import socket
    from urllib.parse import urlsplit

    text = address if "://" in address else f"tcp://{address}"
    try:
        parts = urlsplit(text)
        host, port = parts.hostname, parts.port
    except ValueError as exc:  # a port out of range or not a number
        raise InputError(
            f"not a scheduler address ({exc}); expected HOST:PORT, e.g. tcp://10.0.0.5:8786",
            "--scheduler",
        ) from None
    if not host or port is None:
        raise InputError(
            f"{address!r} is not a scheduler address; expected HOST:PORT, e.g. tcp://10.0.0.5:8786",
            "--scheduler",
        )
    if parts.scheme not in ("tcp", "tls"):
        return  # inproc://, ucx://, ...: leave them to Dask
    try:
        with socket.create_connection((host, port), timeout=timeout):
            pass
    except OSError as exc:
        raise InputError(
            f"no Dask scheduler answers at {host}:{port} ({exc.strerror or exc})", "--scheduler"
        ) from None


def _validate_sources(tasks) -> None:
    """Read every instance file of the planned tasks once, before the first task runs, so a bad
    instance (``k: -1``) stops the bench with exit 2 instead of writing error rows."""
    from mobopt.problems import load_instance

    seen = set()
    for t in tasks:
        path = (t.get("source") or {}).get("file")
        if path and path not in seen:
            seen.add(path)
            load_instance(path)


def _write_index(root: Path, index) -> None:
    lines = [
        "# Bundled benchmark suites",
        "",
        "Generated by `mobopt bench --all`. One folder per suite, each with "
        "`summary.md`, `results.csv`, `summary.csv` and plots.",
        "",
        "| suite | runs | instances | report |",
        "| --- | ---: | ---: | --- |",
    ]
    for s, out, res in index:
        rows = res["rows"]
        n_inst = len({(r["problem"], r["instance_id"]) for r in rows})
        try:
            rel = out.relative_to(root).as_posix()
        except ValueError:
            rel = out.as_posix()
        text = " ".join(s.description.split())
        first = s.title or text.split(". ")[0]
        lines.append(
            f"| `{s.name}` — {first} | {len(rows)} | {n_inst} | [summary]({rel}/summary.md) |"
        )
    write_text_atomic(root / "index.md", "\n".join(lines) + "\n")
