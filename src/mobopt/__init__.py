"""mobopt: exact models, thesis heuristics and certified gaps for mobility problems
in wireless networks (mobile sinks, drones, data collection).

The public entry points are :func:`mobopt.api.load`, :func:`mobopt.api.solve` and
:func:`mobopt.api.compare`; the command line is ``mobopt``.
"""

__version__ = "0.1.0"

from mobopt.core.errors import InputError, InstanceError, SolverUnavailableError  # noqa: E402

__all__ = ["__version__", "InputError", "InstanceError", "SolverUnavailableError"]
