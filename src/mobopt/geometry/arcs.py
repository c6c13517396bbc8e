r"""Arcs of circles: signed sweeps, lengths, the :class:`Arc` piece and the reading rule.

An arc on a circle of centre :math:`c` and radius :math:`r` starts at polar angle :math:`\alpha`
and turns by a signed *sweep* :math:`\Delta` (positive counter-clockwise). Its direction is
:math:`s = \operatorname{sign}\Delta`, its length :math:`r|\Delta|`. Loops are allowed:
:math:`|\Delta|` may exceed :math:`2\pi` (a sink circling a sensor while it reads).

From polar angle :math:`\alpha` to :math:`\beta` in direction :math:`s` the sweep is

.. math:: \Delta(\alpha, \beta, s) = s\,\bigl((s(\beta - \alpha)) \bmod 2\pi\bigr)
          \in s\cdot[0, 2\pi),

i.e. the shortest turn *in that direction* (0 when the angles are equal, never a full loop).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mobopt.geometry.primitives import EPS, TWO_PI, Point, as_point, heading_on_circle, wrap_angle

__all__ = ["arc_sweep", "arc_length", "Arc", "reading_arc_length"]


def arc_sweep(alpha, beta, s):
    r"""Signed sweep from polar angle ``alpha`` to ``beta`` travelling in direction ``s``.

    .. math:: \Delta = s\,\bigl((s(\beta-\alpha)) \bmod 2\pi\bigr)

    Parameters
    ----------
    alpha, beta : float or array_like
        Polar angles (radians, any range).
    s : {+1, -1}
        Direction of travel.

    Returns
    -------
    float or numpy.ndarray
        The sweep, in :math:`[0, 2\pi)` for ``s = +1`` and :math:`(-2\pi, 0]` for ``s = -1``.
        Equal angles (mod :math:`2\pi`) give 0.
    """
    if s not in (1, -1):
        raise ValueError(f"direction s must be +1 or -1, got {s!r}")
    w = wrap_angle(s * (np.asarray(beta, dtype=float) - np.asarray(alpha, dtype=float)))
    out = s * np.asarray(w, dtype=float)
    if np.ndim(out) == 0:
        return float(out) + 0.0  # + 0.0 turns -0.0 into 0.0
    return out + 0.0


def arc_length(alpha, beta, s, r):
    r"""Length of the arc from ``alpha`` to ``beta`` in direction ``s`` on a circle of radius ``r``.

    .. math:: \ell = r\,\bigl|\Delta(\alpha, \beta, s)\bigr| = r\,\bigl((s(\beta-\alpha)) \bmod 2\pi\bigr)
    """
    if np.any(np.asarray(r) < 0):
        raise ValueError(f"radius must be >= 0, got {r!r}")
    out = np.asarray(r, dtype=float) * np.abs(arc_sweep(alpha, beta, s))
    if np.ndim(out) == 0:
        return float(out)
    return out


def reading_arc_length(arc_len, ell, r):
    r"""The thesis's reading rule: add whole loops until the arc covers the reading length.

    A sink reads sensor :math:`i` only while it rides the visiting circle (radius :math:`r`). If
    the route gives an arc of length :math:`a` but reading needs :math:`\ell`, the sink circles
    :math:`m` extra times:

    .. math:: a' = a + 2\pi r\,\max\Bigl(0, \Bigl\lceil \frac{\ell - a}{2\pi r} \Bigr\rceil\Bigr),

    the least :math:`a + 2\pi r m \ge \ell`, :math:`m \in \mathbb{Z}_{\ge 0}`. The quotient is
    compared with a relative tolerance :data:`~mobopt.geometry.primitives.EPS`, so that an
    :math:`\ell` that is an exact multiple above :math:`a` (up to rounding) does not add a
    spurious extra loop.

    Parameters
    ----------
    arc_len : float
        Arc length :math:`a \ge 0` given by the route.
    ell : float
        Required reading length :math:`\ell \ge 0`.
    r : float
        Circle radius; must be > 0 whenever a loop is needed.

    Returns
    -------
    float
        The adjusted arc length :math:`a'`.
    """
    a = float(arc_len)
    ell = float(ell)
    if a < 0 or ell < 0 or not (math.isfinite(a) and math.isfinite(ell)):
        raise ValueError(f"arc_len and ell must be finite and >= 0, got {arc_len!r}, {ell!r}")
    if ell <= a:
        return a
    r = float(r)
    if not r > 0:
        raise ValueError(f"a loop is needed (ell > arc) but the radius is {r!r}")
    loop = TWO_PI * r
    x = (ell - a) / loop
    slack = EPS * max(1.0, ell / loop, a / loop)
    m = max(0, math.ceil(x - slack))
    return a + loop * m


@dataclass(frozen=True)
class Arc:
    r"""An arc piece: centre, radius, start polar angle and signed sweep (loops allowed).

    Parameters
    ----------
    center : (float, float)
    radius : float
        :math:`r \ge 0`.
    start_angle : float
        Polar angle :math:`\alpha` of the start point.
    sweep : float
        Signed turn :math:`\Delta` (> 0 counter-clockwise); :math:`|\Delta| > 2\pi` is a loop.

    Notes
    -----
    Start point :math:`c + r(\cos\alpha, \sin\alpha)`, end point at :math:`\alpha + \Delta`,
    headings :math:`\alpha + s\pi/2` and :math:`\alpha + \Delta + s\pi/2` with
    :math:`s = \operatorname{sign}\Delta`. A zero sweep has no direction; its headings are NaN.
    """

    center: Point
    radius: float
    start_angle: float
    sweep: float

    def __post_init__(self):
        object.__setattr__(self, "center", as_point(self.center))
        for name in ("radius", "start_angle", "sweep"):
            v = float(getattr(self, name))
            if not math.isfinite(v):
                raise ValueError(f"Arc.{name} must be finite, got {v!r}")
            object.__setattr__(self, name, v)
        if self.radius < 0:
            raise ValueError(f"Arc.radius must be >= 0, got {self.radius!r}")

    @property
    def direction(self) -> int:
        r""":math:`\operatorname{sign}\Delta`: +1, -1, or 0 for a zero sweep."""
        return (self.sweep > 0) - (self.sweep < 0)

    @property
    def length(self) -> float:
        r""":math:`r|\Delta|`."""
        return self.radius * abs(self.sweep)

    @property
    def end_angle(self) -> float:
        r""":math:`(\alpha + \Delta) \bmod 2\pi`."""
        return wrap_angle(self.start_angle + self.sweep)

    def point_at(self, angle: float) -> Point:
        r"""The point of the arc's circle at polar ``angle``."""
        cx, cy = self.center
        return (cx + self.radius * math.cos(angle), cy + self.radius * math.sin(angle))

    @property
    def start_point(self) -> Point:
        return self.point_at(self.start_angle)

    @property
    def end_point(self) -> Point:
        return self.point_at(self.start_angle + self.sweep)

    @property
    def start_heading(self) -> float:
        r"""Heading at the start, :math:`\alpha + s\pi/2` wrapped to :math:`[0, 2\pi)` (NaN if s = 0)."""
        s = self.direction
        return float("nan") if s == 0 else heading_on_circle(self.center, self.start_angle, s)

    @property
    def end_heading(self) -> float:
        s = self.direction
        return (
            float("nan")
            if s == 0
            else heading_on_circle(self.center, self.start_angle + self.sweep, s)
        )

    def reversed(self) -> Arc:
        r"""The same arc travelled backwards."""
        return Arc(self.center, self.radius, self.start_angle + self.sweep, -self.sweep)
