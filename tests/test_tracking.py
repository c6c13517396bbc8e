"""Sink tracking (thesis ch. 3): the receiving-probability model, the topology-preserving map of a
grid in closed form, the analytic truth, the Riccati equation against scipy's algebraic Riccati
solver, the printed Riccati equation's divergence, and the filter with epsilon = 0 against
filterpy's extended Kalman filter on the same readings."""

import dataclasses
import math

import numpy as np
import pytest
from scipy.linalg import solve_continuous_are

from mobopt import api
from mobopt.core.errors import InstanceError
from mobopt.instances.tracking import (
    constant_acceleration_position,
    evaluate_tracking,
    motion_truth,
)
from mobopt.physics.sensing import (
    receive_gradient,
    receive_probability,
    receive_probability_uncertain,
    receive_slope,
)
from mobopt.physics.tpm import build_tpm, ens_anchors, radio_graph, sink_virtual_coordinates
from mobopt.solvers.tracking import (
    discretise,
    filter_config,
    integrate_riccati,
    run_filter,
    state_matrices,
)

D0, A = 1.5, 0.75


# ------------------------------------------------------------------------------ sensing
@pytest.mark.unit
def test_receive_probability_passes_through_the_three_points():
    assert receive_probability(0.0, D0, A) == 1.0
    assert receive_probability(A, D0, A) == pytest.approx(A / D0)
    assert receive_probability(D0, D0, A) == pytest.approx(0.0, abs=1e-15)
    assert receive_probability(D0 + 1e-9, D0, A) == 0.0
    d = np.linspace(0, 3, 3001)
    c = receive_probability(d, D0, A)
    assert np.all(np.diff(c) <= 1e-15) and c.min() >= 0 and c.max() <= 1  # eq. 5
    # the two pieces of eq. 7 written out
    assert receive_probability(0.3, D0, A) == pytest.approx((1 / D0 - 1 / A) * 0.3 + 1)
    assert receive_probability(1.2, D0, A) == pytest.approx(
        A / (D0 * (A - D0)) * 1.2 - A / (A - D0)
    )


@pytest.mark.unit
def test_slope_and_gradient_match_finite_differences():
    for d in (0.2, 0.6, 0.9, 1.4, 2.0):
        h = 1e-7
        fd = (receive_probability(d + h, D0, A) - receive_probability(d - h, D0, A)) / (2 * h)
        assert receive_slope(d, D0, A) == pytest.approx(fd, abs=1e-6)
    rng = np.random.default_rng(1)
    nodes = rng.uniform(-1, 1, size=(20, 2))
    p = np.array([0.1, -0.2])
    c, g = receive_gradient(p, nodes, D0, A)
    for axis in range(2):
        e = np.zeros(2)
        e[axis] = 1e-7
        fd = (
            receive_gradient(p + e, nodes, D0, A)[0] - receive_gradient(p - e, nodes, D0, A)[0]
        ) / 2e-7
        assert np.allclose(g[:, axis], fd, atol=1e-5)


@pytest.mark.unit
def test_uncertain_model_is_silent_outside_the_disc_and_exact_without_uncertainty():
    d = np.linspace(0, 3, 301)
    assert np.allclose(
        receive_probability_uncertain(d, D0, A, eta=0.0), receive_probability(d, D0, A)
    )
    y = receive_probability_uncertain(
        d, D0, A, eta=0.05, xi=10, noise_std=0.1, rng=np.random.default_rng(0)
    )
    assert np.all(y[d > D0] == 0) and y.min() >= 0 and y.max() <= 1
    raw = receive_probability_uncertain(0.4, D0, A, eta=0.05, xi=10.0, clip=False)
    assert raw == pytest.approx(receive_probability(0.4, D0, A) + 0.05 * math.sin(4.0))


@pytest.mark.unit
@pytest.mark.parametrize("d0,a", [(1.5, 1.5), (1.5, 2.0), (1.5, 0.0)])
def test_bad_sensing_parameters(d0, a):
    with pytest.raises(ValueError):
        receive_probability(1.0, d0, a)


# ------------------------------------------------------------------------------ TPM
def _grid(n, spacing=1.0):
    g = np.arange(n) * spacing
    gx, gy = np.meshgrid(g, g)
    return np.column_stack([gx.ravel(), gy.ravel()])


