"""Errors and warnings that reach a user as ``FILE:LINE:COL: message``.

Every problem found in a spec is a :class:`Diagnostic` with a 1-based line and
column of the YAML node it concerns. :class:`SpecError` carries all the errors
found in one pass (the loader keeps going where that is cheap); the CLI prints
each on its own line and exits with status 2.
"""

from __future__ import annotations

import unicodedata
from dataclasses import dataclass


def printable(text: str) -> str:
    """``text`` on one line with nothing hidden: control and format characters (newlines, ANSI
    escapes, bidirectional overrides, zero-width characters) and line separators written as
    ``\\x1b``, ``\\u202e``. Every message that can quote a spec passes through here."""
    def escape(char: str) -> str:
        if unicodedata.category(char)[0] == "C" or unicodedata.category(char) in ("Zl", "Zp"):
            code = ord(char)
            return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}" if code < 0x10000 else f"\\U{code:08x}"
        return char
    return "".join(escape(char) for char in text)


@dataclass(frozen=True)
class Location:
    """Where something starts in a spec (a YAML node) or a URDF (an XML element): 1-based line and
    column, and for an element how a message names it (``<joint name="elbow">``; empty for YAML);
    ``path`` the file when it is not the one being read (a URDF's loops sidecar), else empty."""

    line: int
    col: int
    element: str = ""
    path: str = ""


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
        return printable(f"{self.path}:{self.line}:{self.col}: {prefix}{self.message}")


class RobotspecError(Exception):
    """A failure a user can act on (bad option, unknown name); exit status 2."""


class SpecError(RobotspecError):
    """One or more located errors in a spec file."""

    def __init__(self, diagnostics: list[Diagnostic]):
        self.diagnostics = tuple(diagnostics)
        super().__init__("\n".join(str(d) for d in diagnostics))
