r"""Straight pieces of a path: the :class:`Line` segment.

A line piece from :math:`a` to :math:`b` has length :math:`|b-a|` and the constant heading
:math:`\operatorname{atan2}(b_y-a_y, b_x-a_x)`; a zero-length line has no heading (NaN).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from mobopt.geometry.primitives import Point, as_point, wrap_angle

__all__ = ["Line"]


@dataclass(frozen=True)
class Line:
    r"""A straight segment travelled from ``start`` to ``end``.

    Parameters
    ----------
    start, end : (float, float)
    """

    start: Point
    end: Point

    def __post_init__(self):
        s, e = as_point(self.start), as_point(self.end)
        if not all(math.isfinite(v) for v in s + e):
            raise ValueError(f"Line end points must be finite, got {s}, {e}")
        object.__setattr__(self, "start", s)
        object.__setattr__(self, "end", e)

    @property
    def length(self) -> float:
        r""":math:`|b - a|`."""
        return math.hypot(self.end[0] - self.start[0], self.end[1] - self.start[1])

    @property
    def heading(self) -> float:
        r""":math:`\operatorname{atan2}(b_y - a_y, b_x - a_x)` in :math:`[0, 2\pi)`; NaN if the line has zero length."""
        dx, dy = self.end[0] - self.start[0], self.end[1] - self.start[1]
        if dx == 0.0 and dy == 0.0:
            return float("nan")
        return wrap_angle(math.atan2(dy, dx))

    @property
    def start_point(self) -> Point:
        return self.start

    @property
    def end_point(self) -> Point:
        return self.end

    @property
    def start_heading(self) -> float:
        return self.heading

    @property
    def end_heading(self) -> float:
        return self.heading

    def reversed(self) -> Line:
        return Line(self.end, self.start)
