"""Compact printed forms of reduced trigonometric polynomials (robotspec.algebra.trig).

A reduced polynomial is unique but not always short: c2 c3 - s2 s3 is
cos(q2 + q3). :func:`compact` writes an expression as a sum of groups, each a
product of trigonometric factors times a coefficient polynomial in the
parameters, with its common factor and then, recursively, the name most of its
terms share taken out (m3*(a3*(a3 + 2*MX3) + ...)). The trigonometric factors
are in one of two forms (the caller picks, robotspec.render.dynamics.choose_fourier):

- product form: powers of cos v and sin v of single angle variables, the form
  in which sums over non-parallel joints (a wrist) stay short;
- Fourier form in the angles of parallel joints (``fourier_angles``): their
  products turned into cosines and sines of integer combinations (product-to-sum,
  through cos v = (z + 1/z)/2, sin v = (z - 1/z)/(2i), z = e^{iv}), the form in
  which chains of parallel axes (q2 + q3) stay short; other angles keep the
  product form.

:func:`to_text` and :func:`to_latex` print the result; atoms (symbol names
and cos/sin of angle combinations) are printed by a callback, so that text can
use the c1/s23 abbreviations.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import NamedTuple

from robotspec.algebra.canonical import round_float
from fractions import Fraction

import symengine as se


class Trig(NamedTuple):
    """cos or sin of sum_v k_v angle_v (k's first nonzero entry positive)."""

    kind: str
    k: tuple


@dataclass(frozen=True)
class Term:
    """coefficient * product of factors (atom, exponent); an atom is a name, a Trig or a Sum."""

    coefficient: Fraction
    factors: tuple


@dataclass(frozen=True)
class Sum:
    terms: tuple

    @property
    def is_zero(self) -> bool:
        return not self.terms


@dataclass(frozen=True)
class AngleNames:
    """The symbol names of the angle variables' cosines and sines, in the algebra's order."""

    cos: tuple
    sin: tuple


# ----------------------------------------------------------------------------
# symengine -> groups


def _fraction(number) -> Fraction:
    if isinstance(number, int):
        return Fraction(number)
    if number.is_Integer:
        return Fraction(int(number))
    if number.is_Rational:
        numerator, denominator = number.get_num_den()
        return Fraction(int(numerator), int(denominator))
    return Fraction(float(number)).limit_denominator(10**15)


@functools.lru_cache(maxsize=8192)
def compact(expr, names: AngleNames, fourier_angles: Sequence[int] = (), decimal: bool = False) -> Sum:
    """The product form, or with ``fourier_angles`` the Fourier form in those angles (memoized).

    With ``decimal`` the coefficients are floats (for specs written with decimals),
    otherwise exact Fractions.
    """
    return _grouped(_groups(expr, names, tuple(fourier_angles)), decimal)


def _groups(expr, names: AngleNames, chosen: tuple) -> dict:
    """{trig key: {parameter monomial: symengine number}}; a trig key is a tuple of (Trig, exponent).

    A parameter monomial is a sorted tuple of (name, exponent). Monomials recur
    across the entries of one result, so each is read, and turned into its
    Fourier series in the ``chosen`` angles, once (:class:`_Reader`).
    """
    reader = _reader(names, chosen)
    collected: dict = {}
    parsed = reader.parsed
    for monomial, number in se.expand(expr).as_coefficients_dict().items():
        parts = parsed.get(monomial)
        if parts is None:
            parts = parsed[monomial] = reader.read(monomial)
        for key, rest, factor in parts:
            collected.setdefault((key, rest), []).append(number if factor is None else number * factor)
    groups: dict = {}
    for (key, rest), numbers in collected.items():
        total = numbers[0] if len(numbers) == 1 else se.Add(*numbers)
        if total != 0:
            groups.setdefault(key, {})[rest] = total
    return groups


def terms_count(entries, names: AngleNames, fourier_angles: tuple) -> int:
    """The number of terms (trig factors times a parameter monomial) of ``entries`` in one form."""
    return sum(len(group) for expr in entries for group in _groups(expr, names, fourier_angles).values())


@functools.lru_cache(maxsize=16)
def _reader(names: AngleNames, chosen: tuple) -> "_Reader":
    return _Reader(names, chosen)


class _Reader:
    """Splits monomials into trig factors and parameter factors, memoized.

    The powers of cos v and sin v of a chosen angle v become their Fourier series
    (through cos v = (z + 1/z)/2, sin v = (z - 1/z)/(2i), z = e^{iv}); a monomial
    then stands for several (trig key, parameter monomial, rational factor) parts.
    """

    def __init__(self, names: AngleNames, chosen: tuple):
        self.size = len(names.cos)
        self.chosen = set(chosen)
        self.lookup = {}
        for index, (c, s) in enumerate(zip(names.cos, names.sin)):
            self.lookup[se.Symbol(c)] = (index, 0)
            self.lookup[se.Symbol(s)] = (index, 1)
        self.parsed: dict = {}

    def read(self, monomial) -> list:
        """[(trig key, parameter monomial, rational factor or None for 1)] of one monomial."""
        if monomial.is_Number:  # a bare number stands as its own monomial
            return [((), (), monomial)]
        powers, rest = {}, []
        items = () if monomial == 1 else monomial.args if monomial.is_Mul else (monomial,)
        for item in items:
            if item.is_Pow and item.args[1].is_Integer:
                base, exponent = item.args[0], int(item.args[1])
            else:
                base, exponent = item, 1
            entry = self.lookup.get(base)
            if entry is None:
                rest.append((str(base), exponent))
                continue
            index, kind = entry
            c, s = powers.get(index, (0, 0))
            powers[index] = (c + exponent, s) if kind == 0 else (c, s + exponent)
        if len(rest) > 1:
            rest.sort()
        product, fourier = [], []
        for index in sorted(powers) if len(powers) > 1 else powers:
            c, s = powers[index]
            (fourier if index in self.chosen else product).append((index, c, s))
        return [(key, tuple(rest), None if factor == 1 else factor)
                for key, factor in _series(tuple(product), tuple(fourier), self.size)]


@functools.lru_cache(maxsize=None)
def _series(product: tuple, fourier: tuple, size: int) -> list:
    """[(trig key, rational factor)] of prod cos^c sin^s: product angles as powers, Fourier angles expanded."""
    factors = []
    for index, c, s in product:
        if c:
            factors.append((_single("cos", index, size), c))
        if s:
            factors.append((_single("sin", index, size), s))
    factors = tuple(factors)
    return [(head + factors, factor) for head, factor in _fourier(fourier, size)]


@functools.lru_cache(maxsize=None)
def _single(kind: str, index: int, size: int) -> Trig:
    """cos or sin of one angle variable."""
    return Trig(kind, tuple(1 if i == index else 0 for i in range(size)))


@functools.lru_cache(maxsize=None)
def _fourier(fourier: tuple, size: int) -> list:
    """[(leading trig factors, rational factor)] of prod cos^c v sin^s v over the Fourier angles v."""
    series = {(0,) * size: (Fraction(1), Fraction(0))}
    for index, c, s in fourier:
        combined: dict = {}
        for k, (a, b) in series.items():
            for n, (x, y) in _power_series(c, s).items():
                key = k[:index] + (k[index] + n,) + k[index + 1:]
                re, im = combined.get(key, (Fraction(0), Fraction(0)))
                combined[key] = (re + a * x - b * y, im + a * y + b * x)
        series = combined
    parts = []
    for k, (re, im) in sorted(series.items()):
        sign = next((1 if e > 0 else -1 for e in k if e), 0)
        if sign < 0:
            continue
        if sign == 0:
            if re:
                parts.append(((), se.Rational(re.numerator, re.denominator)))
            continue
        if re:
            parts.append((((Trig("cos", k), 1),), se.Rational(2 * re.numerator, re.denominator)))
        if im:
            parts.append((((Trig("sin", k), 1),), se.Rational(-2 * im.numerator, im.denominator)))
    return parts


@functools.lru_cache(maxsize=None)
def _power_series(c: int, s: int) -> dict:
    """cos^c v sin^s v as {n: coefficient of e^{i n v}}, coefficients complex as (re, im) Fractions."""
    series = {0: (Fraction(1), Fraction(0))}
    half = Fraction(1, 2)
    factors = [((1, (half, Fraction(0))), (-1, (half, Fraction(0))))] * c
    factors += [((1, (Fraction(0), -half)), (-1, (Fraction(0), half)))] * s
    for factor in factors:
        result: dict = {}
        for n, (a, b) in series.items():
            for shift, (x, y) in factor:
                re, im = result.get(n + shift, (Fraction(0), Fraction(0)))
                result[n + shift] = (re + a * x - b * y, im + a * y + b * x)
        series = result
    return series


def _grouped(groups: dict, decimal: bool) -> Sum:
    """Each group as trig factors times its coefficient with the common factor taken out."""
    terms = []
    for key in sorted(groups, key=_trig_order):
        coefficient = groups[key]
        if not coefficient:
            continue
        if len(coefficient) == 1:
            (monomial, value), = coefficient.items()
            terms.append(Term(float(value) if decimal else _fraction(value), monomial + key))
            continue
        number, common, remainder = _content({m: _fraction(v) for m, v in coefficient.items()})
        if len(remainder) == 1:
            group = [Term(number, common + key)]
        elif not key and not common:
            group = [Term(number * term.coefficient, term.factors) for term in _factored(remainder).terms]
        else:
            group = [Term(number, common + ((_factored(remainder), 1),) + key)]
        terms.extend(_decimal(Sum(tuple(group))).terms if decimal else group)
    return Sum(tuple(terms))


def _decimal(expr: Sum) -> Sum:
    """The sum with every Fraction coefficient as a float, nested sums included."""
    terms = []
    for term in expr.terms:
        factors = tuple((_decimal(base), e) if isinstance(base, Sum) else (base, e) for base, e in term.factors)
        terms.append(Term(float(term.coefficient), factors))
    return Sum(tuple(terms))


def _factored(polynomial: dict) -> Sum:
    """A sum of monomials with the name shared by most terms (two or more) taken out, recursively."""
    counts: dict = {}
    for monomial in polynomial:
        for name, _ in monomial:
            counts[name] = counts.get(name, 0) + 1
    best = min(counts, key=lambda name: (-counts[name], name), default=None)
    if best is None or counts[best] < 2 or counts[best] == len(polynomial) == 1:
        return _positive_first(Term(value, monomial) for monomial, value in
                               sorted(polynomial.items(), key=lambda item: _monomial_order(item[0])))
    inside, outside = {}, {}
    for monomial, value in polynomial.items():
        if any(name == best for name, _ in monomial):
            reduced = tuple((n, e - 1) if n == best else (n, e) for n, e in monomial)
            inside[tuple((n, e) for n, e in reduced if e)] = value
        else:
            outside[monomial] = value
    number, common, remainder = _content(inside)
    powers = dict(common)
    powers[best] = powers.get(best, 0) + 1
    common = tuple(sorted(powers.items()))
    if len(remainder) == 1:
        head = Term(number, common)
    else:
        head = Term(number, common + ((_factored(remainder), 1),))
    rest = _factored(outside).terms if outside else ()
    return _positive_first((head,) + rest)


def _positive_first(terms) -> Sum:
    """The terms with the positive ones first (a - b rather than -b + a), otherwise in order."""
    return Sum(tuple(sorted(terms, key=lambda term: term.coefficient < 0)))


def _content(coefficient: dict):
    """(number, common monomial, remainder) with coefficient = number * common * remainder.

    ``common`` is a sorted tuple of (name, exponent); a single-term coefficient
    leaves the remainder {(): 1}.
    """
    items = sorted(coefficient.items(), key=lambda item: _monomial_order(item[0]))
    number = Fraction(math.gcd(*(abs(v.numerator) for _, v in items)), math.lcm(*(v.denominator for _, v in items)))
    if 2 * sum(1 for _, v in items if v < 0) > len(items):  # mostly negative: take the sign out
        number = -number
    shared = dict(items[0][0])
    for monomial, _ in items[1:]:
        powers = dict(monomial)
        shared = {n: min(e, powers[n]) for n, e in shared.items() if n in powers}
    remainder = {}
    for monomial, value in items:
        reduced = tuple((n, e - shared.get(n, 0)) for n, e in monomial if e - shared.get(n, 0) > 0)
        remainder[reduced] = value / number
    return number, tuple(sorted(shared.items())), remainder


@functools.lru_cache(maxsize=None)
def _trig_order(key) -> tuple:
    return (sum(e for _, e in key), tuple((t.k, t.kind, e) for t, e in key))


def _monomial_order(monomial) -> tuple:
    return (-sum(e for _, e in monomial), monomial)


# ----------------------------------------------------------------------------
# size and printing


def decimal_text(value: float) -> str:
    """A decimal coefficient at SIGNIFICANT_DIGITS (robotspec.algebra.canonical), without a trailing .0."""
    text = repr(round_float(value))
    return text[:-2] if text.endswith(".0") else text


def _coefficient(value, factors: list[str], joiner: str, fraction: Callable) -> tuple[str, bool]:
    """(text of |value| times the factors, negative)."""
    negative = value < 0
    value = -value if negative else value
    if isinstance(value, float):
        head = decimal_text(value)
        return (joiner.join(factors) if head == "1" and factors else joiner.join([head] + factors)), negative
    head = [str(value.numerator)] if value.numerator != 1 or not factors else []
    body = joiner.join(head + factors)
    return (fraction(body, value.denominator) if value.denominator != 1 else body), negative


def _signed(parts: list[tuple[str, bool]]) -> str:
    if not parts:
        return "0"
    text, negative = parts[0]
    pieces = [("-" if negative else "") + text]
    pieces += [(" - " if negative else " + ") + text for text, negative in parts[1:]]
    return "".join(pieces)


def to_text(expr: Sum, atom: Callable, cache: dict | None = None) -> str:
    """The sum as sympy-style text: a*b**2*(c + d)/2 - cos(q1).

    ``cache`` keeps the printed factors of terms without nested sums, which recur.
    """
    parts = []
    for term in expr.terms:
        factors = None if cache is None else cache.get(term.factors)
        if factors is None:
            factors = []
            for base, exponent in term.factors:
                text = "(" + to_text(base, atom, cache) + ")" if isinstance(base, Sum) else atom(base)
                factors.append(text if exponent == 1 else f"{text}**{exponent}")
            if cache is not None and not any(isinstance(base, Sum) for base, _ in term.factors):
                cache[term.factors] = factors
        parts.append(_coefficient(term.coefficient, factors, "*", _over))
    return _signed(parts)


def _over(body: str, denominator: int) -> str:
    return f"{body}/{denominator}"


def to_latex(expr: Sum, atom: Callable) -> str:
    """The sum as LaTeX: \\frac{a b^{2} \\left(c + d\\right)}{2} - \\cos{q_1}."""
    parts = []
    for term in expr.terms:
        factors = []
        for base, exponent in term.factors:
            if isinstance(base, Sum):
                text = r"\left(" + to_latex(base, atom) + r"\right)"
            else:
                text = atom(base)
            if exponent != 1:
                text = f"\\left({text}\\right)^{{{exponent}}}" if isinstance(base, Trig) else f"{text}^{{{exponent}}}"
            factors.append(text)
        parts.append(_coefficient(term.coefficient, factors, " ", lambda body, d: f"\\frac{{{body}}}{{{d}}}"))
    return _signed(parts)
