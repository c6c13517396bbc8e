r"""Asymmetric travelling salesman instances: data, TSPLIB reader/writer, evaluator, generator.

An instance is an :math:`n\times n` matrix :math:`c` of non-negative arc costs (row :math:`i` holds
the costs of the arcs :math:`i\to j`); the diagonal is never a real cost and is stored as 0
whatever the input held (TSPLIB files use 0, 9999, 9999999 or 100000000 there). Optional planar
coordinates are kept only for pictures.

Input forms (``docs/contract.md``)::

    problem: atsp
    tsplib: ftv33.atsp          # TSPLIB EXPLICIT / FULL_MATRIX, relative to the YAML file
    # or
    matrix: [[0, 3, 5], [2, 0, 4], [6, 1, 0]]
    coordinates: [[0, 0], [1, 0], [0, 1]]   # optional, for plots only

A solution is ``{"tour": [0, ...]}``: the cities in visiting order (0-based, starting at 0); the
closing arc back to the first city is implied. :func:`evaluate_atsp` recomputes its length from
the matrix and rejects anything that is not a permutation of the cities.

Thesis ch. 4 (SVPP step 1) orders the sensor nodes by an ATSP whose arc cost is the mean tangent
path between visiting circles plus the reading-adjusted arc on the head node; the ``wind``
generator family below has the same "cost depends on the head" flavour plus a directional term.
"""

from __future__ import annotations

import difflib
import math
import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from mobopt.core.errors import InstanceError
from mobopt.core.results import Evaluation
from mobopt.instances.schema import (
    Fields,
    write_text_atomic,
)

__all__ = [
    "AtspInstance",
    "evaluate_atsp",
    "tour_length",
    "read_tsplib",
    "parse_tsplib",
    "write_tsplib",
    "format_tsplib",
    "generate_atsp",
    "cycles_of_successor",
    "PROBLEM_ID",
]

PROBLEM_ID = "atsp"


@dataclass(frozen=True, eq=False)
class AtspInstance:
    """An ATSP instance.

    Attributes
    ----------
    cost : numpy.ndarray, shape (n, n), float64, read-only
        ``cost[i, j]`` is the cost of arc i -> j (>= 0, finite); the diagonal is 0 and unused.
    name : str
    coordinates : numpy.ndarray, shape (n, 2), optional
        Planar positions, used for pictures only (never for costs).
    comment : str
        Free text (the TSPLIB ``COMMENT`` line when read from a file).
    source : str, optional
        The file the matrix was read from (informational; not written back).
    """

    cost: np.ndarray
    name: str = "unnamed"
    coordinates: np.ndarray | None = None
    comment: str = ""
    source: str | None = None
    problem: ClassVar[str] = PROBLEM_ID

    def _repr_html_(self) -> str:  # Jupyter: fields as a table (arrays by shape)
        from mobopt.core.display import instance_html

        return instance_html(self)

    def __post_init__(self):
        c = np.array(self.cost, dtype=float, copy=True)
        if c.ndim != 2 or c.shape[0] != c.shape[1]:
            raise InstanceError(f"cost matrix must be square, got shape {c.shape}", "matrix")
        n = c.shape[0]
        if n < 2:
            raise InstanceError(f"an ATSP needs at least 2 cities, got {n}", "matrix")
        np.fill_diagonal(c, 0.0)
        if not np.all(np.isfinite(c)):
            i, j = np.argwhere(~np.isfinite(c))[0]
            raise InstanceError(
                f"cost of arc {i}->{j} is not finite ({c[i, j]!r})", f"matrix[{i}][{j}]"
            )
        if np.any(c < 0):
            i, j = np.argwhere(c < 0)[0]
            raise InstanceError(f"negative cost {c[i, j]:g} on arc {i}->{j}", f"matrix[{i}][{j}]")
        c.setflags(write=False)
        object.__setattr__(self, "cost", c)
        if self.coordinates is not None:
            xy = np.array(self.coordinates, dtype=float, copy=True)
            if xy.shape != (n, 2):
                raise InstanceError(
                    f"coordinates must be {n} pairs [x, y], got shape {xy.shape}", "coordinates"
                )
            if not np.all(np.isfinite(xy)):
                raise InstanceError("coordinates must be finite numbers", "coordinates")
            xy.setflags(write=False)
            object.__setattr__(self, "coordinates", xy)

    @property
    def n(self) -> int:
        """Number of cities."""
        return int(self.cost.shape[0])

    @cached_property
    def integral(self) -> bool:
        """True when every cost is an integer (then tour lengths are integers and bounds round up)."""
        return bool(np.all(self.cost == np.round(self.cost)))

    @cached_property
    def triangle_violation(self) -> float:
        r"""Largest :math:`c_{ij} - (c_{ik} + c_{kj})` over distinct i, j, k (<= 0 means the directed
        triangle inequality holds). O(n^3) time, O(n^2) memory."""
        c = self.cost
        n = self.n
        worst = -math.inf
        for k in range(n):
            via = c[:, k][:, None] + c[k, :][None, :]
            diff = c - via
            diff[k, :] = -math.inf
            diff[:, k] = -math.inf
            np.fill_diagonal(diff, -math.inf)
            worst = max(worst, float(diff.max()))
        return worst

    @property
    def satisfies_triangle_inequality(self) -> bool:
        return self.triangle_violation <= 1e-9 * max(1.0, float(self.cost.max()))

    @cached_property
    def asymmetry(self) -> float:
        """``||C - C^T||_1 / ||C + C^T||_1`` (0 for a symmetric matrix)."""
        c = self.cost
        den = float(np.abs(c + c.T).sum())
        return float(np.abs(c - c.T).sum()) / den if den > 0 else 0.0


