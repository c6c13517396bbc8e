"""Reading YAML with errors that name the file and the field.

Each problem's reader (declared in :mod:`mobopt.problems`) receives a :class:`Fields` view of its
mapping that checks types and ranges and rejects unknown keys (with a "did you mean" hint).
Dispatching a document to its problem by ``problem:`` id happens one layer up, in
:func:`mobopt.problems.instance_from_dict`.
"""

from __future__ import annotations

import difflib
import functools
import math
import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from mobopt.core.errors import InstanceError

__all__ = [
    "Fields",
    "read_yaml",
    "resolve_bundled",
    "write_text_atomic",
    "BUNDLED_DIR",
    "COMMON_KEYS",
]

SCHEMA_VERSION = 1
BUNDLED_DIR = Path(__file__).resolve().parent / "data"
COMMON_KEYS = ("problem", "name", "seed", "schema_version", "best_known", "description")


_MISSING = object()


class Fields:
    """A checked view of one YAML mapping.

    ``f.req("k", int, min=1)`` reads a required key, ``f.opt("beta", float, 0.0, min=0)`` an optional
    one; both name the dotted field in their error. Call :meth:`done` after reading to reject any
    key that was not read (typos).
    """

    def __init__(self, data: Any, path: str = "", file: str | None = None):
        if not isinstance(data, Mapping):
            raise InstanceError(
                f"expected a mapping, got {type(data).__name__}", path or None, file
            )
        self.data = data
        self.path = path
        self.file = file
        self._used: set[str] = set()

    def _name(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def error(self, key: str | None, message: str) -> InstanceError:
        return InstanceError(message, self._name(key) if key else (self.path or None), self.file)

    def has(self, key: str) -> bool:
        return key in self.data

    def raw(self, key: str, default: Any = _MISSING) -> Any:
        self._used.add(key)
        if key not in self.data:
            if default is _MISSING:
                near = difflib.get_close_matches(key, [str(k) for k in self.data], n=1)
                extra = f" (the file has {near[0]!r}: a misspelling?)" if near else ""
                raise self.error(key, f"required key is missing{extra}")
            return default
        return self.data[key]

    def _convert(
        self,
        key: str,
        value: Any,
        typ: Any,
        *,
        min=None,
        max=None,
        min_exclusive=False,
        max_exclusive=False,
        choices=None,
    ) -> Any:
        name = getattr(typ, "__name__", str(typ))
        if typ is float:
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                if isinstance(value, str):
                    try:
                        value = float(value)
                    except ValueError:
                        raise self.error(key, f"expected a number, got {value!r}") from None
                else:
                    raise self.error(key, f"expected a number, got {value!r}")
            value = float(value)
            if not math.isfinite(value):
                raise self.error(key, f"expected a finite number, got {value!r}")
        elif typ is int:
            if (
                isinstance(value, bool)
                or not isinstance(value, (int, float))
                or (isinstance(value, float) and not value.is_integer())
            ):
                raise self.error(key, f"expected an integer, got {value!r}")
            value = int(value)
        elif typ is str:
            if not isinstance(value, (str, int, float)) or isinstance(value, bool):
                raise self.error(key, f"expected a string, got {value!r}")
            value = str(value)
        elif typ is bool:
            if not isinstance(value, bool):
                raise self.error(key, f"expected true or false, got {value!r}")
        elif typ is list:
            if not isinstance(value, (list, tuple)):
                raise self.error(key, f"expected a list, got {type(value).__name__}")
        elif typ is dict:
            if not isinstance(value, Mapping):
                raise self.error(key, f"expected a mapping, got {type(value).__name__}")
        elif typ is not None and not isinstance(value, typ):
            raise self.error(key, f"expected {name}, got {value!r}")
        if choices is not None and value not in choices:
            hint = difflib.get_close_matches(str(value), [str(c) for c in choices], n=1)
            extra = f" (did you mean {hint[0]!r}?)" if hint else ""
            raise self.error(
                key, f"must be one of {', '.join(map(str, choices))}; got {value!r}{extra}"
            )
        if min is not None and (value <= min if min_exclusive else value < min):
            raise self.error(key, f"must be {'>' if min_exclusive else '>='} {min}, got {value!r}")
        if max is not None and (value >= max if max_exclusive else value > max):
            raise self.error(key, f"must be {'<' if max_exclusive else '<='} {max}, got {value!r}")
        return value

    def req(self, key: str, typ: Any = None, **checks) -> Any:
        return self._convert(key, self.raw(key), typ, **checks)

    def opt(self, key: str, typ: Any = None, default: Any = None, **checks) -> Any:
        self._used.add(key)
        value = self.data.get(key)
        if value is None:
            return default
        return self._convert(key, value, typ, **checks)

    def sub(self, key: str, default: Any = _MISSING) -> Fields:
        """A nested mapping as Fields (``default`` is used when the key is absent)."""
        value = self.raw(key, default)
        if value is None:
            value = {}
        return Fields(value, self._name(key), self.file)

    def items(self, key: str, default: Any = _MISSING) -> list[Fields]:
        """A list of mappings, each as Fields with its index in the path."""
        value = self.raw(key, default)
        if value is None:
            value = []
        if not isinstance(value, (list, tuple)):
            raise self.error(key, f"expected a list, got {type(value).__name__}")
        return [Fields(v, f"{self._name(key)}[{i}]", self.file) for i, v in enumerate(value)]

    def done(self, also_allowed: Iterable[str] = ()) -> None:
        allowed = self._used | set(also_allowed)
        unknown = [k for k in self.data if k not in allowed]
        if unknown:
            key = str(unknown[0])
            hint = difflib.get_close_matches(key, sorted(allowed), n=1)
            extra = f" (did you mean {hint[0]!r}?)" if hint else ""
            raise self.error(key, f"unknown key{extra}")


@functools.cache
def _unique_key_loader():
    """(the YAML loader that refuses a repeated key, its duplicate-key error); built on first use,
    so that a process reading no YAML (``mobopt solve FILE.atsp``) never imports PyYAML."""
    import yaml

    safe_construct_mapping = yaml.constructor.SafeConstructor.construct_mapping

    class DuplicateKey(yaml.constructor.ConstructorError):
        def __init__(self, key, first_line: int, mark):
            self.key = key
            super().__init__(
                None,
                None,
                f"duplicate key {key!r} at line {mark.line + 1} (first at line {first_line})",
                mark,
            )

    def construct_mapping_unique(self, node, deep=False):
        """SafeConstructor.construct_mapping that refuses a repeated key (the file is ambiguous).

        Cheap: the keys are compared only when the built mapping is shorter than the node (a
        duplicate, or a ``<<`` merge overridden by an own key). ``own`` is the node's own list of
        pairs; ``<<`` merge entries in it are skipped (PyYAML up to 6.0.3 deletes them from that
        list while flattening, 6.0.5 leaves them).
        """
        own = node.value if isinstance(node, yaml.MappingNode) else None
        mapping = safe_construct_mapping(self, node, deep=deep)
        if own is not None and len(mapping) != len(node.value):
            seen: dict[Any, int] = {}
            for key_node, _ in own:
                if (
                    key_node.tag == "tag:yaml.org,2002:merge"
                ):  # a `<<` entry (PyYAML 6.0.5 keeps them here)
                    continue
                key = self.construct_object(key_node, deep=deep)
                if key in seen:
                    raise DuplicateKey(key, seen[key], key_node.start_mark)
                seen[key] = key_node.start_mark.line + 1
        return mapping

    loader = type(
        "_UniqueKeyLoader",
        (getattr(yaml, "CSafeLoader", yaml.SafeLoader),),
        {"construct_mapping": construct_mapping_unique},
    )
    return loader, DuplicateKey


def read_yaml(path: str | os.PathLike) -> Any:
    """Read a YAML file; any read or parse problem becomes an InstanceError naming the file.

    A mapping that repeats a key (``k: 3`` ... ``k: 5``) is refused, naming the key and its line.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InstanceError("file not found", None, str(path)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InstanceError(
            f"cannot read file ({exc.__class__.__name__}: {exc})", None, str(path)
        ) from None
    import yaml

    loader, duplicate_key = _unique_key_loader()
    try:
        # libyaml's safe loader when present: about 3x faster on large instance files
        return yaml.load(text, Loader=loader)
    except duplicate_key as exc:
        raise InstanceError(
            f"{exc.problem}; a key may appear only once", str(exc.key), str(path)
        ) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc).split("\n")[0]
        raise InstanceError(f"invalid YAML{where}: {problem}", None, str(path)) from None


def resolve_bundled(path: str | os.PathLike) -> Path:
    """A path as given, or the bundled instance of that name (``kdd-trap`` -> data/kdd-trap.yaml)."""
    p = Path(path)
    if p.exists():
        return p
    for cand in (BUNDLED_DIR / p.name, BUNDLED_DIR / f"{p.name}.yaml"):
        if cand.exists():
            return cand
    return p


def write_text_atomic(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file, so failure leaves nothing half-written."""
    from mobopt.core.files import write_text

    write_text(path, text)  # temp + rename; through a symlink or into a FIFO; missing folders made
