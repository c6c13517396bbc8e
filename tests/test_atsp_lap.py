"""The numpy assignment solver behind the exact ATSP method, against SciPy (the oracle here) and
brute force; and the start-up it spares an ATSP process."""

from __future__ import annotations

import itertools
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

from mobopt.solvers.atsp.heuristics import assignment
from mobopt.solvers.atsp.lap import linear_assignment

BUNDLED = (
    Path(__file__).resolve().parents[1] / "src" / "mobopt" / "instances" / "data" / "tsplib_atsp"
)


def _matrix(rng: np.random.Generator, n: int, kind: int) -> np.ndarray:
    if kind == 0:  # many ties
        c = rng.integers(0, 4, (n, n)).astype(float)
    elif kind == 1:
        c = rng.random((n, n))
    elif kind == 2:
        c = rng.integers(0, 1000, (n, n)).astype(float)
    elif kind == 3:  # floats with ties, some forbidden pairs
        c = np.round(rng.random((n, n)) * 3, 1)
        c[rng.random((n, n)) < 0.2] = np.inf
    else:  # symmetric: every cycle ties with its reverse
        a = rng.random((n, n))
        c = a + a.T
        np.fill_diagonal(c, np.inf)
    return c


def _cost(c: np.ndarray, cols: np.ndarray) -> float:
    return float(c[np.arange(len(cols)), cols].sum())


@pytest.mark.unit
def test_is_scipys_assignment_tie_for_tie():
    """Not only the same cost: the same assignment, also where many assignments tie (small
    integers, symmetric matrices), so that FGM and patching build the same tours as with SciPy."""
    rng = np.random.default_rng(7)
    checked = 0
    for trial in range(600):
        n = int(rng.integers(1, 45))
        c = _matrix(rng, n, trial % 5)
        try:
            r, k = linear_sum_assignment(c)
        except ValueError:
            with pytest.raises(ValueError, match="infeasible"):
                linear_assignment(c)
            continue
        cols = linear_assignment(c)
        assert sorted(cols.tolist()) == list(range(n))
        assert np.isfinite(c[np.arange(n), cols]).all()
        assert _cost(c, cols) == pytest.approx(float(c[r, k].sum()), rel=1e-12, abs=1e-9)
        assert np.array_equal(cols, k), trial
        checked += 1
    assert checked > 450


@pytest.mark.unit
def test_equals_brute_force_on_tiny_matrices():
    rng = np.random.default_rng(3)
    for trial in range(60):
        n = int(rng.integers(1, 7))
        c = _matrix(rng, n, trial % 3)
        best = min(sum(c[i, p[i]] for i in range(n)) for p in itertools.permutations(range(n)))
        assert _cost(c, linear_assignment(c)) == pytest.approx(best, abs=1e-9)


@pytest.mark.unit
def test_rejects_what_has_no_assignment():
    c = np.ones((3, 3))
    c[:, 1] = np.inf  # column 1 has no allowed entry
    with pytest.raises(ValueError, match="infeasible"):
        linear_assignment(c)
    c = np.full((4, 4), np.inf)
    c[0, 0] = c[1, 0] = c[2, :] = c[3, :] = (
        1.0  # rows 0 and 1 both need column 0 (Hall's condition fails)
    )
    with pytest.raises(ValueError, match="infeasible"):
        linear_assignment(c)
    with pytest.raises(ValueError, match="square"):
        linear_assignment(np.ones((2, 3)))
    with pytest.raises(ValueError, match="NaN"):
        linear_assignment(np.array([[1.0, np.nan], [1.0, 1.0]]))
    assert linear_assignment(np.zeros((0, 0))).shape == (0,)


@pytest.mark.unit
@pytest.mark.parametrize("name", ["br17", "p43", "ry48p", "ftv70"])
def test_tsplib_cycle_covers_match_scipy(name):
    from mobopt.instances.atsp import read_tsplib

    c = read_tsplib(BUNDLED / f"{name}.atsp").cost.astype(float)
    succ, value = assignment(c)
    np.fill_diagonal(c, np.inf)
    r, k = linear_sum_assignment(c)
    assert value == float(c[r, k].sum())
    assert np.array_equal(succ, k)
    assert np.all(succ != np.arange(len(succ)))


@pytest.mark.unit
def test_a_tsplib_solve_process_imports_no_scipy_and_no_yaml(tmp_path):
    """``mobopt solve FILE.atsp`` needs numpy and highspy only: no SciPy, no Pyomo, no PyYAML."""
    out = tmp_path / "r.json"
    code = (
        "import sys\nfrom mobopt.cli import main\n"
        f"sys.argv = ['mobopt', 'solve', {str(BUNDLED / 'ftv33.atsp')!r}, '--json', {str(out)!r}]\n"
        "try:\n    main()\nexcept SystemExit as e:\n    assert not e.code, e.code\n"
        "print(sorted({m.split('.')[0] for m in sys.modules} & {'scipy', 'pyomo', 'yaml', 'cvxpy'}))"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.stdout.strip().splitlines()[-1] == "[]"
    assert '"optimal"' in out.read_text()
