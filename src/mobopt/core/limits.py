"""Refuse requests that cannot fit in this machine, before allocating anything.

Every problem estimates what a request needs (from its sizes, with the per-item costs measured
on this code) and calls :func:`check_memory` / :func:`check_time`; the refusal is an
:class:`~mobopt.core.errors.InstanceError` (exit status 2) carrying the estimate and the cap.

* memory cap: the smallest of what this process may still allocate under its address-space limit
  (``RLIMIT_AS``), what its cgroup's ``memory.max`` (cgroup v2) or ``memory.limit_in_bytes`` (v1)
  leaves, and the machine's physical RAM (``os.sysconf``); or ``MOBOPT_MAX_MEMORY_GB`` when set;
* time cap: one hour of estimated work, or ``MOBOPT_MAX_SECONDS``.

The time budget of one command (``--time-limit``) lives here too: :func:`time_budget` opens it
(counted from the start of the process when asked, so that loading counts), :func:`remaining`
says what is left, and :func:`budget_limit` turns a stage's own limit into the part of the budget
it may use. Every HiGHS run and every method is clamped to it.

Only the standard library and :mod:`mobopt.core.errors` are imported here.
"""

from __future__ import annotations

import contextlib
import math
import os
import time
from collections.abc import Iterator

from mobopt.core.errors import InstanceError