# --------------------------------------------------------------------------------------------
# evaluator


def tour_length(cost: np.ndarray, tour: Sequence[int]) -> float:
    """Length of the closed tour ``tour`` (closing arc included), summed from ``cost``."""
    t = np.asarray(tour, dtype=np.int64)
    return float(cost[t, np.roll(t, -1)].sum())


def evaluate_atsp(inst: AtspInstance, solution: Mapping[str, Any]) -> Evaluation:
    """Recompute the tour length from the matrix; reject anything that is not a tour.

    A tour must be a list of ``n`` distinct integer city indices in ``0..n-1`` (any rotation is
    accepted; mobopt's methods start at 0). The objective is the sum of ``cost`` over the ``n``
    arcs of the closed tour.
    """
    n = inst.n
    tour = solution.get("tour") if isinstance(solution, Mapping) else None
    if tour is None:
        return Evaluation(False, None, ("solution has no 'tour'",))
    try:
        values = list(tour)
    except TypeError:
        return Evaluation(False, None, ("tour is not a list",))
    if not all(_is_index(v) for v in values):
        return Evaluation(False, None, ("tour entries must be integer city indices",))
    t = [int(v) for v in values]
    violations = []
    if len(t) != n:
        violations.append(f"tour has {len(t)} cities, the instance has {n}")
    out_of_range = sorted({v for v in t if not 0 <= v < n})
    if out_of_range:
        violations.append(f"cities out of range 0..{n - 1}: {out_of_range[:5]}")
    seen, dup = set(), set()
    for v in t:
        (dup if v in seen else seen).add(v)
    if dup:
        violations.append(f"cities visited more than once: {sorted(dup)[:5]}")
    missing = sorted(set(range(n)) - seen)
    if missing and not out_of_range:
        violations.append(f"cities never visited: {missing[:5]}")
    if violations:
        return Evaluation(False, None, tuple(violations))
    length = tour_length(inst.cost, t)
    return Evaluation(True, length, (), {"n": n})


def _is_index(v: Any) -> bool:
    if isinstance(v, (bool, np.bool_)):
        return False
    if isinstance(v, (int, np.integer)):
        return True
    return isinstance(v, (float, np.floating)) and math.isfinite(v) and float(v).is_integer()


def cycles_of_successor(succ: Sequence[int]) -> list[list[int]]:
    """The cycles of a permutation given as a successor array (each cycle from its least city)."""
    succ = list(int(s) for s in succ)
    n = len(succ)
    seen = [False] * n
    out = []
    for s in range(n):
        if seen[s]:
            continue
        cyc = []
        v = s
        while not seen[v]:
            seen[v] = True
            cyc.append(v)
            v = succ[v]
        out.append(cyc)
    return out


# --------------------------------------------------------------------------------------------
# TSPLIB reader / writer

