r"""Which common tangents of many circles can be free: a proof that long ones are blocked.

The tangent graph (:mod:`mobopt.geometry.tangent_graph`) needs every directed common tangent
whose segment enters no forbidden disk. Among :math:`n` disks there are :math:`4n(n-1)` of them,
but in a crowded field almost all the long ones are blocked. This module proves, for each element and
each heading, a length beyond which every tangent ray leaving it is blocked, so that only the
pairs within reach get their tangents computed and tested. The graph that results has exactly
the free tangents of the full one.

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

**Envelopes.** For element :math:`i`, family :math:`\sigma` and each of :math:`M = 256` equal
heading bins, :math:`\beta_{i\sigma}(b)` is the smallest :math:`d_{ik}` (0 for *inside*, the
exit bound for a wall) over the blocked sets that contain the whole bin, with each set shrunk by
:math:`\varepsilon = 10^{-9}` rad at both ends; :math:`\infty` when none does. A tangent leaving
:math:`i` in family :math:`\sigma` with heading in bin :math:`b` and length
:math:`L > \beta_{i\sigma}(b)` is not an edge. Read backwards, a tangent from :math:`i` to
:math:`j` is a tangent ray leaving :math:`j` (family :math:`\sigma = s_2`, heading
:math:`+\pi`), so both ends' envelopes apply, and a blocker is never an end of the tangent it
blocks (the tangent only touches its end circles, which the open sets exclude).

**Which pairs.** The envelope of every element is first built from its 24 nearest forbidden
disks (distance :math:`\rho_i` to the farthest of them). A tangent of length
:math:`L \le \rho_i` reaches a circle with :math:`d_{ij} \le \rho_i + r_i + r_j`: those near
pairs are always computed. When some bin bound exceeds :math:`\rho_i`, the element's envelope is
rebuilt from more disks (160), and the pairs beyond :math:`\rho_i` are kept only where the heading
window of all tangents between the two circles, :math:`\psi_{ij} \pm \arcsin((r_i + r_j) /
d_{ij})`, meets at both ends a block of bins whose bound reaches :math:`d_{ij} - r_i - r_j \le L`.
Every tangent of the kept pairs is then checked against both ends' envelopes at its own heading.
None of these steps drops a tangent that is free, so the graph is the one the full construction
gives (:func:`~mobopt.geometry.tangent_graph.build_tangent_graph` with ``candidates="all"``, the
oracle of the tests), only built from far fewer candidates.

**Segment tests.** The free-tangent test needs the forbidden disks near each segment: the disks
are hashed into a uniform grid of cell ``h``; a segment's candidates are the disks whose centre
lies in a cell met by its bounding box grown by the largest radius (a disk meeting the segment has
its centre within its radius of it). Arcs on circle :math:`e` can only be entered by disks that
overlap :math:`e`.
"""

from __future__ import annotations

import math

import numpy as np

from mobopt.core.lazy import lazy_attr
from mobopt.geometry.distances import point_segment_distances
from mobopt.geometry.primitives import TWO_PI

cKDTree = lazy_attr("scipy.spatial", "cKDTree")

__all__ = [
    "tangent_pairs",
    "candidate_tangents",
    "segment_hits",
    "overlap_pairs",
]

_EPS_ANGLE = 1e-9
#: nearest-disk counts of the envelope tiers of :func:`candidate_tangents`
TIERS = (24, 160)
_GROUP_STRIDE = 8.0  # > 2 pi: keeps the running maximum of one group out of the next


