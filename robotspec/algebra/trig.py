"""Trigonometric polynomials in a unique form, computed with symengine: the one normal form.

Every angle variable v (a coordinate or parameter inside a sine or cosine, or
any other angle expression, kept whole) gets two symbols c_v, s_v standing for
cos v and sin v. A cosine or sine of an integer combination of angle variables
plus a multiple of pi/d (d in PI_DENOMINATORS, so its cosine is an exact radical)
is expanded by the angle-sum formulas into a polynomial in them, which symengine
multiplies and expands in C++. Floats are read as the decimals they denote
(:func:`rational`), square roots of rationals as products of square roots of
primes (sqrt(6) = sqrt(2) sqrt(3), so that the radicals are independent).

:meth:`TrigAlgebra.reduce` rewrites s_v^2 as 1 - c_v^2 after expanding. The
result, of degree at most one in every s_v, is unique: {s_v^2 + c_v^2 - 1} is a
Groebner basis of the relations among the c's and s's (their leading terms s_v^2
are coprime), and reduction by it is the normal form (Cox, Little & O'Shea,
Ideals, Varieties, and Algorithms, ch. 2 sec. 6). So an expression is
identically zero exactly when its reduced form is 0 (:func:`is_zero`): the zero
tests, the decoupling conditions and the skew-symmetry proof are plain
comparisons. Derivatives follow from dc_v/dq = -s_v dv/dq and ds_v/dq = c_v dv/dq.
The factoring and solving of robotspec.algebra.factoring work on this form.
"""

from __future__ import annotations

from dataclasses import dataclass

import symengine as se
import sympy

from robotspec.spec.expr import as_sympy

PI_DENOMINATORS = (1, 2, 3, 4, 6)  # multiples of pi/d whose cos and sin are exact radicals
MAX_POWER = 8  # highest power of a sine that reduce() rewrites; products stay far below it


@dataclass(frozen=True)
class Angle:
    """An angle variable: its sympy value, its symbols c = cos(value), s = sin(value), d value/d q_k."""

    value: sympy.Expr
    c: se.Symbol
    s: se.Symbol
    rates: tuple


