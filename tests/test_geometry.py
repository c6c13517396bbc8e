"""Geometry layer: closed forms, tangents, polygons, exact intersection tests, paths, tangent graph."""

import math

import numpy as np
import pytest

from mobopt.geometry import (
    Arc,
    Line,
    Pose,
    RoundedPolygon,
    all_circle_tangents,
    angle_diff,
    angle_of,
    arc_hits_disk,
    arc_hits_polygon,
    arc_length,
    arc_segment_distance,
    arc_sweep,
    build_tangent_graph,
    circle_point_tangent,
    circle_polygon_tangents,
    circle_tangent,
    heading_gaps,
    heading_on_circle,
    is_smooth,
    path_from_json,
    path_length,
    path_to_json,
    piece_from_json,
    piece_to_json,
    point_arc_distance,
    point_circle_tangent,
    point_segment_distance,
    polygon_circle_tangents,
    polygon_polygon_tangents,
    pose_circles,
    reading_arc_length,
    segment_hits_disk,
    segment_hits_polygon,
    segment_segment_distance,
    shortest_path,
    tangent_matrix,
    wrap_angle,
)

pytestmark = pytest.mark.unit

TAU = 2 * math.pi


def _dist_line(c, t):
    """Unsigned distance from point c to the infinite line of tangent t."""
    u = np.array([math.cos(t.heading), math.sin(t.heading)])
    w = np.asarray(c) - np.asarray(t.start)
    return abs(float(u[0] * w[1] - u[1] * w[0]))


def _random_circle_pair(rng):
    c1 = rng.uniform(-10, 10, 2)
    c2 = rng.uniform(-10, 10, 2)
    return c1, rng.uniform(0.1, 3), c2, rng.uniform(0.1, 3)


def _sample_arc(arc, n=4001):
    a = arc.start_angle + np.linspace(0.0, arc.sweep, n)
    return np.asarray(arc.center) + arc.radius * np.stack([np.cos(a), np.sin(a)], axis=1)


def _sample_segment(a, b, n=4001):
    t = np.linspace(0.0, 1.0, n)[:, None]
    return np.asarray(a) + t * (np.asarray(b) - np.asarray(a))


def _sample_rounded_boundary(poly, per_edge=400, per_corner=400):
    """Dense sample of the grown boundary: pushed-out edges and corner arcs (test oracle)."""
    pts = []
    v, nrm, d = poly.vertices, poly.normals, poly.offset
    m = len(v)
    for i in range(m):
        a, b = v[i] + d * nrm[i], v[(i + 1) % m] + d * nrm[i]
        pts.append(_sample_segment(a, b, per_edge))
        if d > 0:
            a0 = math.atan2(nrm[i - 1][1], nrm[i - 1][0])
            a1 = math.atan2(nrm[i][1], nrm[i][0])
            sw = arc_sweep(a0, a1, 1)
            ang = a0 + np.linspace(0, sw, per_corner)
            pts.append(v[i] + d * np.stack([np.cos(ang), np.sin(ang)], axis=1))
    return np.concatenate(pts)


def _random_convex_polygon(rng, center=(0.0, 0.0), rad=3.0, m=None):
    m = m or int(rng.integers(3, 8))
    ang = np.sort(rng.uniform(0, TAU, m))
    while np.min(np.diff(np.r_[ang, ang[0] + TAU])) < 0.3:
        ang = np.sort(rng.uniform(0, TAU, m))
    rr = rad * rng.uniform(0.7, 1.0)
    return np.asarray(center) + rr * np.stack([np.cos(ang), np.sin(ang)], axis=1)


# ---------------------------------------------------------------- primitives and arcs


def test_wrap_angle_and_headings():
    assert wrap_angle(-math.pi / 2) == pytest.approx(1.5 * math.pi)
    assert wrap_angle(5 * math.pi) == pytest.approx(math.pi)
    assert wrap_angle(TAU) == 0.0
    w = wrap_angle(np.array([-1e-18, -TAU, 7.0, -7.0]))
    assert np.all((w >= 0) & (w < TAU))
    assert w[2] == pytest.approx(7.0 - TAU) and w[3] == pytest.approx(-7.0 + 2 * TAU)
    assert heading_on_circle((0, 0), 0.0, 1) == pytest.approx(math.pi / 2)
    assert heading_on_circle((0, 0), 0.0, -1) == pytest.approx(1.5 * math.pi)
    assert angle_of((1, 1), (1, 0)) == pytest.approx(1.5 * math.pi)
    assert angle_diff(0.1, TAU - 0.1) == pytest.approx(0.2)
    with pytest.raises(ValueError):
        heading_on_circle((0, 0), 0.0, 0)


