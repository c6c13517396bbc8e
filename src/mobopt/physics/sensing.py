r"""The receiving-probability model of the sink-tracking chapter (thesis ch. 3, eqs. 5-7 and 25).

A sensor at distance :math:`d` from the mobile sink hears it with probability :math:`C(d)`, a
non-increasing function that is 1 at the sensor, 0 beyond the sensing range :math:`d_0`, and
piecewise linear through the three points :math:`(0, 1)`, :math:`(a, a/d_0)` and :math:`(d_0, 0)`
with a break at :math:`0 < a < d_0` (eq. 7):

.. math::

   C(d) = \begin{cases}
     (1/d_0 - 1/a)\,d + 1, & 0 \le d \le a,\\
     \dfrac{a}{d_0(a-d_0)}\,d - \dfrac{a}{a-d_0}, & a < d \le d_0,\\
     0, & d > d_0 .
   \end{cases}

As :math:`a \to d_0` the second piece becomes vertical and :math:`C` tends to the binary disc
model (eq. 6). The "uncertain" model of eq. 25 is what a sensor actually reports in the
simulations, :math:`C(d) + \eta\sin(\xi d) + v` with white noise :math:`v`; mobopt applies the
sine term and the noise only inside the sensing disc (a node farther than :math:`d_0` does not
detect the sink and reports nothing) and clips the reading to [0, 1] unless asked not to.

Everything here works elementwise on numpy arrays.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "check_sensing",
    "receive_probability",
    "receive_slope",
    "receive_gradient",
    "receive_probability_uncertain",
]


def check_sensing(d0: float, a: float) -> None:
    """Raise ``ValueError`` unless ``0 < a < d0`` (both finite)."""
    if not (np.isfinite(d0) and np.isfinite(a)):
        raise ValueError(f"d0 and a must be finite, got d0={d0!r}, a={a!r}")
    if not 0.0 < a < d0:
        raise ValueError(f"the break point must satisfy 0 < a < d0, got a={a!r}, d0={d0!r}")


def receive_probability(d, d0: float, a: float):
    r"""C(d) of eq. 7: 1 at ``d = 0``, ``a/d0`` at ``d = a``, 0 from ``d0`` on (elementwise).

    Parameters
    ----------
    d : float or array
        Distances (>= 0; negative values are treated as their absolute value).
    d0 : float
        Sensing range (> a).
    a : float
        Break point of the two linear pieces (0 < a < d0).
    """
    check_sensing(d0, a)
    d = np.abs(np.asarray(d, dtype=float))
    near = (1.0 / d0 - 1.0 / a) * d + 1.0
    far = a / (d0 * (a - d0)) * d - a / (a - d0)
    out = np.where(d <= a, near, np.where(d <= d0, far, 0.0))
    return out if out.ndim else float(out)


def receive_slope(d, d0: float, a: float):
    r"""dC/dd: ``1/d0 - 1/a`` on [0, a], ``a / (d0 (a - d0))`` on (a, d0], 0 beyond (both < 0).

    At the kinks the one-sided slope of the piece that contains the point is returned (the left
    piece at ``d = a``, the middle piece at ``d = d0``), so the slope is that of the closed piece
    :func:`receive_probability` evaluates there.
    """
    check_sensing(d0, a)
    d = np.abs(np.asarray(d, dtype=float))
    out = np.where(d <= a, 1.0 / d0 - 1.0 / a, np.where(d <= d0, a / (d0 * (a - d0)), 0.0))
    return out if out.ndim else float(out)


def receive_gradient(point, nodes, d0: float, a: float):
    r"""Gradient of :math:`C(\lVert p - p_i\rVert)` with respect to the sink position ``p``.

    ``point`` is ``(2,)``, ``nodes`` is ``(k, 2)``; returns ``(C (k,), grad (k, 2))`` with
    :math:`\nabla_p C_i = C'(d_i)\,(p - p_i)/d_i` (0 at ``d_i = 0``, where C has a cone tip and
    no gradient).
    """
    p = np.asarray(point, dtype=float)
    q = np.asarray(nodes, dtype=float).reshape(-1, 2)
    diff = p[None, :] - q
    d = np.hypot(diff[:, 0], diff[:, 1])
    c = np.atleast_1d(receive_probability(d, d0, a))
    slope = np.atleast_1d(receive_slope(d, d0, a))
    with np.errstate(invalid="ignore", divide="ignore"):
        unit = np.where(d[:, None] > 0, diff / np.where(d > 0, d, 1.0)[:, None], 0.0)
    return c, slope[:, None] * unit


def receive_probability_uncertain(
    d,
    d0: float,
    a: float,
    *,
    eta: float = 0.05,
    xi: float = 10.0,
    noise_std: float = 0.0,
    rng: np.random.Generator | None = None,
    clip: bool = True,
):
    r"""A sensor's report under eq. 25: :math:`C(d) + \eta\sin(\xi d) + v` inside the sensing disc.

    ``v`` is white Gaussian noise of standard deviation ``noise_std`` (the thesis's covariance
    0.01 is ``noise_std = 0.1``) drawn from ``rng``. Outside the disc (``d > d0``) the report is
    exactly 0. With ``clip`` the report is clipped to [0, 1] (a probability).
    """
    if eta < 0 or noise_std < 0:
        raise ValueError("eta and noise_std must be >= 0")
    d = np.abs(np.asarray(d, dtype=float))
    y = np.asarray(receive_probability(d, d0, a), dtype=float) + eta * np.sin(xi * d)
    if noise_std > 0:
        if rng is None:
            raise ValueError("noise_std > 0 needs an rng")
        y = y + rng.normal(0.0, noise_std, size=d.shape)
    y = np.where(d <= d0, y, 0.0)
    if clip:
        y = np.clip(y, 0.0, 1.0)
    return y if y.ndim else float(y)
