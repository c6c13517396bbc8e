"""The only result type of mobopt: :class:`Result`, with two-axis status (:class:`Status`,
what we hold; :class:`Stop`, why the run ended), incumbent and bound."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

__all__ = ["Status", "Stop", "Result", "Results", "Evaluation", "relative_gap", "json_safe"]


class Status(str, Enum):
    """What the run holds."""

    OPTIMAL = "optimal"
    FEASIBLE = "feasible"
    INFEASIBLE = "infeasible"
    UNBOUNDED = "unbounded"
    NO_SOLUTION = "no_solution"
    INVALID = "invalid"  # the method returned a solution that the independent evaluator rejects
    ERROR = "error"

    def __str__(self) -> str:
        return self.value


class Stop(str, Enum):
    """Why the run stopped."""

    COMPLETED = "completed"
    CONVERGED = "converged"
    TIME_LIMIT = "time_limit"
    ITERATION_LIMIT = "iteration_limit"
    ERROR = "error"

    def __str__(self) -> str:
        return self.value


@dataclass(frozen=True)
class Evaluation:
    """The independent evaluator's verdict on one solution.

    ``objective`` is recomputed from the instance data alone; ``violations`` lists every
    constraint the solution breaks (empty when feasible); ``metrics`` holds problem-specific
    figures (served ratio, spectral efficiency, ...).
    """

    feasible: bool
    objective: float | None
    violations: tuple[str, ...] = ()
    metrics: Mapping[str, Any] = field(default_factory=dict)


class Results(list):
    """A list of :class:`Result` (what :func:`mobopt.api.compare` returns) that shows as one
    table in Jupyter; otherwise a plain list."""

    def _repr_html_(self) -> str:
        from mobopt.core.display import result_rows_html

        return result_rows_html(self)


def relative_gap(objective: float | None, bound: float | None) -> float | None:
    """``|bound - objective| / max(|objective|, 1e-9)``, or ``None`` without both values."""
    if objective is None or bound is None:
        return None
    if not (math.isfinite(objective) and math.isfinite(bound)):
        return None
    return abs(bound - objective) / max(abs(objective), 1e-9)


def json_safe(value: Any) -> Any:
    """Convert to plain JSON types; non-finite floats become ``None`` (JSON has no inf/NaN)."""
    import numpy as np  # a dependency of mobopt; imported here to keep ``core`` light to import

    if isinstance(value, Enum):
        return value.value
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if isinstance(value, int):
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return json_safe(float(value))
    if isinstance(value, np.ndarray):
        return [json_safe(v) for v in value.tolist()]
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {k: json_safe(v) for k, v in dataclasses.asdict(value).items()}
    if isinstance(value, Mapping):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, set, frozenset)):
        return [json_safe(v) for v in value]
    return str(value)


@dataclass(frozen=True)
class Result:
    """Outcome of one method on one instance.

    Attributes
    ----------
    problem, instance, method : str
        Problem id (``"kdd"``), instance name, method name (``"exact"``, ``"greedy"``).
    status, stop : Status, Stop
        What we hold and why the run ended. A time-limited MILP with an incumbent is
        ``FEASIBLE`` / ``TIME_LIMIT`` with a ``bound``.
    objective : float or None
        Value of ``solution``; after :func:`mobopt.api.solve` it is the evaluator's value.
    bound : float or None
        Best proven bound (exact methods; ``None`` for heuristics unless proved).
    solution : mapping or None
        Problem-specific solution fields (``docs/contract.md``), e.g. ``{"sites": [...]}``.
    runtime_s : float
        Seconds spent in the method (``wall_time`` is the same value under its former name).
    sense : {"max", "min"}
        Optimisation sense, for gaps.
    verified : bool or None
        Whether the independent evaluator found the solution feasible with the same objective.
    metrics : mapping
        Problem-specific figures from the evaluator.
    """

    problem: str
    instance: str
    method: str
    status: Status
    stop: Stop
    objective: float | None
    bound: float | None
    solution: Mapping[str, Any] | None
    runtime_s: float
    sense: str = "max"
    seed: int | None = None
    solver: str = "mobopt"
    solver_version: str = ""
    params: Mapping[str, Any] = field(default_factory=dict)
    verified: bool | None = None
    metrics: Mapping[str, Any] = field(default_factory=dict)
    message: str = ""

    @property
    def wall_time(self) -> float:
        """The former name of :attr:`runtime_s`."""
        return self.runtime_s

    @property
    def gap(self) -> float | None:
        """The ``gap`` of the result JSON: |bound - objective| / max(|objective|, 1e-9)."""
        return self.mip_gap

    @property
    def mip_gap(self) -> float | None:
        """Relative gap between incumbent and bound (``gap`` in the result JSON)."""
        if self.status == Status.OPTIMAL and self.bound is None:
            return 0.0
        return relative_gap(self.objective, self.bound)

    def approx_gap(self, reference: float) -> float:
        """Relative shortfall against a reference value (an optimum), >= 0 in either sense."""
        if self.objective is None:
            return math.inf
        diff = reference - self.objective if self.sense == "max" else self.objective - reference
        return max(diff, 0.0) / max(abs(reference), 1e-9)

    @property
    def has_solution(self) -> bool:
        return self.solution is not None and self.status in (Status.OPTIMAL, Status.FEASIBLE)

    def raise_for_status(self) -> None:
        """Raise ``RuntimeError`` unless the result is proven optimal."""
        if self.status != Status.OPTIMAL:
            raise RuntimeError(
                f"{self.problem}/{self.method} on {self.instance}: status {self.status.value}, "
                f"stop {self.stop.value}" + (f" ({self.message})" if self.message else "")
            )

    def replace(self, **changes: Any) -> Result:
        return dataclasses.replace(self, **changes)

    def _repr_html_(self) -> str:  # Jupyter
        from mobopt.core.display import result_html

        return result_html(self)

    def to_json(self) -> dict[str, Any]:
        """The result JSON of ``docs/contract.md`` (plus ``seed``, ``params``, ``metrics``, ``message``)."""
        doc: dict[str, Any] = json_safe(
            {
                "problem": self.problem,
                "instance": self.instance,
                "method": self.method,
                "status": self.status.value,
                "stop": self.stop.value,
                "objective": self.objective,
                "bound": self.bound,
                "gap": self.mip_gap,
                "verified": self.verified,
                "runtime_s": self.runtime_s,
                "solution": self.solution,
                "solver": {"name": self.solver, "version": self.solver_version},
                "sense": self.sense,
                "seed": self.seed,
                "params": dict(self.params),
                "metrics": dict(self.metrics),
                "message": self.message,
            }
        )
        return doc

    @classmethod
    def from_json(
        cls,
        data: Mapping[str, Any],
        *,
        strict: bool = False,
        problem: str | None = None,
        file: str | None = None,
        field: str = "",
    ) -> Result:
        """Inverse of :meth:`to_json` (for ``plot --result`` and benchmark resumes).

        With ``strict=True`` (result files given by a user) every field is checked first, as an
        instance is: a missing ``problem``/``status``/``stop``, an unknown status, a key that
        :meth:`to_json` never writes, a wrong type, or (with ``problem``) the result of another
        problem raise :class:`~mobopt.core.errors.InstanceError` naming ``file`` and the field
        (``field`` prefixes it, e.g. ``[2]`` for the third result of a list).
        """
        if strict:
            _check_result_json(data, problem=problem, file=file, prefix=field)
        solver = data.get("solver") or {}
        return cls(
            problem=data["problem"],
            instance=data.get("instance", ""),
            method=data.get("method", ""),
            status=Status(data.get("status", "error")),
            stop=Stop(data.get("stop", "error")),
            objective=data.get("objective"),
            bound=data.get("bound"),
            solution=data.get("solution"),
            runtime_s=float(data.get("runtime_s") or 0.0),
            sense=data.get("sense", "max"),
            seed=data.get("seed"),
            solver=solver.get("name", ""),
            solver_version=solver.get("version", ""),
            params=data.get("params") or {},
            verified=data.get("verified"),
            metrics=data.get("metrics") or {},
            message=data.get("message", ""),
        )


#: The keys :meth:`Result.to_json` writes, with their accepted JSON types (None: null allowed).
_RESULT_KEYS: dict[str, tuple] = {
    "problem": (str,),
    "instance": (str,),
    "method": (str,),
    "status": (str,),
    "stop": (str,),
    "objective": ((int, float), None),
    "bound": ((int, float), None),
    "gap": ((int, float), None),
    "verified": (bool, None),
    "runtime_s": ((int, float), None),
    "solution": (Mapping, None),
    "solver": (Mapping, None),
    "sense": (str,),
    "seed": (int, None),
    "params": (Mapping, None),
    "metrics": (Mapping, None),
    "message": (str, None),
}
_REQUIRED_KEYS = ("problem", "status", "stop")


def _check_result_json(
    data: Any, *, problem: str | None, file: str | None, prefix: str = ""
) -> None:
    """Raise InstanceError (file, field) unless ``data`` is a result JSON object (of ``problem``)."""
    import difflib

    from mobopt.core.errors import InstanceError

    def err(key: str | None, msg: str) -> InstanceError:
        name = f"{prefix}.{key}" if prefix and key else (key or prefix or None)
        return InstanceError(msg, name, file)

    if not isinstance(data, Mapping):
        raise err(None, f"not a mobopt result: expected a JSON object, got {type(data).__name__}")
    for key in data:
        if key not in _RESULT_KEYS:
            hint = difflib.get_close_matches(str(key), list(_RESULT_KEYS), n=1)
            extra = f" (did you mean {hint[0]!r}?)" if hint else ""
            raise err(
                str(key), f"unknown key in a result{extra}; is this a `mobopt solve --json` file?"
            )
    for key in _REQUIRED_KEYS:
        if key not in data:
            raise err(key, "required key is missing (not a `mobopt solve --json` result?)")
    for key, value in data.items():
        types = _RESULT_KEYS[key]
        if value is None:
            if None in types:
                continue
            raise err(key, "must not be null")
        ok = [t for t in types if t is not None]
        if isinstance(value, bool) and bool not in ok:
            raise err(
                key,
                f"expected {'a number' if (int, float) in ok else ok[0].__name__}, got {value!r}",
            )
        if not any(isinstance(value, t) for t in ok):
            want = {
                str: "a string",
                bool: "true or false",
                int: "an integer",
                Mapping: "a mapping",
                (int, float): "a number",
            }.get(ok[0], str(ok[0]))
            raise err(key, f"expected {want}, got {value!r}")
        if isinstance(value, float) and not math.isfinite(value):
            raise err(key, f"expected a finite number, got {value!r}")
    for key, enum in (("status", Status), ("stop", Stop)):
        known = [e.value for e in enum]
        if data[key] not in known:
            hint = difflib.get_close_matches(str(data[key]), known, n=1)
            extra = f" (did you mean {hint[0]!r}?)" if hint else ""
            raise err(key, f"must be one of {', '.join(known)}; got {data[key]!r}{extra}")
    if data.get("sense") is not None and data["sense"] not in ("max", "min"):
        raise err("sense", f"must be max or min; got {data['sense']!r}")
    if data.get("runtime_s") is not None and data["runtime_s"] < 0:
        raise err("runtime_s", f"must be >= 0, got {data['runtime_s']!r}")
    solver = data.get("solver")
    if solver is not None:
        for key in solver:
            if key not in ("name", "version"):
                raise err(f"solver.{key}", "unknown key (known: name, version)")
            if solver[key] is not None and not isinstance(solver[key], str):
                raise err(f"solver.{key}", f"expected a string, got {solver[key]!r}")
    if problem is not None and data["problem"] != problem:
        raise err(
            "problem",
            f"this is a result of problem {data['problem']!r}, but the instance is a "
            f"{problem!r} instance",
        )
