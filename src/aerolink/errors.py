"""Exceptions that reach the user as one line.

`ModelError` is a user's mistake in a model (exit code 2 in the CLI); it carries
the location of the problem as a dotted path (``bodies.stick.joint.axis``) and,
when read from a file, the file name and line.  `SolveError` is a linkage that
cannot be solved (exit code 3): failed assembly, no convergence, a toggle.
"""
from __future__ import annotations


class ModelError(ValueError):
    """A model that is malformed or inconsistent.

    Parameters
    ----------
    location : str
        Dotted path to the offending entry, e.g. ``constraints.CD.between``;
        empty for the whole model.
    message : str
        What is wrong, e.g. ``must be a non-zero 3-vector``.
    source : str, optional
        File (and ``:line``) the entry was read from.
    """

    def __init__(self, location: str, message: str, source: str | None = None):
        self.location = location
        self.message = message
        self.source = source
        super().__init__(str(self))

    def __str__(self) -> str:
        where = ": ".join(p for p in (self.source, self.location) if p)
        text = f"{where}: {self.message}" if where else self.message
        return printable(text)

    def with_source(self, source: str) -> "ModelError":
        return ModelError(self.location, self.message, source)


def printable(text: str, keep: str = "") -> str:
    """`text` with its control characters (and every other non-printable one but
    those in `keep`) escaped as Python writes them (``\\x1b``, ``\\n``), so that
    text from a file can neither break a one-line message nor drive the terminal."""
    return "".join(c if c.isprintable() or c in keep else repr(c)[1:-1] for c in text)


class SolveError(RuntimeError):
    """The linkage cannot be solved at the requested motion.

    Attributes
    ----------
    constraint : str or None
        Name of the constraint (or driver) the failure is attributed to.
    at : float or None
        Time in s (simulate) or driver value in model units (sweep) of the last
        solved sample before the failure.
    """

    def __init__(self, message: str, constraint: str | None = None, at: float | None = None):
        self.constraint = constraint
        self.at = at
        super().__init__(message)

    def __str__(self) -> str:
        return printable(super().__str__())


class ToggleError(SolveError):
    """The motion reaches a dead-centre (toggle) position of a loop."""


class AssemblyError(SolveError):
    """The linkage cannot be assembled at the start of the motion."""
