"""Exceptions of mobopt: bad input and missing solvers (never a non-optimal end)."""

from __future__ import annotations

__all__ = ["InputError", "InstanceError", "SolverUnavailableError"]


class InputError(ValueError):
    """Bad input: instance data, a command-line flag, a suite file, a result file, an option.

    The message names the file (when known) and the field (a dotted key path, or the flag), so
    the CLI can print one line and exit with status 2.

    Parameters
    ----------
    message : str
        What is wrong, in words.
    field : str, optional
        Dotted path of the offending key, e.g. ``street_graph.edges[3].length``, or the flag
        (``--trials``).
    file : str, optional
        The file the data came from.
    """

    def __init__(self, message: str, field: str | None = None, file: str | None = None):
        self.message = message
        self.field = field
        self.file = file
        super().__init__(str(self))

    def with_file(self, file: str) -> InputError:
        """Return the same error with ``file`` filled in when it was unknown."""
        if self.file is None:
            return type(self)(self.message, self.field, str(file))
        return self

    def __str__(self) -> str:
        parts = []
        if self.file:
            parts.append(f"{self.file}")
        if self.field:
            parts.append(f"field '{self.field}'")
        parts.append(self.message)
        return ": ".join(parts)


#: The name this error had first, when instance data were the only input checked; the same class,
#: so ``except InstanceError`` keeps catching every bad input.
InstanceError = InputError


class SolverUnavailableError(RuntimeError):
    """A solver (or optional peer package) that a method needs is not installed."""