def test_arc_sweep_and_length_closed_forms():
    r = 2.5
    assert arc_sweep(0, math.pi / 2, 1) == pytest.approx(math.pi / 2)
    assert arc_sweep(0, math.pi / 2, -1) == pytest.approx(-1.5 * math.pi)
    assert arc_sweep(math.pi / 2, 0, -1) == pytest.approx(-math.pi / 2)
    assert arc_sweep(1.0, 1.0, 1) == 0.0 and arc_sweep(1.0, 1.0 + TAU, -1) == 0.0
    assert arc_length(0, math.pi / 2, 1, r) == pytest.approx(math.pi * r / 2)
    assert arc_length(0, math.pi / 2, -1, r) == pytest.approx(3 * math.pi * r / 2)
    assert arc_length(3.0, 3.0 - 0.25, 1, r) == pytest.approx(r * (TAU - 0.25))


def test_arc_piece_properties_and_loops():
    a = Arc((1.0, 2.0), 2.0, 0.0, math.pi / 2)
    assert a.length == pytest.approx(math.pi)
    assert a.start_point == pytest.approx((3.0, 2.0)) and a.end_point == pytest.approx((1.0, 4.0))
    assert a.start_heading == pytest.approx(math.pi / 2) and a.end_heading == pytest.approx(math.pi)
    assert a.direction == 1
    loop = Arc((0.0, 0.0), 3.0, 0.5, -(TAU * 2 + 1.0))  # two full loops clockwise plus one radian
    assert loop.length == pytest.approx(3.0 * (2 * TAU + 1.0))
    assert loop.direction == -1
    assert loop.end_angle == pytest.approx(wrap_angle(0.5 - 1.0))
    assert loop.end_heading == pytest.approx(wrap_angle(-0.5 - math.pi / 2))
    with pytest.raises(ValueError):
        Arc((0, 0), -1.0, 0.0, 1.0)


def test_reading_rule_exact_multiples_and_just_above():
    r = 3.0
    loop = TAU * r
    assert reading_arc_length(5.0, 4.0, r) == 5.0  # enough already
    assert reading_arc_length(5.0, 5.0, r) == 5.0
    for m in (1, 2, 3, 7):
        for a in (0.0, 0.1, 1.7, 5.0):
            ell = a + m * loop  # exact multiple (in floating point, up to rounding)
            assert reading_arc_length(a, ell, r) == pytest.approx(a + m * loop, rel=1e-12)
            assert reading_arc_length(a, ell * (1 + 1e-7), r) == pytest.approx(
                a + (m + 1) * loop, rel=1e-12
            )
    assert reading_arc_length(1.0, 1.0 + 1e-6, r) == pytest.approx(1.0 + loop)
    # the rounding trap: 0.1 + 3 * (2 pi 0.7) computed in floating point
    rr = 0.7
    ell = 0.1 + 3 * (TAU * rr)
    assert reading_arc_length(0.1, ell, rr) == pytest.approx(0.1 + 3 * TAU * rr, rel=1e-12)
    with pytest.raises(ValueError):
        reading_arc_length(1.0, 2.0, 0.0)


def test_line_piece():
    ln = Line((1, 1), (4, 5))
    assert ln.length == 5.0
    assert ln.heading == pytest.approx(math.atan2(4, 3))
    assert math.isnan(Line((1, 1), (1, 1)).heading)


# ---------------------------------------------------------------- tangents


@pytest.mark.parametrize("r,d", [(1.0, 5.0), (2.0, 4.0), (0.5, 10.0), (3.0, 6.5)])
def test_equal_circles_outer_and_inner_lengths(r, d):
    c1, c2 = (0.3, -1.0), (0.3 + d * math.cos(0.7), -1.0 + d * math.sin(0.7))
    ts = all_circle_tangents(c1, r, c2, r)
    assert ts[(1, 1)].length == pytest.approx(d) and ts[(-1, -1)].length == pytest.approx(d)
    inner = math.sqrt(d * d - 4 * r * r)
    assert ts[(1, -1)].length == pytest.approx(inner, abs=1e-12)
    assert ts[(-1, 1)].length == pytest.approx(inner, abs=1e-12)


def test_tangent_existence():
    # overlapping equal circles: only the two outer tangents
    assert set(all_circle_tangents((0, 0), 1.0, (1.5, 0), 1.0)) == {(1, 1), (-1, -1)}
    # circle inside another: none
    assert all_circle_tangents((0, 0), 3.0, (0.5, 0), 1.0) == {}
    # concentric / identical: none
    assert circle_tangent((0, 0), 1.0, 1, (0, 0), 1.0, 1) is None
    # externally touching: inner tangents of length 0 at the contact point
    t = circle_tangent((0, 0), 1.0, 1, (2, 0), 1.0, -1)
    assert t.length == pytest.approx(0.0, abs=1e-12) and t.start == pytest.approx((1.0, 0.0))


