"""Every declared problem, checked piece by piece (in the spirit of scikit-learn's check_estimator).

A declaration that misses a piece (no bundled example, a method option the function does not take,
a plot or model neither given nor explained) fails here; nothing is skipped silently. Bundled
instances with a ``best_known`` optimum are solved and compared.
"""

from __future__ import annotations

import importlib.util
import inspect
import re
import subprocess
import sys
from functools import cache
from pathlib import Path

import pytest

from mobopt import api
from mobopt.core.errors import InstanceError
from mobopt.core.results import Result, Status, Stop
from mobopt.instances.schema import BUNDLED_DIR, read_yaml
from mobopt.problems import REGISTRY, instance_from_dict, instance_to_dict

PROBLEMS = sorted(REGISTRY.problems())
RUN_OPTIONS = {"time_limit", "seed"}


def _keyword_parameters(func) -> tuple[set[str], bool]:
    sig = inspect.signature(func)
    params = list(sig.parameters.values())[1:]  # the instance comes first
    names = {p.name for p in params if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)}
    return names, any(p.kind == p.VAR_KEYWORD for p in params)


@cache
def _known_optima() -> tuple[tuple[str, str, bool], ...]:
    """(file, method, slow) of every bundled instance with a best_known objective, read once.

    Only the head of each file is parsed (``best_known`` and ``problem`` come first by convention;
    the whole file is read when they do not)."""
    out = []
    for path in sorted(BUNDLED_DIR.glob("*.yaml")):
        text = path.read_text(encoding="utf-8")
        if "best_known" not in text:
            continue
        doc = read_yaml(path)
        best = doc.get("best_known") if isinstance(doc, dict) else None
        if isinstance(best, dict) and best.get("objective") is not None:
            out.append((path.name, best.get("method"), bool(best.get("slow"))))
    return tuple(out)


# ------------------------------------------------------------------------------ declarations


@pytest.mark.unit
@pytest.mark.parametrize("pid", PROBLEMS)
def test_declaration_is_complete(pid):
    p = REGISTRY.get(pid)
    assert p.methods, "a problem without methods"
    assert sum(m.default for m in p.methods) == 1, "exactly one default method"
    exact = p.method("exact")
    assert exact.kind == "exact", "`--method exact` must name an exact method"
    for piece in ("model", "generator", "plot"):
        assert getattr(p, piece) is not None or piece in p.absent, (
            f"{piece} is missing without a reason"
        )
        assert not (getattr(p, piece) is not None and piece in p.absent), (
            f"{piece} given and declared absent"
        )
    assert p.examples, "at least one bundled example (the conformance tests run on it)"
    for name in p.examples:
        assert (BUNDLED_DIR / f"{name}.yaml").exists(), f"example {name} is not bundled"


@pytest.mark.unit
@pytest.mark.parametrize("pid", PROBLEMS)
def test_declared_options_match_the_functions(pid):
    p = REGISTRY.get(pid)
    for m in p.methods:
        params, var_kw = _keyword_parameters(m.func)
        declared = set(m.options.names)
        assert not declared & RUN_OPTIONS, (
            f"{m.name}: time_limit / seed are run options, not declared ones"
        )
        assert declared <= params, f"{m.name}: declared but not taken: {declared - params}"
        assert var_kw or params - RUN_OPTIONS <= declared, (
            f"{m.name}: taken but not declared: {params - RUN_OPTIONS - declared}"
        )
        for o in m.options:
            assert o.doc, f"{m.name}: option {o.name} has no description"
    if p.generator is not None:
        names = set(p.generator.options.names)
        assert "seed" not in names, "the seed is the command's own option"
        for o in p.generator.options:
            assert o.doc, f"generator option {o.name} has no description"
        sig = inspect.signature(inspect.unwrap(p.generator.func))
        if not any(q.kind == q.VAR_KEYWORD for q in sig.parameters.values()):
            assert names <= set(sig.parameters), (
                f"generator options not taken: {names - set(sig.parameters)}"
            )


