"""The reproduction atlas: every number the thesis prints, beside mobopt's, with a verdict.

``mobopt reproduce [CHAPTER ...] [-o DIR] [--html FILE] [--quick]`` on the command line;
:func:`reproduce` in Python. The rows are declared in :mod:`mobopt.reproduce.chapters`, the
verdict rules in :mod:`mobopt.reproduce.atlas`, the running in :mod:`mobopt.reproduce.run`.

This package sits above :mod:`mobopt.benchmarks` (it runs its chapters as bench suites), which
sits above :mod:`mobopt.api`; the Python entry point is therefore ``mobopt.reproduce.reproduce``
rather than a function of :mod:`mobopt.api`, which may not import the bench runner.
"""

from mobopt.reproduce.atlas import Row, Tolerance, Verdict
from mobopt.reproduce.chapters import CHAPTERS
from mobopt.reproduce.run import reproduce

__all__ = ["reproduce", "CHAPTERS", "Row", "Tolerance", "Verdict"]