@pytest.mark.parametrize("d,r", [(5.0, 3.0), (2.0, 1.0), (10.0, 0.1)])
def test_point_circle_tangent_length(d, r):
    p, c = (1.0, 2.0), (1.0 + d, 2.0)
    for s in (1, -1):
        t = point_circle_tangent(p, c, r, s)
        assert t.length == pytest.approx(math.sqrt(d * d - r * r))
        assert t.start == pytest.approx(p)
        assert math.hypot(t.end[0] - c[0], t.end[1] - c[1]) == pytest.approx(r)
        assert angle_diff(t.heading, heading_on_circle(c, angle_of(c, t.end), s)) < 1e-12
        back = circle_point_tangent(c, r, s, p)
        assert back.length == pytest.approx(math.sqrt(d * d - r * r))
        assert back.end == pytest.approx(p)
    assert point_circle_tangent((0.5, 0.0), (0, 0), 1.0, 1) is None


def test_heading_consistency_random_pairs():
    rng = np.random.default_rng(1)
    checked = 0
    for _ in range(100):
        c1, r1, c2, r2 = _random_circle_pair(rng)
        for (s1, s2), t in all_circle_tangents(c1, r1, c2, r2).items():
            checked += 1
            for c, r, s, p in ((c1, r1, s1, t.start), (c2, r2, s2, t.end)):
                assert math.hypot(p[0] - c[0], p[1] - c[1]) == pytest.approx(r, abs=1e-9)
                assert angle_diff(t.heading, heading_on_circle(c, angle_of(c, p), s)) < 1e-9
                # the line touches the circle: distance from the centre to the line is exactly r
                assert _dist_line(c, t) == pytest.approx(r, abs=1e-9)
                assert not segment_hits_disk(t.start, t.end, c, r)
                assert segment_hits_disk(t.start, t.end, c, r * 1.001 + 1e-3) or t.length < 1e-6
            assert t.end == pytest.approx(
                tuple(
                    np.asarray(t.start)
                    + t.length * np.array([math.cos(t.heading), math.sin(t.heading)])
                ),
                abs=1e-9,
            )
    assert checked > 200


def test_tangent_matrix_matches_scalar():
    rng = np.random.default_rng(2)
    n = 12
    cs = rng.uniform(-10, 10, (n, 2))
    rs = rng.uniform(0, 2, n)
    rs[3] = 0.0
    tm = tangent_matrix(cs, rs)
    assert tm.length.shape == (4, n, n) and tm.start.shape == (4, n, n, 2)
    from mobopt.geometry import DIRECTION_PAIRS

    for q, (s1, s2) in enumerate(DIRECTION_PAIRS):
        for i in range(n):
            assert np.isnan(tm.length[q, i, i])
            for j in range(n):
                if i == j:
                    continue
                t = circle_tangent(cs[i], rs[i], s1, cs[j], rs[j], s2)
                if t is None:
                    assert np.isnan(tm.length[q, i, j])
                else:
                    assert tm.length[q, i, j] == pytest.approx(t.length, abs=1e-12)
                    assert tm.start[q, i, j] == pytest.approx(t.start, abs=1e-12)
                    assert tm.end[q, i, j] == pytest.approx(t.end, abs=1e-12)
                    assert angle_diff(tm.heading[q, i, j], t.heading) < 1e-12


def test_pose_circles():
    pose = Pose(1.0, 2.0, 0.4)
    (cl, sl), (cr, sr) = pose_circles(pose, 2.0)
    assert (sl, sr) == (1, -1)
    for c, s in ((cl, sl), (cr, sr)):
        assert math.hypot(c[0] - 1.0, c[1] - 2.0) == pytest.approx(2.0)
        assert angle_diff(heading_on_circle(c, angle_of(c, pose.point), s), 0.4) < 1e-12
    # the left circle is to the left of the heading
    w = np.subtract(cl, pose.point)
    assert math.cos(0.4) * w[1] - math.sin(0.4) * w[0] > 0


# ---------------------------------------------------------------- rounded polygons


def test_polygon_validation_messages():
    with pytest.raises(ValueError, match="at least 3"):
        RoundedPolygon([(0, 0), (1, 0)], 0.5)
    with pytest.raises(ValueError, match="clockwise"):
        RoundedPolygon([(0, 0), (0, 1), (1, 1), (1, 0)], 0.5)
    with pytest.raises(ValueError, match="not convex.*vertex 2"):
        RoundedPolygon([(0, 0), (2, 0), (1, 0.5), (2, 2), (0, 2)], 0.5)
    with pytest.raises(ValueError, match="repeated point: vertices 1 and 2"):
        RoundedPolygon([(0, 0), (1, 0), (1, 0), (1, 1)], 0.5)
    with pytest.raises(ValueError, match="collinear"):
        RoundedPolygon([(0, 0), (1, 0), (2, 0), (1, 1)], 0.5)
    with pytest.raises(ValueError, match="offset"):
        RoundedPolygon([(0, 0), (1, 0), (1, 1)], -0.1)
    star = [(math.cos(a), math.sin(a)) for a in np.arange(5) * 4 * math.pi / 5]
    with pytest.raises(ValueError, match="self-intersecting"):
        RoundedPolygon(star, 0.1)


