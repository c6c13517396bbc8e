r"""Which common tangents of many circles can be free: a proof that long ones are blocked.

The tangent graph (:mod:`mobopt.geometry.tangent_graph`) needs every directed common tangent
whose segment enters no forbidden disk. Among :math:`n` disks there are :math:`4n(n-1)` of them,
but in a crowded field almost all the long ones are blocked. This module finds, for each circle,
a radius :math:`D_i` beyond which *every* tangent ray leaving it is proven blocked, so that only
the pairs within reach need their tangents computed and tested; circles without such a proof keep
all their pairs. The graph that results has exactly the free tangents of the full one.

**Tangent rays.** A tangent leaving circle :math:`i` (centre :math:`c_i`, radius :math:`r_i > 0`)
with heading :math:`u(\varphi) = (\cos\varphi, \sin\varphi)` starts at
:math:`p(\varphi) = c_i + \sigma r_i\, n(\varphi)` with :math:`n(\varphi) = (-\sin\varphi,
\cos\varphi)` and :math:`\sigma = -s_1` (:math:`s_1` the travel direction on :math:`i`; see
:mod:`mobopt.geometry.tangents`). For each :math:`\sigma \in \{-1, +1\}` the rays form a family
indexed by :math:`\varphi \in [0, 2\pi)`.

**Blocked directions.** Let :math:`k \ne i` be a forbidden disk, :math:`w = c_k - c_i = d\,
(\cos\psi, \sin\psi)`, :math:`\theta = \psi - \varphi` and :math:`r' = r_k - 2\,\mathrm{tol}`
(the graph accepts grazing by up to ``tol``; :math:`r'` keeps a margin). The centre :math:`c_k`
lies at signed offset :math:`e = d\sin\theta - \sigma r_i` from the ray's line and at
:math:`a = d\cos\theta` along it (measured from :math:`p`). Two sets of :math:`\varphi` are
blocked by :math:`k`:

* *ahead*: :math:`|e| < r'` and :math:`\cos\theta > 0`, i.e.
  :math:`\theta \in (\arcsin\ell, \arcsin h)` with :math:`\ell = (\sigma r_i - r')/d`,
  :math:`h = (\sigma r_i + r')/d` clipped to :math:`[-1, 1]`. The ray enters the open disk
  :math:`(c_k, r')` at :math:`a - \sqrt{r'^2 - e^2} < a \le d`, so every tangent of this family and
  heading whose length exceeds :math:`d` enters :math:`k` and is not an edge;
* *inside*: :math:`|p(\varphi) - c_k| < r'`, i.e. :math:`\sigma \sin\theta > m` with
  :math:`m = (r_i^2 + d^2 - r'^2) / (2 r_i d)`: the segment starts inside :math:`k` and is never an
  edge.

With the convex region :math:`\{x : \nu_w \cdot x \le b_w\}` of minimum-threat navigation, an edge
must also end inside it (up to the tolerance :math:`\tau` of
:func:`~mobopt.geometry.regions.restrict_to_region`, which removes the others). With
:math:`g = b_w + \tau - \nu_w\cdot c_i + r_i \ge b_w + \tau - \nu_w\cdot p`, a ray with
:math:`\nu_w\cdot u > g/\rho` leaves the region before length :math:`\rho`: the wall blocks
:math:`\varphi` within :math:`\arccos(g/\rho)` of the polar angle of :math:`\nu_w`.

**The proof.** Take every forbidden :math:`k` with :math:`d_{ik} \le \rho` and the walls. If the
blocked sets, each shrunk by :math:`\varepsilon = 10^{-9}` rad at both ends and then taken as
closed intervals, cover :math:`[0, 2\pi]` for both families, every tangent ray from :math:`i`
longer than :math:`\rho` is blocked, hence every free tangent from :math:`i` has length
:math:`\le \rho`. A tangent of length :math:`L` between circles at centre distance :math:`d_{ij}`
has :math:`L \ge d_{ij} - r_i - r_j`, so only the circles :math:`j` with
:math:`d_{ij} \le \rho + r_i + r_j` need to be paired with :math:`i`. A tangent *into* :math:`i`
is a tangent *out of* its other end, so the pairs kept for each start circle are all there is.
The radius :math:`\rho` is tried at a few multiples of the typical spacing; circles never proven
(points, start/goal elements, a disk at the edge of an open area) keep all their pairs.

**Segment tests.** The free-tangent test needs the forbidden disks near each segment: the disks
are hashed into a uniform grid of cell ``h``; a segment's candidates are the disks whose centre
lies in a cell met by its bounding box grown by the largest radius (a disk meeting the segment has
its centre within its radius of it). Arcs on circle :math:`e` can only be entered by disks that
overlap :math:`e`.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial import cKDTree

from mobopt.geometry.intersect import _psd
from mobopt.geometry.primitives import TWO_PI

__all__ = [
    "tangent_pairs",
    "reach_radii",
    "candidate_pairs",
    "segment_hits",
    "overlap_pairs",
]

_EPS_ANGLE = 1e-9
_GROUP_STRIDE = 8.0  # > 2 pi: keeps the running maximum of one group out of the next


def tangent_pairs(C, R, I, J, sp, tol):
    r"""The four directed common tangents of each ordered pair ``(I[m], J[m])``.

    Same closed form as :func:`~mobopt.geometry.tangents.tangent_matrix` (direction pairs ``sp``,
    shape (4, 2)), on (4, m) arrays; returns ``(q, I, J, L, P1, P2, H)`` for the tangents that
    exist (``q`` the direction-pair index).
    """
    I = np.asarray(I, dtype=np.int64)
    J = np.asarray(J, dtype=np.int64)
    s1 = sp[:, 0].astype(float)[:, None]
    s2 = sp[:, 1].astype(float)[:, None]
    D = C[J] - C[I]  # (m, 2)
    d2 = np.einsum("mk,mk->m", D, D)
    d = np.sqrt(d2)
    k = s2 * R[J][None, :] - s1 * R[I][None, :]  # (4, m)
    ok = (d[None] > tol) & (d[None] >= np.abs(k) - tol)
    q, col = np.nonzero(ok)
    kk = k[q, col]
    Dm, dm2 = D[col], d2[col]
    L = np.sqrt(np.maximum(dm2 - kk * kk, 0.0))
    nD = np.stack([-Dm[:, 1], Dm[:, 0]], axis=1)
    u = (L[:, None] * Dm - kk[:, None] * nD) / dm2[:, None]
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    nu = np.stack([-u[:, 1], u[:, 0]], axis=1)
    Ii, Jj = I[col], J[col]
    P1 = C[Ii] - (sp[q, 0] * R[Ii])[:, None] * nu
    P2 = P1 + L[:, None] * u
    H = np.mod(np.arctan2(u[:, 1], u[:, 0]), TWO_PI)
    H[H >= TWO_PI] = 0.0
    return q, Ii, Jj, L, P1, P2, H


def _wrap_intervals(g, a, b):
    """Closed intervals ``[a, b]`` (b - a < 2 pi, any real a) as pieces inside [0, 2 pi]."""
    a0 = np.mod(a, TWO_PI)
    b0 = a0 + (b - a)
    over = b0 > TWO_PI
    ga = np.concatenate([g, g[over]])
    aa = np.concatenate([a0, np.zeros(int(over.sum()))])
    bb = np.concatenate([np.minimum(b0, TWO_PI), b0[over] - TWO_PI])
    return ga, aa, bb


def _covered(n_groups, g, a, b):
    """Whether the closed intervals ``[a, b]`` of each group cover [0, 2 pi]."""
    full = np.zeros(n_groups, dtype=bool)
    whole = (b - a) >= TWO_PI
    full[g[whole]] = True
    keep = ~whole & (b > a)
    g, a, b = _wrap_intervals(g[keep], a[keep], b[keep])
    if g.size == 0:
        return full
    o = np.lexsort((a, g))
    g, a, b = g[o], a[o], b[o]
    A = a + _GROUP_STRIDE * g
    B = np.maximum.accumulate(b + _GROUP_STRIDE * g)
    first = np.r_[True, g[1:] != g[:-1]]
    last = np.r_[g[1:] != g[:-1], True]
    gap = np.zeros(g.size, dtype=bool)
    gap[first] = a[first] > 0.0
    inner = ~first
    gap[inner] = A[inner] > B[np.flatnonzero(inner) - 1]
    ok_end = np.zeros(n_groups, dtype=bool)
    ok_end[g[last]] = B[last] >= _GROUP_STRIDE * g[last] + TWO_PI
    bad = np.zeros(n_groups, dtype=bool)
    np.logical_or.at(bad, g[gap], True)
    present = np.zeros(n_groups, dtype=bool)
    present[g] = True
    return full | (present & ok_end & ~bad)


def _blocked_intervals(C, R, ii, kk, sigma, rk):
    """Blocked heading intervals (as ``(lo, hi)`` in phi) of the rays of family ``sigma`` from
    circle ``ii`` by disk ``kk`` of margin radius ``rk`` (module docstring), ahead and inside."""
    w = C[kk] - C[ii]
    d = np.hypot(w[:, 0], w[:, 1])
    psi = np.arctan2(w[:, 1], w[:, 0])
    ri = R[ii]
    los, his = [], []
    with np.errstate(invalid="ignore", divide="ignore"):
        lo = np.clip((sigma * ri - rk) / d, -1.0, 1.0)
        hi = np.clip((sigma * ri + rk) / d, -1.0, 1.0)
        ok = (rk > 0) & (d > 0) & (lo < hi)
        # theta in (asin lo, asin hi) -> phi = psi - theta in (psi - asin hi, psi - asin lo)
        los.append(np.where(ok, psi - np.arcsin(hi), np.nan))
        his.append(np.where(ok, psi - np.arcsin(lo), np.nan))
        m = (ri * ri + d * d - rk * rk) / (2 * ri * d)
        inside_all = (rk > 0) & (ri + d < rk)
        ok2 = (rk > 0) & (d > 0) & (m < 1.0) & ~inside_all
        am = np.arcsin(np.clip(m, -1.0, 1.0))
        if sigma > 0:  # sin(theta) > m: theta in (am, pi - am)
            l2, h2 = psi - (math.pi - am), psi - am
        else:  # sin(theta) < -m: theta in (-pi + am, -am)
            l2, h2 = psi + am, psi + math.pi - am
        los.append(np.where(ok2, l2, np.nan))
        his.append(np.where(ok2, h2, np.nan))
        los.append(np.where(inside_all, psi - math.pi, np.nan))
        his.append(np.where(inside_all, psi + math.pi + 2 * _EPS_ANGLE, np.nan))
    return np.concatenate(los), np.concatenate(his), np.tile(np.arange(len(ii)), 3)


def reach_radii(C, R, forbidden, candidates, rho, tol, walls=None):
    r"""For each circle in ``candidates``: True when every tangent ray leaving it longer than
    ``rho`` is proven blocked (module docstring), else False.

    Parameters
    ----------
    C, R : ndarray
        Centres (E, 2) and radii (E,).
    forbidden : ndarray of bool
        The blocking disks.
    candidates : ndarray of int
        Circles to prove (radius > 0).
    rho : float
    tol : float
        The graph's length tolerance.
    walls : (normals (K, 2), offsets (K,), tau) or None
        A convex region every edge must end in, with its end-point tolerance.
    """
    candidates = np.asarray(candidates, dtype=np.int64)
    nc = candidates.size
    if nc == 0:
        return np.zeros(0, dtype=bool)
    F = np.flatnonzero(forbidden)
    proven = np.ones(nc, dtype=bool)
    if F.size:
        tree = cKDTree(C[F])
        nb = tree.query_ball_point(C[candidates], rho, return_sorted=False)
        cnt = np.fromiter((len(x) for x in nb), dtype=np.int64, count=nc)
        rows = np.repeat(np.arange(nc), cnt)
        kk = F[np.concatenate([np.asarray(x, dtype=np.int64) for x in nb])] if cnt.sum() else F[:0]
        ii = candidates[rows]
        sel = kk != ii
        rows, ii, kk = rows[sel], ii[sel], kk[sel]
    else:
        rows = ii = kk = np.zeros(0, dtype=np.int64)
    rk = R[kk] - 2 * tol
    for sigma in (-1.0, 1.0):
        lo, hi, idx = _blocked_intervals(C, R, ii, kk, sigma, rk)
        g = rows[idx]
        good = np.isfinite(lo)
        g, lo, hi = g[good], lo[good] + _EPS_ANGLE, hi[good] - _EPS_ANGLE
        if walls is not None:
            normals, offsets, tau = walls
            alpha = np.arctan2(normals[:, 1], normals[:, 0])
            gap = offsets[None, :] + tau - C[candidates] @ normals.T + R[candidates][:, None]
            kap = gap / rho
            okw = (gap > 0) & (kap < 1.0)
            r_, w_ = np.nonzero(okw)
            half = np.arccos(kap[r_, w_])
            g = np.concatenate([g, r_])
            lo = np.concatenate([lo, alpha[w_] - half + _EPS_ANGLE])
            hi = np.concatenate([hi, alpha[w_] + half - _EPS_ANGLE])
        proven &= _covered(nc, g, lo, hi)
    return proven


def candidate_pairs(C, R, forbidden, provable, tol, walls=None, spacing=None):
    r"""Ordered pairs ``(I, J)`` whose tangents may be free (module docstring).

    Circles in ``provable`` (radius > 0) are tried at :math:`\rho = 3, 6, 12` times ``spacing``
    (default: the median nearest-neighbour distance of the forbidden disks plus twice their median
    radius); the others, and those never proven, are paired with every circle.
    Returns ``(I, J, n_unproven)``.
    """
    E = C.shape[0]
    provable = np.asarray(provable, dtype=np.int64)
    F = np.flatnonzero(forbidden)
    if spacing is None:
        if F.size >= 2:
            dd, _ = cKDTree(C[F]).query(C[F], k=2)
            spacing = float(np.median(dd[:, 1]) + 2 * np.median(R[F]))
        else:
            spacing = math.inf
    reach = np.full(E, math.inf)
    todo = provable
    if math.isfinite(spacing) and spacing > 0:
        for mult in (3.0, 6.0, 12.0):
            if todo.size == 0:
                break
            rho = mult * spacing
            ok = reach_radii(C, R, forbidden, todo, rho, tol, walls)
            reach[todo[ok]] = rho
            todo = todo[~ok]
    rmax = float(R.max()) if E else 0.0
    tree = cKDTree(C)
    Is, Js = [], []
    for rho in np.unique(reach[np.isfinite(reach)]):
        src = np.flatnonzero(reach == rho)
        nb = tree.query_ball_point(C[src], rho + R[src] + rmax + tol, return_sorted=False)
        cnt = np.fromiter((len(x) for x in nb), dtype=np.int64, count=src.size)
        Is.append(np.repeat(src, cnt))
        Js.append(np.concatenate([np.asarray(x, dtype=np.int64) for x in nb]))
    glob = np.flatnonzero(~np.isfinite(reach))
    if glob.size:
        Is.append(np.repeat(glob, E))
        Js.append(np.tile(np.arange(E, dtype=np.int64), glob.size))
    if not Is:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), 0
    I = np.concatenate(Is)
    J = np.concatenate(Js)
    sel = I != J
    n_unproven = int(np.isin(provable, glob).sum())
    return I[sel], J[sel], n_unproven


class _Grid:
    """Forbidden disks hashed by centre into square cells of side ``h``."""

    def __init__(self, C, R, F, h):
        self.F = F
        self.h = h
        self.origin = C[F].min(axis=0) if F.size else np.zeros(2)
        cell = np.floor((C[F] - self.origin) / h).astype(np.int64)
        self.nx = int(cell[:, 0].max()) + 1 if F.size else 1
        self.ny = int(cell[:, 1].max()) + 1 if F.size else 1
        key = cell[:, 0] * self.ny + cell[:, 1]
        o = np.argsort(key, kind="stable")
        self.sorted_disks = F[o]
        self.start = np.searchsorted(key[o], np.arange(self.nx * self.ny + 1))

    def pairs(self, lo, hi):
        """``(item, disk)`` for every item box ``[lo, hi]`` and disk whose centre cell it meets."""
        g0 = np.floor((lo - self.origin) / self.h).astype(np.int64)
        g1 = np.floor((hi - self.origin) / self.h).astype(np.int64)
        g0[:, 0] = np.clip(g0[:, 0], 0, self.nx - 1)
        g1[:, 0] = np.clip(g1[:, 0], -1, self.nx - 1)
        g0[:, 1] = np.clip(g0[:, 1], 0, self.ny - 1)
        g1[:, 1] = np.clip(g1[:, 1], -1, self.ny - 1)
        wx = np.maximum(g1[:, 0] - g0[:, 0] + 1, 0)
        wy = np.maximum(g1[:, 1] - g0[:, 1] + 1, 0)
        ncell = wx * wy
        item = np.repeat(np.arange(lo.shape[0]), ncell)
        off = np.arange(item.size) - np.repeat(np.cumsum(ncell) - ncell, ncell)
        cx = g0[item, 0] + off // np.maximum(wy[item], 1)
        cy = g0[item, 1] + off % np.maximum(wy[item], 1)
        key = cx * self.ny + cy
        a, b = self.start[key], self.start[key + 1]
        cnt = b - a
        it = np.repeat(item, cnt)
        pos = np.arange(it.size) - np.repeat(np.cumsum(cnt) - cnt, cnt) + np.repeat(a, cnt)
        return it, self.sorted_disks[pos]


def segment_hits(C, R, forbidden, P1, P2, I, J, tol, chunk=1 << 21):
    """Whether each segment ``[P1, P2]`` (leaving element ``I``, reaching ``J``) comes closer
    than ``R_f - tol`` to the centre of a forbidden disk ``f`` other than ``I`` and ``J``."""
    F = np.flatnonzero(forbidden)
    hit = np.zeros(P1.shape[0], dtype=bool)
    if F.size == 0 or P1.shape[0] == 0:
        return hit
    rmax = float(R[F].max())
    h = max(2.0 * rmax, float(np.median(np.hypot(*(P2 - P1).T))) / 2, 1e-9)
    grid = _Grid(C, R, F, h)
    lo = np.minimum(P1, P2) - rmax
    hi = np.maximum(P1, P2) + rmax
    # blocks of about ``chunk`` (segment, cell) pairs bound the memory
    w = np.cumsum((np.floor(hi / h) - np.floor(lo / h) + 1).prod(axis=1))
    cuts = np.searchsorted(w, np.arange(chunk, w[-1], chunk))
    bounds = np.unique(np.r_[0, cuts, P1.shape[0]])
    for s0, s1 in zip(bounds[:-1], bounds[1:]):
        it, f = grid.pairs(lo[s0:s1], hi[s0:s1])
        it += s0
        sel = (f != I[it]) & (f != J[it])
        it, f = it[sel], f[sel]
        # the box of the segment itself against the disk's box, then the exact distance
        box = (
            (C[f, 0] + R[f] >= lo[it, 0] + rmax)
            & (C[f, 0] - R[f] <= hi[it, 0] - rmax)
            & (C[f, 1] + R[f] >= lo[it, 1] + rmax)
            & (C[f, 1] - R[f] <= hi[it, 1] - rmax)
        )
        it, f = it[box], f[box]
        if it.size:
            bad = _psd(C[f], P1[it], P2[it]) < R[f] - tol
            hit[it[bad]] = True
    return hit


def overlap_pairs(C, R, elements, forbidden):
    """``(e, f)``: forbidden disks ``f != e`` whose closed disk meets the closed disk of element
    ``e`` (the only ones an arc on ``e`` can enter), for the given elements."""
    F = np.flatnonzero(forbidden)
    elements = np.asarray(elements, dtype=np.int64)
    if F.size == 0 or elements.size == 0:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    rmax = float(R[F].max())
    tree = cKDTree(C[F])
    nb = tree.query_ball_point(C[elements], R[elements] + rmax, return_sorted=False)
    cnt = np.fromiter((len(x) for x in nb), dtype=np.int64, count=elements.size)
    e = np.repeat(elements, cnt)
    f = F[np.concatenate([np.asarray(x, dtype=np.int64) for x in nb])] if cnt.sum() else F[:0]
    d = np.hypot(*(C[f] - C[e]).T)
    sel = (f != e) & (d <= R[e] + R[f])
    return e[sel], f[sel]
