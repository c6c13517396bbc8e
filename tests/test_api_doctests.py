"""The examples in the docstrings of the public API run, and print what they say."""

from __future__ import annotations

import doctest

import pytest

import mobopt.api


@pytest.mark.solver
def test_the_examples_of_load_solve_and_compare_hold():
    finder = doctest.DocTestFinder()
    tests = {t.name.rsplit(".", 1)[-1]: t for t in finder.find(mobopt.api) if t.examples}
    assert {"load", "solve", "compare"} <= set(tests)
    runner = doctest.DocTestRunner(optionflags=doctest.NORMALIZE_WHITESPACE)
    for name in ("load", "solve", "compare"):
        runner.run(tests[name])
    result = runner.summarize(verbose=False)
    assert result.failed == 0 and result.attempted >= 8
