r"""The probability that a bus picks an urgent message up at a stop (thesis ch. 7).

A bus arrives at a stop at the random time :math:`X` and stays for :math:`Y`; the message reaches
the stop at :math:`\tau` and must be picked up by the deadline :math:`\Delta`. The pick-up
succeeds when :math:`X \le \Delta` and :math:`X + Y \ge \tau`. This module computes that
probability (and its complement, without cancellation) exactly for Gaussian laws through the
bivariate normal CDF, and by one-dimensional quadrature for other laws; it also evaluates the
thesis's product formula. The problem's data layer (:mod:`mobopt.instances.target_selection`)
applies it to every candidate stop.
"""

from __future__ import annotations

import functools
import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from mobopt.core.lazy import lazy_import

integrate = lazy_import("scipy.integrate")
special = lazy_import("scipy.special")
stats = lazy_import("scipy.stats")


__all__ = ["Distribution", "FAMILIES", "bvn_cdf", "gaussian_delivery", "general_delivery"]

FAMILIES = ("normal", "lognormal", "gamma", "uniform")


@dataclass(frozen=True)
class Distribution:
    """A random time (s) given by its family, mean and standard deviation.

    ``normal`` is the thesis's choice; ``lognormal``, ``gamma`` and ``uniform`` are matched to
    the same mean and std (the first two need ``mean > 0``). ``std = 0`` is a fixed time.
    """

    mean: float
    std: float
    family: str = "normal"

    @property
    def deterministic(self) -> bool:
        return self.std == 0.0

    @property
    def gaussian(self) -> bool:
        return self.family == "normal" or self.deterministic

    def frozen(self):
        """The scipy.stats frozen distribution (``None`` for a fixed time)."""
        if self.deterministic:
            return None
        m, s = self.mean, self.std
        if self.family == "normal":
            return stats.norm(loc=m, scale=s)
        if self.family == "lognormal":
            s2 = math.log1p((s / m) ** 2)
            return stats.lognorm(s=math.sqrt(s2), scale=m * math.exp(-s2 / 2))
        if self.family == "gamma":
            return stats.gamma(a=(m / s) ** 2, scale=s * s / m)
        if self.family == "uniform":
            half = math.sqrt(3.0) * s
            return stats.uniform(loc=m - half, scale=2 * half)
        raise ValueError(f"unknown distribution family {self.family!r}")

    def cdf(self, t: float) -> float:
        """``P(V <= t)``."""
        d = self.frozen()
        return float(self.mean <= t) if d is None else float(d.cdf(t))

    def sf_incl(self, t: float) -> float:
        """``P(V >= t)`` (inclusive; equals the survival function for continuous laws)."""
        d = self.frozen()
        return float(self.mean >= t) if d is None else float(d.sf(t))

    def sample(self, rng: np.random.Generator, size) -> np.ndarray:
        if self.deterministic:
            return np.full(size, self.mean)
        if self.family == "normal":
            return rng.normal(self.mean, self.std, size)
        return np.asarray(self.frozen().rvs(size=size, random_state=rng), dtype=float)

    def to_dict(self) -> dict:
        out: dict[str, Any] = {"mean": self.mean, "std": self.std}
        if self.family != "normal":
            out["dist"] = self.family
        return out


def bvn_cdf(h, k, rho) -> np.ndarray:
    r"""Standard bivariate normal CDF :math:`\Phi_2(h, k; \rho) = \Pr(U \le h, V \le k)`.

    Vectorised, through Owen's T function (Owen 1956, eq. 3.1):
    :math:`\Phi_2 = \tfrac12\Phi(h) + \tfrac12\Phi(k) - T(h, a_h) - T(k, a_k) - b`,
    :math:`a_h = (k-\rho h)/(h\sqrt{1-\rho^2})`, :math:`a_k = (h-\rho k)/(k\sqrt{1-\rho^2})`,
    :math:`b = \tfrac12` when :math:`hk < 0` or (:math:`hk = 0`, :math:`h + k < 0`), else 0.
    When :math:`b = \tfrac12` the leading terms are rewritten as
    :math:`\tfrac12\Phi(\min) - \tfrac12\Phi(-\max)` so that small results keep their absolute
    accuracy (about 1e-17). ``scipy.special.owens_t`` is the Patefield–Tandy algorithm.

    References
    ----------
    .. [1] Owen, D. B. 1956. "Tables for Computing Bivariate Normal Probabilities." Annals of
       Mathematical Statistics 27 (4): 1075-1090. doi:10.1214/aoms/1177728074
    """
    h, k, rho = np.broadcast_arrays(
        np.asarray(h, float), np.asarray(k, float), np.asarray(rho, float)
    )
    h, k, rho = h.ravel(), k.ravel(), rho.ravel()
    out = np.zeros(h.shape)
    Phi = special.ndtr
    done = np.zeros(h.shape, bool)

    m = (h == -np.inf) | (k == -np.inf)
    done |= m  # out = 0
    m = ~done & (h == np.inf)
    out[m] = Phi(k[m])
    done |= m
    m = ~done & (k == np.inf)
    out[m] = Phi(h[m])
    done |= m
    m = ~done & (rho >= 1.0)
    out[m] = Phi(np.minimum(h[m], k[m]))
    done |= m
    m = ~done & (rho <= -1.0)
    out[m] = np.maximum(Phi(h[m]) - Phi(-k[m]), 0.0)
    done |= m
    m = ~done & (h == 0) & (k == 0)
    out[m] = 0.25 + np.arcsin(rho[m]) / (2 * np.pi)
    done |= m
    g = ~done
    if g.any():
        hh, kk, rr = h[g], k[g], rho[g]
        s = np.sqrt((1.0 - rr) * (1.0 + rr))
        with np.errstate(divide="ignore", invalid="ignore"):
            ah = np.where(hh != 0, (kk - rr * hh) / (hh * s), np.copysign(np.inf, kk))
            ak = np.where(kk != 0, (hh - rr * kk) / (kk * s), np.copysign(np.inf, hh))
        half = (hh * kk < 0) | ((hh * kk == 0) & (hh + kk < 0))
        lo, hi = np.minimum(hh, kk), np.maximum(hh, kk)
        base = np.where(half, 0.5 * Phi(lo) - 0.5 * Phi(-hi), 0.5 * Phi(hh) + 0.5 * Phi(kk))
        val = base - special.owens_t(hh, ah) - special.owens_t(kk, ak)
        out[g] = np.clip(val, 0.0, np.minimum(Phi(hh), Phi(kk)))
    return out