def tangent_pairs(C, R, I, J, sp, tol):
    r"""The four directed common tangents of each ordered pair ``(I[m], J[m])``.

    Same closed form as :func:`~mobopt.geometry.tangents.tangent_matrix` (direction pairs ``sp``,
    shape (4, 2)), on (4, m) arrays; returns ``(q, col, I, J, L, P1, P2, H)`` for the tangents that
    exist (``q`` the direction-pair index, ``col`` the index of the pair).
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
    return q, col, Ii, Jj, L, P1, P2, H


def _blocked_intervals(C, R, ii, kk, sigma, rk):
    """Blocked heading intervals ``(lo, hi, dist, pair)`` of the rays of family ``sigma`` from
    element ``ii`` by disk ``kk`` of margin radius ``rk`` (module docstring): *ahead* (blocking
    every tangent longer than ``dist = d``) and *inside* (``dist = 0``)."""
    w = C[kk] - C[ii]
    d = np.hypot(w[:, 0], w[:, 1])
    psi = np.arctan2(w[:, 1], w[:, 0])
    ri = R[ii]
    m_ = len(ii)
    with np.errstate(invalid="ignore", divide="ignore"):
        lo = np.clip((sigma * ri - rk) / d, -1.0, 1.0)
        hi = np.clip((sigma * ri + rk) / d, -1.0, 1.0)
        ok = (rk > 0) & (d > 0) & (lo < hi)
        # theta in (asin lo, asin hi) -> phi = psi - theta in (psi - asin hi, psi - asin lo)
        a1, b1 = psi - np.arcsin(hi), psi - np.arcsin(lo)
        inside_all = (rk > 0) & (ri + d < rk)
        m = (ri * ri + d * d - rk * rk) / (2 * ri * d)
        ok2 = (rk > 0) & (ri > 0) & (d > 0) & (m < 1.0) & ~inside_all
        am = np.arcsin(np.clip(m, -1.0, 1.0))
    if sigma > 0:  # sin(theta) > m: theta in (am, pi - am)
        a2, b2 = psi - (math.pi - am), psi - am
    else:  # sin(theta) < -m: theta in (-pi + am, -am)
        a2, b2 = psi + am, psi + math.pi - am
    a3, b3 = psi - math.pi, psi + math.pi + 4 * _EPS_ANGLE
    idx = np.arange(m_)
    sel = [ok, ok2, inside_all]
    los = np.concatenate([a[s] for a, s in zip((a1, a2, a3), sel)])
    his = np.concatenate([b[s] for b, s in zip((b1, b2, b3), sel)])
    dist = np.concatenate([d[ok], np.zeros(int(ok2.sum()) + int(inside_all.sum()))])
    pair = np.concatenate([idx[s] for s in sel])
    return los, his, dist, pair


def _envelope(C, R, forb, src, K, tol, walls, M):
    r"""Blocking envelopes of the elements ``src``: ``beta[s, f, b]`` bounds the length of any
    free tangent leaving ``src[s]`` in family ``f`` (:math:`\sigma = -1, +1`) with a heading in
    bin ``b`` of ``M`` equal bins of :math:`[0, 2\pi)` (``inf``: nothing proven). Only intervals
    that contain a whole bin count, so the envelope is conservative. Uses the ``K`` forbidden
    disks nearest to each source, and the walls."""
    ns = src.size
    beta = np.full((ns, 2, M), np.inf)
    dK = np.full(ns, np.inf)
    F = np.flatnonzero(forb)
    width = TWO_PI / M
    if F.size:
        kq = min(K + 1, F.size)
        dd, nb = cKDTree(C[F]).query(C[src], k=kq)
        nb = np.asarray(nb).reshape(ns, kq)
        if F.size > K + 1:
            dK = np.asarray(dd).reshape(ns, kq)[:, -1]
        rows = np.repeat(np.arange(ns), kq)
        kk = F[nb.reshape(-1)]
        ii = src[rows]
        sel = kk != ii
        rows, ii, kk = rows[sel], ii[sel], kk[sel]
        rk = R[kk] - 2 * tol
        for f, sigma in enumerate((-1.0, 1.0)):
            lo, hi, dist, pair = _blocked_intervals(C, R, ii, kk, sigma, rk[:])
            lo, hi = lo + _EPS_ANGLE, hi - _EPS_ANGLE
            b0 = np.ceil(lo / width).astype(np.int64)
            cnt = np.minimum(np.floor(hi / width).astype(np.int64) - b0, M)
            good = cnt > 0
            b0, cnt, dist, pair = b0[good], cnt[good], dist[good], pair[good]
            rep = np.repeat(np.arange(b0.size), cnt)
            b = np.mod(b0[rep] + np.arange(rep.size) - np.repeat(np.cumsum(cnt) - cnt, cnt), M)
            flat = beta[:, f, :].copy().reshape(-1)
            np.minimum.at(flat, rows[pair[rep]] * M + b, dist[rep])
            beta[:, f, :] = flat.reshape(ns, M)
    if walls is not None:
        normals, offsets, tau = walls
        alpha = np.arctan2(normals[:, 1], normals[:, 0])
        g = offsets[None, :] + tau - C[src] @ normals.T + R[src][:, None]  # (ns, W)
        edges = np.arange(M + 1) * width
        c = np.cos(edges[None, :] - alpha[:, None])  # (W, M + 1)
        cmin = np.minimum(c[:, :-1], c[:, 1:])
        opposite = np.mod(alpha + math.pi, TWO_PI)
        has_opp = (edges[None, :-1] <= opposite[:, None]) & (opposite[:, None] <= edges[None, 1:])
        cmin = np.where(has_opp, -1.0, cmin)  # (W, M)
        with np.errstate(divide="ignore", invalid="ignore"):
            bw = np.where(
                g[:, :, None] <= 0,
                0.0,
                np.where(cmin[None] > 0, g[:, :, None] / cmin[None], np.inf),
            ).min(axis=1)  # (ns, M)
        beta = np.minimum(beta, bw[:, None, :])
    return beta, dK


def _window_ok(C, R, ii, jj, cm, cwidth, tol):
    """Whether the heading window of the tangents between ``ii`` and ``jj`` meets, at ``ii`` and
    read backwards at ``jj``, a block of bins of ``cm`` (the envelope's maximum over blocks of
    bins, both families) whose bound reaches the shortest length a tangent of the pair can have."""
    nblk = cm.shape[1]
    w = C[jj] - C[ii]
    d = np.hypot(w[:, 0], w[:, 1])
    psi = np.arctan2(w[:, 1], w[:, 0])
    with np.errstate(divide="ignore", invalid="ignore"):
        delta = np.arcsin(np.minimum(1.0, (R[ii] + R[jj]) / d))
    need = d - R[ii] - R[jj] - tol
    short = ~(d > 0) | (need <= 0)
    ok = np.ones(d.size, dtype=bool)
    for ee, ang in ((ii, psi), (jj, psi + math.pi)):
        c0 = np.floor((ang - delta) / cwidth).astype(np.int64)
        c1 = np.floor((ang + delta) / cwidth).astype(np.int64)
        top = np.maximum(cm[ee, np.mod(c0, nblk)], cm[ee, np.mod(c1, nblk)])
        ok &= ((c1 - c0) > 1) | (top >= need)
    return short | ok


def _coarse_max(beta, block):
    ns, nf, M = beta.shape
    return beta.reshape(ns, nf, M // block, block).max(axis=3).max(axis=1)


def _ball_pairs(tree, centres, radii, src):
    nb = tree.query_ball_point(centres, radii, return_sorted=False)
    cnt = np.fromiter((len(x) for x in nb), dtype=np.int64, count=len(src))
    J = np.concatenate([np.asarray(x, dtype=np.int64) for x in nb]) if cnt.sum() else src[:0]
    return np.repeat(src, cnt), J


def candidate_tangents(C, R, forb, sp, tol, walls=None, M=256, tiers=None):
    r"""The tangents that may be free: ``(q, I, J, L, P1, P2, H)`` (module docstring).

    The envelope of every element is built from its ``tiers[0]`` nearest forbidden disks; those
    with a bin bound beyond the disks used are rebuilt with the next tier. The *reach* of an
    element is the distance to the farthest disk its envelope used; it is *open* when a bin bound
    exceeds its reach. Pairs: every element within reach (``min(max bound, reach) + r_i + r_j``)
    of a source, both ways; and, between two open elements, the pairs beyond reach. Pairs whose
    heading window meets no long-enough bin at both ends go; the tangents of the others are
    checked against both ends' envelopes at their own heading.
    """
    tiers = TIERS if tiers is None else tiers
    E = C.shape[0]
    width = TWO_PI / M
    block = 8
    rmax = float(R.max()) if E else 0.0
    beta_all = np.full((E, 2, M), np.inf)
    reach = np.full(E, np.inf)
    todo = np.arange(E, dtype=np.int64)
    for t_i, K in enumerate(tiers):
        if todo.size == 0:
            break
        beta, dK = _envelope(C, R, forb, todo, K, tol, walls, M)
        beta_all[todo] = beta
        reach[todo] = dK
        if t_i < len(tiers) - 1:
            todo = todo[beta.max(axis=(1, 2)) > dK]
    bmax = beta_all.max(axis=(1, 2))
    near = np.minimum(bmax, reach)
    is_open = bmax > reach
    cm = _coarse_max(beta_all, block)
    tree = cKDTree(C)
    src = np.arange(E, dtype=np.int64)
    fin = np.isfinite(near)
    I, J = _ball_pairs(tree, C[src[fin]], near[fin] + R[fin] + rmax + tol, src[fin])
    glob = np.flatnonzero(~fin)  # every disk was used and some bin is unbounded: all pairs
    if glob.size:
        I = np.concatenate([I, np.repeat(glob, E)])
        J = np.concatenate([J, np.tile(src, glob.size)])
    # both ways: a tangent into an element is a tangent out of it read backwards; the reversed
    # pair is added where the other end's own ball does not already hold it
    dij = np.hypot(*(C[J] - C[I]).T)
    back = ~(dij <= near[J] + R[J] + rmax + tol)
    I, J = np.concatenate([I, J[back]]), np.concatenate([J, I[back]])
    sel = I != J
    I, J = I[sel], J[sel]
    sel = _window_ok(C, R, I, J, cm, width * block, tol)
    I, J = [I[sel]], [J[sel]]
    # far pairs, between open elements only: a tangent longer than the reach of one end is
    # shorter than both ends' largest bounds
    opn = np.flatnonzero(is_open & fin)
    step = max(1, (1 << 21) // max(opn.size, 1))
    for o0 in range(0, opn.size, step):
        oi = np.repeat(opn[o0 : o0 + step], opn.size)
        oj = np.tile(opn, min(step, opn.size - o0))
        d = np.hypot(*(C[oj] - C[oi]).T)
        far = (d > near[oi] + R[oi] + rmax + tol) & (
            d <= np.minimum(bmax[oi], bmax[oj]) + R[oi] + R[oj] + tol
        )
        oi, oj = oi[far], oj[far]
        ok = _window_ok(C, R, oi, oj, cm, width * block, tol)
        I.append(oi[ok])
        J.append(oj[ok])
    I, J = np.concatenate(I), np.concatenate(J)
    q, _, Ii, Jj, L, P1, P2, H = tangent_pairs(C, R, I, J, sp, tol)
    # both ends: the tangent leaves Ii (family of sigma = -s1) with heading H, and, read
    # backwards, leaves Jj (sigma = s2) with heading H + pi
    b = np.minimum((H / width).astype(np.int64), M - 1)
    rb = np.mod(b + M // 2, M)
    fam_i = (sp[q, 0] < 0).astype(np.int64)
    fam_j = (sp[q, 1] > 0).astype(np.int64)
    keep = (L <= beta_all[Ii, fam_i, b]) & (L <= beta_all[Jj, fam_j, rb])
    return tuple(x[keep] for x in (q, Ii, Jj, L, P1, P2, H))


class _Grid:
    """Forbidden disks hashed by centre into square cells of side ``h``."""

    def __init__(self, C, F, h):
        self.h = h
        self.origin = C[F].min(axis=0) - h
        cell = np.floor((C[F] - self.origin) / h).astype(np.int64)
        self.nx = int(cell[:, 0].max()) + 2
        self.ny = int(cell[:, 1].max()) + 2
        key = cell[:, 0] * self.ny + cell[:, 1]
        o = np.argsort(key, kind="stable")
        self.disks = F[o]
        self.first = np.searchsorted(key[o], np.arange(self.nx * self.ny + 1))

    def near(self, item, pts):
        """``(item, disk)`` for every point ``pts[m]`` (labelled ``item[m]``) and every disk whose
        centre lies in the 3 x 3 cells around the point's cell."""
        cell = np.floor((pts - self.origin) / self.h).astype(np.int64)
        inside = (
            (cell[:, 0] >= -1)
            & (cell[:, 0] <= self.nx)
            & (cell[:, 1] >= -1)
            & (cell[:, 1] <= self.ny)
        )
        item, cell = item[inside], cell[inside]
        its, keys = [], []
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                cx, cy = cell[:, 0] + dx, cell[:, 1] + dy
                ok = (cx >= 0) & (cx < self.nx) & (cy >= 0) & (cy < self.ny)
                its.append(item[ok])
                keys.append(cx[ok] * self.ny + cy[ok])
        it, key = np.concatenate(its), np.concatenate(keys)
        a, b = self.first[key], self.first[key + 1]
        cnt = b - a
        it = np.repeat(it, cnt)
        pos = np.arange(it.size) - np.repeat(np.cumsum(cnt) - cnt, cnt) + np.repeat(a, cnt)
        return it, self.disks[pos]


