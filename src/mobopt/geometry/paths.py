r"""Paths as lists of pieces (:class:`~mobopt.geometry.segments.Line` | :class:`~mobopt.geometry.arcs.Arc`).

A path is smooth (the *heading constraint* of a viable path) when at every junction the end
point of a piece equals the start point of the next and so does the heading:

.. math:: |e_k - b_{k+1}| \le \mathrm{tol},\qquad \delta(\psi^{\mathrm{end}}_k, \psi^{\mathrm{start}}_{k+1}) \le \mathrm{angle\_tol},

with :math:`\delta` the circular angle difference. A closed path also checks the junction from
the last piece back to the first.

JSON form of a piece (angles in radians, sweep signed, loops allowed)::

    {"type": "line", "from": [x, y], "to": [x, y]}
    {"type": "arc", "center": [x, y], "radius": r, "start_angle": a, "sweep": s}
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from mobopt.geometry.arcs import Arc
from mobopt.geometry.primitives import EPS, angle_diff
from mobopt.geometry.segments import Line

__all__ = [
    "Piece",
    "path_length",
    "heading_gaps",
    "is_smooth",
    "piece_to_json",
    "piece_from_json",
    "path_to_json",
    "path_from_json",
    "path_scale",
]

Piece = Line | Arc


def path_length(pieces: Sequence[Piece]) -> float:
    r"""Total length :math:`\sum_k \ell_k` (lines :math:`|b-a|`, arcs :math:`r|\Delta|`)."""
    return float(sum(p.length for p in pieces))


def path_scale(pieces: Sequence[Piece]) -> float:
    r"""Size of a path for default tolerances: :math:`\max(1, |\text{coordinates}|, r)`."""
    m = 1.0
    for p in pieces:
        if isinstance(p, Line):
            m = max(m, *map(abs, p.start), *map(abs, p.end))
        else:
            m = max(m, *map(abs, p.center), p.radius + max(map(abs, p.center)))
    return m


def _has_heading(p: Piece) -> bool:
    return p.length > 0 and math.isfinite(p.start_heading)


def heading_gaps(pieces: Sequence[Piece], closed: bool = False) -> list[tuple[float, float]]:
    r"""Position and heading mismatch at every junction.

    Returns ``[(|e_k - b_{k+1}|, delta(psi_end_k, psi_start_{k+1})), ...]`` for
    :math:`k = 0 \dots K-2`, plus the closing junction (last → first) if ``closed``. Degenerate
    pieces (zero length: they have no heading) are skipped before pairing, so a junction is
    measured between the neighbouring pieces that do have a heading.
    """
    ps = [p for p in pieces if _has_heading(p)]
    out = []
    pairs = list(zip(ps[:-1], ps[1:]))
    if closed and ps:
        pairs.append((ps[-1], ps[0]))
    for a, b in pairs:
        e, s = a.end_point, b.start_point
        out.append(
            (math.hypot(e[0] - s[0], e[1] - s[1]), angle_diff(a.end_heading, b.start_heading))
        )
    return out


def is_smooth(
    pieces: Sequence[Piece],
    tol: float | None = None,
    closed: bool = False,
    angle_tol: float | None = None,
) -> bool:
    r"""Whether every junction's gaps are within tolerance.

    Defaults: ``tol = 1e3 * EPS * scale`` (positions; the graph merges tangent points closer than
    ``EPS * scale``) and ``angle_tol = 1e-6`` rad.
    """
    if tol is None:
        tol = 1e3 * EPS * path_scale(pieces)
    if angle_tol is None:
        angle_tol = 1e-6
    return all(dp <= tol and dh <= angle_tol for dp, dh in heading_gaps(pieces, closed=closed))


def piece_to_json(piece: Piece) -> dict[str, Any]:
    r"""A piece as a JSON-ready dict (see the module docstring for the format)."""
    if isinstance(piece, Line):
        return {
            "type": "line",
            "from": [piece.start[0], piece.start[1]],
            "to": [piece.end[0], piece.end[1]],
        }
    if isinstance(piece, Arc):
        return {
            "type": "arc",
            "center": [piece.center[0], piece.center[1]],
            "radius": piece.radius,
            "start_angle": piece.start_angle,
            "sweep": piece.sweep,
        }
    raise TypeError(f"not a path piece: {piece!r}")


def _where(index):
    return "piece" if index is None else f"piece {index}"


def _num(d, key, index):
    if key not in d:
        raise ValueError(f"{_where(index)}: missing field {key!r}")
    v = d[key]
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise ValueError(f"{_where(index)}: field {key!r} must be a number, got {v!r}")
    v = float(v)
    if not math.isfinite(v):
        raise ValueError(f"{_where(index)}: field {key!r} must be finite, got {v!r}")
    return v


def _pt(d, key, index):
    if key not in d:
        raise ValueError(f"{_where(index)}: missing field {key!r}")
    v = d[key]
    if not isinstance(v, (list, tuple)) or len(v) != 2:
        raise ValueError(f"{_where(index)}: field {key!r} must be [x, y], got {v!r}")
    return (_num({key: v[0]}, key, index), _num({key: v[1]}, key, index))


def piece_from_json(d: Mapping[str, Any], index: int | None = None) -> Piece:
    r"""Parse one piece; raise ``ValueError`` naming the piece index (if given) and the field."""
    if not isinstance(d, Mapping):
        raise ValueError(f"{_where(index)}: expected an object, got {type(d).__name__}")
    kind = d.get("type")
    if kind == "line":
        allowed = {"type", "from", "to"}
        extra = set(d) - allowed
        if extra:
            raise ValueError(f"{_where(index)}: unknown field(s) {sorted(extra)} for a line")
        return Line(_pt(d, "from", index), _pt(d, "to", index))
    if kind == "arc":
        allowed = {"type", "center", "radius", "start_angle", "sweep"}
        extra = set(d) - allowed
        if extra:
            raise ValueError(f"{_where(index)}: unknown field(s) {sorted(extra)} for an arc")
        c = _pt(d, "center", index)
        r = _num(d, "radius", index)
        if r < 0:
            raise ValueError(f"{_where(index)}: field 'radius' must be >= 0, got {r!r}")
        return Arc(c, r, _num(d, "start_angle", index), _num(d, "sweep", index))
    raise ValueError(f"{_where(index)}: field 'type' must be 'line' or 'arc', got {kind!r}")


def path_to_json(pieces: Sequence[Piece]) -> list[dict[str, Any]]:
    r"""A path as a list of piece dicts."""
    return [piece_to_json(p) for p in pieces]


def path_from_json(data: Sequence[Mapping[str, Any]]) -> list[Piece]:
    r"""Parse a list of piece dicts (``ValueError`` names the bad piece's index and field)."""
    if (
        isinstance(data, Mapping)
        or isinstance(data, (str, bytes))
        or not isinstance(data, Sequence)
    ):
        raise ValueError(f"a path must be a list of pieces, got {type(data).__name__}")
    return [piece_from_json(d, i) for i, d in enumerate(data)]
