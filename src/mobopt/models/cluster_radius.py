r"""The two energy models of the cluster radius (thesis ch. 6), as data: coefficients and pieces.

Nothing here solves anything: :func:`build_cluster_radius_continuous` returns the polynomial
coefficients of the continuous model, :func:`build_cluster_radius_exact_hop` the hop bands of the
ring model. The exact methods (proven enumerations, not MILPs) live in
:mod:`mobopt.solvers.cluster_radius`; there is no LP to export, see
:func:`build_cluster_radius_lp`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mobopt.core.errors import InstanceError
from mobopt.instances.cluster_radius import ClusterRadiusInstance, hop_count, ring_hop_sum

__all__ = [
    "ContinuousEnergyModel",
    "ExactHopEnergyModel",
    "HopBand",
    "build_cluster_radius_continuous",
    "build_cluster_radius_exact_hop",
    "build_cluster_radius",
    "formulation_builders",
    "build_cluster_radius_lp",
]


@dataclass(frozen=True)
class ContinuousEnergyModel:
    r"""``E(R) = a1 R + a2/R + a3/R^2 + a4`` on ``[r_min, r_max]``.

    ``intra`` and ``inter`` hold the same polynomial split into its two physical parts, each as
    ``(c1, c_1, c_2, c0)`` for ``c1 R + c_1/R + c_2/R^2 + c0``.
    """

    a1: float
    a2: float
    a3: float
    a4: float
    r_min: float
    r_max: float
    intra: tuple[float, float, float, float]
    inter: tuple[float, float, float, float]
    a4_variant: str = "corrected"

    @staticmethod
    def _poly(c, r):
        r = np.asarray(r, dtype=float)
        return c[0] * r + c[1] / r + c[2] / r**2 + c[3]

    def energy(self, r):
        """Total energy at radius ``r`` (scalar or array)."""
        return self._poly((self.a1, self.a2, self.a3, self.a4), r)

    def energy_intra(self, r):
        return self._poly(self.intra, r)

    def energy_inter(self, r):
        return self._poly(self.inter, r)

    def derivative(self, r):
        r"""``E'(R) = a1 - a2/R^2 - 2 a3/R^3``."""
        r = np.asarray(r, dtype=float)
        return self.a1 - self.a2 / r**2 - 2.0 * self.a3 / r**3

    @property
    def stationary_cubic(self) -> tuple[float, float, float, float]:
        r"""Coefficients (highest first) of ``R^3 E'(R) = a1 R^3 - a2 R - 2 a3``."""
        return (self.a1, 0.0, -self.a2, -2.0 * self.a3)


@dataclass(frozen=True)
class HopBand:
    """Radii ``lo < R <= hi`` (``lo`` included only when ``lo_closed``) served by ``hops`` rings."""

    hops: int
    lo: float
    hi: float
    lo_closed: bool
    k: float  # intra-cluster energy = k / R^2 on this band


@dataclass(frozen=True)
class ExactHopEnergyModel:
    r"""``E(R) = K_h / R^2 + A / R - B`` with ``h = ceil(R/R0)``, on ``[r_min, r_max]``."""

    hop_range: float
    a: float
    b: float
    r_min: float
    r_max: float
    bands: tuple[HopBand, ...]
    k_of: tuple[float, float]  # K_h = k_of[0] * S(h) + k_of[1]

    def k(self, hops):
        """``K_h`` for integer (or array of) hop counts."""
        h = np.asarray(hops, dtype=float)
        return self.k_of[0] * h * (h + 1.0) * (4.0 * h - 1.0) / 6.0 + self.k_of[1]

    def hops_of(self, r):
        """``ceil(R/R0)`` with the band-end tolerance of :func:`hop_count` (vectorised)."""
        r = np.asarray(r, dtype=float)
        x = r / self.hop_range
        return np.maximum(1, np.ceil(x - 1e-9 * np.maximum(1.0, x))).astype(int)

    def energy(self, r, hops=None):
        r = np.asarray(r, dtype=float)
        h = self.hops_of(r) if hops is None else np.asarray(hops)
        return self.k(h) / r**2 + self.a / r - self.b

    def energy_intra(self, r, hops=None):
        r = np.asarray(r, dtype=float)
        h = self.hops_of(r) if hops is None else np.asarray(hops)
        return self.k(h) / r**2

    def energy_inter(self, r):
        r = np.asarray(r, dtype=float)
        return self.a / r - self.b


