"""Speed and scaling studies of mobopt, kept out of the installed package.

Each module is a script: run it from the repository root as ``python -m benchmarks.NAME`` or
``python benchmarks/NAME.py`` (``--help`` lists its parts). They measure mobopt against peers
and earlier implementations; their numbers are written up in ``docs/benchmarks/``. The
benchmark harness itself (``mobopt bench`` and ``mobopt report``: runner, executors, report,
bundled suites) is part of the package, in ``mobopt.benchmarks``.
"""
