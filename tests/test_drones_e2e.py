"""The end-to-end drone benchmark (generate -> load -> build -> greedy-lazy + bound -> evaluator) on a small grid."""

import pytest

from benchmarks import drones_e2e


@pytest.mark.solver
def test_end_to_end_small_grid(tmp_path):
    path = drones_e2e.write_instance(30, 5, tmp_path)
    assert drones_e2e.write_instance(30, 5, tmp_path) == path  # reused
    row = drones_e2e.run(str(path))
    assert row["n"] == 900 and row["k"] == 5 and row["verified"] is True
    assert row["bound"] >= row["objective"] > 0 and row["gap_pct"] >= 0
    assert row["cliques"] > 0 and row["coverage_nnz"] > 900
