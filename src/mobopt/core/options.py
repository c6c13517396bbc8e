"""Typed options of methods and generators.

Every method and every instance generator declares its options as :class:`Option` objects
(name, type, default, range, meaning). :meth:`Options.validate` is the single place where a value
given on the command line (``--option mip_gap=0.01``), in a benchmark suite or as a keyword of
:func:`mobopt.api.solve` is checked and converted; an unknown name or a bad value is an
:class:`~mobopt.core.errors.InstanceError` naming the option and listing the known ones (exit 2
in the CLI). Nothing is silently dropped.

The shared vocabulary has one meaning everywhere:

``time_limit``
    wall-clock seconds for the whole method after the instance is loaded (float, > 0);
``seed``
    the integer seed of every random choice the method makes (>= 0);
``threads``
    threads the solver may use (>= 1);
``mip_gap``
    relative gap at which a MIP solver may stop (>= 0; ``optimal`` is still only reported for a
    gap of at most 1e-6);
``warm_start``
    whether the method hands its own heuristic solution to the solver as a starting point (bool).
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field, replace
from typing import Any

from mobopt.core.errors import InstanceError

__all__ = [
    "Option",
    "Options",
    "TIME_LIMIT",
    "SEED",
    "THREADS",
    "MIP_GAP",
    "WARM_START",
    "SOLVER_OPTIONS",
    "RUN_OPTIONS",
    "validate_run_options",
]

_TYPE_NAMES = {int: "int", float: "float", bool: "bool", str: "str", list: "list", dict: "mapping"}


@dataclass(frozen=True)
class Option:
    """One declared option.

    Parameters
    ----------
    name : str
        The option's name (snake_case; ``--option name=value`` also accepts dashes).
    type : {int, float, bool, str, list, dict}
        Values are converted to this type; an ``int`` option refuses 2.7, a ``float`` one NaN.
    default : any
        The value used when the option is not given (``None``: the method decides, documented in
        ``doc``).
    doc : str
        One line: what it does, with its unit.
    min, max : float, optional
        Inclusive range (``min_exclusive`` makes the lower end strict).
    choices : tuple, optional
        Allowed values (for ``str`` options). ``number_or`` allows numbers as well as the choices
        (``beta: gmax`` or ``beta: 95``).
    aliases : tuple of str
        Older names still accepted (they map to ``name``).
    nullable : bool
        Whether ``None`` (YAML ``null``) is an accepted value.
    """

    name: str
    type: type
    default: Any = None
    doc: str = ""
    min: float | None = None
    max: float | None = None
    min_exclusive: bool = False
    choices: tuple[Any, ...] | None = None
    number_or: bool = False
    aliases: tuple[str, ...] = ()
    nullable: bool = True

    def type_name(self) -> str:
        base = _TYPE_NAMES.get(self.type, getattr(self.type, "__name__", str(self.type)))
        if self.choices is not None:
            base = " | ".join(map(str, self.choices)) + (" | number" if self.number_or else "")
        return base

    def range_text(self) -> str:
        lo = "" if self.min is None else f"{'>' if self.min_exclusive else '>='} {self.min:g}"
        hi = "" if self.max is None else f"<= {self.max:g}"
        return ", ".join(p for p in (lo, hi) if p)

    def convert(self, value: Any, where: str = "") -> Any:
        """Check and convert ``value``; raise InstanceError naming the option otherwise."""
        label = f"{where}: option" if where else "option"

        def bad(msg: str) -> InstanceError:
            return InstanceError(f"{label} {self.name!r} {msg}", f"option {self.name}")

        if value is None:
            if self.nullable:
                return None
            raise bad("needs a value")
        if self.choices is not None and not (self.number_or and _is_number(value)):
            text = value if isinstance(value, str) else str(value)
            if isinstance(value, bool) and self.type is not bool:
                text = str(value).lower()
            if text not in [str(c) for c in self.choices]:
                hint = difflib.get_close_matches(text, [str(c) for c in self.choices], n=1)
                raise bad(
                    f"must be one of {', '.join(map(str, self.choices))}"
                    + (f" (did you mean {hint[0]!r}?)" if hint else "")
                    + f"; got {value!r}"
                )
            for c in self.choices:
                if str(c) == text:
                    return c
        typ = float if (self.number_or and _is_number(value)) else self.type
        if typ is bool:
            if isinstance(value, bool):
                out: Any = value
            elif isinstance(value, str) and value.lower() in (
                "true",
                "yes",
                "on",
                "1",
                "false",
                "no",
                "off",
                "0",
            ):
                out = value.lower() in ("true", "yes", "on", "1")
            elif isinstance(value, int) and value in (0, 1):
                out = bool(value)
            else:
                raise bad(f"expects true or false, got {value!r}")
            return out
        if typ is int:
            v = _number(value)
            if v is None or not math.isfinite(v) or not float(v).is_integer():
                raise bad(f"expects an integer, got {value!r}")
            out = int(v)
        elif typ is float:
            v = _number(value)
            if v is None:
                raise bad(f"expects a number, got {value!r}")
            if not math.isfinite(v):
                raise bad(f"expects a finite number, got {value!r}")
            out = float(v)
        elif typ is str:
            if isinstance(value, (dict, list, tuple, bool)):
                raise bad(f"expects a string, got {value!r}")
            return str(value)
        elif typ is list:
            if isinstance(value, str):
                value = [v.strip() for v in value.split(",") if v.strip()]
            if not isinstance(value, (list, tuple)):
                raise bad(f"expects a list, got {value!r}")
            return list(value)
        elif typ is dict:
            if not isinstance(value, Mapping):
                raise bad(f"expects a mapping, got {value!r}")
            return dict(value)
        else:  # pragma: no cover - declarations use the types above
            return value
        if self.min is not None and (out <= self.min if self.min_exclusive else out < self.min):
            raise bad(f"must be {'>' if self.min_exclusive else '>='} {self.min:g}, got {value!r}")
        if self.max is not None and out > self.max:
            raise bad(f"must be <= {self.max:g}, got {value!r}")
        return out

    def with_default(self, default: Any, doc: str | None = None) -> Option:
        return replace(self, default=default, doc=self.doc if doc is None else doc)


def _is_number(value: Any) -> bool:
    return not isinstance(value, bool) and _number(value) is not None


def _number(value: Any) -> float | None:
    if isinstance(value, bool):
        return None
    if isinstance(value, (int, float)):
        return float(value)
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            return None
    try:  # numpy scalars
        import numbers

        if isinstance(value, numbers.Real):
            return float(value)
    except Exception:  # pragma: no cover
        pass
    return None


@dataclass(frozen=True)
class Options:
    """An ordered, immutable set of declared options."""

    items: tuple[Option, ...] = field(default_factory=tuple)

    def __init__(self, *options: Option | Options):
        flat: list[Option] = []
        for o in options:
            flat.extend(o.items if isinstance(o, Options) else (o,))
        names = [o.name for o in flat]
        dup = {n for n in names if names.count(n) > 1}
        if dup:
            raise ValueError(f"option declared twice: {', '.join(sorted(dup))}")
        object.__setattr__(self, "items", tuple(flat))

    def __iter__(self) -> Iterator[Option]:
        return iter(self.items)

    def __len__(self) -> int:
        return len(self.items)

    def __contains__(self, name: str) -> bool:
        return self.lookup(name) is not None

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(o.name for o in self.items)

    def lookup(self, name: str) -> Option | None:
        key = name.replace("-", "_")
        for o in self.items:
            if o.name == key or key in o.aliases:
                return o
        return None

    def defaults(self) -> dict[str, Any]:
        return {o.name: o.default for o in self.items}

    def validate(self, given: Mapping[str, Any], *, where: str = "") -> dict[str, Any]:
        """Convert the given options; refuse unknown names (with the known ones listed).

        Returns only the options that were given (under their declared names), so a function's own
        defaults stay in force for the rest.
        """
        out: dict[str, Any] = {}
        for key, value in given.items():
            opt = self.lookup(str(key))
            if opt is None:
                raise unknown_option(str(key), self.names, where)
            if opt.name in out:
                raise InstanceError(
                    f"{where + ': ' if where else ''}option {opt.name!r} given twice "
                    f"(also as {key!r})",
                    f"option {opt.name}",
                )
            out[opt.name] = opt.convert(value, where)
        return out

    def describe(self, indent: str = "    ") -> list[str]:
        """One line per option: name, type, range, default, meaning (``methods --options``)."""
        lines = []
        for o in self.items:
            rng = o.range_text()
            default = "" if o.default is None else f" (default {o.default!r})"
            lines.append(
                f"{indent}{o.name:<22} {o.type_name()}{' ' + rng if rng else ''}{default}"
                + (f"  {o.doc}" if o.doc else "")
            )
        return lines


def unknown_option(name: str, known: Iterable[str], where: str = "") -> InstanceError:
    known = list(known)
    hint = difflib.get_close_matches(name.replace("-", "_"), known, n=1)
    msg = f"{where + ': ' if where else ''}unknown option {name!r}"
    if hint:
        msg += f" (did you mean {hint[0]!r}?)"
    msg += f"; known: {', '.join(known) if known else '(none)'}"
    return InstanceError(msg, f"option {name}")


# ----------------------------------------------------------------- the shared vocabulary

TIME_LIMIT = Option(
    "time_limit",
    float,
    None,
    "wall-clock seconds for the whole method after loading",
    min=0.0,
    min_exclusive=True,
)
SEED = Option("seed", int, None, "seed of every random choice the method makes", min=0)
THREADS = Option("threads", int, None, "solver threads (default: the solver's own choice)", min=1)
MIP_GAP = Option(
    "mip_gap",
    float,
    None,
    "relative gap at which the MIP solver may stop (optimal still needs <= 1e-6)",
    min=0.0,
)
WARM_START = Option(
    "warm_start", bool, True, "start the solver from the method's own heuristic solution"
)
SOLVER_OPTIONS = Option("solver_options", dict, None, "raw options passed to the solver unchanged")

#: Options every method accepts (a method that has no use for them ignores them).
RUN_OPTIONS = Options(TIME_LIMIT, SEED)


def validate_run_options(
    time_limit: Any, seed: Any, where: str = ""
) -> tuple[float | None, int | None]:
    """Check ``time_limit`` (> 0, finite) and ``seed`` (integer >= 0) as given to any method."""
    return TIME_LIMIT.convert(time_limit, where), SEED.convert(seed, where)
