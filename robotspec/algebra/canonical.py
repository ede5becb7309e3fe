"""Deterministic, version-stable text and JSON forms of derived expressions.

Rules (docs/output.md):

- An entry that evaluates to a number is a JSON number: an int when it is an
  integer, otherwise a float rounded to ``SIGNIFICANT_DIGITS`` significant
  digits (so last-bit differences between machines' libm never show), with -0
  written as 0.
- Any other entry is its canonical sympy string: terms in sympy's canonical
  order (``default_sort_key``), floats written with the same 12 significant
  digits. The strings parse back with robotspec.spec.expr.parse_expression.
"""

from __future__ import annotations

import math

import sympy
from sympy.printing.str import StrPrinter

SIGNIFICANT_DIGITS = 12


def round_float(value: float) -> float:
    """``value`` rounded to SIGNIFICANT_DIGITS significant digits; -0.0 becomes 0.0."""
    if not math.isfinite(value):
        raise ValueError(f"non-finite value {value}")
    rounded = float(f"{value:.{SIGNIFICANT_DIGITS}g}")
    return 0.0 if rounded == 0 else rounded


class CanonicalPrinter(StrPrinter):
    """sympy's str printer with floats at a fixed precision."""

    def _print_Float(self, expr):
        text = repr(round_float(float(expr)))
        return text[:-2] if text.endswith(".0") else text


_PRINTER = CanonicalPrinter({"order": None})


def expression_text(expr) -> str:
    """The canonical string of an expression."""
    return _PRINTER.doprint(expr)


def json_value(expr):
    """A JSON number when ``expr`` evaluates to a number, else its canonical string."""
    if isinstance(expr, (int, float)) and not isinstance(expr, bool):
        expr = sympy.Integer(expr) if isinstance(expr, int) else sympy.Float(expr)
    if expr.is_Integer:
        return int(expr)
    if expr.is_number:
        value = complex(expr.evalf(30))
        if abs(value.imag) > 1e-12 * max(1.0, abs(value.real)):
            return expression_text(expr)
        rounded = round_float(value.real)
        return int(rounded) if rounded.is_integer() and abs(rounded) < 2**53 and expr.is_Rational else rounded
    return expression_text(expr)


def json_matrix(matrix) -> list:
    """Nested lists of json_value entries, row by row."""
    return [[json_value(matrix[r, c]) for c in range(matrix.shape[1])] for r in range(matrix.shape[0])]


def json_vector(vector) -> list:
    return [json_value(entry) for entry in vector]
