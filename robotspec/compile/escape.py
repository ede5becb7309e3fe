"""User text in generated code: one escaping function per context.

A spec is untrusted, and its strings (the robot's name, link, coordinate and
parameter names, the spec's path) reach the generated files' docstrings and
comments. Each context has one function here, and the printers pass every user
string through it:

- :func:`python_text`: inside a non-raw triple-quoted Python string (the
  module and function docstrings). ``\\`` and ``"`` are backslash-escaped, so
  no ``\"\"\"`` can close the string and no ``\\N{...}``/``\\u`` sequence can
  break it; every non-printable character (newline, NUL, other controls, line
  separators) becomes its ``\\xNN``/``\\uNNNN``/``\\UNNNNNNNN`` escape. The
  docstring's value is then exactly the user's text, on one line.
- :func:`c_comment`: inside a C block comment. ``*/`` and ``/*`` are broken up
  (``*\\/``, ``/\\*``), ``??`` (a trigraph's start under -std=c99) becomes ``?\\?``,
  ``\\`` is doubled and every non-printable character is written as the text of
  its escape: the comment cannot end early, nest or splice lines.
- :func:`c_identifier`: a C identifier made from a name (the symbols' prefix,
  the include guard): ASCII letters and digits kept, every run of other
  characters (``_`` included) one ``_``, none at the ends; a leading digit or an empty result gets ``robot_``
  before it. :func:`checked_c_identifier` refuses anything but an identifier
  (``--prefix``).
- :func:`c_include_name`: a header's file name inside ``#include "..."``, which
  knows no escapes: refused when it holds a quote, a backslash or a control
  character.
"""

from __future__ import annotations

import re

from robotspec.spec.errors import RobotspecError

C_KEYWORDS = frozenset((
    "auto break case char const continue default do double else enum extern float for goto if inline int "
    "long register restrict return short signed sizeof static struct switch typedef union unsigned void "
    "volatile while _Bool _Complex _Imaginary").split())
_C_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


def _escape(ch: str) -> str:
    code = ord(ch)
    return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}" if code < 0x10000 else f"\\U{code:08x}"


def python_text(text: str) -> str:
    """``text`` written so that, inside a non-raw \"\"\"docstring\"\"\", it reads back as itself on one line."""
    return "".join("\\\\" if ch == "\\" else '\\"' if ch == '"' else ch if ch.isprintable() else _escape(ch)
                   for ch in str(text))


def c_comment(text: str) -> str:
    """``text`` made safe inside a C ``/* ... */`` comment (module docstring): one line, no comment delimiters."""
    escaped = "".join("\\\\" if ch == "\\" else ch if ch.isprintable() else _escape(ch) for ch in str(text))
    escaped = escaped.replace("??", "?\\?")
    while "*/" in escaped or "/*" in escaped:
        escaped = escaped.replace("*/", "*\\/").replace("/*", "/\\*")
    return escaped


def c_identifier(name: str) -> str:
    """A C identifier made from ``name``: ``puma560-symbolic`` -> ``puma560_symbolic`` (module docstring)."""
    identifier = re.sub(r"[^A-Za-z0-9]+", "_", str(name)).strip("_")
    if not identifier:
        return "robot"
    return "robot_" + identifier if identifier[0].isdigit() or identifier in C_KEYWORDS else identifier


def checked_c_identifier(name: str, what: str = "--prefix") -> str:
    """``name`` when it is a C identifier (ASCII, not a keyword); otherwise an error saying what is expected."""
    if not _C_IDENTIFIER.match(name) or name in C_KEYWORDS:
        raise RobotspecError(f"{what} {name!r} is not a C identifier; expected ASCII letters, digits and _, "
                             "not starting with a digit, not a C keyword")
    return name


def c_include_name(header: str) -> str:
    """``header`` when it can stand inside ``#include "..."`` (module docstring); otherwise an error."""
    if any(ch in header for ch in '"\\') or not header.isprintable():
        raise RobotspecError(f"cannot #include the header {header!r}: its name has a quote, a backslash or a "
                             "control character; choose another -o FILE.c")
    return header
