r"""Points, angles and poses: the vocabulary of the geometry layer.

Conventions used throughout :mod:`mobopt.geometry`:

* angles are in radians; a *polar angle* of a point :math:`p` on a circle of centre :math:`c`
  is :math:`\operatorname{atan2}(p_y - c_y,\; p_x - c_x)`;
* a *direction* :math:`s` of travel on a circle is :math:`+1` for counter-clockwise (a left turn)
  and :math:`-1` for clockwise (a right turn);
* a *heading* is the angle of the velocity vector.

On a circle of centre :math:`c` travelled in direction :math:`s`, the point at polar angle
:math:`\varphi` moves with heading

.. math:: \psi = \varphi + s\,\frac{\pi}{2},

because the velocity is the radius vector :math:`(\cos\varphi, \sin\varphi)` turned by
:math:`s\cdot 90^\circ`.

Tolerances are explicit. :data:`EPS` is a *relative* tolerance; a length tolerance is
``EPS * scale`` where ``scale`` is the size of the configuration (see :func:`length_tol`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

__all__ = [
    "EPS",
    "TWO_PI",
    "Point",
    "wrap_angle",
    "angle_diff",
    "Pose",
    "heading_on_circle",
    "angle_of",
    "point_on_circle",
    "length_tol",
    "normal",
    "as_point",
]

#: Relative tolerance of the geometry layer (multiply by the configuration's scale).
EPS = 1e-9
TWO_PI = 2.0 * math.pi

Point = tuple[float, float]


def as_point(p) -> Point:
    r"""Return ``p`` as a tuple of two Python floats (raises ``ValueError`` otherwise)."""
    try:
        x, y = p
        out = (float(x), float(y))
    except (TypeError, ValueError):
        raise ValueError(f"expected a point (x, y), got {p!r}") from None
    return out


def wrap_angle(a):
    r"""Wrap an angle to :math:`[0, 2\pi)`.

    Parameters
    ----------
    a : float or array_like
        Angle(s) in radians.

    Returns
    -------
    float or numpy.ndarray
        :math:`a \bmod 2\pi`, guaranteed to be strictly below :math:`2\pi` (a value that rounds
        up to :math:`2\pi` in floating point is mapped to 0).
    """
    w = np.mod(a, TWO_PI)
    w = np.where(w >= TWO_PI, 0.0, w)
    if np.ndim(w) == 0:
        return float(w)
    return w


def angle_diff(a, b):
    r"""Absolute difference of two angles on the circle, in :math:`[0, \pi]`.

    .. math:: \delta(a, b) = \min\bigl(w,\; 2\pi - w\bigr),\quad w = (a - b) \bmod 2\pi .
    """
    w = np.mod(np.asarray(a, dtype=float) - np.asarray(b, dtype=float), TWO_PI)
    d = np.minimum(w, TWO_PI - w)
    if np.ndim(d) == 0:
        return float(d)
    return d


@dataclass(frozen=True)
class Pose:
    r"""A configuration of a Dubins car: position :math:`(x, y)` and heading (radians).

    The heading is stored as given (not wrapped); compare headings with :func:`angle_diff`.
    """

    x: float
    y: float
    heading: float

    @property
    def point(self) -> Point:
        r"""The position :math:`(x, y)`."""
        return (float(self.x), float(self.y))

    @property
    def direction(self) -> Point:
        r"""Unit velocity :math:`(\cos\psi, \sin\psi)`."""
        return (math.cos(self.heading), math.sin(self.heading))


def heading_on_circle(center, angle, s):
    r"""Heading of travel at polar ``angle`` on a circle traversed in direction ``s``.

    .. math:: \psi = \varphi + s\,\frac{\pi}{2}\pmod{2\pi}

    Parameters
    ----------
    center : (float, float)
        Centre of the circle (kept for symmetry of the call; the heading does not depend on it).
    angle : float or array_like
        Polar angle :math:`\varphi` of the point, seen from ``center``.
    s : {+1, -1}
        Direction: +1 counter-clockwise, -1 clockwise.

    Returns
    -------
    float or numpy.ndarray
        The heading wrapped to :math:`[0, 2\pi)`.
    """
    if s not in (1, -1):
        raise ValueError(f"direction s must be +1 or -1, got {s!r}")
    return wrap_angle(np.asarray(angle, dtype=float) + s * (math.pi / 2.0))


def angle_of(center, point):
    r"""Polar angle of ``point`` seen from ``center``: :math:`\operatorname{atan2}(\Delta y, \Delta x)`.

    Returns a value in :math:`[0, 2\pi)`; ``point == center`` gives 0.
    Accepts arrays of shape ``(..., 2)`` (broadcast).
    """
    c = np.asarray(center, dtype=float)
    p = np.asarray(point, dtype=float)
    d = p - c
    return wrap_angle(np.arctan2(d[..., 1], d[..., 0]))


def point_on_circle(center, radius, angle):
    r"""The point :math:`c + r(\cos\varphi, \sin\varphi)` (broadcasts over arrays of angles)."""
    c = np.asarray(center, dtype=float)
    a = np.asarray(angle, dtype=float)
    out = c + np.asarray(radius, dtype=float)[..., None] * np.stack([np.cos(a), np.sin(a)], axis=-1)
    if out.ndim == 1:
        return (float(out[0]), float(out[1]))
    return out


def normal(v):
    r"""The vector turned by :math:`+90^\circ`: :math:`n(v) = (-v_y, v_x)` (broadcasts)."""
    v = np.asarray(v, dtype=float)
    return np.stack([-v[..., 1], v[..., 0]], axis=-1)


def length_tol(tol, *scales: Iterable[float] | float) -> float:
    r"""A length tolerance: ``tol`` if given, else ``EPS * max(1, |scales|)``.

    ``scales`` are coordinates or lengths of the configuration (numbers or arrays); the
    default makes the tolerance relative to the size of the problem.
    """
    if tol is not None:
        tol = float(tol)
        if not tol >= 0.0:
            raise ValueError(f"tol must be >= 0, got {tol}")
        return tol
    m = 1.0
    for s in scales:
        a = np.abs(np.asarray(s, dtype=float))
        if a.size:
            fin = a[np.isfinite(a)]
            if fin.size:
                m = max(m, float(fin.max()))
    return EPS * m
