"""The pruned tangent graph (candidates='visible') has exactly the free tangents of the full one."""

from __future__ import annotations

import math

import numpy as np
import pytest

import mobopt.geometry.visibility as visibility
from mobopt.geometry.polygons import RoundedPolygon
from mobopt.geometry.primitives import Pose
from mobopt.geometry.regions import ConvexRegion, restrict_to_region
from mobopt.geometry.tangent_graph import build_tangent_graph, shortest_path

pytestmark = pytest.mark.unit


def _segments(g):
    """The tangent edges of a graph as rounded end-point pairs."""
    out = set()
    for (_u, _v), k in g._edge_index.items():
        if g._edge_kind[k] == 0:
            a, b = g._edge_a[k], g._edge_b[k]
            out.add(tuple(round(float(x), 6) for x in (a[0], a[1], b[0], b[1])))
    return out


def _field(seed, n, dense=False):
    rng = np.random.default_rng(seed)
    w, h = (120.0, 60.0) if dense else (float(rng.uniform(150, 500)), float(rng.uniform(60, 250)))
    pts = np.c_[rng.uniform(0, w, n), rng.uniform(0, h, n)]
    radii = rng.uniform(4, 9, n) if dense else rng.uniform(1, 15, n)
    return [(tuple(p), float(r)) for p, r in zip(pts, radii)], w, h


def _both(circles, region=None, **kw):
    graphs = []
    for mode in ("all", "visible"):
        g = build_tangent_graph(
            circles,
            forbidden="all",
            candidates=mode,
            region=region if mode == "visible" else None,
            **kw,
        )
        graphs.append(restrict_to_region(g, region) if region is not None else g)
    return graphs


@pytest.mark.parametrize("tiers", [(3, 8), (2, 5, 12), visibility.TIERS])
@pytest.mark.parametrize("seed", range(6))
def test_visible_pairs_keep_every_free_tangent(monkeypatch, seed, tiers):
    # small tiers make most elements "open" and exercise the far pairs and both-end envelopes
    monkeypatch.setattr(visibility, "TIERS", tiers)
    circles, w, h = _field(seed, 20 + 12 * seed, dense=seed % 3 == 0)
    region = ConvexRegion.rectangle(-5, -5, w + 5, h + 5) if seed % 2 else None
    start = Pose(-2.0, h / 2, 0.0) if seed % 2 else (-2.0, h / 2)
    full, pruned = _both(circles, region, start=start, goal=(w + 2, h / 3), turning_radius=1.5)
    assert _segments(full) == _segments(pruned)
    la, lb = shortest_path(full)[0], shortest_path(pruned)[0]
    assert la == pytest.approx(lb, rel=1e-12) or (math.isinf(la) and math.isinf(lb))


def test_visible_pairs_with_polygons_and_a_disk_region(monkeypatch):
    monkeypatch.setattr(visibility, "TIERS", (3, 6))
    circles, w, h = _field(7, 25)
    poly = RoundedPolygon([(60, 20), (90, 20), (80, 50)], 2.0)
    region = ConvexRegion.circle(w / 2, h / 2, max(w, h))
    kw = dict(start=(-2.0, h / 2), goal=(w + 2, h / 3), obstacles=[poly, ((30.0, 30.0), 4.0)])
    full, pruned = _both(circles, region, **kw)
    assert _segments(full) == _segments(pruned)
    assert shortest_path(full)[0] == pytest.approx(shortest_path(pruned)[0], rel=1e-12)


def test_envelope_bounds_hold_on_sampled_rays():
    # every finite bin bound is a length beyond which a ray of that family and heading enters a disk
    rng = np.random.default_rng(3)
    circles, _w, _h = _field(3, 60, dense=True)
    C = np.array([c for c, _ in circles])
    R = np.array([r for _, r in circles])
    forb = np.ones(len(R), dtype=bool)
    src = np.arange(10)
    M = 64
    beta, _ = visibility._envelope(C, R, forb, src, 12, 1e-9, None, M)
    for s in src:
        for f, sigma in enumerate((-1.0, 1.0)):
            for b in rng.choice(M, 8, replace=False):
                if not np.isfinite(beta[s, f, b]):
                    continue
                phi = (b + rng.uniform(0.01, 0.99)) * 2 * math.pi / M
                u = np.array([math.cos(phi), math.sin(phi)])
                nrm = np.array([-u[1], u[0]])
                p = C[s] + sigma * R[s] * nrm
                q = p + (beta[s, f, b] + 1e-6) * u
                ts = np.linspace(0.0, 1.0, 4001)[:, None]
                pts = p + ts * (q - p)
                others = np.delete(np.arange(len(R)), s)
                d = np.hypot(*(pts[:, None, :] - C[others][None]).transpose(2, 0, 1))
                assert (d < R[others][None] - 1e-9).any(), (s, f, b)
