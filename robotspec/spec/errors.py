"""Errors and warnings that reach a user as ``FILE:LINE:COL: message``.

Every problem found in a spec is a :class:`Diagnostic` with a 1-based line and
column of the YAML node it concerns. :class:`SpecError` carries all the errors
found in one pass (the loader keeps going where that is cheap); the CLI prints
each on its own line and exits with status 2.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Diagnostic:
    """One located message about a spec: an error or a warning."""

    path: str
    line: int
    col: int
    message: str
    severity: str = "error"

    def __str__(self) -> str:
        prefix = "warning: " if self.severity == "warning" else ""
        return f"{self.path}:{self.line}:{self.col}: {prefix}{self.message}"


class RobotspecError(Exception):
    """A failure a user can act on (bad option, unknown name); exit status 2."""


class SpecError(RobotspecError):
    """One or more located errors in a spec file."""

    def __init__(self, diagnostics: list[Diagnostic]):
        self.diagnostics = tuple(diagnostics)
        super().__init__("\n".join(str(d) for d in diagnostics))
