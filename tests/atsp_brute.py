"""Brute-force ATSP optimum for the tests (tiny instances only)."""

import itertools

import numpy as np


def brute_force(c) -> float:
    """Optimum by enumerating the (n-1)! tours that start at 0 (vectorised)."""
    c = np.asarray(c, dtype=float)
    n = len(c)
    perms = np.array(list(itertools.permutations(range(1, n))), dtype=np.int64)
    tours = np.hstack([np.zeros((len(perms), 1), dtype=np.int64), perms])
    return float(c[tours, np.roll(tours, -1, axis=1)].sum(axis=1).min())