def test_polygon_distance_and_contains_against_sampling():
    rng = np.random.default_rng(3)
    for _ in range(10):
        poly = RoundedPolygon(_random_convex_polygon(rng), rng.uniform(0.0, 1.5))
        bnd = _sample_rounded_boundary(poly, 600, 600)
        pts = rng.uniform(-6, 6, (200, 2))
        d = poly.distance(pts)
        sampled = np.min(np.hypot(*(pts[:, None, :] - bnd[None]).transpose(2, 0, 1)), axis=1)
        assert np.allclose(np.abs(d), sampled, atol=2e-2)
        # sign: inside the grown region iff some point of the polygon is within the offset
        seg = np.stack([poly.vertices, np.roll(poly.vertices, -1, 0)], 1)
        inside_poly = np.all(poly.edge_values(pts) <= 0, axis=1)
        dpoly = np.min([point_segment_distance(pts, a, b) for a, b in seg], axis=0)
        truth = inside_poly | (dpoly < poly.offset)
        clear = np.abs(d) > 1e-6
        assert np.array_equal((d < 0)[clear], truth[clear])
        assert np.array_equal(poly.contains(pts)[clear], truth[clear])
    sq = RoundedPolygon([(0, 0), (2, 0), (2, 2), (0, 2)], 1.0)
    assert not sq.contains((3.0, 1.0)) and sq.contains((3.0, 1.0), strict=False)  # boundary point
    assert sq.distance((4.0, 1.0)) == pytest.approx(1.0)
    assert sq.distance((1.0, 1.0)) == pytest.approx(-2.0)
    assert sq.distance((3.0, 3.0)) == pytest.approx(math.sqrt(2) - 1)
    assert sq.corner_circles()[2] == ((2.0, 2.0), 1.0)


def _check_support(tg, poly, tol=1e-9):
    """The tangent's line leaves all of the rounded polygon on one side and touches it."""
    u = np.array([math.cos(tg.heading), math.sin(tg.heading)])
    nu = np.array([-u[1], u[0]])
    off_v = (poly.vertices - np.asarray(tg.start)) @ nu
    side = 1 if np.median(off_v) > 0 else -1
    assert np.all(side * off_v >= poly.offset - tol)
    bnd = _sample_rounded_boundary(poly)
    off_b = side * ((bnd - np.asarray(tg.start)) @ nu)
    assert off_b.min() >= -1e-9 and off_b.min() < 1e-4  # supports and touches
    return side


def test_circle_polygon_tangents_support_and_count():
    rng = np.random.default_rng(4)
    for _ in range(25):
        poly = RoundedPolygon(_random_convex_polygon(rng), rng.uniform(0.0, 1.0))
        ang = rng.uniform(0, TAU)
        c = 9.0 * np.array([math.cos(ang), math.sin(ang)])
        r = rng.uniform(0.0, 2.0)
        for s in (1, -1):
            out = circle_polygon_tangents(c, r, s, poly)
            assert len(out) == 2
            assert {sp for _, sp, _ in out} == {1, -1}
            for i, sp, tg in out:
                side = _check_support(tg, poly)
                if poly.offset > 0:
                    assert side == sp
                    v = poly.vertices[i]
                    assert math.hypot(tg.end[0] - v[0], tg.end[1] - v[1]) == pytest.approx(
                        poly.offset
                    )
                    assert (
                        angle_diff(tg.heading, heading_on_circle(v, angle_of(v, tg.end), sp)) < 1e-9
                    )
                assert math.hypot(tg.start[0] - c[0], tg.start[1] - c[1]) == pytest.approx(r)
            back = polygon_circle_tangents(poly, c, r, s)
            assert len(back) == 2
            for _i, _sp, tg in back:
                _check_support(tg, poly)
                assert math.hypot(tg.end[0] - c[0], tg.end[1] - c[1]) == pytest.approx(r)


def test_point_polygon_tangents_hit_extreme_vertices():
    """Offset 0 and a point: the two tangents end at the vertices of extreme polar angle."""
    rng = np.random.default_rng(5)
    for _ in range(20):
        v = _random_convex_polygon(rng)
        poly = RoundedPolygon(v, 0.0)
        p = np.array([10.0, rng.uniform(-3, 3)])
        rel = np.arctan2(v[:, 1] - p[1], v[:, 0] - p[0])  # around pi for points to the left
        rel = np.mod(rel, TAU)
        expect = {int(np.argmin(rel)), int(np.argmax(rel))}
        got = {i for i, _, _ in circle_polygon_tangents(p, 0.0, 1, poly)}
        assert got == expect


