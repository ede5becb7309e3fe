"""Numbers at a configuration: exact results printed as decimals.

A question at a configuration asks for numbers. Where some parameter is still a
symbol the result is exact (``sqrt(sqrt(2)/4 + 1/2)*l2``); :func:`decimal` writes
every number in it as a decimal (``0.923879532511*l2``, 12 significant digits when
printed, robotspec.algebra.canonical) while the symbols stay. ``--exact`` keeps the
exact form; JSON keeps exact strings for entries with symbols and numbers for the rest.
"""

from __future__ import annotations

from dataclasses import replace

import sympy

from robotspec.algebra.canonical import round_float
from robotspec.spec.expr import as_sympy

DIGITS = 17


def decimal(expr) -> sympy.Expr:
    """``expr`` with its numbers (radicals, pi, fractions, trig of numbers) as Floats rounded to the
    printed 12 significant digits; integers, and numbers that round to integers, are integers."""
    expr = as_sympy(expr)
    if expr.is_Integer:
        return expr
    value = expr.evalf(DIGITS)
    rounded = {}
    for f in value.atoms(sympy.Float):
        short = round_float(float(f))
        rounded[f] = sympy.Integer(int(short)) if short == int(short) else sympy.Float(short, DIGITS)
    return value.xreplace(rounded) if rounded else value


def decimal_matrix(matrix) -> sympy.ImmutableMatrix:
    return sympy.ImmutableMatrix(matrix).applyfunc(decimal)


def decimal_fk(fk):
    """A ForwardKinematics with every entry through :func:`decimal`."""
    return replace(fk, transforms=tuple(decimal_matrix(m) for m in fk.transforms),
                   frames=tuple(decimal_matrix(m) for m in fk.frames), end_effector=decimal_matrix(fk.end_effector))


def decimal_jacobian(result):
    """A JacobianResult with J and the point through :func:`decimal`."""
    return replace(result, matrix=decimal_matrix(result.matrix), position=decimal_matrix(result.position))


def decimal_printer(json: bool, latex: bool):
    """show(expr) for results evaluated at a configuration: a number (JSON) or the decimal text/LaTeX."""
    from robotspec.algebra.canonical import expression_text, json_value

    def show(expr):
        value = decimal(as_sympy(expr))
        if json:
            return json_value(value)
        return sympy.latex(value) if latex else expression_text(value)

    return show