__all__ = [
    "GIB",
    "total_memory_bytes",
    "memory_cap_bytes",
    "check_memory",
    "time_cap_seconds",
    "check_time",
    "memory_limits",
    "time_budget",
    "remaining",
    "budget_limit",
    "process_age",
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


_UNLIMITED = 2**60  # cgroup files and rlimits report "no limit" as a huge number


def _read(path: str) -> str | None:
    try:
        with open(path, encoding="ascii", errors="replace") as fh:
            return fh.read()
    except OSError:
        return None


def _int_or_none(text: str | None) -> int | None:
    if text is None:
        return None
    text = text.strip()
    if not text or text == "max":
        return None
    try:
        v = int(text)
    except ValueError:
        return None
    return v if 0 < v < _UNLIMITED else None


def _cgroup_left() -> int | None:
    """Bytes the cgroup of this process may still take: the tightest ``memory.max`` (v2) or
    ``memory.limit_in_bytes`` (v1) on the way up its hierarchy, minus its usage without the
    reclaimable file cache. None when no limit is set or none is visible."""
    text = _read("/proc/self/cgroup")
    if text is None:
        return None
    best: int | None = None
    for line in text.splitlines():
        parts = line.split(":", 2)
        if len(parts) != 3:
            continue
        _, controllers, rel = parts
        if controllers == "":  # cgroup v2
            root, files = "/sys/fs/cgroup", ("memory.max", "memory.current", "file")
        elif "memory" in controllers.split(","):  # cgroup v1
            root = "/sys/fs/cgroup/memory"
            files = ("memory.limit_in_bytes", "memory.usage_in_bytes", "total_cache")
        else:
            continue
        rel = rel.strip().strip("/")
        # the path in /proc/self/cgroup may not be visible inside a namespace: try it, then the
        # mount's own root
        for folder in dict.fromkeys(
            [os.path.join(root, rel) if rel else root, root]
        ):  # ordered, without duplicates
            if not os.path.isdir(folder):
                continue
            f = folder
            while True:
                limit = _int_or_none(_read(os.path.join(f, files[0])))
                if limit is not None:
                    used = _int_or_none(_read(os.path.join(f, files[1]))) or 0
                    stat = _read(os.path.join(f, "memory.stat")) or ""
                    cache = 0
                    for row in stat.splitlines():
                        key, _, val = row.partition(" ")
                        if key == files[2]:
                            cache = _int_or_none(val) or 0
                    left = max(limit - max(used - cache, 0), 0)
                    best = left if best is None else min(best, left)
                if os.path.normpath(f) == os.path.normpath(root):
                    break
                f = os.path.dirname(f)
            break
    return best


def _rlimit_left() -> int | None:
    """Bytes of address space this process may still map under ``RLIMIT_AS`` (None: no limit)."""
    try:
        import resource
    except ImportError:  # pragma: no cover - not POSIX
        return None
    try:
        soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    except (OSError, ValueError):  # pragma: no cover
        return None
    if soft == resource.RLIM_INFINITY or soft <= 0 or soft >= _UNLIMITED:
        return None
    mapped = 0
    statm = _read("/proc/self/statm")
    if statm:
        with contextlib.suppress(ValueError, IndexError, OSError):
            mapped = int(statm.split()[0]) * int(os.sysconf("SC_PAGE_SIZE"))
    return max(int(soft) - mapped, 0)


def memory_limits() -> dict[str, float]:
    """Every limit that applies to this process, in bytes: ``RLIMIT_AS`` (what is left of it),
    ``cgroup`` (what the cgroup's limit leaves), ``RAM`` (physical memory). Missing ones are left
    out."""
    out: dict[str, float] = {}
    for name, value in (
        ("RLIMIT_AS", _rlimit_left()),
        ("cgroup", _cgroup_left()),
        ("RAM", total_memory_bytes()),
    ):
        if value is not None:
            out[name] = float(value)
    return out


def _tightest() -> tuple[str | None, float]:
    limits = memory_limits()
    if not limits:
        return None, math.inf
    name = min(limits, key=limits.__getitem__)
    return name, limits[name]


def memory_cap_bytes() -> float:
    """``MOBOPT_MAX_MEMORY_GB`` (GiB) when set, else the tightest of :func:`memory_limits`
    (infinite if none is known)."""
    env = _env_number(MEMORY_ENV)
    if env is not None:
        return env * GIB
    return _tightest()[1]


def check_memory(
    need_bytes: float, what: str, field: str | None = None, file: str | None = None
) -> None:
    """Raise InstanceError when ``need_bytes`` (an estimate) exceeds the memory cap."""
    cap = memory_cap_bytes()
    if not (need_bytes <= cap):  # also catches NaN / inf estimates
        env = _env_number(MEMORY_ENV)
        if env is not None:
            have = f"the cap {MEMORY_ENV} is {env:g} GiB"
        else:
            which = _tightest()[0]
            have = {
                "RLIMIT_AS": f"the process's address-space limit (RLIMIT_AS) leaves {cap / GIB:.3g} GiB",
                "cgroup": f"the cgroup's memory limit leaves {cap / GIB:.3g} GiB",
            }.get(which or "", f"this machine has {cap / GIB:.3g} GiB")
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


# ------------------------------------------------------------------ the time budget of a command

_DEADLINE: float | None = None  # time.monotonic() at which the command's budget runs out


def process_age() -> float:
    """Seconds since this process started (0 where the system cannot tell)."""
    stat = _read("/proc/self/stat")
    uptime = _read("/proc/uptime")
    if not stat or not uptime:
        return 0.0
    try:
        fields = stat[stat.rindex(")") + 2 :].split()
        start_ticks = int(fields[19])  # field 22 of stat(5), counted after the command name
        age = float(uptime.split()[0]) - start_ticks / os.sysconf("SC_CLK_TCK")
    except (ValueError, IndexError, OSError):
        return 0.0
    return age if 0.0 <= age < 86400.0 * 365 else 0.0


@contextlib.contextmanager
def time_budget(seconds: float | None, *, from_process_start: bool = False) -> Iterator[None]:
    """Within the block, :func:`remaining` counts down from ``seconds`` (from the start of the
    process with ``from_process_start``, so that interpreter start and imports count). A budget
    inside another one never extends it. ``None`` (or a non-positive or non-finite number, which
    the option validation refuses elsewhere) opens no budget."""
    global _DEADLINE
    saved = _DEADLINE
    try:
        ok = seconds is not None and math.isfinite(float(seconds)) and float(seconds) > 0
    except (TypeError, ValueError):
        ok = False
    if ok and seconds is not None:
        now = time.monotonic()
        end = now + float(seconds) - (process_age() if from_process_start else 0.0)
        _DEADLINE = end if saved is None else min(saved, end)
    try:
        yield
    finally:
        _DEADLINE = saved


def remaining() -> float | None:
    """Seconds left in the current :func:`time_budget` (None outside one; never below 0)."""
    if _DEADLINE is None:
        return None
    return max(_DEADLINE - time.monotonic(), 0.0)


def budget_limit(
    time_limit: float | None, reserve: float = 0.0, floor: float = 1e-3
) -> float | None:
    """A stage's time limit clamped to the command's budget: the smaller of ``time_limit`` and
    what is left minus ``reserve`` (seconds kept for the stages after this one), at least
    ``floor``. None when neither limit applies."""
    left = remaining()
    if left is None:
        return time_limit
    left = max(left - reserve, floor)
    return left if time_limit is None else max(min(float(time_limit), left), floor)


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
