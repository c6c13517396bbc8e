"""One declaration per problem, and the registry that holds them.

A :class:`Problem` says everything mobopt knows about one problem id in one place: how its YAML
is read and written, the independent evaluator, the optimisation sense, the exact model (for
``show --formulation`` and ``export``), the methods with their typed options, the instance
generator with its options, the picture, and extra actions such as ``simulate``. The declarations
themselves live in :mod:`mobopt.problems` (one module per problem family), the layer that sits
above instances, models, solvers and plotting and may therefore name their functions directly.

This module imports nothing from the rest of mobopt except the other ground modules.
"""

from __future__ import annotations

import difflib
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field, replace
from typing import Any, Protocol

from mobopt.core.errors import InstanceError
from mobopt.core.options import Options

__all__ = ["Instance", "Method", "Action", "Model", "Generator", "Problem", "Registry", "EXACT"]


class Instance(Protocol):
    """What every instance type has, whatever its problem: the id of the problem it belongs to
    (the key of the registry) and its name. Everything else is the problem's own."""

    @property
    def problem(self) -> str: ...

    @property
    def name(self) -> str: ...


#: The name under which every problem's default exact method can be asked for.
EXACT = "exact"


@dataclass(frozen=True)
class Method:
    """One method of a problem.

    ``func(inst, *, time_limit=None, seed=None, **options) -> Result``; it receives only options
    declared in ``options`` (already validated), and ``time_limit`` / ``seed`` when its signature
    has them. ``kind`` is ``"exact"`` (returns a proven bound) or ``"heuristic"``.

    ``preload`` names the heavy libraries the method imports on first use (``pyomo.environ``,
    ``cvxpy``): :func:`mobopt.api.solve` imports them before the method's clock starts, as it
    loads the instance before it, so a time limit governs the method's work and not a one-time
    import of about a second.
    """

    name: str
    func: Callable[..., Any]
    kind: str
    summary: str
    options: Options = field(default_factory=Options)
    default: bool = False
    in_compare: bool = True  # run by `compare` when no --methods are given
    relaxes: str = ""  # a constraint the method deliberately ignores
    requires: str = ""  # an optional package the method needs (a benchmark peer)
    preload: tuple[str, ...] = ()  # libraries imported before the method's clock starts
    problem: str = ""

    def __post_init__(self) -> None:
        if self.kind not in ("exact", "heuristic"):
            raise ValueError(
                f"method {self.name!r}: kind must be 'exact' or 'heuristic', not {self.kind!r}"
            )


@dataclass(frozen=True)
class Action:
    """A problem-specific command beside the methods (``mobopt simulate``), and what the command
    line needs to know before it starts one.

    ``func(inst, results, *, trials, seed, **options) -> report``. ``default_trials`` is used when
    ``--trials`` is not given. The time a request needs is checked before anything runs, from
    ``estimate_seconds(inst, trials, runs)`` when the cost depends on the instance's size, else
    from ``trials_per_second`` (the measured throughput of one simulated run, times ``runs``).
    """

    func: Callable[..., Any]
    default_trials: int = 10000
    trials_per_second: float | None = None
    estimate_seconds: Callable[[Any, int, int], float] | None = None

    def __post_init__(self) -> None:
        if self.default_trials < 1:
            raise ValueError(f"action {self.name!r}: default_trials must be >= 1")
        if self.trials_per_second is not None and not self.trials_per_second > 0:
            raise ValueError(f"action {self.name!r}: trials_per_second must be > 0")

    @property
    def name(self) -> str:
        """The function's name (for messages)."""
        return str(getattr(self.func, "__name__", "action"))

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        return self.func(*args, **kwargs)

    def seconds(self, inst: Any, trials: int, runs: int) -> float | None:
        """The time ``trials`` trials of ``runs`` compared results need, or ``None`` (unknown)."""
        if self.estimate_seconds is not None:
            return float(self.estimate_seconds(inst, trials, runs))
        if self.trials_per_second is not None:
            return trials * runs / self.trials_per_second
        return None


@dataclass(frozen=True)
class Model:
    """The declared exact model: ``build(inst)`` returns the Pyomo model that ``export`` writes;
    ``formulation(inst)`` returns the builder function(s) whose docstrings ``show --formulation``
    prints (for the instance's variant)."""

    build: Callable[[Any], Any]
    formulation: Callable[[Any], Any] | None = None

    def builders(self, inst: Any) -> list[Callable[..., Any]]:
        funcs = self.formulation(inst) if self.formulation is not None else self.build
        return [funcs] if callable(funcs) else list(funcs)


