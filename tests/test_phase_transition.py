"""Exact finite-size success probability of basis pursuit (mobopt.physics.phase_transition)."""

import math

import numpy as np
import pytest

from mobopt.physics.phase_transition import (
    bp_success_probability,
    crosspolytope_external_angle,
    l1_descent_cone_intrinsic_volumes,
    simplex_internal_angle,
)


@pytest.mark.unit
@pytest.mark.parametrize("k,n", [(1, 3), (2, 4), (5, 7), (30, 32)])
def test_internal_angle_two_free_vertices_is_the_bivariate_orthant_probability(k, n):
    # Z ~ N(0, I - 11'/n) in R^2 has correlation -1/(n - 1): P(Z >= 0) = 1/4 + arcsin(rho)/(2 pi)
    exact = 0.25 + math.asin(-1.0 / (n - 1)) / (2 * math.pi)
    assert simplex_internal_angle(k, n) == pytest.approx(exact, rel=1e-12)


@pytest.mark.unit
@pytest.mark.parametrize("k,n", [(1, 4), (3, 6), (10, 13)])
def test_internal_angle_three_free_vertices_is_the_trivariate_orthant_probability(k, n):
    exact = 0.125 + 3 * math.asin(-1.0 / (n - 1)) / (4 * math.pi)
    assert simplex_internal_angle(k, n) == pytest.approx(exact, rel=1e-12)


@pytest.mark.unit
def test_internal_angle_trivial_cases_and_monte_carlo():
    assert simplex_internal_angle(4, 4) == 1.0 and simplex_internal_angle(4, 5) == 0.5
    # five of seven standard normals above their mean, by sampling (seeded; 4 sigma)
    rng = np.random.default_rng(1)
    w = rng.standard_normal((200_000, 7))
    hits = np.all(w[:, :5] > w.mean(axis=1, keepdims=True), axis=1).mean()
    beta = simplex_internal_angle(2, 7)
    assert abs(hits - beta) < 4 * math.sqrt(beta * (1 - beta) / w.shape[0])
    with pytest.raises(ValueError):
        simplex_internal_angle(5, 4)


@pytest.mark.unit
def test_external_angles_of_the_cross_polytope():
    assert crosspolytope_external_angle(10, 10) == pytest.approx(0.5, abs=1e-15)  # facet
    for dim in (2, 7, 200):  # vertex: the normal cones of the 2N vertices tile the space
        assert crosspolytope_external_angle(1, dim) == pytest.approx(1 / (2 * dim), rel=1e-12)
    # edge of the octahedron: (pi - dihedral angle) / (2 pi), dihedral angle arccos(-1/3)
    assert crosspolytope_external_angle(2, 3) == pytest.approx(
        (math.pi - math.acos(-1 / 3)) / (2 * math.pi), rel=1e-12
    )
    with pytest.raises(ValueError):
        crosspolytope_external_angle(0, 3)


@pytest.mark.unit
def test_double_precision_agrees_with_mpmath():
    fast, ref = simplex_internal_angle(2, 11), simplex_internal_angle(2, 11, dps=20)
    assert fast == pytest.approx(float(ref), rel=1e-10)
    fast, ref = crosspolytope_external_angle(4, 12), crosspolytope_external_angle(4, 12, dps=20)
    assert fast == pytest.approx(float(ref), rel=1e-10)


@pytest.mark.unit
def test_intrinsic_volumes_are_a_distribution_with_zero_alternating_sum():
    vols, residual = l1_descent_cone_intrinsic_volumes(200, 4)
    assert len(vols) == 201 and all(
        v == 0.0 for v in vols[:3]
    )  # lineality space of dimension k - 1 = 3
    assert min(vols) >= -1e-12 and math.fsum(vols) == pytest.approx(1.0, abs=1e-14)
    assert abs(residual) < 1e-11
    # the statistical dimension sum_j j v_j is close to its asymptotic value rho_W(delta) ~ 0.1894 at M = 20
    delta = sum(j * v for j, v in enumerate(vols)) / 200
    assert 0.09 < delta < 0.11


@pytest.mark.unit
def test_success_probability_known_values():
    assert bp_success_probability(50, 0, 1) == 0.0
    assert bp_success_probability(50, 50, 20) == 1.0 and bp_success_probability(50, 10, 0) == 1.0
    for n in (5, 30):  # one measurement recovers e_1 iff |a_1| is the largest entry: 1/N
        assert bp_success_probability(n, 1, 1) == pytest.approx(1 / n, rel=1e-10)
    assert bp_success_probability(30, 8, 9) == pytest.approx(
        0.0, abs=1e-12
    )  # more nonzeros than rows
    p = [bp_success_probability(200, 20, k) for k in (3, 4, 5)]
    assert p[0] > p[1] > p[2]  # falls with k
    assert p[1] == pytest.approx(
        0.48, abs=0.005
    )  # k = 4 at M = 20, N = 200 (measured 0.4804 +- 0.01)
    with pytest.raises(ValueError):
        bp_success_probability(10, 5, 11)


@pytest.mark.solver
def test_success_probability_matches_basis_pursuit_monte_carlo():
    from mobopt.solvers.l1_recovery import BasisPursuitHighs

    n, m, trials = 20, 10, 500
    rng = np.random.default_rng(7)
    for k in (3, 5):
        wins = 0
        for _ in range(trials):
            a = rng.standard_normal((m, n))
            x = np.zeros(n)
            x[rng.choice(n, size=k, replace=False)] = np.where(rng.random(k) < 0.5, -1.0, 1.0)
            s, *_ = BasisPursuitHighs(a).solve(a @ x)
            wins += s is not None and np.linalg.norm(s - x) <= 1e-6 * np.linalg.norm(x)
        p = bp_success_probability(n, m, k)
        assert abs(wins / trials - p) < 4 * math.sqrt(p * (1 - p) / trials) + 1e-3, (k, wins, p)