@pytest.mark.unit
@pytest.mark.parametrize("n", [5, 9, 16])
def test_tpm_of_a_grid_with_corner_anchors_has_a_closed_form(n):
    """Manhattan hops to the four corners are affine in the grid indices (i, j); the anchors' VC
    matrix is L [[0,1,1,2],[1,0,2,1],[1,2,0,1],[2,1,1,0]] with singular values 4L, 2L, 2L, 0, and
    the topology coordinates are (2i - L, 2j - L) up to a rotation or reflection (the repeated
    singular value 2L leaves the basis of that plane free). So every TC distance is exactly twice
    the index distance."""
    xy = _grid(n, spacing=1.3)
    L = n - 1
    corners = [0, n - 1, n * (n - 1), n * n - 1]
    tpm = build_tpm(xy, 1.3 * 1.2, corners, scale="raw")  # 4-neighbour radio graph
    ij = np.round(xy / 1.3).astype(int)
    assert np.allclose(tpm.vc[:, 0], ij[:, 0] + ij[:, 1])  # hop count = Manhattan distance
    assert np.allclose(tpm.singular_values, [4 * L, 2 * L, 2 * L, 0], atol=1e-9)
    rng = np.random.default_rng(n)
    a, b = rng.integers(0, n * n, size=(2, 200))
    d_tc = np.hypot(*(tpm.tc[a] - tpm.tc[b]).T)
    d_ij = np.hypot(*(ij[a] - ij[b]).T)
    assert np.allclose(d_tc, 2.0 * d_ij, atol=1e-9)
    # centred: the map of (2i - L, 2j - L) has its centroid at the origin
    assert np.allclose(tpm.tc.mean(axis=0), 0.0, atol=1e-9)


@pytest.mark.unit
def test_tpm_scale_links_and_back_map():
    xy = _grid(8, spacing=1.0)
    corners = [0, 7, 56, 63]
    tpm = build_tpm(xy, 1.2, corners, scale="links")
    assert tpm.scale == pytest.approx(1.2 / 2.0)  # raw link length is 2 on a grid
    assert np.allclose(tpm.back_map(tpm.tc, k=1), xy)  # a node maps back onto itself
    # the sink's VC between two neighbours is their mean (eq. 8)
    vc = sink_virtual_coordinates(tpm.vc, [9, 10])
    assert np.allclose(tpm.tc_of_vc(vc), 0.5 * (tpm.tc[9] + tpm.tc[10]))


@pytest.mark.unit
def test_extreme_node_rule_starts_at_opposite_corners():
    xy = _grid(10)
    g = radio_graph(xy, 1.2)
    anchors = ens_anchors(g, 4, start=44)
    corners = {0, 9, 90, 99}
    assert set(anchors.tolist()) == corners  # the four extremes of a square grid
    # the first two are a diametrically opposite pair
    i, j = anchors[:2]
    assert abs(xy[i] - xy[j]).sum() == 18.0


# ------------------------------------------------------------------------------ truth
@pytest.mark.unit
def test_constant_acceleration_truth_is_the_thesis_u_turn():
    """Start (1, 1), v0 = (1.2, 0.48) m/s, a = (-0.04, 0) m/s^2: the x-speed is 0 at 30 s (x = 19)
    and the sink is back at x = 1 (y = 29.8, the top left) at 60 s."""
    spec = {
        "model": "ca",
        "start": (1.0, 1.0),
        "velocity": (1.2, 0.48),
        "acceleration": (-0.04, 0.0),
        "duration": 60.0,
    }
    tr = motion_truth(spec, 30.0, 30.0, 1.0, 0)
    assert np.allclose(tr.pos[30], [19.0, 15.4]) and np.allclose(tr.vel[30], [0.0, 0.48])
    assert np.allclose(tr.pos[60], [1.0, 29.8])
    t = np.array([0.0, 7.5, 42.0])
    assert np.allclose(
        constant_acceleration_position(t, (1, 1), (1.2, 0.48), (-0.04, 0)),
        np.column_stack([1 + 1.2 * t - 0.02 * t * t, 1 + 0.48 * t]),
    )


@pytest.mark.unit
def test_random_motion_is_seeded_and_stays_in_the_field():
    spec = {
        "model": "random",
        "start": (15.0, 15.0),
        "duration": 300.0,
        "speed": (0.5, 1.5),
        "segment": (5.0, 15.0),
        "varying": True,
    }
    a = motion_truth(spec, 30.0, 30.0, 1.0, 4)
    b = motion_truth(spec, 30.0, 30.0, 1.0, 4)
    c = motion_truth(spec, 30.0, 30.0, 1.0, 5)
    assert np.array_equal(a.pos, b.pos) and not np.array_equal(a.pos, c.pos)
    assert a.pos.min() >= 0 and a.pos.max() <= 30
    step = np.hypot(*np.diff(a.pos, axis=0).T)
    assert step.max() <= 1.5 + 1e-9  # never faster than the top speed
    assert len(a.turns) >= 300 / 15