def build_cluster_radius_continuous(
    inst: ClusterRadiusInstance, *, a4: str | None = None
) -> ContinuousEnergyModel:
    r"""Continuous cluster-radius model: the ring model with ``h = R/R0`` substituted.

    .. math::

       \begin{aligned}
       \min_{R}\;& E(R) = a_1 R + \frac{a_2}{R} + \frac{a_3}{R^2} + a_4
            = E_{intra}(R) + E_{inter}(R) && \text{(energy)}\\
       \text{s.t. }& R_{min} = \sqrt{LW/(\pi N)} \;\le\; R \;\le\; R_{max} = \sqrt{LW/\pi}
            && \text{(domain: } N \ge C \ge 1)\\[4pt]
       & a_1 = \frac{2NTP}{3R_0},\quad a_2 = \frac{2LWMTP}{\pi R_0} - \frac{NTPR_0}{6},\quad
         a_3 = -\frac{LWTP}{\pi},\quad a_4 = \frac{NTP}{2} - \frac{2LMTP}{\pi R_0}\\
       & E_{intra} = \frac{2NTP}{3R_0}R - \frac{NTPR_0}{6R} - \frac{LWTP}{\pi R^2} + \frac{NTP}{2},
         \qquad
         E_{inter} = \frac{2LWMTP}{\pi R_0 R} - \frac{2LMTP}{\pi R_0}
       \end{aligned}

    ``N`` nodes on an ``L x W`` field, ``C = LW/(pi R^2)`` clusters of radius ``R``, tour time
    ``T`` (readings per node), ``M`` measurements per reading slot, single-hop range ``R0`` and
    energy ``P`` per hop and reading. ``E_intra`` is the ring sum
    :math:`TP(\pi R_0^2\rho\,h(h+1)(4h-1)/6 - 1)\,C` with :math:`\rho = N/(LW)` and ``h = R/R0``;
    ``E_inter`` lets ``C(1 - 2R/W)`` heads send ``M T`` values ``2R/R0`` hops to the next head
    and the ``C 2R/W`` heads in the strip along the path send them ``R/R0`` hops to the sink.

    Exact solution (:func:`mobopt.solvers.cluster_radius.exact_cluster_radius`): ``E`` is smooth on
    the compact domain, so its global minimum is at an end or at a stationary point, a positive
    root of :math:`a_1R^3 - a_2R - 2a_3 = 0` (stationary). With :math:`a_3 < 0` the cubic is
    positive at 0 and has at most two positive roots :math:`r_1 \le r_2`; ``E`` rises on
    ``(0, r1)``, falls on ``(r1, r2)``, rises after ``r2``: ``r1`` is a local maximum, ``r2`` the only
    interior local minimum. Comparing ``E(R_min)``, ``E(r2)`` (if inside) and ``E(R_max)`` is a
    proof of global optimality.

    Parameters
    ----------
    inst : ClusterRadiusInstance
    a4 : {"corrected", "thesis"}, optional
        ``"thesis"`` uses the printed constant :math:`NTP/2 - 2L/(\pi R_0)`. Default: "thesis"
        when ``inst.model == "continuous-thesis"``, else "corrected".

    Returns
    -------
    ContinuousEnergyModel
        Coefficients ``a1..a4``, the domain, and the intra/inter split.

    Notes
    -----
    Thesis ch. 6, Eqs. (e_intra), (e_inter), (energy_cluster). Erratum: the printed
    :math:`a_4 = NTP/2 - 2L/(\pi R_0)` drops the factor ``MTP`` of the inter-cluster constant
    (expanding Eq. (e_inter) gives :math:`-2LMTP/(\pi R_0)`); it does not move ``R*`` but shifts
    ``E*`` by :math:`2L(MTP-1)/(\pi R_0)`. The thesis bounds ``R`` only from above; the model is
    unbounded below as :math:`R\to 0` (:math:`a_3/R^2 \to -\infty`), so the lower end ``R_min``
    (at most one cluster per node, where the member count :math:`\pi R^2\rho - 1` reaches 0) is
    part of the model here. Validity caveats of the thesis model kept as printed: the strip share
    ``2R/W`` exceeds 1 for ``R > W/2`` (the N = 200 optimum 6.15 > 5) and ``E_inter < 0`` for
    ``R > W``; ``E_intra`` is negative for ``R < R0`` (fractional rings).

    References
    ----------
    .. [1] Huang, H., and A. V. Savkin. "The cluster based compressive data collection for
       wireless sensor networks with mobile sinks." Thesis ch. 6 (submitted to IEEE Internet of
       Things Journal).
    .. [2] Xie, R., and X. Jia. 2014. "Transmission-efficient clustering method for wireless sensor
       networks using compressive sensing." IEEE Trans. Parallel Distrib. Syst. 25(3): 806-815.
    """
    variant = a4 or ("thesis" if inst.model == "continuous-thesis" else "corrected")
    if variant not in ("corrected", "thesis"):
        raise ValueError(f"a4 must be 'corrected' or 'thesis', not {variant!r}")
    n, t, p, m = inst.nodes, inst.tour_time, inst.hop_power, inst.measurements
    lw, l_, r0 = inst.area, inst.length, inst.hop_range
    intra = (2 * n * t * p / (3 * r0), -n * t * p * r0 / 6, -lw * t * p / math.pi, n * t * p / 2)
    inter_const = (
        -2 * l_ * m * t * p / (math.pi * r0) if variant == "corrected" else -2 * l_ / (math.pi * r0)
    )
    inter = (0.0, 2 * lw * m * t * p / (math.pi * r0), 0.0, inter_const)
    a1, a2, a3, a4v = (intra[i] + inter[i] for i in range(4))
    return ContinuousEnergyModel(a1, a2, a3, a4v, inst.r_min, inst.r_max, intra, inter, variant)