_KEYWORDS = {
    "NAME",
    "TYPE",
    "COMMENT",
    "DIMENSION",
    "CAPACITY",
    "EDGE_WEIGHT_TYPE",
    "EDGE_WEIGHT_FORMAT",
    "EDGE_DATA_FORMAT",
    "NODE_COORD_TYPE",
    "DISPLAY_DATA_TYPE",
}
_SECTIONS = {
    "EDGE_WEIGHT_SECTION",
    "DISPLAY_DATA_SECTION",
    "NODE_COORD_SECTION",
    "DEPOT_SECTION",
    "DEMAND_SECTION",
    "EDGE_DATA_SECTION",
    "FIXED_EDGES_SECTION",
    "TOUR_SECTION",
}
_UNSUPPORTED_SECTIONS = {
    "DEPOT_SECTION",
    "DEMAND_SECTION",
    "EDGE_DATA_SECTION",
    "FIXED_EDGES_SECTION",
    "TOUR_SECTION",
}
_KEY_RE = re.compile(r"^\s*([A-Za-z_]+)\s*(?::|$|\s)")


def _keyword_of(line: str) -> str | None:
    """The word a line starts with, upper-cased (``NAME : x`` -> NAME), or None for a number line."""
    m = _KEY_RE.match(line)
    return m.group(1).upper() if m else None