# ------------------------------------------------------------------------------ Riccati
def _cv_position_model():
    a, (ix, iy) = state_matrices("cv")
    h = np.zeros((2, 4))
    h[0, ix] = h[1, iy] = 1.0
    return a, h


@pytest.mark.unit
@pytest.mark.parametrize("eps", [0.0, 0.1, 0.5, 0.7])
def test_corrected_riccati_converges_to_the_algebraic_riccati_solution(eps):
    """Steady state of P' = AP + PA^T + BQ^-1B^T + P(K'K - H'RH)P (B = Q = R = I, H = position)
    equals scipy's solve_continuous_are of the dual problem; for eps > 0 the K'K term is a second
    'measurement' with the negative weight -1/eps^2."""
    a, h = _cv_position_model()
    g = np.eye(4)
    t, p = integrate_riccati(0.1 * np.eye(4), a, g, eps**2 * np.eye(4), h.T @ h, 300.0)
    assert t == 300.0
    if eps == 0:
        x = solve_continuous_are(a.T, h.T, g, np.eye(2))
    else:
        b = np.hstack([h.T, np.eye(4)])
        r = np.zeros((6, 6))
        r[:2, :2] = np.eye(2)
        r[2:, 2:] = -np.eye(4) / eps**2
        x = solve_continuous_are(a.T, b, g, r)
    assert np.allclose(p, x, rtol=1e-6, atol=1e-8)
    if eps == 0:  # the double integrator's filter ARE per axis: [[sqrt 3, 1], [1, sqrt 3]]
        assert np.allclose(p[:2, :2], [[math.sqrt(3), 1.0], [1.0, math.sqrt(3)]])


@pytest.mark.unit
def test_no_steady_state_beyond_epsilon_0_7():
    a, h = _cv_position_model()
    t, _ = integrate_riccati(0.1 * np.eye(4), a, np.eye(4), 0.75**2 * np.eye(4), h.T @ h, 300.0)
    assert t < 10.0  # finite escape


@pytest.mark.unit
@pytest.mark.parametrize("eps", [0.0, 0.1])
def test_printed_riccati_diverges_where_the_corrected_one_converges(eps):
    a, h = _cv_position_model()
    g, kk = np.eye(4), eps**2 * np.eye(4)
    t1, p1 = integrate_riccati(10 * np.eye(4), a, g, kk, h.T @ h, 200.0)
    t2, p2 = integrate_riccati(10 * np.eye(4), a, g, kk, h.T @ h, 200.0, form="thesis")
    assert t1 == 200.0 and np.max(np.abs(p1)) < 3
    if eps == 0:
        # A^T P + P A: the velocity of the transposed system is unobservable, its variance grows
        # like 2t (unbounded) while the position variance settles at 1
        assert t2 == 200.0 and p2[1, 1] > 400 and p2[0, 0] == pytest.approx(1.0, abs=1e-6)
        _, p3 = integrate_riccati(10 * np.eye(4), a, g, kk, h.T @ h, 400.0, form="thesis")
        assert p3[1, 1] > 1.9 * p2[1, 1]
    else:
        assert t2 < 10.0  # finite escape


@pytest.mark.unit
def test_without_detection_the_robust_riccati_escapes_within_seconds():
    a, _ = _cv_position_model()
    t, _ = integrate_riccati(
        10 * np.eye(4), a, np.eye(4), 0.01 * np.eye(4), np.zeros((4, 4)), 100.0
    )
    assert t < 3.0  # eps = 0.1, P(0) = N^-1 = 10 I


@pytest.mark.unit
def test_van_loan_discretisation_of_the_cv_model():
    a, _ = state_matrices("cv")
    phi, qd = discretise(a, np.eye(4), 1.0)
    assert np.allclose(phi[:2, :2], [[1, 1], [0, 1]])
    # int_0^1 [[1, s], [0, 1]] [[1, 0], [s, 1]] ds = [[1 + 1/3, 1/2], [1/2, 1]]
    assert np.allclose(qd[:2, :2], [[4 / 3, 0.5], [0.5, 1.0]])