def test_polygon_polygon_tangents():
    rng = np.random.default_rng(6)
    for _ in range(8):
        p1 = RoundedPolygon(_random_convex_polygon(rng, (-6, 0), 2.5), rng.uniform(0, 0.8))
        p2 = RoundedPolygon(_random_convex_polygon(rng, (6, 1), 2.5), rng.uniform(0, 0.8))
        out = polygon_polygon_tangents(p1, p2)
        assert len(out) == 4  # two outer, two inner support lines
        for _i, _s1, _j, _s2, tg in out:
            _check_support(tg, p1)
            _check_support(tg, p2)


# ---------------------------------------------------------------- intersections


def test_distances_against_sampling():
    rng = np.random.default_rng(7)
    for _ in range(60):
        p = rng.uniform(-5, 5, 2)
        a, b, c, d = rng.uniform(-5, 5, (4, 2))
        sa = _sample_segment(a, b)
        assert point_segment_distance(p, a, b) == pytest.approx(
            np.hypot(*(sa - p).T).min(), abs=5e-3
        )
        assert point_segment_distance(p, a, b) <= np.hypot(*(sa - p).T).min() + 1e-12
        # pair oracles: dense samples of one piece against the (separately checked) exact
        # point-segment distance to the other; the sampled minimum is >= the true one and
        # exceeds it by at most the sample spacing
        brute = point_segment_distance(_sample_segment(c, d), a, b).min()
        assert segment_segment_distance(a, b, c, d) == pytest.approx(brute, abs=5e-3)
        assert segment_segment_distance(a, b, c, d) <= brute + 1e-12
        arc = Arc(
            tuple(rng.uniform(-3, 3, 2)),
            rng.uniform(0.2, 3),
            rng.uniform(0, TAU),
            rng.choice([-1, 1]) * rng.uniform(0.1, 8.0),
        )  # includes loops beyond 2 pi
        sarc = _sample_arc(arc)
        assert point_arc_distance(p, arc) == pytest.approx(np.hypot(*(sarc - p).T).min(), abs=5e-3)
        assert point_arc_distance(p, arc) <= np.hypot(*(sarc - p).T).min() + 1e-12
        brute = point_segment_distance(_sample_arc(arc, 20000), a, b).min()
        assert arc_segment_distance(arc, a, b) == pytest.approx(brute, abs=5e-3)
        assert arc_segment_distance(arc, a, b) <= brute + 1e-12


def test_distance_special_cases():
    assert segment_segment_distance((0, 0), (2, 2), (0, 2), (2, 0)) == 0.0  # crossing
    assert segment_segment_distance((0, 0), (1, 0), (2, 0), (3, 0)) == pytest.approx(
        1.0
    )  # collinear
    full = Arc((0, 0), 1.0, 0.3, -TAU)
    assert point_arc_distance((3, 0), full) == pytest.approx(2.0)
    half = Arc((0, 0), 1.0, 0.0, math.pi)  # upper half
    assert point_arc_distance((0, -3), half) == pytest.approx(math.hypot(1, 3))
    assert point_arc_distance((0, 0), half) == pytest.approx(1.0)
    assert arc_segment_distance(half, (-2, 2), (2, 2)) == pytest.approx(
        1.0
    )  # interior critical point
    assert arc_segment_distance(half, (-2, -0.5), (2, -0.5)) == pytest.approx(0.5)  # end points
    assert arc_segment_distance(half, (0, 0), (0, 5)) == 0.0  # crosses


def _sampled_hit_verdict(values, margin):
    """From sampled signed values along a piece: True (surely hits), False (surely not), None."""
    m = values.min()
    if m < -margin:
        return True
    if m > margin:
        return False
    return None


def test_disk_hits_against_sampling():
    rng = np.random.default_rng(8)
    decided = 0
    for _ in range(400):
        c = rng.uniform(-3, 3, 2)
        r = rng.uniform(0.5, 3)
        a, b = rng.uniform(-6, 6, (2, 2))
        pts = _sample_segment(a, b)
        h = np.hypot(*(b - a)) / 4000
        v = _sampled_hit_verdict(np.hypot(*(pts - c).T) - r, h + 1e-9)
        if v is not None:
            decided += 1
            assert segment_hits_disk(a, b, c, r) == v
        arc = Arc(
            tuple(rng.uniform(-3, 3, 2)),
            rng.uniform(0.2, 3),
            rng.uniform(0, TAU),
            rng.choice([-1, 1]) * rng.uniform(0.1, 7.0),
        )
        pts = _sample_arc(arc)
        h = arc.length / 4000
        v = _sampled_hit_verdict(np.hypot(*(pts - c).T) - r, h + 1e-9)
        if v is not None:
            decided += 1
            assert arc_hits_disk(arc, c, r) == v
    assert decided > 700


