r"""Exact finite-size success probability of basis pursuit with a Gaussian measurement matrix.

Let :math:`A\in\mathbb R^{M\times N}` have i.i.d. centred Gaussian entries and let
:math:`x\in\mathbb R^N` have :math:`k` nonzeros. Basis pursuit
:math:`\min\lVert s\rVert_1\ \text{s.t.}\ As=Ax` returns :math:`x` (as its unique solution) exactly
when the null space of :math:`A` meets the descent cone
:math:`D=D(\lVert\cdot\rVert_1,x)=\operatorname{cone}\{s-x:\lVert s\rVert_1\le\lVert x\rVert_1\}`
only at 0. The null space is a uniformly random subspace of dimension :math:`N-M`, so by the
spherical Crofton formula

.. math::

   P_{\mathrm{succ}}(N,M,k) = 1 - 2\sum_{i\ge0} v_{M+1+2i}(D),

where :math:`v_0,\dots,v_N` are the conic intrinsic volumes of :math:`D`. The probability depends on
the support and the signs of :math:`x` only through :math:`k` (and not at all on the magnitudes).
:math:`D` is the tangent cone of the cross-polytope :math:`C^N` at the :math:`(k-1)`-face
:math:`F` spanned by :math:`\operatorname{sign}(x_i)e_i`. Its :math:`j`-dimensional faces are the
tangent cones at :math:`F` of the faces :math:`G\supseteq F` of :math:`C^N` with :math:`\dim G=j`;
for :math:`j=k-1+r<N` these are simplices with :math:`k+r` vertices, of which there are
:math:`\binom{N-k}{r}2^r`. With :math:`\beta(F,G)` the internal angle of :math:`G` at :math:`F` and
:math:`\gamma(G,C^N)` the external angle of :math:`C^N` at :math:`G`,

.. math::

   v_{k-1+r}(D) = \binom{N-k}{r}\,2^r\,\beta(k,\,k+r)\,\gamma(k+r,\,N),\qquad r=0,\dots,N-k,

and :math:`v_N(D)` (the solid angle of :math:`D`) follows from :math:`\sum_j v_j=1`; the
Gauss–Bonnet relation :math:`\sum_j(-1)^jv_j=0` is then an independent check
(:func:`l1_descent_cone_intrinsic_volumes` returns its residual). This is the face-count formula of
Affentranger and Schneider, :math:`P_{\mathrm{succ}}=\mathbb E f_{k-1}(AC^N)/f_{k-1}(C^N)`, as used
by Donoho, written in the form of Amelunxen, Lotz, McCoy and Tropp.

The angles, as one-dimensional integrals (:math:`n` = number of vertices of :math:`G`):

* external angle of the cross-polytope at a face with :math:`n` vertices,

  .. math::

     \gamma(n,N)=\sqrt{\frac n\pi}\int_0^\infty e^{-nu^2}\operatorname{erf}(u)^{N-n}\,du ;

* internal angle of a regular simplex with :math:`n` vertices at a face with :math:`k` of them: with
  :math:`r=n-k` and :math:`w\in\mathbb R^n` standard Gaussian,
  :math:`\beta(k,n)=P(w_i>\bar w,\ i=1,\dots,r)`, the orthant probability of
  :math:`Z\sim\mathcal N(0,\,I_r-\tfrac1n\mathbf 1\mathbf 1^{\mathsf T})`. Writing
  :math:`Z=X+\tfrac{i}{\sqrt n}Y\mathbf 1` (an analytic continuation of the positively correlated
  case) gives

  .. math::

     \beta(k,n)=\int_{\mathbb R}\varphi(y)\,\Phi\!\bigl(iy/\sqrt n\bigr)^{r}\,dy
              =\operatorname{Re}\int_{\mathbb R}\varphi(x+i\eta)\,
                \Phi\!\Bigl(\frac{ix-\eta}{\sqrt n}\Bigr)^{r}dx ,

  evaluated on the line :math:`\operatorname{Im}y=\eta` through the saddle point
  (:math:`\eta` minimises :math:`\eta^2/2+r\log\Phi(-\eta/\sqrt n)`), where the integrand no longer
  oscillates and cancels; :math:`\varphi,\Phi` are the standard normal density and distribution
  function continued to the complex plane.

Two independent evaluations are provided: double precision in log space (SciPy's adaptive
quadrature, :func:`scipy.special.log_ndtr` for the complex normal distribution function; the
default, a few milliseconds per angle) and mpmath at ``dps`` decimal digits (tanh-sinh quadrature;
about a second per angle), used to check the first. No alternating sum is needed: the :math:`v_j`
are positive and are added as they are, so double precision loses nothing there. The weak threshold
:math:`\rho_W(\delta)` (:func:`weak_threshold`) is the
:math:`N\to\infty` limit of the 50 % point of :math:`P_{\mathrm{succ}}` in :math:`\rho=k/M`.

References
----------
.. [1] Affentranger, F., and R. Schneider. 1992. "Random projections of regular simplices."
   Discrete & Computational Geometry 7: 219–226. doi:10.1007/BF02187839
.. [2] Donoho, D. L. 2006. "High-dimensional centrally symmetric polytopes with neighborliness
   proportional to dimension." Discrete & Computational Geometry 35: 617–652.
   doi:10.1007/s00454-005-1220-0
.. [3] Böröczky, K., Jr., and M. Henk. 1999. "Random projections of regular polytopes." Archiv der
   Mathematik 73: 465–473. doi:10.1007/s000130050424
.. [4] Amelunxen, D., M. Lotz, M. B. McCoy, and J. A. Tropp. 2014. "Living on the edge: phase
   transitions in convex programs with random data." Information and Inference 3 (3): 224–294.
   doi:10.1093/imaiai/iau005
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

__all__ = [
    "RHO_W_TABLE",
    "weak_threshold",
    "crosspolytope_external_angle",
    "simplex_internal_angle",
    "l1_descent_cone_intrinsic_volumes",
    "bp_success_probability",
]

#: Donoho–Tanner weak threshold for signed signals, rho_W(delta) (the published table).
RHO_W_TABLE = {
    0.1: 0.1894,
    0.2: 0.2433,
    0.3: 0.2908,
    0.4: 0.3373,
    0.5: 0.3857,
    0.6: 0.4384,
    0.7: 0.4988,
    0.8: 0.5733,
    0.9: 0.6782,
}


@lru_cache(maxsize=256)
def weak_threshold(delta: float) -> float:
    r"""Weak phase-transition threshold :math:`\rho_W(\delta)` of basis pursuit (signed signals).

    .. math::

       \rho_W(\delta)=\max_{z\ge0}\ \frac{1-\tfrac2\delta\,[(1+z^2)\Phi(-z)-z\varphi(z)]}
                                     {1+z^2-2\,[(1+z^2)\Phi(-z)-z\varphi(z)]}

    with :math:`\varphi,\Phi` the standard normal density and distribution. This is the
    state-evolution formula of Donoho, Maleki and Montanari, which coincides with the
    Donoho–Tanner polytope threshold and with the statistical-dimension curve of Amelunxen et al.
    It reproduces the published table (``docs/problems/l1-recovery.md``) to four decimals.

    Parameters
    ----------
    delta : float
        Undersampling ratio :math:`M/N` in (0, 1].

    Returns
    -------
    float
        :math:`\rho_W=k/M` at the 50 % point of the asymptotic transition (1.0 at delta = 1).

    References
    ----------
    .. [1] Donoho, D. L., A. Maleki, and A. Montanari. 2009. "Message-passing algorithms for
       compressed sensing." PNAS 106 (45): 18914–18919. doi:10.1073/pnas.0909892106
    .. [2] Amelunxen, D., M. Lotz, M. B. McCoy, and J. A. Tropp. 2014. "Living on the edge: phase
       transitions in convex programs with random data." Information and Inference 3 (3):
       224–294. doi:10.1093/imaiai/iau005
    """
    from scipy.optimize import minimize_scalar
    from scipy.stats import norm

    delta = float(delta)
    if not 0.0 < delta <= 1.0:
        raise ValueError(f"delta must lie in (0, 1], got {delta}")
    if delta >= 1.0 - 1e-12:
        return 1.0

    def neg(z: float) -> float:
        m = (1.0 + z * z) * norm.cdf(-z) - z * norm.pdf(z)
        return -(1.0 - 2.0 / delta * m) / (1.0 + z * z - 2.0 * m)

    res = minimize_scalar(neg, bounds=(1e-9, 12.0), method="bounded", options={"xatol": 1e-12})
    return float(-res.fun)


_SQRT2 = math.sqrt(2.0)


def _mp(dps: int):
    try:
        import mpmath
    except ImportError:  # only the optional high-precision path needs it (the dev extra has it)
        raise ImportError(
            "dps= needs mpmath (pip install mpmath, or the 'dev' extra); "
            "without dps the angles are computed in double precision"
        ) from None

    ctx = mpmath.mp.clone()
    ctx.dps = int(dps)
    return ctx


def _check_gamma(n: int, dim: int) -> None:
    if not 1 <= n <= dim:
        raise ValueError(f"need 1 <= n <= dim, got n = {n}, dim = {dim}")


def _check_beta(k: int, n: int) -> None:
    if not 1 <= k <= n:
        raise ValueError(f"need 1 <= k <= n, got k = {k}, n = {n}")


def _quad_sum(f, pts) -> float:
    """Integral of f over [pts[0], inf) by adaptive quadrature on the pieces between the points.

    f is scaled to 1 at its peak, so the relative tolerance is met in absolute terms; SciPy's
    round-off warnings (the last digit or two) are silenced, and the Gauss–Bonnet residual of
    :func:`l1_descent_cone_intrinsic_volumes` and the mpmath path check the accuracy instead.
    """
    import warnings

    from scipy.integrate import IntegrationWarning, quad

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IntegrationWarning)
        val = sum(
            quad(f, a, b, epsabs=0.0, epsrel=1e-13, limit=200)[0] for a, b in zip(pts, pts[1:])
        )
        val += quad(f, pts[-1], math.inf, epsabs=1e-300, epsrel=1e-13, limit=200)[0]
    return val


# --------------------------------------------------------------------------- external angle
def _gamma_peak(n: int, p: int) -> float:
    """Maximiser u0 > 0 of -n u^2 + p log erf(u), the root of p erf'(u) = 2 n u erf(u)."""
    from scipy.optimize import brentq
    from scipy.special import erf

    g = lambda u: p * 2.0 / math.sqrt(math.pi) * math.exp(-u * u) - 2.0 * n * u * erf(u)  # noqa: E731
    hi = 1.0
    while g(hi) > 0:
        hi *= 2.0
    return brentq(g, 1e-300, hi, xtol=1e-15, rtol=1e-15)


