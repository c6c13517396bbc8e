"""Subtour separation: the strongly connected components against SciPy, and the minimum-cut
separation with and without contracting the arcs at 1, against brute force over all subsets."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy.sparse import csr_array
from scipy.sparse.csgraph import connected_components

from mobopt.solvers.atsp.separation import arc_index, separate_subtours, strong_components


@pytest.mark.unit
def test_strong_components_equal_scipy():
    rng = np.random.default_rng(11)
    for _ in range(300):
        n = int(rng.integers(1, 70))
        m = int(rng.integers(0, 3 * n + 1))
        u, v = rng.integers(0, n, m), rng.integers(0, n, m)
        k1, lab1 = connected_components(
            csr_array((np.ones(m), (u, v)), shape=(n, n)), directed=True, connection="strong"
        )
        k2, lab2 = strong_components(n, u, v)
        assert k2 == k1
        # the same partition: labels correspond one to one
        assert len(set(zip(lab1.tolist(), lab2.tolist()))) == k1


def _cover(rng: np.random.Generator, n: int) -> np.ndarray:
    while True:
        p = rng.permutation(n)
        if np.all(p != np.arange(n)):
            return p


def _point(rng: np.random.Generator, n: int) -> np.ndarray:
    """A convex combination of 1-3 cycle covers and tours: degree equations hold, subtour rows may not."""
    k = int(rng.integers(1, 4))
    lam = rng.dirichlet(np.ones(k))
    X = np.zeros((n, n))
    for weight in lam:
        if rng.random() < 0.4:
            t = rng.permutation(n)
            X[t, np.roll(t, -1)] += weight
        else:
            X[np.arange(n), _cover(rng, n)] += weight
    return X


def _violated(n: int, X: np.ndarray, S) -> bool:
    S = list(S)
    T = [i for i in range(n) if i not in S]
    return X[np.ix_(S, T)].sum() < 1 - 1e-7


@pytest.mark.unit
@pytest.mark.parametrize("shrink", [False, True])
def test_separation_finds_a_violated_set_exactly_when_there_is_one(shrink):
    rng = np.random.default_rng(5)
    found = 0
    for _ in range(1500):
        n = int(rng.integers(4, 11))
        X = _point(rng, n)
        tails, heads, _ = arc_index(n)
        sets = separate_subtours(n, tails, heads, X[tails, heads], shrink=shrink)
        brute = any(
            _violated(n, X, S) for r in range(2, n - 1) for S in itertools.combinations(range(n), r)
        )
        assert all(_violated(n, X, S) for S in sets)
        assert bool(sets) == brute
        found += brute
    assert 300 < found < 1500  # both cases occur often


@pytest.mark.unit
def test_contraction_keeps_whole_arcs_on_one_side():
    """Two 4-cycles joined by half arcs: the cut between them is 1 < 2 and no 1-arc crosses it."""
    n = 8
    X = np.zeros((n, n))
    for block in ([0, 1, 2, 3], [4, 5, 6, 7]):
        for a, b in zip(block, block[1:]):
            X[a, b] = 1.0
        X[block[-1], block[0]] = 0.5
    X[3, 4] = X[7, 0] = 0.5
    tails, heads, _ = arc_index(n)
    sets = separate_subtours(n, tails, heads, X[tails, heads], shrink=True)
    assert frozenset({0, 1, 2, 3}) in sets or frozenset({4, 5, 6, 7}) in sets
    assert all(_violated(n, X, S) for S in sets)