def test_touching_is_not_hitting():
    # tangent segment to a disk, and the same segment pushed into it by 1e-6
    assert not segment_hits_disk((-5, 1), (5, 1), (0, 0), 1.0)
    assert segment_hits_disk((-5, 1 - 1e-6), (5, 1 - 1e-6), (0, 0), 1.0)
    # arc of an externally touching circle
    assert not arc_hits_disk(Arc((2, 0), 1.0, math.pi / 2, math.pi), (0, 0), 1.0)
    assert arc_hits_disk(Arc((2 - 1e-6, 0), 1.0, math.pi / 2, math.pi), (0, 0), 1.0)
    # grown edges and exterior corner arcs of a rounded polygon touch it
    for off in (0.0, 0.7):
        poly = RoundedPolygon([(0, 0), (3, 0), (3, 2), (0, 2)], off)
        for a, b in poly.grown_edges():
            assert not segment_hits_polygon(a, b, poly)
        if off > 0:
            for i, (v, d) in enumerate(poly.corner_circles()):
                a0 = math.atan2(*poly.normals[i - 1][::-1])
                sw = arc_sweep(a0, math.atan2(*poly.normals[i][::-1]), 1)
                assert not arc_hits_polygon(Arc(v, d, a0, sw), poly)
                # the rest of the corner circle lies inside the grown polygon
                assert arc_hits_polygon(Arc(v, d, a0 + sw + 0.01, TAU - sw - 0.02), poly)
        assert segment_hits_polygon((-1, 1), (4, 1), poly)  # straight through
        assert not segment_hits_polygon((-1, 2 + off), (4, 2 + off), poly)  # along the top
        assert segment_hits_polygon((-1, 2 + off - 1e-6), (4, 2 + off - 1e-6), poly)


def test_polygon_hits_against_sampling():
    rng = np.random.default_rng(9)
    decided = 0
    for k in range(80):
        off = 0.0 if k % 3 == 0 else rng.uniform(0.05, 1.2)
        poly = RoundedPolygon(_random_convex_polygon(rng), off)
        a, b = rng.uniform(-6, 6, (2, 2))
        pts = _sample_segment(a, b, 2000)
        v = _sampled_hit_verdict(poly.distance(pts), np.hypot(*(b - a)) / 2000 + 1e-9)
        if v is not None:
            decided += 1
            assert segment_hits_polygon(a, b, poly) == v
        arc = Arc(
            tuple(rng.uniform(-4, 4, 2)),
            rng.uniform(0.3, 4),
            rng.uniform(0, TAU),
            rng.choice([-1, 1]) * rng.uniform(0.1, 7.0),
        )
        pts = _sample_arc(arc, 2000)
        v = _sampled_hit_verdict(poly.distance(pts), arc.length / 2000 + 1e-9)
        if v is not None:
            decided += 1
            assert arc_hits_polygon(arc, poly) == v
    assert decided > 130


# ---------------------------------------------------------------- paths and JSON


def test_path_length_gaps_and_smoothness():
    # a stadium: two half circles of radius 1 joined by straight segments of length 4
    p = [
        Line((0, -1), (4, -1)),
        Arc((4, 0), 1.0, -math.pi / 2, math.pi),
        Line((4, 1), (0, 1)),
        Arc((0, 0), 1.0, math.pi / 2, math.pi),
    ]
    assert path_length(p) == pytest.approx(8 + TAU)
    assert is_smooth(p, closed=True)
    gaps = heading_gaps(p, closed=True)
    assert len(gaps) == 4 and max(g for pair in gaps for g in pair) < 1e-12
    kinked = p[:2] + [Line((4, 1), (0, 1.5))]
    assert not is_smooth(kinked)
    gap = heading_gaps(kinked)[1]
    assert gap[0] < 1e-12 and gap[1] == pytest.approx(math.atan2(0.5, 4))
    broken = [Line((0, 0), (1, 0)), Line((1, 0.1), (2, 0.1))]
    assert heading_gaps(broken)[0][0] == pytest.approx(0.1)
    assert not is_smooth(p[:3], closed=True)  # not closed


def test_json_roundtrip_and_errors():
    p = [Line((0, 0), (1, 2)), Arc((3, 4), 2.0, 0.5, -9.0)]
    data = path_to_json(p)
    assert data[0] == {"type": "line", "from": [0.0, 0.0], "to": [1.0, 2.0]}
    assert data[1] == {
        "type": "arc",
        "center": [3.0, 4.0],
        "radius": 2.0,
        "start_angle": 0.5,
        "sweep": -9.0,
    }
    assert path_from_json(data) == p
    assert piece_from_json(piece_to_json(p[1])) == p[1]
    bad = [
        dict(data[0]),
        {"type": "arc", "center": [0, 0], "radius": -1, "start_angle": 0, "sweep": 1},
    ]
    with pytest.raises(ValueError, match=r"piece 1: field 'radius'"):
        path_from_json(bad)
    with pytest.raises(ValueError, match=r"piece 0: field 'to'"):
        path_from_json([{"type": "line", "from": [0, 0], "to": [1]}])
    with pytest.raises(ValueError, match=r"piece 2: missing field 'sweep'"):
        path_from_json(data + [{"type": "arc", "center": [0, 0], "radius": 1, "start_angle": 0}])
    with pytest.raises(ValueError, match=r"piece 0: field 'type'"):
        path_from_json([{"type": "spline"}])
    with pytest.raises(ValueError, match=r"piece 0: field 'start_angle' must be a number"):
        path_from_json(
            [{"type": "arc", "center": [0, 0], "radius": 1, "start_angle": "x", "sweep": 1}]
        )