def parse_tsplib(text: str, *, file: str | None = None, name: str | None = None) -> AtspInstance:
    """Parse the text of a TSPLIB ``.atsp`` file (``EXPLICIT`` / ``FULL_MATRIX``).

    The ``EDGE_WEIGHT_SECTION`` is read as a stream of whitespace-separated numbers (line breaks
    need not match matrix rows) and must hold exactly ``DIMENSION**2`` of them; the diagonal is
    ignored whatever it holds. An optional ``DISPLAY_DATA_SECTION`` (or ``NODE_COORD_SECTION``)
    ``id x y`` gives coordinates for pictures.

    Raises
    ------
    InstanceError
        Naming the file and the TSPLIB keyword at fault: a wrong ``DIMENSION`` (too few or too many
        numbers), a missing section, a non-numeric token, a negative or non-finite cost.
    """
    header: dict[str, str] = {}
    sections: dict[str, list[tuple[int, str]]] = {}
    current: str | None = None
    for lineno, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        word = _keyword_of(line)
        if word is not None and (
            current is None or word in _KEYWORDS or word in _SECTIONS or word == "EOF"
        ):
            if word == "EOF":
                current = None
                break
            if word in _SECTIONS:
                if word in _UNSUPPORTED_SECTIONS:
                    raise InstanceError(
                        f"{word} is not supported for ATSP instances (line {lineno})", word, file
                    )
                if word in sections:
                    raise InstanceError(f"{word} appears twice (line {lineno})", word, file)
                current = word
                sections[word] = []
                rest = line.split(":", 1)[1] if ":" in line else line.strip()[len(word) :]
                if rest.strip():
                    sections[word].append((lineno, rest))
                continue
            if word not in _KEYWORDS:
                hint = difflib.get_close_matches(word, sorted(_KEYWORDS | _SECTIONS), n=1)
                extra = f" (did you mean {hint[0]!r}?)" if hint else ""
                raise InstanceError(f"unknown TSPLIB keyword on line {lineno}{extra}", word, file)
            value = (
                line.split(":", 1)[1].strip() if ":" in line else line.strip()[len(word) :].strip()
            )
            if word in header:
                raise InstanceError(f"{word} appears twice (line {lineno})", word, file)
            header[word] = value
            current = None
            continue
        if current is None:
            raise InstanceError(
                f"unexpected data outside any section on line {lineno}: {line.strip()[:40]!r}",
                None,
                file,
            )
        sections[current].append((lineno, line))

    typ = header.get("TYPE", "ATSP").upper()
    if typ not in ("ATSP", "TSP"):
        raise InstanceError(f"TYPE must be ATSP (or TSP), got {typ!r}", "TYPE", file)
    if "DIMENSION" not in header:
        raise InstanceError("required keyword is missing", "DIMENSION", file)
    try:
        n = int(header["DIMENSION"])
    except ValueError:
        raise InstanceError(
            f"expected an integer, got {header['DIMENSION']!r}", "DIMENSION", file
        ) from None
    if n < 2:
        raise InstanceError(f"must be >= 2, got {n}", "DIMENSION", file)
    wtype = header.get("EDGE_WEIGHT_TYPE", "EXPLICIT").upper()
    if wtype != "EXPLICIT":
        raise InstanceError(
            f"only EXPLICIT weights are supported, got {wtype!r}", "EDGE_WEIGHT_TYPE", file
        )
    wfmt = header.get("EDGE_WEIGHT_FORMAT", "FULL_MATRIX").upper()
    if wfmt != "FULL_MATRIX":
        raise InstanceError(
            f"only FULL_MATRIX is supported, got {wfmt!r}", "EDGE_WEIGHT_FORMAT", file
        )
    if "EDGE_WEIGHT_SECTION" not in sections:
        raise InstanceError("required section is missing", "EDGE_WEIGHT_SECTION", file)

    values = _numbers(sections["EDGE_WEIGHT_SECTION"], "EDGE_WEIGHT_SECTION", file)
    if len(values) != n * n:
        raise InstanceError(
            f"EDGE_WEIGHT_SECTION holds {len(values)} numbers but DIMENSION {n} needs {n * n} ({n} x {n})",
            "DIMENSION",
            file,
        )
    cost = np.asarray(values, dtype=float).reshape(n, n)
    off = ~np.eye(n, dtype=bool)
    if not np.all(np.isfinite(cost[off])):
        i, j = np.argwhere(off & ~np.isfinite(cost))[0]
        raise InstanceError(f"cost of arc {i}->{j} is not finite", "EDGE_WEIGHT_SECTION", file)
    if np.any(cost[off] < 0):
        i, j = np.argwhere(off & (cost < 0))[0]
        raise InstanceError(
            f"negative cost {cost[i, j]:g} on arc {i}->{j} (row {i + 1}, column {j + 1})",
            "EDGE_WEIGHT_SECTION",
            file,
        )
    np.fill_diagonal(cost, 0.0)

    coords = None
    for sec in ("DISPLAY_DATA_SECTION", "NODE_COORD_SECTION"):
        if sec in sections:
            nums = _numbers(sections[sec], sec, file)
            if len(nums) != 3 * n:
                raise InstanceError(
                    f"{sec} holds {len(nums)} numbers; expected {n} lines 'id x y'", sec, file
                )
            arr = np.asarray(nums, dtype=float).reshape(n, 3)
            ids = arr[:, 0].astype(int)
            if sorted(ids.tolist()) != list(range(1, n + 1)):
                raise InstanceError(f"{sec} node ids must be 1..{n}", sec, file)
            coords = np.empty((n, 2))
            coords[ids - 1] = arr[:, 1:]
            break
    nm = name or header.get("NAME") or (Path(file).stem if file else "unnamed")
    try:
        return AtspInstance(
            cost,
            name=nm.strip(),
            coordinates=coords,
            comment=header.get("COMMENT", ""),
            source=file,
        )
    except InstanceError as exc:
        raise (exc.with_file(file) if file else exc) from None


def _numbers(lines: list[tuple[int, str]], section: str, file: str | None) -> list[float]:
    out: list[float] = []
    for lineno, line in lines:
        for tok in line.split():
            try:
                v = float(tok)
            except ValueError:
                raise InstanceError(
                    f"non-numeric token {tok!r} on line {lineno} (number {len(out) + 1})",
                    section,
                    file,
                ) from None
            out.append(v)
    return out


