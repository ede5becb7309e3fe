"""Operation counts of straight-line code.

Every operation is counted once, where it is written (robotspec.compile.straightline),
so a common subexpression assigned once and used many times costs once.

Counting rules (those used in the literature the benchmarks compare with,
Khalil & Dombre, "Modeling, Identification and Control of Robots", ch. 9):

- ``mul``: multiplications and divisions; ``x**2`` is one multiplication,
  ``x**k`` is k - 1 (printed as a product); a factor +-1 is free, any other
  numeric factor (a rational p/q too: one literal) costs one.
- ``add``: additions and subtractions; ``a - b`` is one, a negation is free.
- ``func``: calls of sin, cos, sqrt, atan2 and the like (also ``x**(1/2)``;
  ``x**(-1/2)`` is a call and a division).
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy


@dataclass(frozen=True)
class OpCount:
    """Multiplications (and divisions), additions (and subtractions), function calls."""

    mul: int = 0
    add: int = 0
    func: int = 0

    @property
    def total(self) -> int:
        return self.mul + self.add + self.func

    def __add__(self, other: OpCount) -> OpCount:
        return OpCount(self.mul + other.mul, self.add + other.add, self.func + other.func)

    def as_dict(self) -> dict[str, int]:
        return {"mul": self.mul, "add": self.add, "func": self.func, "total": self.total}


def power_cost(exponent: int) -> int:
    """Multiplications of x**exponent printed as x*x*...*x."""
    return exponent - 1


def count_expr(expr: sympy.Expr) -> OpCount:
    """Operations to evaluate one expression tree, by the module's rules.

    A constant subexpression (``sqrt(2)/2``, ``pi/3``) is printed as one literal: free.
    """
    if expr.is_Atom or expr.is_number:
        return OpCount()
    if expr.is_Add:
        inner = sum((count_expr(arg) for arg in expr.args), OpCount())
        return inner + OpCount(add=len(expr.args) - 1)
    if expr.is_Mul:
        return _count_mul(expr)
    if expr.is_Pow:
        base, exponent = expr.args
        if exponent.is_Integer and exponent != 0:
            cost = power_cost(abs(int(exponent))) + (1 if exponent < 0 else 0)
            return count_expr(base) + OpCount(mul=cost)
        division = 1 if exponent == sympy.Rational(-1, 2) else 0
        return sum((count_expr(arg) for arg in expr.args), OpCount()) + OpCount(mul=division, func=1)
    if isinstance(expr, sympy.Function):
        return sum((count_expr(arg) for arg in expr.args), OpCount()) + OpCount(func=1)
    raise TypeError(f"cannot count the operations of {type(expr).__name__}: {expr}")


def _count_mul(expr: sympy.Mul) -> OpCount:
    """a*b*c/(d*e): (numerators - 1) + (denominators - 1) + 1 division.

    A numeric factor other than +-1 is one constant (a rational p/q is printed as one
    literal) and counts as one numerator.
    """
    inner = OpCount()
    numerators = denominators = 0
    for factor in expr.args:
        if factor.is_Number:
            numerators += abs(factor) != 1
            continue
        if factor.is_Pow and factor.exp.is_Integer and factor.exp < 0:
            inner = inner + count_expr(factor.base) + OpCount(mul=power_cost(-int(factor.exp)))
            denominators += 1
            continue
        inner = inner + count_expr(factor)
        numerators += 1
    muls = max(numerators - 1, 0) + max(denominators - 1, 0) + (1 if denominators else 0)
    return inner + OpCount(mul=muls)