# ---------------------------------------------------------------- tangent graph


def _assert_clear(pieces, disks=(), polys=(), tol=1e-7):
    for pc in pieces:
        pts = (
            _sample_segment(pc.start, pc.end, 500) if isinstance(pc, Line) else _sample_arc(pc, 500)
        )
        for c, r in disks:
            assert np.hypot(*(pts - np.asarray(c)).T).min() >= r - tol
        for poly in polys:
            assert poly.distance(pts).min() >= -tol


def _check_path(graph, length, pieces, **clear):
    assert pieces is not None
    assert path_length(pieces) == pytest.approx(length, rel=1e-12, abs=1e-9)
    assert is_smooth(pieces)
    _assert_clear(pieces, **clear)


def test_graph_two_points_straight():
    g = build_tangent_graph([], start=(1.0, 2.0), goal=(4.0, 6.0))
    L, pcs = shortest_path(g)
    assert L == pytest.approx(5.0) and len(pcs) == 1 and isinstance(pcs[0], Line)


@pytest.mark.parametrize("a,r", [(3.0, 1.0), (5.0, 4.0), (2.0, 1.9)])
def test_graph_detour_around_one_disk_closed_form(a, r):
    # points at distance a on both sides of a disk of radius r: two tangents of length
    # sqrt(a^2 - r^2); the tangent points sit at polar angle arccos(r/a) from the axis on each
    # side, so the arc between them spans pi - 2 arccos(r/a)
    expect = 2 * math.sqrt(a * a - r * r) + r * (math.pi - 2 * math.acos(r / a))
    c = (1.0, -2.0)
    for obstacles, circles in (([(c, r)], []), ([], [(c, r)])):
        g = build_tangent_graph(
            circles, obstacles=obstacles, start=(c[0] - a, c[1]), goal=(c[0] + a, c[1])
        )
        L, pcs = shortest_path(g)
        assert L == pytest.approx(expect, rel=1e-12)
        _check_path(g, L, pcs, disks=[(c, r)])
        assert [type(p).__name__ for p in pcs] == ["Line", "Arc", "Line"]
    # with the circle not forbidden the straight segment is allowed
    g = build_tangent_graph(
        [(c, r)], start=(c[0] - a, c[1]), goal=(c[0] + a, c[1]), forbidden="none"
    )
    assert shortest_path(g)[0] == pytest.approx(2 * a)


def test_graph_around_rounded_square():
    d = 0.5
    sq = RoundedPolygon([(-1, -1), (1, -1), (1, 1), (-1, 1)], d)
    a = 4.0
    g = build_tangent_graph([], obstacles=[sq], start=(-a, 0.0), goal=(a, 0.0))
    L, pcs = shortest_path(g)
    # over the top (or symmetrically below): tangent onto corner (-1, 1) travelled clockwise,
    # arc to its top point, the grown top edge of length 2, and the mirror image
    t = point_circle_tangent((-a, 0.0), (-1, 1), d, -1)
    arc = arc_length(angle_of((-1, 1), t.end), math.pi / 2, -1, d)
    assert L == pytest.approx(2 * (t.length + arc) + 2.0, rel=1e-12)
    _check_path(g, L, pcs, polys=[sq])