class TrigAlgebra:
    """Converts the sympy expressions of one spec into reduced trigonometric polynomials.

    ``coordinates`` are the generalized coordinates (sympy symbols). Floats are
    read as the decimals they were written as (0.333 -> 333/1000) so that
    cancellations are exact; :attr:`inexact` records that one was seen, so that
    results can be printed as decimals again.
    """

    def __init__(self, coordinates):
        self.coordinates = tuple(coordinates)
        self.q = tuple(se.Symbol(c.name) for c in self.coordinates)
        self.angles: list[Angle] = []
        self._angle_index: dict[sympy.Expr, int] = {}
        self._cache: dict[sympy.Expr, se.Basic] = {}
        self._reductions: dict = {}
        self._symbols: dict[se.Basic, sympy.Symbol] = {}
        self.inexact = False
        for coordinate in self.coordinates:  # coordinates first, in order: the printed angle order
            self._angle(coordinate)

    # -- sympy -> polynomial ----------------------------------------------------
    def convert(self, expr) -> se.Basic:
        """A sympy expression as a symengine polynomial in the c's and s's (cached)."""
        expr = as_sympy(expr)
        cached = self._cache.get(expr)
        if cached is None:
            cached = self._convert(expr)
            self._cache[expr] = cached
        return cached

    def _convert(self, expr) -> se.Basic:
        if expr.is_Float:
            self.inexact = True
            return se.sympify(rational(expr))
        if isinstance(expr, sympy.Symbol):
            symbol = se.Symbol(f"_dummy{expr.dummy_index}_{expr.name}" if isinstance(expr, sympy.Dummy) else expr.name)
            self._symbols[symbol] = expr
            return symbol
        if expr.is_Atom:
            return se.sympify(expr)
        if expr.is_Pow and expr.base.is_Rational and expr.exp == sympy.S.Half:
            return _square_root(expr.base)
        if isinstance(expr, (sympy.cos, sympy.sin)):
            cos, sin = self.cos_sin(expr.args[0])
            return cos if isinstance(expr, sympy.cos) else sin
        if isinstance(expr, sympy.tan):
            cos, sin = self.cos_sin(expr.args[0])
            return sin / cos
        args = [self.convert(arg) for arg in expr.args]
        if expr.is_Add:
            return se.Add(*args)
        if expr.is_Mul:
            return se.Mul(*args)
        if expr.is_Pow:
            return args[0] ** args[1]
        return se.sympify(expr)

    def cos_sin(self, angle) -> tuple[se.Basic, se.Basic]:
        """(cos angle, sin angle) expanded by the angle-sum formulas.

        The angle is split into integer multiples of symbols (each its own angle
        variable), a multiple of pi/d with d in PI_DENOMINATORS (exact constants),
        and the rest, which becomes one angle variable of its own.
        """
        pi_part, rest = sympy.Integer(0), sympy.Integer(0)
        pair = (se.Integer(1), se.Integer(0))
        for term in sympy.Add.make_args(sympy.expand(angle)):
            coeff, factor = term.as_coeff_Mul()
            if factor.is_Symbol and coeff.is_Integer:
                variable = self._angle(factor)
                pair = _add(pair, _multiple((variable.c, variable.s), int(coeff)))
            elif factor is sympy.pi and coeff.is_Rational and coeff.q in PI_DENOMINATORS:
                pi_part += term
            else:
                rest += term
        if rest != 0:
            if rest.has(sympy.Float):
                self.inexact = True
            variable = self._angle(rest)
            pair = _add(pair, (variable.c, variable.s))
        if pi_part != 0:
            pair = _add(pair, (se.sympify(sympy.cos(pi_part)), se.sympify(sympy.sin(pi_part))))
        return se.expand(pair[0]), se.expand(pair[1])

    def _angle(self, value) -> Angle:
        index = self._angle_index.get(value)
        if index is None:
            index = len(self.angles)
            name = value.name if value.is_Symbol else f"w{index}"
            rates = tuple(self.convert(sympy.diff(value, c)) for c in self.coordinates)
            self.angles.append(Angle(value, se.Symbol(f"cos_{name}"), se.Symbol(f"sin_{name}"), rates))
            self._angle_index[value] = index
            self._reductions = {}
        return self.angles[index]

    # -- normal form and calculus -------------------------------------------------
    def reduce(self, expr) -> se.Basic:
        """The unique form: expanded, with every s^2 rewritten as 1 - c^2."""
        expr = se.expand(expr)
        if not self.angles:
            return expr
        if not self._reductions:
            for angle in self.angles:
                for power in range(2, MAX_POWER + 1):
                    self._reductions[angle.s ** power] = angle.s ** (power % 2) * (1 - angle.c ** 2) ** (power // 2)
        return se.expand(expr.subs(self._reductions))

    def diff(self, expr, k: int) -> se.Basic:
        """d expr / d q_k in reduced form, through q_k itself and every angle that moves with it.

        Differentiating a reduced form raises only the powers of the sines of the
        angles that move with q_k, so only those are rewritten.
        """
        result = expr.diff(self.q[k])
        moving = {}
        for angle in self.angles:
            rate = angle.rates[k]
            if rate != 0:
                result += rate * (angle.c * expr.diff(angle.s) - angle.s * expr.diff(angle.c))
                moving.update({angle.s ** p: angle.s ** (p % 2) * (1 - angle.c ** 2) ** (p // 2)
                               for p in range(2, MAX_POWER + 1)})
        result = se.expand(result)
        if any(rate.free_symbols for angle in self.angles for rate in angle.rates):
            return self.reduce(result)  # a rate that depends on q can bring in any power
        return se.expand(result.subs(moving)) if moving else result

    def polynomial(self, expr) -> se.Basic:
        """The reduced form of ``expr``, which must be a polynomial in sines and cosines of
        symbols and in other symbols (ValueError otherwise: then its reduced form would not
        be unique, as with cos(q/2) beside cos q, or not a polynomial, as with sqrt(a), 1/a).
        """
        result = self.reduce(self.convert(expr))
        for angle in self.angles:
            if not angle.value.is_Symbol and {angle.c, angle.s} & result.free_symbols:
                raise ValueError(f"not a polynomial in sin and cos of symbols: cos({angle.value})")
        if result.atoms(se.Function):
            raise ValueError(f"not a polynomial in sin and cos: {next(iter(result.atoms(se.Function)))}")
        for power in result.atoms(se.Pow):
            base, exponent = power.args
            if base.free_symbols and not (exponent.is_Integer and exponent > 0):
                raise ValueError(f"not a polynomial: {power}")
        return result

    def symbol(self, converted: se.Basic) -> sympy.Symbol:
        """The sympy symbol a converted symbol stands for (its assumptions kept)."""
        return self._symbols.get(converted) or sympy.Symbol(converted.name)

    def to_sympy_functions(self) -> dict:
        """{c symbol: cos(value), s symbol: sin(value)} in sympy, for turning results back."""
        mapping = {}
        for angle in self.angles:
            mapping[sympy.Symbol(angle.c.name)] = sympy.cos(angle.value)
            mapping[sympy.Symbol(angle.s.name)] = sympy.sin(angle.value)
        return mapping


def rational(number) -> sympy.Rational:
    """The rational a float denotes: the shortest decimal that reads back as it (0.316 -> 79/250)."""
    return sympy.Rational(repr(float(number)))


def exact(expr: sympy.Expr) -> tuple[sympy.Expr, bool]:
    """``expr`` with every Float replaced by the rational it denotes, and whether there was one."""
    floats = expr.atoms(sympy.Float)
    if not floats:
        return expr, False
    return expr.xreplace({f: rational(f) for f in floats}), True


def inexact(expr: sympy.Expr) -> sympy.Expr:
    """Non-integer rationals as floats, except in exponents and inside sines and cosines
    (sqrt stays sqrt, sin(q + pi/6) stays): results of an input that had floats."""
    if expr.is_Rational:
        return expr if expr.is_Integer else sympy.Float(expr, 15)
    if isinstance(expr, (sympy.sin, sympy.cos)) or not expr.args:
        return expr
    if expr.is_Pow:
        return sympy.Pow(inexact(expr.base), expr.exp)
    return expr.func(*[inexact(arg) for arg in expr.args])


def is_zero(expr) -> bool:
    """True when ``expr`` (a rational function of sines, cosines and symbols) is identically zero.

    Exact: the reduced form of the numerator must be 0 (module docstring);
    ValueError when the numerator is not such a polynomial (:meth:`TrigAlgebra.polynomial`).
    """
    expr = as_sympy(expr)
    if expr == 0:
        return True
    numerator, _ = sympy.together(expr).as_numer_denom()
    return TrigAlgebra(()).polynomial(numerator) == 0


def _square_root(number: sympy.Rational) -> se.Basic:
    """sqrt(p/q) as a rational times square roots of distinct primes (one form for each radical)."""
    root = se.Integer(1)
    for part, sign in ((number.p, 1), (number.q, -1)):
        for prime, power in sympy.factorint(part).items():
            root *= se.Integer(prime) ** (power // 2 * sign)
            if power % 2:
                root = root * se.sqrt(prime) if sign == 1 else root * se.sqrt(prime) / prime
    return root


def _add(first, second):
    """(cos, sin) of a sum from those of its parts."""
    (c1, s1), (c2, s2) = first, second
    return c1 * c2 - s1 * s2, s1 * c2 + c1 * s2


def _multiple(pair, n: int):
    """(cos, sin) of n times an angle."""
    c, s = pair
    if n < 0:
        return _multiple((c, -s), -n)
    result = (se.Integer(1), se.Integer(0))
    for _ in range(n):
        result = _add(result, pair)
    return result


def terms(expr: se.Basic):
    """(number, {symbol: power}) for each term of a polynomial, expanded; numeric
    factors such as sqrt(2) are folded into the number."""
    for monomial, number in se.expand(expr).as_coefficients_dict().items():
        powers = {}
        for base, power in monomial.as_powers_dict().items():
            if base.free_symbols:
                powers[base] = int(power)
            else:
                number = number * base ** power
        if number != 0:
            yield number, powers


class PolynomialFunction:
    """Numeric evaluation of polynomials: f(x) -> [p_0(x), p_1(x), ...] for a vector x of variables.

    The terms of all polynomials are stored once as a coefficient vector and an
    exponent matrix (terms x variables); evaluating is one power, one product
    and one weighted bincount in numpy. Numeric factors such as sqrt(2) are
    folded into the coefficients.
    """

    def __init__(self, expressions, variables):
        import numpy as np

        position = {variable: i for i, variable in enumerate(variables)}
        rows, coefficients, exponents = [], [], []
        for row, expr in enumerate(expressions):
            for number, monomial in terms(expr):
                powers = [0] * len(variables)
                for base, power in monomial.items():
                    powers[position[base]] = power
                rows.append(row)
                coefficients.append(float(number))
                exponents.append(powers)
        self._np = np
        self.size = len(expressions)
        self.rows = np.asarray(rows, dtype=np.intp)
        self.coefficients = np.asarray(coefficients, dtype=float)
        self.exponents = np.asarray(exponents, dtype=float).reshape(len(rows), len(variables))

    def __call__(self, x):
        np = self._np
        monomials = np.prod(np.asarray(x, dtype=float)[None, :] ** self.exponents, axis=1)
        return np.bincount(self.rows, weights=self.coefficients * monomials, minlength=self.size)