@lru_cache(maxsize=8192)
def _log_gamma_float(n: int, dim: int) -> float:
    from scipy.special import erf

    p = dim - n
    if p == 0:
        return math.log(0.5)
    u0 = _gamma_peak(n, p)
    log_g = lambda u: -n * u * u + p * math.log(erf(u)) if u > 0 else -math.inf  # noqa: E731
    peak = log_g(u0)
    width = 1.0 / math.sqrt(2.0 * n + 2.0 * p * (1.0 + 1.0 / u0**2))
    pts = sorted({0.0, *(max(u0 + c * width, 0.0) for c in (-40, -12, -4, -1, 0, 1, 4, 12, 40))})
    f = lambda u: math.exp(log_g(u) - peak)  # noqa: E731
    val = _quad_sum(f, pts)
    return 0.5 * math.log(n / math.pi) + math.log(val) + peak


@lru_cache(maxsize=4096)
def _gamma_mp(n: int, dim: int, dps: int):
    mp = _mp(dps)
    p = dim - n
    if p == 0:
        return mp.mpf(1) / 2
    u0 = mp.mpf(_gamma_peak(n, p))
    u0 = abs(
        mp.findroot(lambda u: p * 2 / mp.sqrt(mp.pi) * mp.exp(-u * u) - 2 * n * u * mp.erf(u), u0)
    )

    def log_g(u):
        return -n * u * u + p * mp.log(mp.erf(u))

    peak = log_g(u0)  # dividing by the peak makes mpmath's absolute tolerance a relative one
    width = 1 / mp.sqrt(2 * n + 2 * p * (1 + 1 / u0**2))
    pts = sorted(
        {mp.mpf(0), *(max(u0 + c * width, 0) for c in (-40, -12, -4, -1, 0, 1, 4, 12, 40))}
    ) + [mp.inf]
    val = mp.quad(lambda u: mp.exp(log_g(u) - peak) if u > 0 else mp.mpf(0), pts)
    return mp.sqrt(n / mp.pi) * val * mp.exp(peak)


