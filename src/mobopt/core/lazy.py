"""Heavy libraries imported on first use, so that a command pays only for what it runs.

``pyo = lazy_import("pyomo.environ")`` at the top of a module stands for the module: the first
attribute read (``pyo.ConcreteModel``) imports it, and every attribute read is then cached on the
stand-in. ``dijkstra = lazy_attr("scipy.sparse.csgraph", "dijkstra")`` stands for one callable
(a function or a class that is only called, never used with ``isinstance``). Listing the
problems (``mobopt methods``) or generating an instance thus imports numpy but not scipy, Pyomo,
cvxpy or networkx, which take seconds together.
"""

from __future__ import annotations

import importlib
import types
from collections.abc import Callable
from typing import Any

__all__ = ["lazy_import", "lazy_attr"]


class _LazyModule(types.ModuleType):
    """A stand-in for the module ``name``, imported when an attribute is first read."""

    def __init__(self, name: str):
        super().__init__(name, f"(imported on first use: {name})")
        self.__dict__["_lazy_target"] = name

    def _load(self) -> types.ModuleType:
        return importlib.import_module(self.__dict__["_lazy_target"])

    def __getattr__(self, attr: str) -> Any:  # called only for names not yet cached
        if attr.startswith("__") and attr.endswith("__"):
            return getattr(self._load(), attr)
        value = getattr(self._load(), attr)
        self.__dict__[attr] = value
        return value

    def __dir__(self) -> list[str]:
        return dir(self._load())

    def __repr__(self) -> str:
        return f"<lazy module {self.__dict__['_lazy_target']!r}>"


def lazy_import(name: str) -> Any:
    """The module ``name`` if it is already imported, else a stand-in that imports it on first
    attribute access."""
    import sys

    return sys.modules.get(name) or _LazyModule(name)


def lazy_attr(module: str, name: str) -> Callable[..., Any]:
    """A callable standing for ``module.name``, importing ``module`` on the first call."""

    def call(*args: Any, **kwargs: Any) -> Any:
        return getattr(importlib.import_module(module), name)(*args, **kwargs)

    call.__name__ = call.__qualname__ = name
    call.__doc__ = f"``{module}.{name}``, imported on first call."
    return call
