"""Decimals read from files and written to them: exact values near 0 and quarter turns, shortest text.

A URDF writes 1.5708 for pi/2 and 0.39225000000000004 for 0.39225; a spec
reads best with the exact value and the decimal as written. Every angle is
compared with the multiples of pi/2 after an exact reduction
(:func:`quarter_turns`), so an angle of 1e20 is never taken for k pi/2 by the
rounding of k * (pi/2) in floating point.
"""

from __future__ import annotations

import math

import mpmath
import sympy

from robotspec.spec.expr import as_sympy

SNAP_TOLERANCE = 1e-9


def quarter_turns(value: float) -> tuple[int, float]:
    """(k, |value - k pi/2|) for the multiple k of pi/2 nearest ``value``, both exact.

    The reduction runs in binary precision enough for every bit of ``value``
    (its exponent plus 64 bits), so the distance is right for any finite double
    (an infinite one is at an infinite distance).
    """
    value = float(value)
    if not math.isfinite(value):
        return 0, math.inf
    with mpmath.workprec(max(math.frexp(value)[1], 0) + 64):
        quarter = mpmath.pi / 2
        k = int(mpmath.nint(mpmath.mpf(value) / quarter))
        return k, float(abs(mpmath.mpf(value) - k * quarter))


def snap(value: float, step: float) -> tuple[sympy.Expr, bool]:
    """(exact value, changed): ``value`` within 1e-9 of 0 (step 0) or of k pi/2 (step pi/2) becomes exact.

    Anything else stays a Float. ``changed`` says the exact value differs from the decimal written.
    """
    if abs(value) <= SNAP_TOLERANCE:
        return sympy.Integer(0), value != 0
    if step:
        k, distance = quarter_turns(value)
        if k and distance <= SNAP_TOLERANCE:
            return sympy.Rational(k, 2) * sympy.pi, True
    return exact(value), False


def exact(value: float) -> sympy.Expr:
    """An integral decimal as an Integer (1.0 -> 1), any other as a Float."""
    if float(value).is_integer() and abs(value) < 1e15:
        return sympy.Integer(int(value))
    return sympy.Float(value)


def tidy(value: float) -> float:
    """The shortest decimal within 4 ulp of ``value`` (0.39225000000000004 -> 0.39225): noise of the
    arithmetic that composed it, far below any tolerance, dropped so the file reads as written."""
    value = float(value)
    if value == 0 or not math.isfinite(value):
        return value
    for digits in range(1, 18):
        shorter = float(f"{value:.{digits}g}")
        if abs(shorter - value) <= 4 * math.ulp(value):
            return shorter
    return value


def expression_text(value) -> str:
    """An exact value as spec expression text: pi/2, q1 - pi, 0.13585 (each Float as its :func:`tidy` repr)."""
    value = as_sympy(value)
    if value.is_Integer:
        return str(int(value))
    if value.is_number and value.has(sympy.Float):
        return repr(tidy(float(value)))
    floats = sorted(value.atoms(sympy.Float), key=float)
    if not floats:
        return sympy.sstr(value)
    marks = {f: sympy.Symbol(f"_float{k}_") for k, f in enumerate(floats)}
    text = sympy.sstr(value.xreplace(marks))
    for f, mark in marks.items():
        text = text.replace(mark.name, repr(tidy(float(f))))
    return text


def vector_text(values) -> str:
    return "[" + ", ".join(expression_text(v) for v in values) + "]"


def number_text(value: float) -> str:
    """A number as YAML: an integral value below 1e15 as an integer, any other as its :func:`tidy` repr."""
    value = tidy(value)
    return str(int(value)) if value.is_integer() and abs(value) < 1e15 else repr(value)