def crosspolytope_external_angle(n: int, dim: int, *, dps: int | None = None, log: bool = False):
    r"""External angle :math:`\gamma(G,C^{N})` of the cross-polytope :math:`C^N` (N = ``dim``) at
    a face G with ``n`` vertices (dimension n − 1), 1 <= n <= N:

    .. math::

       \gamma(n,N)=\sqrt{n/\pi}\int_0^\infty e^{-nu^2}\operatorname{erf}(u)^{N-n}\,du

    (1/2 at a facet, n = N; :math:`1/(2N)` at a vertex, n = 1).

    Parameters
    ----------
    n, dim : int
        Vertices of the face and dimension of the cross-polytope.
    dps : int, optional
        Evaluate with mpmath at this many decimal digits (returns an ``mpf``); default: double
        precision (returns a float).
    log : bool
        Return the natural logarithm (double precision only; avoids underflow for large N).
    """
    n, dim = int(n), int(dim)
    _check_gamma(n, dim)
    if dps is not None:
        return _gamma_mp(n, dim, int(dps))
    value = _log_gamma_float(n, dim)
    return value if log else math.exp(value)


# --------------------------------------------------------------------------- internal angle
def _beta_saddle(k: int, n: int) -> tuple[float, float]:
    r"""Saddle height eta > 0 (minimiser of eta^2/2 + r log Phi(-eta/sqrt n)) and the width
    1/sqrt(h''(eta)) of the integrand along the real line there."""
    from scipy.optimize import brentq
    from scipy.special import log_ndtr

    r, sq = n - k, math.sqrt(n)

    def lam(t):  # phi(t) / Phi(t), computed in logs
        return math.exp(-0.5 * t * t - 0.5 * math.log(2 * math.pi) - float(log_ndtr(t)))

    dh = lambda e: e - r / sq * lam(-e / sq)  # noqa: E731
    hi = 1.0
    while dh(hi) < 0:
        hi *= 2.0
    eta = brentq(dh, 0.0, hi, xtol=1e-14, rtol=1e-15)
    t = -eta / sq
    curv = 1.0 - r / n * lam(t) * (t + lam(t))
    return eta, 1.0 / math.sqrt(max(curv, 1.0 / n))