@dataclass(frozen=True)
class Generator:
    """``func(seed=..., **options) -> dict`` returns an instance document for ``generate``."""

    func: Callable[..., dict]
    summary: str
    options: Options = field(default_factory=Options)


@dataclass(frozen=True)
class Problem:
    """Everything about one problem id.

    Attributes
    ----------
    id : str
        As written in YAML (``problem: kdd``).
    sense : {"max", "min"}
    description : str
        One line for ``mobopt methods``.
    read : callable (Fields, *, name, base_dir) -> instance
    write : callable instance -> dict
        The YAML document without ``problem`` / ``name`` (round-trips through ``read``).
    evaluate : callable (instance, solution mapping) -> Evaluation
        The independent judge of every solution.
    methods : tuple of Method
    model : Model or None
        ``None`` only with a reason in ``absent["model"]``.
    generator : Generator or None
    plot : callable (instance, results, path, **options) or None
    summary : callable instance -> str, optional
    actions : mapping name -> Action
        Problem-specific commands (``simulate``); a plain callable is taken as ``Action(func)``.
    file_readers : mapping suffix -> callable(path) -> instance
        Native formats ``load`` reads directly (``.atsp``).
    binary : callable (doc, npz_name, mode) -> (doc, arrays or None), optional
        Moves a document's large arrays into a companion ``.npz`` file on writing (``mode`` one
        of ``auto``, ``yaml``, ``npz``); ``None``: the problem is always written as plain YAML.
    examples : tuple of str
        Bundled instances (names under ``instances/data``) the conformance tests run on.
    absent : mapping piece -> reason
        Pieces deliberately missing, with the reason (the conformance test fails on a piece that
        is missing without one).
    """

    id: str
    sense: str
    description: str
    read: Callable[..., Any]
    write: Callable[[Any], dict]
    evaluate: Callable[[Any, Mapping[str, Any]], Any]
    methods: tuple[Method, ...]
    model: Model | None = None
    generator: Generator | None = None
    plot: Callable[..., Any] | None = None
    summary: Callable[[Any], str] | None = None
    actions: Mapping[str, Action | Callable[..., Any]] = field(default_factory=dict)
    file_readers: Mapping[str, Callable[[Any], Any]] = field(default_factory=dict)
    examples: tuple[str, ...] = ()
    absent: Mapping[str, str] = field(default_factory=dict)
    aliases: tuple[str, ...] = ()
    binary: Callable[..., Any] | None = None

    def __post_init__(self) -> None:
        if self.sense not in ("max", "min"):
            raise ValueError(f"problem {self.id!r}: sense must be 'max' or 'min'")
        names = [m.name for m in self.methods]
        if len(set(names)) != len(names):
            raise ValueError(f"problem {self.id!r}: a method name is declared twice")
        object.__setattr__(
            self, "methods", tuple(replace(m, problem=self.id) for m in self.methods)
        )
        object.__setattr__(
            self,
            "actions",
            {k: a if isinstance(a, Action) else Action(a) for k, a in self.actions.items()},
        )

    # ------------------------------------------------------------------ methods
    def method_map(self) -> dict[str, Method]:
        return {m.name: m for m in self.methods}

    def default_method(self) -> Method:
        for m in self.methods:
            if m.default:
                return m
        for m in self.methods:
            if m.kind == "exact":
                return m
        if not self.methods:
            raise InstanceError(f"problem {self.id!r} has no methods", "problem")
        return self.methods[0]

    def method(self, name: str | None) -> Method:
        """The method called ``name``; ``None`` or ``"exact"`` give the default exact method."""
        if name is None:
            return self.default_method()
        ms = self.method_map()
        if name in ms:
            return ms[name]
        if name == EXACT:
            m = self.default_method()
            if m.kind == "exact":
                return m
        hint = difflib.get_close_matches(name, list(ms), n=1)
        msg = f"unknown method {name!r} for problem {self.id!r}"
        msg += f" (did you mean {hint[0]!r}?)" if hint else f"; known: {', '.join(ms)}"
        raise InstanceError(msg, "method")

    def action(self, name: str) -> Action:
        action = self.actions.get(name)
        if action is None:
            raise InstanceError(f"'{name}' is not available for problem {self.id!r}", "problem")
        assert isinstance(action, Action)  # wrapped in __post_init__
        return action