# ------------------------------------------------------------------------------ EKF == filterpy
def _filterpy_replay(inst, run, domain):
    fp = pytest.importorskip("filterpy.kalman")
    from mobopt.solvers.tracking import _Measurements

    a, (ix, iy) = state_matrices("cv")
    phi, qd = discretise(a, np.eye(4) / inst.weight_q, inst.dt)
    meas = _Measurements(inst, domain, np.random.default_rng(0))
    ekf = fp.ExtendedKalmanFilter(dim_x=4, dim_z=1)
    ekf.F, ekf.Q = phi, qd
    ekf.P = np.eye(4) / inst.weight_n
    x0 = np.zeros(4)
    x0[ix], x0[iy] = _start(inst, run, meas)
    ekf.x = x0
    out = []
    for k in range(len(run.truth.t)):
        if k > 0:
            ekf.predict()
        idx, y = run.records.get(k, (np.zeros(0, int), np.zeros(0)))
        if idx.size:

            def hjac(x, idx=idx):
                hp = meas.model(x[[ix, iy]], idx)[1]
                h = np.zeros((idx.size, 4))
                h[:, ix], h[:, iy] = hp[:, 0], hp[:, 1]
                return h

            ekf.update(
                y,
                hjac,
                lambda x, idx=idx: meas.model(x[[ix, iy]], idx)[0],
                R=np.eye(idx.size) / inst.weight_r,
            )
        out.append(ekf.x[[ix, iy]].copy())
    return np.array(out)


def _start(inst, run, meas):
    first = np.asarray(meas.phys.query_ball_point(run.truth.pos[0], inst.d0), dtype=np.int64)
    return meas.coords[first].mean(axis=0) if first.size else meas.coords.mean(axis=0)


@pytest.mark.solver
@pytest.mark.parametrize("domain", ["physical", "tpm"])
def test_epsilon_zero_is_filterpys_extended_kalman_filter(domain):
    """The information-form filter with eps = 0 and filterpy's EKF (covariance form, Joseph
    update), fed the same nodes and readings, give the same estimates."""
    inst = dataclasses.replace(api.load("tracking-small"), reacquire=False, p_guard="none")
    run = run_filter(
        inst,
        filter_config(inst, domain=domain, epsilon=0.0, integrator="discrete"),
        seed=5,
        record=True,
    )
    ref = _filterpy_replay(inst, run, domain)
    assert np.all(np.isfinite(run.estimates))
    assert np.allclose(run.estimates, ref, atol=1e-8)


@pytest.mark.solver
def test_epsilon_zero_with_probability_readings_in_the_physical_domain_is_filterpys_ekf():
    inst = dataclasses.replace(
        api.load("tracking-small"),
        reacquire=False,
        p_guard="none",
        physical_measurement="probability",
    )
    run = run_filter(inst, filter_config(inst, domain="physical", epsilon=0.0), seed=2, record=True)
    assert np.allclose(run.estimates, _filterpy_replay(inst, run, "physical"), atol=1e-8)


@pytest.mark.solver
def test_continuous_and_discrete_forms_both_track_the_small_instance():
    """The same filter sampled two ways (solve_ivp over each interval with the closing reading
    held, and the information form) both follow the U-turn to within a few decimetres and stay
    within 0.3 m of each other on average (they are different discretisations, not equal)."""
    inst = api.load("tracking-small")
    d = run_filter(inst, filter_config(inst, epsilon=0.0, integrator="discrete"), seed=1)
    c = run_filter(inst, filter_config(inst, epsilon=0.0, integrator="continuous"), seed=1)
    for run in (d, c):
        assert np.hypot(*(run.estimates - run.truth.pos).T).mean() < 0.2
    assert np.hypot(*(d.estimates - c.estimates).T).mean() < 0.3


# ------------------------------------------------------------------------------ methods and evaluator
@pytest.mark.solver
def test_methods_verify_and_the_printed_riccati_needs_the_guard():
    inst = api.load("tracking-small")
    good = api.solve(inst, "rekf", seed=1)
    printed = api.solve(inst, "rekf-thesis", seed=1)
    assert good.verified and printed.verified
    assert good.metrics["guard_events"] == 0 and good.objective < 0.2
    assert (
        printed.metrics["guard_events"] > 10
        and printed.metrics["p_trace_max"] >= 0.5 * inst.p_limit
    )
    assert printed.objective > 5 * good.objective
    ex = api.solve(inst, "exact", seed=1)
    assert (
        ex.bound == 0.0
        and ex.status.value == "feasible"
        and ex.objective == pytest.approx(good.objective)
    )