@lru_cache(maxsize=8192)
def _log_beta_float(k: int, n: int) -> float:
    from scipy.special import log_ndtr

    r = n - k
    if r == 0:
        return 0.0
    if r == 1:
        return math.log(0.5)
    eta, width = _beta_saddle(k, n)
    sq = math.sqrt(n)
    c0 = -0.5 * math.log(2 * math.pi)

    def log_f(x):  # log of the complex integrand on the line Im y = eta
        y = complex(x, eta)
        return -0.5 * y * y + c0 + r * complex(log_ndtr(1j * y / sq))

    peak = log_f(0.0).real  # real at x = 0; the real part of the integrand is even in x
    f = lambda x: (np.exp(log_f(x) - peak)).real  # noqa: E731
    pts = [0.0] + [c * width for c in (1, 2, 4, 8, 16, 40)]
    val = _quad_sum(f, pts)
    return math.log(2.0 * val) + peak


@lru_cache(maxsize=4096)
def _beta_mp(k: int, n: int, dps: int):
    mp = _mp(dps)
    r = n - k
    if r == 0:
        return mp.mpf(1)
    if r == 1:
        return mp.mpf(1) / 2
    sq = mp.sqrt(n)

    def ncdf(z):
        return mp.erfc(-z / mp.sqrt(2)) / 2

    def dh(eta):
        t = -eta / sq
        return eta - r * mp.npdf(t) / (sq * ncdf(t))

    eta0, width = _beta_saddle(k, n)
    eta = mp.findroot(dh, mp.mpf(eta0))

    def log_f(x):
        y = mp.mpc(x, eta)
        return -y * y / 2 - mp.log(2 * mp.pi) / 2 + r * mp.log(ncdf(1j * y / sq))

    peak = log_f(0).real
    pts = [mp.mpf(0)] + [c * mp.mpf(width) for c in (0.5, 1, 2, 3, 4, 6, 8, 12, 20, 40)] + [mp.inf]
    val = mp.quad(lambda x: mp.exp(log_f(x) - peak).real, pts)
    return 2 * val * mp.exp(peak)


def simplex_internal_angle(k: int, n: int, *, dps: int | None = None, log: bool = False):
    r"""Internal angle :math:`\beta(F,G)` of a regular simplex G with ``n`` vertices at a face F
    with ``k`` of them (1 <= k <= n).

    It is the probability that r = n − k given coordinates of a standard Gaussian vector
    :math:`w\in\mathbb R^n` all exceed the mean :math:`\bar w`, computed as the contour integral
    of the module docstring. 1 for n = k, 1/2 for n = k + 1, and for n = k + 2 the bivariate
    orthant probability :math:`\tfrac14+\arcsin(-1/(n-1))/(2\pi)`.

    Parameters
    ----------
    k, n : int
        Vertices of the face and of the simplex.
    dps : int, optional
        Evaluate with mpmath at this many decimal digits (returns an ``mpf``); default: double
        precision (returns a float).
    log : bool
        Return the natural logarithm (double precision only).
    """
    k, n = int(k), int(n)
    _check_beta(k, n)
    if dps is not None:
        return _beta_mp(k, n, int(dps))
    value = _log_beta_float(k, n)
    return value if log else math.exp(value)


