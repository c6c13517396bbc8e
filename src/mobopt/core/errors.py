"""Exceptions of mobopt: bad input and missing solvers (never a non-optimal end)."""

from __future__ import annotations


class InstanceError(ValueError):
    """Invalid instance data.

    The message names the file (when known) and the field, so the CLI can print one line and
    exit with status 2.

    Parameters
    ----------
    message : str
        What is wrong, in words.
    field : str, optional
        Dotted path of the offending key, e.g. ``street_graph.edges[3].length``.
    file : str, optional
        The file the data came from.
    """

    def __init__(self, message: str, field: str | None = None, file: str | None = None):
        self.message = message
        self.field = field
        self.file = file
        super().__init__(str(self))

    def with_file(self, file: str) -> InstanceError:
        """Return the same error with ``file`` filled in when it was unknown."""
        if self.file is None:
            return InstanceError(self.message, self.field, str(file))
        return self

    def __str__(self) -> str:
        parts = []
        if self.file:
            parts.append(f"{self.file}")
        if self.field:
            parts.append(f"field '{self.field}'")
        parts.append(self.message)
        return ": ".join(parts)


class SolverUnavailableError(RuntimeError):
    """A solver (or optional peer package) that a method needs is not installed."""
