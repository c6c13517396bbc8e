"""Tangents and tangent-graph paths against OMPL's Dubins distance (an independent oracle)."""

import math

import numpy as np
import pytest

from mobopt.geometry import (
    Pose,
    all_circle_tangents,
    angle_of,
    arc_sweep,
    build_tangent_graph,
    is_smooth,
    path_length,
    pose_circles,
    shortest_path,
)

ob = pytest.importorskip("ompl.base")

pytestmark = pytest.mark.unit

TAU = 2 * math.pi


def _dubins(space, a, b):
    # the Python wrapper owns states from allocState (calling freeState as well double-frees)
    s1, s2 = space.allocState(), space.allocState()
    s1.setXY(a[0], a[1])
    s1.setYaw(a[2])
    s2.setXY(b[0], b[1])
    s2.setYaw(b[2])
    return space.distance(s1, s2)


def _ccc(A: Pose, B: Pose, R: float) -> float:
    """Shortest CCC (LRL or RLR) path, closed form: a middle circle touching both end circles.

    The middle circle's centre lies at distance 2R from both end-circle centres (two choices);
    the path rides the start circle to the contact point, the middle circle (opposite
    direction) to the next contact point and the goal circle to B.
    """
    best = math.inf
    for (ca, s), (cb, s_b) in zip(pose_circles(A, R), pose_circles(B, R)):
        assert s == s_b
        ca, cb = np.asarray(ca), np.asarray(cb)
        D = cb - ca
        d = float(np.hypot(*D))
        if d == 0 or d > 4 * R:
            continue
        h = math.sqrt(max(4 * R * R - d * d / 4, 0.0))
        mid = (ca + cb) / 2
        nrm = np.array([-D[1], D[0]]) / d
        for sg in (1, -1):
            cm = mid + sg * h * nrm
            p1 = (ca + cm) / 2
            p2 = (cb + cm) / 2
            l1 = abs(arc_sweep(angle_of(ca, A.point), angle_of(ca, p1), s))
            l2 = abs(arc_sweep(angle_of(cm, p1), angle_of(cm, p2), -s))
            l3 = abs(arc_sweep(angle_of(cb, p2), angle_of(cb, B.point), s))
            best = min(best, R * (l1 + l2 + l3))
    return best


def test_straight_tangent_is_a_dubins_optimum():
    """A tangent's end configurations are collinear and aligned: the Dubins optimum is the line."""
    rng = np.random.default_rng(20)
    R = 1.5
    space = ob.DubinsStateSpace(R)
    checked = 0
    for _ in range(60):
        c1, c2 = rng.uniform(-15, 15, (2, 2))
        for (_s1, _s2), t in all_circle_tangents(c1, R, c2, R).items():
            if t.length < 1e-6:
                continue
            d = _dubins(space, (*t.start, t.heading), (*t.end, t.heading))
            assert d == pytest.approx(t.length, rel=1e-9, abs=1e-9)
            checked += 1
    assert checked > 150


def test_graph_pose_to_pose_matches_dubins():
    """Tangent-graph length >= Dubins distance, with equality unless the optimum is CCC."""
    rng = np.random.default_rng(21)
    R = 2.0
    space = ob.DubinsStateSpace(R)
    csc_cases = ccc_cases = 0
    for k in range(150):
        scale = 3.0 if k % 3 == 0 else 20.0  # near poses make CCC optima likely
        A = Pose(*rng.uniform(-scale, scale, 2), rng.uniform(0, TAU))
        B = Pose(*rng.uniform(-scale, scale, 2), rng.uniform(0, TAU))
        g = build_tangent_graph([], start=A, goal=B, turning_radius=R)
        L, pcs = shortest_path(g)
        assert pcs is not None
        assert path_length(pcs) == pytest.approx(L, rel=1e-12, abs=1e-12)
        assert is_smooth(pcs)
        d = _dubins(space, (A.x, A.y, A.heading), (B.x, B.y, B.heading))
        assert L >= d - 1e-7
        ccc = _ccc(A, B, R)
        assert min(L, ccc) == pytest.approx(d, rel=1e-7, abs=1e-7)
        if L <= d + 1e-7:
            csc_cases += 1
        else:
            ccc_cases += 1
    assert csc_cases >= 100 and ccc_cases >= 3, (csc_cases, ccc_cases)