def test_graph_random_fields_clear_smooth_and_consistent():
    import networkx as nx

    rng = np.random.default_rng(10)
    for k in range(4):
        n = 12
        R = 2.0
        cs = []
        while len(cs) < n:  # sensors >= 2R + margin apart
            p = rng.uniform(0, 60, 2)
            if all(np.hypot(*(p - q)) > 2 * R + 1.0 for q in cs):
                cs.append(p)
        circles = [(tuple(p), R) for p in cs]
        poly = RoundedPolygon(_random_convex_polygon(rng, (30, 30), 4.0), 1.0)
        circles = [c for c in circles if poly.distance(c[0]) > R + 0.5]
        start = Pose(-5.0, -5.0, rng.uniform(0, TAU))
        goal = Pose(65.0, 65.0, rng.uniform(0, TAU)) if k % 2 else (65.0, 65.0)
        g = build_tangent_graph(
            circles, obstacles=[poly, ((30.0, 5.0), 3.0)], start=start, goal=goal, turning_radius=R
        )
        L, pcs = shortest_path(g)
        _check_path(g, L, pcs, disks=circles + [((30.0, 5.0), 3.0)], polys=[poly])
        first = pcs[0]
        assert first.start_point == pytest.approx(start.point, abs=1e-9)
        assert angle_diff(first.start_heading, start.heading) < 1e-9
        if isinstance(goal, Pose):
            assert angle_diff(pcs[-1].end_heading, goal.heading) < 1e-9
        assert pcs[-1].end_point == pytest.approx((65.0, 65.0), abs=1e-9)
        # Dijkstra distance agrees with an independent implementation on the same graph
        G = nx.DiGraph()
        coo = g.matrix.tocoo()
        G.add_weighted_edges_from(zip(coo.row.tolist(), coo.col.tolist(), coo.data.tolist()))
        G.add_weighted_edges_from([("s", int(u), 0.0) for u in g.start_nodes])
        G.add_weighted_edges_from([(int(v), "t", 0.0) for v in g.goal_nodes])
        assert nx.dijkstra_path_length(G, "s", "t") == pytest.approx(L, rel=1e-12)
        # and a path between two circles
        L2, p2 = shortest_path(g, ("circle", 0), ("circle", 1, -1))
        _check_path(g, L2, p2, disks=circles, polys=[poly])


def test_graph_dijkstra_not_fewest_edges():
    """The shortest route has more pieces than the fewest-edges one (a BFS would pick the latter)."""
    A = ((0.0, -1.0), 3.0)  # forbidden disk, the route over its top is the short one
    B = ((0.0, 2.05), 0.15)  # a small forbidden disk on top of A: going over costs extra pieces
    start, goal = (-5.0, 0.0), (5.0, 0.0)
    g = build_tangent_graph([A, B], start=start, goal=goal)
    L, pcs = shortest_path(g)
    _check_path(g, L, pcs, disks=[A, B])
    # the plain route below A: line, arc (counter-clockwise), line
    c, r = A
    t1 = point_circle_tangent(start, c, r, 1)
    t2 = circle_point_tangent(c, r, 1, goal)
    below = t1.length + arc_length(angle_of(c, t1.end), angle_of(c, t2.start), 1, r) + t2.length
    # the route over A alone (B ignored) is a lower bound of the true one
    u1 = point_circle_tangent(start, c, r, -1)
    u2 = circle_point_tangent(c, r, -1, goal)
    over_a = u1.length + arc_length(angle_of(c, u1.end), angle_of(c, u2.start), -1, r) + u2.length
    assert over_a < L < below
    assert len(pcs) >= 5
    assert max(max(p.start_point[1], p.end_point[1]) for p in pcs) > 2.1  # it went over B


def test_graph_on_50_circles():
    rng = np.random.default_rng(11)
    cs = []
    while len(cs) < 50:
        p = rng.uniform(0, 200, 2)
        if all(np.hypot(*(p - q)) > 8.0 for q in cs):
            cs.append(p)
    circles = [(tuple(p), 3.0) for p in cs]
    # the build time is a benchmark matter (docs/benchmarks/); here, the path is checked
    g = build_tangent_graph(circles, start=Pose(-10, -10, 0.0), goal=(210, 210), turning_radius=3.0)
    L, pcs = shortest_path(g)
    assert L >= math.hypot(220, 220) - 1e-9
    _check_path(g, L, pcs, disks=circles)


def test_graph_pose_on_a_visiting_circle():
    """A start pose on visiting circle 0 (tangent heading): its left turning circle *is* circle 0."""
    R = 2.0
    circles = [((0.0, 0.0), R), ((12.0, 3.0), R), ((6.0, 1.0), R)]
    start = Pose(R, 0.0, math.pi / 2)  # on circle 0, counter-clockwise
    g = build_tangent_graph(
        circles, start=start, goal=Pose(14.0, 3.0, math.pi / 2), turning_radius=R
    )
    assert (
        sum(lab[0] == "start" for lab in g.labels) == 1
    )  # only the right turning circle was added
    assert g.node_element[g.start_nodes].tolist().count(0) == 1
    L, pcs = shortest_path(g)
    _check_path(g, L, pcs, disks=circles)
    assert pcs[0].start_point == pytest.approx(start.point)
    # circle 2 sits between circles 0 and 1: the plain tangent 0 -> 1 would cross it
    direct = circle_tangent((0, 0), R, 1, (12, 3), R, 1)
    assert segment_hits_disk(direct.start, direct.end, (6.0, 1.0), R)
    L01, p01 = shortest_path(g, ("circle", 0, 1), ("circle", 1, 1))
    _check_path(g, L01, p01, disks=circles)  # clear of circle 2 (sampled)
    assert all(not (isinstance(pc, Line) and pc.start == pytest.approx(direct.start)) for pc in p01)