# --------------------------------------------------------------------------- intrinsic volumes
def l1_descent_cone_intrinsic_volumes(
    n: int, k: int, *, dps: int | None = None
) -> tuple[list, float]:
    r"""Conic intrinsic volumes :math:`v_0,\dots,v_N` (N = ``n``) of the descent cone of the
    :math:`\ell_1` norm at a point with ``k`` nonzeros (1 <= k <= n):
    :math:`v_{k-1+r}=\binom{N-k}{r}2^r\beta(k,k+r)\gamma(k+r,N)` for r = 0 … N − k, and
    :math:`v_N=1-\sum_{j<N}v_j`.

    Parameters
    ----------
    n, k : int
        Ambient dimension and sparsity.
    dps : int, optional
        mpmath precision (the volumes are then ``mpf``); default double precision.

    Returns
    -------
    volumes : list
        :math:`v_j`, j = 0 … N (:math:`v_j=0` for j < k − 1: the cone contains the
        (k−1)-dimensional span of the face).
    gauss_bonnet_residual : float
        :math:`\sum_j(-1)^jv_j`, zero for exact angles: an accuracy check of the quadratures.
    """
    n, k = int(n), int(k)
    _check_beta(k, n)
    if dps is not None:
        mp = _mp(dps)
        vols = [mp.mpf(0)] * (n + 1)
        for r in range(0, n - k + 1):
            vols[k - 1 + r] = (
                mp.binomial(n - k, r)
                * mp.mpf(2) ** r
                * _beta_mp(k, k + r, int(dps))
                * _gamma_mp(k + r, n, int(dps))
            )
        vols[n] = 1 - mp.fsum(vols[:n])
        return vols, float(mp.fsum((-1) ** j * v for j, v in enumerate(vols)))
    vols = [0.0] * (n + 1)
    for r in range(0, n - k + 1):
        log_c = math.lgamma(n - k + 1) - math.lgamma(r + 1) - math.lgamma(n - k - r + 1)
        vols[k - 1 + r] = math.exp(
            log_c + r * math.log(2.0) + _log_beta_float(k, k + r) + _log_gamma_float(k + r, n)
        )
    vols[n] = 1.0 - math.fsum(vols[:n])
    return vols, math.fsum((-1) ** j * v for j, v in enumerate(vols))


def bp_success_probability(
    n: int, m: int, k: int, *, dps: int | None = None, check: float = 1e-10
) -> float:
    r"""Probability that basis pursuit recovers a fixed k-sparse vector from M = ``m`` Gaussian
    measurements in dimension N = ``n``:

    .. math::

       P_{\mathrm{succ}}(N,M,k)=1-2\sum_{i\ge0}v_{M+1+2i}(D).

    Parameters
    ----------
    n, m, k : int
        Dimension N >= 1, number of measurements M >= 0, sparsity 0 <= k <= N.
    dps : int, optional
        Evaluate the angles with mpmath at this precision (slow; a check of the default).
    check : float
        Raise ``ArithmeticError`` when the Gauss–Bonnet residual exceeds this (lost accuracy).

    Returns
    -------
    float
        The success probability (1 for k = 0 or M >= N).
    """
    n, m, k = int(n), int(m), int(k)
    if n < 1 or m < 0 or not 0 <= k <= n:
        raise ValueError(f"need n >= 1, m >= 0, 0 <= k <= n; got n = {n}, m = {m}, k = {k}")
    if k == 0 or m >= n:
        return 1.0
    vols, residual = l1_descent_cone_intrinsic_volumes(n, k, dps=dps)
    if abs(residual) > check:
        raise ArithmeticError(
            f"Gauss-Bonnet residual {residual:.3g} > {check:g} at n = {n}, k = {k}"
        )
    fail = 2.0 * math.fsum(float(vols[j]) for j in range(m + 1, n + 1, 2))
    return min(max(1.0 - fail, 0.0), 1.0)