def read_tsplib(path: str | os.PathLike, *, name: str | None = None) -> AtspInstance:
    """Read a TSPLIB ``.atsp`` file (see :func:`parse_tsplib`)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8", errors="strict")
    except FileNotFoundError:
        raise InstanceError("file not found", None, str(path)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InstanceError(
            f"cannot read file ({exc.__class__.__name__})", None, str(path)
        ) from None
    return parse_tsplib(text, file=str(path), name=name)


def _num(v: float) -> str:
    return str(int(v)) if float(v).is_integer() and abs(v) < 2**53 else repr(float(v))


def format_tsplib(inst: AtspInstance, *, diagonal: float = 0) -> str:
    """The TSPLIB text of ``inst`` (EXPLICIT / FULL_MATRIX, one matrix row per line).

    ``diagonal`` is the value written on the (ignored) diagonal. Coordinates, when present, go
    to a ``DISPLAY_DATA_SECTION``.
    """
    n = inst.n
    lines = [f"NAME: {inst.name}", "TYPE: ATSP"]
    if inst.comment:
        lines.append(f"COMMENT: {' '.join(inst.comment.split())}")
    lines += [f"DIMENSION: {n}", "EDGE_WEIGHT_TYPE: EXPLICIT", "EDGE_WEIGHT_FORMAT: FULL_MATRIX"]
    if inst.coordinates is not None:
        lines.append("DISPLAY_DATA_TYPE: TWOD_DISPLAY")
    lines.append("EDGE_WEIGHT_SECTION")
    c = np.array(inst.cost)
    np.fill_diagonal(c, diagonal)
    for row in c:
        lines.append(" ".join(_num(v) for v in row))
    if inst.coordinates is not None:
        lines.append("DISPLAY_DATA_SECTION")
        for i, (x, y) in enumerate(inst.coordinates, start=1):
            lines.append(f"{i} {_num(x)} {_num(y)}")
    lines.append("EOF")
    return "\n".join(lines) + "\n"


def write_tsplib(inst: AtspInstance, path: str | os.PathLike, *, diagonal: float = 0) -> None:
    """Write ``inst`` as a TSPLIB ``.atsp`` file (atomically); :func:`read_tsplib` reads it back."""
    write_text_atomic(path, format_tsplib(inst, diagonal=diagonal))


# --------------------------------------------------------------------------------------------
# YAML


def read_atsp(f: Fields, *, name: str, base_dir: Path) -> AtspInstance:
    has_matrix, has_tsplib = f.has("matrix"), f.has("tsplib")
    if has_matrix == has_tsplib:
        raise f.error(
            "matrix" if has_matrix else None,
            "give exactly one of 'matrix' (rows of arc costs) or 'tsplib' (a .atsp file)",
        )
    coords_raw = f.opt("coordinates", list, None)
    comment = f.opt("comment", str, "")
    if has_tsplib:
        rel = f.req("tsplib", str)
        path = Path(rel)
        if not path.is_absolute():
            path = base_dir / path
        if not path.exists():
            raise f.error("tsplib", f"file not found: {path}")
        inst = read_tsplib(path, name=name)
        cost = inst.cost
        coords = inst.coordinates
        comment = comment or inst.comment
        source = str(path)
    else:
        rows = f.req("matrix", list)
        n = len(rows)
        if n < 2:
            raise f.error("matrix", f"an ATSP needs at least 2 cities, got {n}")
        cost = np.zeros((n, n))
        for i, row in enumerate(rows):
            if not isinstance(row, (list, tuple)):
                raise f.error(
                    f"matrix[{i}]", f"expected a list of {n} numbers, got {type(row).__name__}"
                )
            if len(row) != n:
                raise f.error(
                    f"matrix[{i}]", f"row has {len(row)} entries; the matrix has {n} rows"
                )
            for j, v in enumerate(row):
                if i == j:
                    continue  # the diagonal is ignored whatever it holds
                if isinstance(v, bool) or not isinstance(v, (int, float)):
                    raise f.error(f"matrix[{i}][{j}]", f"expected a number, got {v!r}")
                if not math.isfinite(v):
                    raise f.error(f"matrix[{i}][{j}]", f"expected a finite number, got {v!r}")
                if v < 0:
                    raise f.error(f"matrix[{i}][{j}]", f"negative cost {v!r}")
                cost[i, j] = float(v)
        coords = None
        source = None
    if coords_raw is not None:
        try:
            coords = np.asarray(coords_raw, dtype=float)
        except (TypeError, ValueError):
            raise f.error("coordinates", "expected a list of [x, y] pairs") from None
        if coords.shape != (cost.shape[0], 2):
            raise f.error(
                "coordinates", f"expected {cost.shape[0]} pairs [x, y], got shape {coords.shape}"
            )
    try:
        return AtspInstance(cost, name=name, coordinates=coords, comment=comment, source=source)
    except InstanceError as exc:
        field_ = exc.field or "matrix"
        raise InstanceError(exc.message, field_, f.file) from None


def write_atsp(inst: AtspInstance) -> dict:
    c = inst.cost
    doc: dict[str, Any] = {}
    if inst.comment:
        doc["comment"] = inst.comment
    doc["matrix"] = c.astype(np.int64).tolist() if inst.integral else c.tolist()
    if inst.coordinates is not None:
        doc["coordinates"] = inst.coordinates.tolist()
    return doc


def summarize_atsp(inst: AtspInstance) -> str:
    c = inst.cost
    off = c[~np.eye(inst.n, dtype=bool)]
    ti = inst.satisfies_triangle_inequality
    lines = [
        f"cities: {inst.n}   arcs: {inst.n * (inst.n - 1)}   costs: {'integer' if inst.integral else 'real'}, "
        f"min {off.min():g}, median {np.median(off):g}, max {off.max():g}",
        f"asymmetry ||C-C'||/||C+C'||: {inst.asymmetry:.3f}   zero-cost arcs: {int((off == 0).sum())}   "
        f"directed triangle inequality: {'holds' if ti else f'violated (by up to {inst.triangle_violation:g})'}",
    ]
    if inst.source:
        lines.append(f"read from: {inst.source}")
    if inst.comment:
        lines.append(f"comment: {inst.comment}")
    if inst.coordinates is not None:
        lines.append("coordinates: yes (for pictures)")
    return "\n".join(lines)


# --------------------------------------------------------------------------------------------
# generator


def generate_atsp(
    seed: int | None = 0,
    *,
    n: int = 20,
    family: str = "wind",
    low: float = 1,
    high: float = 100,
    wind: float = 0.4,
    service: float = 10.0,
    side: float = 100.0,
    integer: bool = True,
) -> dict:
    r"""A seeded random ATSP instance document.

    Families
    --------
    ``uniform``
        Independent costs drawn uniformly from the integers (or reals) in ``[low, high]``; no
        triangle inequality in general.
    ``wind``
        Cities uniform in a ``side`` x ``side`` square; :math:`c_{ij} = \lVert v\rVert + w^\top v
        + s_j` with :math:`v = p_j - p_i`, a constant wind :math:`w` of norm ``wind`` < 1 and a
        service time :math:`s_j \in [0, \text{service}]` spent at the head city (like the
        reading-adjusted arc of SVPP). The function :math:`v\mapsto\lVert v\rVert + w^\top v` is
        sublinear, so the directed triangle inequality holds exactly for real costs; with
        ``integer: true`` costs are rounded up, which can break it by less than 1.
    """
    rng = np.random.default_rng(seed)
    if n < 2:
        raise InstanceError(f"n must be >= 2, got {n}", "n")
    from mobopt.core.limits import check_memory

    # ~200 bytes per arc: the YAML document's nested lists, the cost matrix and the exact model
    check_memory(
        200.0 * float(n) * float(n),
        f"an ATSP instance of n = {n:,} cities ({float(n) ** 2:.3g} arcs)",
        "n",
    )
    if family == "uniform":
        if integer:
            c = rng.integers(int(low), int(high) + 1, size=(n, n)).astype(float)
        else:
            c = rng.uniform(low, high, size=(n, n))
        coords = None
    elif family == "wind":
        if not 0 <= wind < 1:
            raise InstanceError(f"wind must be in [0, 1), got {wind}", "wind")
        p = rng.uniform(0, side, size=(n, 2))
        ang = rng.uniform(0, 2 * np.pi)
        w = wind * np.array([np.cos(ang), np.sin(ang)])
        s = rng.uniform(0, service, size=n)
        v = p[None, :, :] - p[:, None, :]
        c = np.linalg.norm(v, axis=2) + v @ w + s[None, :]
        if integer:
            c = np.ceil(c)
        coords = np.round(p, 3)
    else:
        raise InstanceError(f"family must be 'uniform' or 'wind', got {family!r}", "family")
    np.fill_diagonal(c, 0)
    doc: dict[str, Any] = {
        "problem": PROBLEM_ID,
        "name": f"atsp-{family}-n{n}-s{seed}",
        "seed": seed,
        "matrix": (c.astype(np.int64).tolist() if integer else np.round(c, 6).tolist()),
    }
    if coords is not None:
        doc["coordinates"] = coords.tolist()
    return doc
