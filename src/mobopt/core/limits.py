"""Refuse requests that cannot fit in this machine, before allocating anything.

Every problem estimates what a request needs (from its sizes, with the per-item costs measured
on this code) and calls :func:`check_memory` / :func:`check_time`; the refusal is an
:class:`~mobopt.core.errors.InstanceError` (exit status 2) carrying the estimate and the cap.

* memory cap: the machine's physical RAM (``os.sysconf``), or ``MOBOPT_MAX_MEMORY_GB``;
* time cap: one hour of estimated work, or ``MOBOPT_MAX_SECONDS``.

Only the standard library and :mod:`mobopt.core.errors` are imported here.
"""

from __future__ import annotations

import math
import os

from mobopt.core.errors import InstanceError

__all__ = [
    "GIB",
    "total_memory_bytes",
    "memory_cap_bytes",
    "check_memory",
    "time_cap_seconds",
    "check_time",
]

GIB = 1024**3
MEMORY_ENV = "MOBOPT_MAX_MEMORY_GB"
TIME_ENV = "MOBOPT_MAX_SECONDS"
DEFAULT_MAX_SECONDS = 3600.0


def total_memory_bytes() -> int | None:
    """Physical RAM of this machine (None where ``os.sysconf`` cannot tell)."""
    try:
        return int(os.sysconf("SC_PAGE_SIZE")) * int(os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, ValueError, OSError):  # pragma: no cover - not POSIX
        return None


def _env_number(name: str) -> float | None:
    raw = os.environ.get(name)
    if raw is None or raw.strip() == "":
        return None
    try:
        value = float(raw)
    except ValueError:
        raise InstanceError(f"must be a positive number, got {raw!r}", name) from None
    if not (math.isfinite(value) and value > 0):
        raise InstanceError(f"must be a positive number, got {raw!r}", name)
    return value


def memory_cap_bytes() -> float:
    """``MOBOPT_MAX_MEMORY_GB`` (GiB) when set, else the machine's RAM (infinite if unknown)."""
    env = _env_number(MEMORY_ENV)
    if env is not None:
        return env * GIB
    total = total_memory_bytes()
    return float(total) if total else math.inf


def check_memory(
    need_bytes: float, what: str, field: str | None = None, file: str | None = None
) -> None:
    """Raise InstanceError when ``need_bytes`` (an estimate) exceeds the memory cap."""
    cap = memory_cap_bytes()
    if not (need_bytes <= cap):  # also catches NaN / inf estimates
        env = _env_number(MEMORY_ENV)
        have = (
            f"the cap {MEMORY_ENV} is {env:g} GiB"
            if env is not None
            else f"this machine has {cap / GIB:.3g} GiB"
        )
        raise InstanceError(
            f"{what} needs ~{_gib(need_bytes)} GiB, {have} (set {MEMORY_ENV}=N to allow up to "
            "N GiB)",
            field,
            file,
        )


def time_cap_seconds() -> float:
    env = _env_number(TIME_ENV)
    return env if env is not None else DEFAULT_MAX_SECONDS


def check_time(
    need_seconds: float, what: str, field: str | None = None, file: str | None = None
) -> None:
    """Raise InstanceError when ``need_seconds`` (an estimate) exceeds the time cap."""
    cap = time_cap_seconds()
    if not (need_seconds <= cap):
        raise InstanceError(
            f"{what} needs ~{_duration(need_seconds)}, more than the {_duration(cap)} allowed "
            f"(set {TIME_ENV}=N to allow N seconds)",
            field,
            file,
        )


def _gib(b: float) -> str:
    if not math.isfinite(b):
        return "inf"
    g = b / GIB
    return f"{g:.3g}" if g < 1e6 else f"{g:.2e}"


def _duration(s: float) -> str:
    if not math.isfinite(s):
        return "forever"
    if s < 120:
        return f"{s:.0f} s"
    if s < 7200:
        return f"{s / 60:.0f} min"
    if s < 86400 * 3:
        return f"{s / 3600:.3g} h"
    return f"{s / 86400:.3g} days"