@pytest.mark.unit
@pytest.mark.parametrize("pid", PROBLEMS)
def test_examples_load_and_round_trip(pid):
    p = REGISTRY.get(pid)
    for name in p.examples:
        inst = api.load(name)
        assert inst.problem == pid
        doc = instance_to_dict(inst)
        again = instance_from_dict(doc, base_dir=BUNDLED_DIR)
        assert instance_to_dict(again) == doc


# ------------------------------------------------------------------------------ known optima


@pytest.mark.parametrize(
    "name,method,slow",
    [
        pytest.param(n, m, s, id=n[:-5], marks=[pytest.mark.slow if s else pytest.mark.solver])
        for n, m, s in _known_optima()
    ],
)
def test_bundled_known_optimum(name, method, slow, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    doc = read_yaml(BUNDLED_DIR / name)
    inst = api.load(BUNDLED_DIR / name)
    res = api.solve(inst, method)
    assert res.status == Status.OPTIMAL, res.message
    assert res.verified
    assert res.objective == pytest.approx(float(doc["best_known"]["objective"]), rel=1e-6, abs=1e-9)
    assert list(tmp_path.iterdir()) == []  # nothing written into the working directory


# ------------------------------------------------------------------------------ method conformance

CONFORMANCE = [
    pytest.param(p.id, m.name, id=f"{p.id}/{m.name}") for p in REGISTRY for m in p.methods
]


@pytest.mark.solver
@pytest.mark.parametrize("pid,method", CONFORMANCE)
def test_method_conformance(pid, method, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    p = REGISTRY.get(pid)
    spec = p.method(method)
    if spec.requires:
        pytest.importorskip(
            spec.requires, reason=f"optional benchmark peer {spec.requires} not installed"
        )
    inst = api.load(p.examples[0])
    a = api.solve(inst, method, time_limit=20.0, seed=3)
    assert isinstance(a, Result) and a.problem == pid and a.method == method
    assert a.status != Status.ERROR, a.message
    if spec.kind == "heuristic":
        assert a.status != Status.OPTIMAL  # heuristics never claim optimality
    if spec.kind == "exact" and a.status in (Status.OPTIMAL, Status.FEASIBLE):
        assert a.bound is not None, "an exact method always reports a bound"
    if a.status in (Status.OPTIMAL, Status.FEASIBLE):
        assert a.solution is not None and a.objective is not None
        assert a.verified, a.message
        if a.status == Status.OPTIMAL:
            assert a.mip_gap is not None and a.mip_gap <= 1e-6
    else:
        # only a method that declares a dropped constraint may hand back a rejected solution
        assert a.status != Status.INVALID or spec.relaxes, a.message
    b = api.solve(inst, method, time_limit=20.0, seed=3)
    assert b.status == a.status
    if a.objective is not None:
        assert b.objective == pytest.approx(a.objective)
    assert a.to_json()["runtime_s"] >= 0 and a.stop in set(Stop)
    assert list(tmp_path.iterdir()) == []  # nothing written into the working directory


@pytest.mark.solver
def test_a_relaxed_method_is_reported_invalid_not_feasible():
    inst = api.load("kdd-greedy-trap")
    r = api.solve(inst, "maxkcover")
    assert r.status == Status.INVALID and r.verified is False
    assert "beta" in r.message


# ------------------------------------------------------------------------------ typed options


@pytest.mark.unit
def test_unknown_option_is_named_with_the_known_ones():
    inst = api.load("kdd-grid5")
    with pytest.raises(
        InstanceError, match=r"unknown option 'mipgap' \(did you mean 'mip_gap'\?\)"
    ) as err:
        api.solve(inst, "exact", mipgap=0.1)
    assert "reduction_iterations" in str(err.value) and err.value.field == "option mipgap"


@pytest.mark.unit
@pytest.mark.parametrize(
    "method,options,pattern",
    [
        ("exact", {"threads": -3}, "'threads' must be >= 1"),
        ("exact", {"mip_gap": -1}, "'mip_gap' must be >= 0"),
        ("exact", {"reduction_iterations": -5}, "'reduction_iterations' must be >= 0"),
        ("exact", {"reduction_iterations": 2.5}, "expects an integer"),
        ("exact", {"warm_start": [1, 2]}, "expects true or false"),
        ("exact", {"reduction": "lagrangain"}, "did you mean 'lagrangian'"),
        ("greedy", {"certify": "maybe"}, "expects true or false"),
    ],
)
def test_bad_option_values_are_refused(method, options, pattern):
    inst = api.load("kdd-grid5")
    with pytest.raises(InstanceError, match=pattern):
        api.solve(inst, method, **options)


@pytest.mark.unit
@pytest.mark.parametrize(
    "kwargs,pattern",
    [
        ({"time_limit": -1}, "'time_limit' must be > 0"),
        ({"time_limit": float("nan")}, "finite"),
        ({"time_limit": 0}, "must be > 0"),
        ({"seed": -1}, "'seed' must be >= 0"),
        ({"seed": 1.5}, "expects an integer"),
    ],
)
def test_run_options_are_validated_for_every_method(kwargs, pattern):
    inst = api.load("atsp-tiny6")
    for method in ("exact", "fgm"):
        with pytest.raises(InstanceError, match=pattern):
            api.solve(inst, method, **kwargs)


@pytest.mark.unit
def test_compare_refuses_an_option_no_method_takes():
    inst = api.load("kdd-grid5")
    with pytest.raises(InstanceError, match="unknown option 'objective'"):
        api.compare(inst, ["exact", "greedy"], objective="thesis-literal")


@pytest.mark.unit
def test_every_problem_answers_to_exact():
    for p in REGISTRY:
        assert p.method("exact").kind == "exact"
    assert REGISTRY.method("l1-recovery", "exact").name == "bp-highs"


@pytest.mark.unit
@pytest.mark.parametrize(
    "argv,needle",
    [
        (["solve", "kdd-grid5", "--option", "mipgap=0.1"], "unknown option 'mipgap'"),
        (["solve", "kdd-grid5", "--time-limit", "-1"], "time_limit"),
        (["solve", "kdd-grid5", "--time-limit", "nan"], "finite"),
        (["solve", "kdd-grid5", "--seed", "-1"], "seed"),
        (["compare", "atsp-tiny6", "--option", "threads=-3"], "threads"),
        (["generate", "kdd", "--rows", "abc", "-o", "x.yaml"], "'rows' expects an integer"),
        (["generate", "kdd", "--hotspots", "-3", "-o", "x.yaml"], "'hotspots' must be >= 0"),
        (["generate", "kdd", "--k", "2.7", "-o", "x.yaml"], "'k' expects an integer"),
        (["generate", "kdd", "--spacing", "nan", "-o", "x.yaml"], "option 'spacing'"),
        (["generate", "kdd", "--option", "rowz=4", "-o", "x.yaml"], "did you mean 'rows'"),
        (["generate", "atsp", "--seed", "-2", "-o", "x.yaml"], "seed"),
        (
            ["generate", "ekdd", "--rows", "3", "--cols", "3", "--recharge", "100", "-o", "x.yaml"],
            "field 'recharge'",
        ),
    ],
)
def test_cli_option_errors_exit_2(argv, needle, capsys, tmp_path, monkeypatch):
    from mobopt.cli import main

    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert needle in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.unit
def test_generate_option_spellings_and_help(capsys, tmp_path, monkeypatch):
    from mobopt.cli import main

    monkeypatch.chdir(tmp_path)
    assert (
        main(
            ["generate", "kdd", "--option", "rows=4", "--cols", "3", "--seed", "2", "-o", "a.yaml"]
        )
        == 0
    )
    inst = api.load(tmp_path / "a.yaml")
    assert inst.graph.n == 12
    capsys.readouterr()
    assert main(["generate", "target-selection", "--help"]) == 0
    out = capsys.readouterr().out
    for name in ("--stops", "--sensors", "--delta", "--probability_model"):
        assert name in out


@pytest.mark.unit
def test_methods_lists_options(capsys):
    from mobopt.cli import main

    assert main(["methods", "kdd", "--options"]) == 0
    out = capsys.readouterr().out
    assert re.search(r"mip_gap\s+float >= 0", out) and "reduction_iterations" in out
    assert "generator:" in out and "hotspots" in out


# ------------------------------------------------------------------------------ layers


@pytest.mark.unit
def test_import_layers_point_down():
    """The import-linter layers contract of pyproject.toml holds, with no exceptions."""
    pytest.importorskip("importlinter")
    root = Path(__file__).resolve().parents[1]
    run = subprocess.run(
        [
            sys.executable,
            "-c",
            "from importlinter.cli import lint_imports_command; lint_imports_command()",
        ],
        cwd=root,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-2000:]
    assert "BROKEN" not in run.stdout


# ------------------------------------------------------------------------------ the lazy table


@pytest.mark.unit
def test_the_family_table_names_every_declaring_module_and_every_id():
    """problems.FAMILIES lists every module of the package, and each module declares exactly the
    ids (and aliases) the table gives it; every native file suffix is in FILE_SUFFIXES."""
    import importlib

    from mobopt import problems as package

    modules = {p.stem for p in Path(package.__file__).parent.glob("*.py") if p.stem != "__init__"}
    assert modules == set(package.FAMILIES.values())
    for module in sorted(modules):
        mod = importlib.import_module(f"mobopt.problems.{module}")
        declared = getattr(mod, "PROBLEMS", None) or (mod.PROBLEM,)
        keys = {k for p in declared for k in (p.id, *p.aliases)}
        assert keys == {k for k, m in package.FAMILIES.items() if m == module}, module
        for p in declared:
            for suffix in p.file_readers:
                assert package.FILE_SUFFIXES.get(suffix) == module, (p.id, suffix)


@pytest.mark.unit
def test_a_registry_loads_a_family_only_when_asked():
    from mobopt.core.problem import Registry

    reg = Registry(
        lazy={"atsp": "mobopt.problems.atsp"}, suffixes={".atsp": "mobopt.problems.atsp"}
    )
    assert "atsp" in reg and reg.ids() == ["atsp"]
    assert reg.file_reader(".yaml") is None and reg.ids() == ["atsp"]
    assert reg.file_reader(".ATSP") is not None
    assert reg.get("atsp").id == "atsp"
    with pytest.raises(ValueError, match="declared twice"):
        reg.add(reg.get("atsp"))
    wrong = Registry(lazy={"atsp": "mobopt.problems.atsp", "svpp": "mobopt.problems.atsp"})
    with pytest.raises(RuntimeError, match="declares"):
        wrong.get("atsp")


@pytest.mark.unit
def test_solving_one_problem_imports_no_other_family():
    """A command on one problem imports its own declaration, not the other families' (nor Pyomo,
    which the ATSP's exact method does not need)."""
    code = (
        "import sys; from mobopt import api; "
        "from mobopt.problems import load_instance; r = api.solve(load_instance('atsp-br17'), method='exact'); assert r.status.value == 'optimal'; "
        "print(sorted(m for m in sys.modules if m.startswith('mobopt.problems.') or m == 'pyomo'))"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.stdout.strip() == "['mobopt.problems.atsp']"


@pytest.mark.unit
def test_declared_libraries_are_imported_before_the_method_starts():
    """A method's ``preload`` libraries are imported by api.solve before its clock starts (the
    spy sees Pyomo already loaded although nothing imported it before the call)."""
    code = (
        "import sys; from mobopt import api; from mobopt.problems import REGISTRY, load_instance\n"
        "inst = load_instance('atsp-br17'); m = REGISTRY.method('atsp', 'mtz'); orig = m.func; seen = []\n"
        "def spy(inst, **kw):\n"
        "    seen.append('pyomo.environ' in sys.modules); return orig(inst, **kw)\n"
        "object.__setattr__(m, 'func', spy)\n"
        "before = 'pyomo' in sys.modules\n"
        "r = api.solve(inst, method='mtz')\n"
        "print(before, seen, r.status.value)"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.stdout.split() == ["False", "[True]", "optimal"]
    for pid in PROBLEMS:
        for m in REGISTRY.get(pid).methods:
            for module in m.preload:
                assert importlib.util.find_spec(module) is not None, (pid, m.name, module)