def segment_hits(C, R, forbidden, P1, P2, I, J, tol, chunk=1 << 20):
    r"""Whether each segment ``[P1, P2]`` (leaving element ``I``, reaching ``J``) comes closer
    than ``R_f - tol`` to the centre of a forbidden disk ``f`` other than ``I`` and ``J``.

    Points are sampled along each segment at most ``h / 2`` apart, ``h = 2 max R_f`` the cell
    side of a grid of the disk centres: a disk that meets the segment has its centre within
    :math:`R_f + h/4 < h` of a sample, hence in the 3 x 3 cells around it; only those disks get
    the exact distance test."""
    F = np.flatnonzero(forbidden)
    n = P1.shape[0]
    hit = np.zeros(n, dtype=bool)
    if F.size == 0 or n == 0:
        return hit
    h = max(2.0 * float(R[F].max()), 1e-9)
    grid = _Grid(C, F, h)
    L = np.hypot(*(P2 - P1).T)
    ns = np.ceil(L / (h / 2)).astype(np.int64) + 1  # samples per segment, ends included
    cum = np.cumsum(ns)
    cuts = np.searchsorted(cum, np.arange(chunk, cum[-1], chunk))
    bounds = np.unique(np.r_[0, cuts, n])
    for s0, s1 in zip(bounds[:-1], bounds[1:]):
        k = ns[s0:s1]
        item = np.repeat(np.arange(s0, s1), k)
        frac = (np.arange(item.size) - np.repeat(np.cumsum(k) - k, k)) / np.repeat(
            np.maximum(k - 1, 1), k
        )
        pts = P1[item] + frac[:, None] * (P2[item] - P1[item])
        it, f = grid.near(item, pts)
        sel = (f != I[it]) & (f != J[it])
        it, f = it[sel], f[sel]
        if it.size:
            bad = point_segment_distances(C[f], P1[it], P2[it]) < R[f] - tol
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
    e, k = _ball_pairs(tree, C[elements], R[elements] + rmax, elements)
    f = F[k]
    d = np.hypot(*(C[f] - C[e]).T)
    sel = (f != e) & (d <= R[e] + R[f])
    return e[sel], f[sel]