@pytest.mark.solver
def test_evaluator_recomputes_and_rejects():
    inst = api.load("tracking-small")
    res = api.solve(inst, "rekf", seed=0, domain="tpm")
    sol = dict(res.solution)
    ev = evaluate_tracking(inst, sol)
    assert ev.feasible and ev.objective == pytest.approx(res.objective)
    truth = inst.default_truth.pos
    perfect = dict(sol, domain="physical", estimates=truth.tolist(), predictions=truth[1:].tolist())
    assert evaluate_tracking(inst, perfect).objective == 0.0
    moved = dict(sol, estimates=(np.asarray(sol["estimates"]) + [0.5, 0.0]).tolist())
    assert not evaluate_tracking(
        inst, moved
    ).feasible  # no longer the back-map of the TPM estimates
    short = dict(sol, estimates=sol["estimates"][:-1])
    assert not evaluate_tracking(inst, short).feasible


@pytest.mark.solver
def test_a_sink_leaving_the_field_triggers_the_guard_and_it_is_reported():
    inst = api.load("tracking-small")
    away = dataclasses.replace(
        inst, motion={"model": "cv", "start": (9.0, 5.0), "velocity": (0.6, 0.0), "duration": 30.0}
    )
    res = api.solve(away, "rekf", seed=0)
    assert res.metrics["no_detection_samples"] > 10
    assert res.metrics["guard_events"] > 0 and res.metrics["p_trace_max"] <= 4 * inst.p_limit + 1e-6


@pytest.mark.unit
@pytest.mark.parametrize(
    "change,field",
    [
        ({"epsilon": -0.1}, "epsilon"),
        ({"sensing": {"d0": 1.5, "a": 1.5}}, "sensing.a"),
        ({"sensing": {"d0": 1.0, "a": 1.2}}, "sensing.a"),
        ({"horizon": 0}, "horizon"),
        ({"radio_range": 0.5}, "anchors"),
        ({"anchors": [0, 11, 999]}, "anchors"),
        (
            {"motion": {"model": "cv", "start": [1, 1], "velocity": [0, 0], "duration": 0}},
            "motion.duration",
        ),
        ({"domain": "topology"}, "domain"),
    ],
)
def test_bad_input_names_the_field(change, field):
    from mobopt.instances.schema import BUNDLED_DIR, read_yaml
    from mobopt.problems import instance_from_dict

    doc = read_yaml(BUNDLED_DIR / "tracking-small.yaml")
    doc.update(change)
    with pytest.raises(InstanceError) as err:
        instance_from_dict(doc)
    assert err.value.field == field, str(err.value)


@pytest.mark.unit
def test_disconnected_anchors_are_named():
    from mobopt.instances.schema import BUNDLED_DIR, read_yaml
    from mobopt.problems import instance_from_dict

    doc = read_yaml(BUNDLED_DIR / "tracking-small.yaml")
    nodes = [{"id": i, "x": float(x), "y": 0.0} for i, x in enumerate([0, 1, 2, 8, 9, 10])]
    doc.update(nodes=nodes, anchors=[0, 1, 5], field={"width": 11.0, "height": 11.0})
    with pytest.raises(InstanceError, match="different connected parts") as err:
        instance_from_dict(doc)
    assert err.value.field == "anchors"


@pytest.mark.slow
def test_a_filter_step_at_100000_nodes_costs_under_a_millisecond():
    """Only the nodes within d0 of the estimate enter an update (k-d tree query), so the median
    step stays well under 1 ms on a 250 x 400 grid (the benchmark's setting)."""
    from benchmarks.tracking_speed import _grid_instance
    from mobopt.solvers.tracking import filter_step_cost

    inst = _grid_instance(100_000)
    assert inst.n == 100_000
    for domain in ("physical", "tpm"):
        cost = filter_step_cost(inst, domain=domain)
        assert cost["median_s"] < 1e-3 and cost["nodes_per_update"] < 10


@pytest.mark.solver
def test_constant_acceleration_state_model_tracks_the_u_turn():
    """The 6-state model [X, X', X'', Y, Y', Y''] follows the U-turn as well as the 4-state one
    (to within a few centimetres of mean error), in both integrators."""
    inst = dataclasses.replace(api.load("tracking-small"), state_model="ca")
    a, (ix, iy) = state_matrices("ca")
    assert (ix, iy) == (0, 3) and a[0, 1] == a[1, 2] == a[3, 4] == a[4, 5] == 1 and a.sum() == 4
    for integrator in ("discrete", "continuous"):
        res = api.solve(inst, "rekf", integrator=integrator)
        assert res.verified and res.objective < 0.2 and res.metrics["guard_events"] == 0