class Registry:
    """All declared problems by id (and alias).

    Problems are added directly (:meth:`add`) or *declared lazily*: ``lazy`` maps each problem id
    and alias to the module that declares it (``PROBLEM`` or ``PROBLEMS`` in that module), and
    ``suffixes`` maps native file suffixes (``.atsp``) to their module. A lazy module is imported
    the first time one of its problems is asked for, so ``mobopt solve ftv33.atsp`` loads the ATSP
    declaration and its solvers, not the fifteen other problems' models, generators and physics.
    Iterating over the registry (listing every problem) imports them all. A module that does not
    declare exactly the ids the table names is an error when it is loaded (and the conformance
    tests load every one).
    """

    def __init__(
        self,
        problems: Iterable[Problem] = (),
        *,
        lazy: Mapping[str, str] | None = None,
        suffixes: Mapping[str, str] | None = None,
    ):
        self._by_id: dict[str, Problem] = {}
        self._pending: dict[str, str] = dict(lazy or {})
        self._suffixes: dict[str, str] = {k.lower(): v for k, v in (suffixes or {}).items()}
        for p in problems:
            self.add(p)

    def add(self, problem: Problem) -> Problem:
        for key in (problem.id, *problem.aliases):
            if key in self._by_id or key in self._pending:
                raise ValueError(f"problem id {key!r} declared twice")
        for key in (problem.id, *problem.aliases):
            self._by_id[key] = problem
        return problem

    def remove(self, problem_id: str) -> None:
        """Take a problem (and its aliases) out again (plugins and tests that add one)."""
        problem = self.get(problem_id)
        for key in (problem.id, *problem.aliases):
            self._by_id.pop(key, None)

    def _load(self, module: str) -> None:
        """Import a lazily declared module and register what it declares."""
        import importlib

        mod = importlib.import_module(module)
        declared = getattr(mod, "PROBLEMS", None) or (mod.PROBLEM,)
        expected = {k for k, m in self._pending.items() if m == module}
        found = {key for p in declared for key in (p.id, *p.aliases)}
        if found != expected:
            raise RuntimeError(
                f"{module} declares {sorted(found)}, the registry's table names {sorted(expected)}"
            )
        for key in expected:
            del self._pending[key]
        for p in declared:
            self.add(p)

    def load_all(self) -> None:
        """Import every lazily declared module."""
        for module in sorted(set(self._pending.values())):
            if module in self._pending.values():
                self._load(module)

    def __iter__(self) -> Iterator[Problem]:
        return iter(self.problems().values())

    def __contains__(self, problem_id: str) -> bool:
        return problem_id in self._by_id or problem_id in self._pending

    def ids(self) -> list[str]:
        """Every problem id and alias, without importing any declaration."""
        return sorted({*self._by_id, *self._pending})

    def problems(self) -> dict[str, Problem]:
        """Problems by id, aliases left out, sorted."""
        self.load_all()
        return {k: v for k, v in sorted(self._by_id.items()) if k == v.id}

    def get(self, problem_id: str, *, file: str | None = None) -> Problem:
        if problem_id not in self._by_id and problem_id in self._pending:
            self._load(self._pending[problem_id])
        if problem_id not in self._by_id:
            hint = difflib.get_close_matches(str(problem_id), self.ids(), n=1)
            msg = f"unknown problem id {problem_id!r}"
            msg += (
                f" (did you mean {hint[0]!r}?)"
                if hint
                else f"; known: {', '.join(self.problems())}"
            )
            raise InstanceError(msg, "problem", file)
        return self._by_id[problem_id]

    def method(self, problem_id: str, name: str | None) -> Method:
        return self.get(problem_id).method(name)

    def generator(self, problem_id: str) -> Generator:
        p = self.get(problem_id)
        if p.generator is None:
            have = ", ".join(q.id for q in self if q.generator is not None)
            raise InstanceError(
                f"no generator for {problem_id!r}; problems with one: {have}", "problem"
            )
        return p.generator

    def file_reader(self, suffix: str) -> Callable[[Any], Any] | None:
        module = self._suffixes.get(suffix.lower())
        if module is not None and module in self._pending.values():
            self._load(module)
        # Only problems already loaded are searched: a native format is named in ``suffixes``.
        for p in {id(p): p for p in self._by_id.values()}.values():
            if suffix.lower() in p.file_readers:
                return p.file_readers[suffix.lower()]
        return None