def _ndtr_diff(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """``Phi(hi) - Phi(lo)`` for ``lo <= hi`` without cancellation in the upper tail."""
    upper = lo > 0
    return np.where(
        upper, special.ndtr(-lo) - special.ndtr(-hi), special.ndtr(hi) - special.ndtr(lo)
    )


def gaussian_delivery(
    mx, sx, my, sy, tau, delta, model: str = "exact"
) -> tuple[np.ndarray, np.ndarray]:
    r"""Delivery probability and failure probability ``(p, q)`` for Gaussian arrival and stop.

    Vectorised over stops. Zero standard deviations (fixed times) are handled exactly. Stops
    with :math:`\tau > \Delta` get ``p = 0, q = 1``.
    """
    mx, sx, my, sy, tau = (
        np.asarray(a, float).ravel() for a in np.broadcast_arrays(mx, sx, my, sy, tau)
    )
    D = float(delta)
    n = mx.size
    p, q = np.zeros(n), np.ones(n)
    ok = tau <= D
    F = special.ndtr

    def cdf(t, mu, s):  # P(V <= t) with fixed times as steps
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(s > 0, F((t - mu) / np.where(s > 0, s, 1.0)), (mu <= t).astype(float))

    def sfi(t, mu, s):  # P(V >= t)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(s > 0, F((mu - t) / np.where(s > 0, s, 1.0)), (mu >= t).astype(float))

    if model == "thesis":
        mz, sz = mx + my, np.hypot(sx, sy)
        fx_tau, sx_tau = cdf(tau, mx, sx), sfi(tau, mx, sx)
        fx_d, sx_d = cdf(D, mx, sx), sfi(D, mx, sx)
        fz_tau, sz_tau = cdf(tau, mz, sz), sfi(tau, mz, sz)
        pt = fx_tau * sz_tau + fx_d * sx_tau
        # 1 - P written as a sum of products (no cancellation): F_X(t)F_Z(t) + S_X(t)S_X(D)
        qt = fx_tau * fz_tau + sx_tau * sx_d
        p[ok], q[ok] = np.clip(pt[ok], 0, 1), np.clip(qt[ok], 0, 1)
        return p, q
    if model != "exact":
        raise ValueError(f"unknown probability model {model!r}")

    both = ok & (sx > 0) & (sy > 0)
    if both.any():
        i = both
        sz = np.hypot(sx[i], sy[i])
        rho = sx[i] / sz
        h = (D - mx[i]) / sx[i]
        k = (tau[i] - mx[i] - my[i]) / sz
        p[i] = bvn_cdf(h, -k, -rho)
        q[i] = F(-h) + bvn_cdf(h, k, rho)
    xonly = ok & (sx > 0) & (sy == 0)  # fixed stop duration: tau - my <= X <= D
    if xonly.any():
        i = xonly
        h = (D - mx[i]) / sx[i]
        a = (tau[i] - my[i] - mx[i]) / sx[i]
        p[i] = np.where(a < h, _ndtr_diff(np.minimum(a, h), h), 0.0)
        q[i] = F(-h) + F(np.minimum(a, h))
    yonly = ok & (sx == 0) & (sy > 0)  # fixed arrival: bus there by D and stays until tau
    if yonly.any():
        i = yonly
        arrives = mx[i] <= D
        t = (my[i] - (tau[i] - mx[i])) / sy[i]
        p[i] = np.where(arrives, F(t), 0.0)
        q[i] = np.where(arrives, F(-t), 1.0)
    fixed = ok & (sx == 0) & (sy == 0)
    if fixed.any():
        i = fixed
        good = (mx[i] <= D) & (mx[i] + my[i] >= tau[i])
        p[i] = good.astype(float)
        q[i] = 1.0 - p[i]
    return np.clip(p, 0, 1), np.clip(q, 0, 1)


_BREAK_QUANTILES = np.array(
    [1e-12, 1e-8, 1e-5, 1e-3, 0.02, 0.16, 0.5, 0.84, 0.98, 0.999, 1 - 1e-5, 1 - 1e-8, 1 - 1e-12]
)


@functools.cache
def _gauss_legendre(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights of the n-point Gauss-Legendre rule (computed on first use)."""
    return np.polynomial.legendre.leggauss(n)


def _quad(f, a: float, b: float, points: Sequence[float] = ()) -> float:
    """Integral of a vectorised ``f`` over [a, b], piece by piece between the break points.

    Each piece gets 32- and 64-point Gauss-Legendre rules; where they disagree by more than
    1e-13 (absolute) the piece is redone by adaptive quadrature.
    """
    if b <= a:
        return 0.0
    pts = np.array([a, *sorted({float(t) for t in points if a < t < b and math.isfinite(t)}), b])
    lo, hi = pts[:-1], pts[1:]
    keep = hi > lo
    lo, hi = lo[keep], hi[keep]
    mid, half = (lo + hi) / 2, (hi - lo) / 2
    est = []
    for n in (32, 64):
        x, w = _gauss_legendre(n)
        u = mid[:, None] + half[:, None] * x[None, :]
        est.append((np.asarray(f(u.ravel()), float).reshape(u.shape) * w).sum(axis=1) * half)
    total = 0.0
    for j in range(lo.size):
        if abs(est[0][j] - est[1][j]) <= 1e-13:
            total += float(est[1][j])
        else:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", integrate.IntegrationWarning)
                total += integrate.quad(
                    lambda t: float(f(np.array([t]))[0]),
                    float(lo[j]),
                    float(hi[j]),
                    epsabs=1e-16,
                    epsrel=1e-11,
                    limit=200,
                )[0]
    return float(total)


def general_delivery(
    X: Distribution, Y: Distribution, tau: float, delta: float, model: str = "exact"
) -> tuple[float, float]:
    r"""``(p, q)`` for arbitrary arrival and stop laws, by one-dimensional quadrature.

    Exact: :math:`p = \int_0^{F_X(\Delta)} \bar F_Y(\tau - F_X^{-1}(u))\,du` and
    :math:`q = \bar F_X(\Delta) + \int_0^{F_X(\Delta)} F_Y(\tau - F_X^{-1}(u))\,du`
    (substituting :math:`u = F_X(x)` keeps the range finite and the integrand in [0, 1]).
    Thesis: the same three CDFs as the Gaussian case, with :math:`F_Z` by the same quadrature.
    """
    if tau > delta:
        return 0.0, 1.0
    dx, dy = X.frozen(), Y.frozen()

    def conv_cdf(t: float) -> float:  # F_Z(t) = P(X + Y <= t)
        if dx is None:
            return Y.cdf(t - X.mean)
        if dy is None:
            return X.cdf(t - Y.mean)
        return _quad(
            lambda u: dy.cdf(t - dx.ppf(u)),
            0.0,
            1.0,
            [float(dx.cdf(t - y)) for y in dy.ppf(_BREAK_QUANTILES)],
        )

    if model == "thesis":
        fx_t, fx_d, fz_t = X.cdf(tau), X.cdf(delta), conv_cdf(tau)
        sx_t, sx_d = X.sf_incl(tau), X.sf_incl(delta)
        p = fx_t * (1.0 - fz_t) + fx_d * sx_t
        q = fx_t * fz_t + sx_t * sx_d
        return min(max(p, 0.0), 1.0), min(max(q, 0.0), 1.0)
    if model != "exact":
        raise ValueError(f"unknown probability model {model!r}")
    if dx is None:
        if X.mean > delta:
            return 0.0, 1.0
        p = Y.sf_incl(tau - X.mean)
        return p, (Y.cdf(tau - X.mean) if dy is not None else 1.0 - p)
    if dy is None:
        lo = tau - Y.mean
        fd = float(dx.cdf(delta))
        if lo >= delta:
            return 0.0, 1.0
        p = max(fd - float(dx.cdf(lo)), 0.0)
        return p, float(dx.sf(delta)) + float(dx.cdf(lo))
    fd = float(dx.cdf(delta))
    # the integrand steps where tau - x crosses the bulk of Y: break the range at the images of
    # Y's quantiles so that adaptive quadrature sees every step
    kink = [float(dx.cdf(tau - y)) for y in dy.ppf(_BREAK_QUANTILES)]
    p = _quad(lambda u: dy.sf(tau - dx.ppf(u)), 0.0, fd, kink)
    q = float(dx.sf(delta)) + _quad(lambda u: dy.cdf(tau - dx.ppf(u)), 0.0, fd, kink)
    return min(max(p, 0.0), 1.0), min(max(q, 0.0), 1.0)
