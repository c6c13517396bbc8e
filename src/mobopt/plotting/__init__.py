"""Pictures. matplotlib is imported lazily (``pip install mobopt[plot]``).

Each module draws one problem family; the problem declarations (:mod:`mobopt.problems`) name the
function that draws their instances, and :func:`mobopt.problems.plot` dispatches on the problem id.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Any

from mobopt.core.errors import InstanceError

__all__ = ["pyplot", "save_figure"]


def pyplot():
    """matplotlib.pyplot with the non-interactive Agg backend, or a clear error."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise InstanceError(
            "plotting needs matplotlib: pip install 'mobopt[plot]'", "plot"
        ) from None
    return plt


def save_figure(draw: Callable[..., Any], inst, results, path: str, **options) -> None:
    """Run ``draw(inst, results, tmp, **options)`` into a temporary PNG, then move it to ``path``."""
    head, tail = os.path.split(str(path))
    tmp = os.path.join(head, f".{tail}.tmp{os.getpid()}.png")
    try:
        draw(inst, list(results), tmp, **options)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