def build_cluster_radius_exact_hop(inst: ClusterRadiusInstance) -> ExactHopEnergyModel:
    r"""Exact-hop cluster-radius model: the ring model with the integer ring count ``h``.

    .. math::

       \begin{aligned}
       \min_{R}\;& E(R) = \frac{K_{h(R)}}{R^2} + \frac{A}{R} - B,
            \qquad h(R) = \lceil R/R_0 \rceil && \text{(energy)}\\
       \text{s.t. }& R_{min} = \sqrt{LW/(\pi N)} \le R \le R_{max} = \sqrt{LW/\pi} && \text{(domain)}\\[4pt]
       & K_h = TP\big(N R_0^2 S(h) - LW/\pi\big),\quad S(h) = \tfrac{h(h+1)(4h-1)}{6},\quad
         A = \frac{2LWMTP}{\pi R_0},\quad B = \frac{2LMTP}{\pi R_0}
       \end{aligned}

    (symbols as in :func:`build_cluster_radius_continuous`; :math:`K_h/R^2 = E_{intra}`, the ring
    sum :math:`TP(\pi R_0^2\rho S(h) - 1)\,LW/(\pi R^2)`, and :math:`A/R - B = E_{inter}`).

    Where the optimum lies (proof used by the exact method). Band ``h`` is
    :math:`(h-1)R_0 < R \le hR_0` intersected with the domain. (i) On every non-empty band
    :math:`K_h \ge 0`: the band meets the domain only if :math:`R_{min} \le hR_0`, and
    :math:`S(h) \ge h^2` (since :math:`(4h+1)(h-1) \ge 0`), so
    :math:`N R_0^2 S(h) \ge N h^2 R_0^2 \ge N R_{min}^2 = LW/\pi`. (ii) Hence on a band ``E`` is
    :math:`K_h/R^2 + A/R - B` with :math:`K_h \ge 0,\ A > 0`: strictly decreasing. Its minimum over
    the band is at the band's upper end :math:`\min(hR_0, R_{max})`, which belongs to the band
    (:math:`\lceil hR_0/R_0\rceil = h`). (iii) So the global optimum is the best of the finitely
    many radii :math:`R = hR_0` for :math:`h = \lceil R_{min}/R_0\rceil, \dots, \lceil R_{max}/R_0\rceil - 1`
    and :math:`R_{max}`: it is a multiple of ``R0`` unless the last, partial band wins, and then it
    is ``R_max`` (one cluster), which is a multiple of ``R0`` only by accident. Enumerating
    :math:`h` is an exact integer program in one variable. (iv) Moreover
    :math:`E_{hop}(R) \ge E_{cont}(R)` with equality at :math:`R = hR_0` (``S`` is increasing
    where it is positive and ``S(x) < 0 < S(1)`` for small ``x``), so the continuous optimum is a
    lower bound and the exact-hop optimum is the continuous energy at the best band end.

    Parameters
    ----------
    inst : ClusterRadiusInstance

    Returns
    -------
    ExactHopEnergyModel
        ``A``, ``B``, ``K_h`` and the list of hop bands met by the domain.

    Notes
    -----
    Thesis ch. 6: the ring model is derived with :math:`h = \lceil R/R_0 \rceil` and then
    approximated by ``h = R/R0``; this is the model before that approximation (the inter-cluster
    part keeps the thesis's average hop counts ``2R/R0`` and ``R/R0``, ``docs/problems/cluster-radius.md``). Between
    band ends the ring model counts :math:`\pi h^2 R_0^2\rho > \pi R^2 \rho` nodes per cluster, i.e.
    more nodes than the field holds; it is self-consistent exactly at :math:`R = hR_0`, the
    points where the optimum lies.

    References
    ----------
    .. [1] Huang, H., and A. V. Savkin. "The cluster based compressive data collection for
       wireless sensor networks with mobile sinks." Thesis ch. 6 (submitted to IEEE Internet of
       Things Journal).
    """
    n, t, p, m = inst.nodes, inst.tour_time, inst.hop_power, inst.measurements
    lw, l_, r0 = inst.area, inst.length, inst.hop_range
    a = 2 * lw * m * t * p / (math.pi * r0)
    b = 2 * l_ * m * t * p / (math.pi * r0)
    k_of = (t * p * n * r0**2, -t * p * lw / math.pi)
    h_lo, h_hi = hop_count(inst.r_min, r0), hop_count(inst.r_max, r0)
    bands = []
    for h in range(h_lo, h_hi + 1):
        lo_edge = (h - 1) * r0
        lo, closed = (inst.r_min, True) if inst.r_min >= lo_edge else (lo_edge, False)
        hi = min(h * r0, inst.r_max)
        bands.append(HopBand(h, lo, hi, closed, k_of[0] * ring_hop_sum(h) + k_of[1]))
    return ExactHopEnergyModel(r0, a, b, inst.r_min, inst.r_max, tuple(bands), k_of)


def build_cluster_radius(inst: ClusterRadiusInstance):
    """The model the instance is judged by (``inst.model``)."""
    if inst.model == "exact-hop":
        return build_cluster_radius_exact_hop(inst)
    return build_cluster_radius_continuous(inst)


def formulation_builders(inst: ClusterRadiusInstance):
    """Both builders for ``show --formulation``, the instance's own model first."""
    both = [build_cluster_radius_continuous, build_cluster_radius_exact_hop]
    return both[::-1] if inst.model == "exact-hop" else both


def build_cluster_radius_lp(inst: ClusterRadiusInstance):
    """No LP/MPS model exists: the exact method is a proven one-variable enumeration.

    Raises
    ------
    InstanceError
        Always, with a message pointing to ``show --formulation`` and ``solve``.
    """
    raise InstanceError(
        "cluster-radius has no LP/MPS model to export: its exact method is a proven enumeration "
        "of stationary points and hop bands in one variable (see 'mobopt show INSTANCE --formulation'; "
        "solve it with 'mobopt solve INSTANCE')",
        "export",
    )
