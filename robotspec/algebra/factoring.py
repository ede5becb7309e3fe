"""Factoring and solving trigonometric polynomials, on the normal form of robotspec.algebra.trig.

A trigonometric polynomial here is a polynomial in cos(x), sin(x) of some angle
symbols x and in other symbols (lengths, prismatic joint variables). It is
first brought to its unique reduced form modulo the Groebner basis
{s_x^2 + c_x^2 - 1} by :class:`robotspec.algebra.trig.TrigAlgebra` (symengine);
determinants, substitutions and the full-angle products below are computed on
that form and reduced the same way. sympy is used only where symengine has
nothing: the multivariate factorization and division of the half-angle
polynomials (their reduced forms become sympy Polys there, :meth:`TrigRing.poly`).

- Factoring. The half-angle (Weierstrass) substitution t = tan(x/2),
  c_x = (1 - t^2)/(1 + t^2), s_x = 2t/(1 + t^2) maps a trigonometric polynomial
  of degree k in x to (1 + t^2)^-k times a polynomial of degree <= 2k in t, in a
  ring with unique factorization. A degree deficit 2k - deg_t counts roots at
  t = infinity, x = pi. Factors of odd degree in some t are half-angle factors
  (t is sin(x/2)/cos(x/2)); they are paired back into full-angle ones (t with
  the root at infinity gives sin x, (1 - t)(1 + t) gives cos x, (t2 + t3)(1 - t2 t3)
  gives sin(x2 + x3)). A group of even degree 2m in t maps back exactly through
  t^j/(1 + t^2)^m = sin^j(x/2) cos^(2m-j)(x/2).
- Solving. A factor of degree one in an angle, A cos x + B sin x + C, has the
  closed-form roots x = atan2(B, A) +/- acos(-C/sqrt(A^2 + B^2)) (x = atan2(-A, B)
  and atan2(A, -B) when C = 0); a factor of degree one or two in another
  variable is solved as a polynomial.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache

import symengine as se
import sympy
from sympy.simplify.fu import TR10i

from robotspec.algebra.trig import TrigAlgebra, exact, inexact, terms
from robotspec.spec.expr import as_sympy


@lru_cache(maxsize=None)
def _placeholders(angle: sympy.Symbol) -> tuple[sympy.Symbol, sympy.Symbol, sympy.Symbol]:
    """(c, s, t) stand-ins for cos(angle), sin(angle), tan(angle/2) in sympy Polys; not valid user names."""
    name = angle.name
    return (sympy.Symbol(f"_c[{name}]", real=True), sympy.Symbol(f"_s[{name}]", real=True),
            sympy.Symbol(f"_t[{name}]", real=True))


_CONSTANT = sympy.Symbol("_constant")


@dataclass(frozen=True)
class TrigFactor:
    """One full-angle factor (primitive, sign fixed), its multiplicity, and its reduced form."""

    expr: sympy.Expr
    multiplicity: int
    poly: se.Basic


@dataclass(frozen=True)
class Factorization:
    """expr = constant * prod(factor.expr ** factor.multiplicity)."""

    constant: sympy.Expr
    factors: tuple[TrigFactor, ...]


@dataclass(frozen=True)
class HalfAngle:
    """poly = N(t) / prod (1 + t_x^2)^degrees[x]; ``at_pi[x]`` = 2 degrees[x] - deg_t N,
    the number of roots at x = pi."""

    poly: sympy.Poly
    degrees: Mapping[sympy.Symbol, int]

    def at_pi(self, angle: sympy.Symbol) -> int:
        return 2 * self.degrees[angle] - self.poly.degree(_placeholders(angle)[2])


@dataclass
class _Piece:
    """A half-angle factor, or a root at infinity (x = pi) when ``poly`` is None."""

    poly: sympy.Poly | None
    degrees: dict


class TrigRing:
    """The reduced forms (robotspec.algebra.trig) of some expressions, with the generators
    sympy's factorization sees: c_x, s_x of each of ``angles``, then ``others`` (symbols that
    occur outside sines and cosines; an angle may be one too, as x and cos x are
    independent), over QQ or the field of the square roots the coefficients need
    (cos(pi/4) = sqrt(2)/2)."""

    def __init__(self, algebra: TrigAlgebra, angles: Sequence[sympy.Symbol], others: Sequence[sympy.Symbol],
                 radicals: Sequence[sympy.Expr]):
        self.algebra = algebra
        self.angles = tuple(angles)
        self.others = tuple(others)
        self.radicals = tuple(radicals)
        self.domain = sympy.QQ.algebraic_field(*self.radicals) if self.radicals else sympy.QQ
        angle_of = {a.value: a for a in algebra.angles}
        self._cs = [(angle_of[x].c, angle_of[x].s) if x in angle_of else (se.Dummy(), se.Dummy())
                    for x in self.angles]
        self._others = [algebra.convert(x) for x in self.others]
        self._t = [se.Symbol(f"_t[{x.name}]") for x in self.angles]
        self.gens = tuple(g for x in self.angles for g in _placeholders(x)[:2]) + self.others or (_CONSTANT,)
        self.half_gens = tuple(_placeholders(x)[2] for x in self.angles) + self.others or (_CONSTANT,)
        self._full_symbols = [g for pair in self._cs for g in pair] + self._others
        self._full_slots = {g: k for k, g in enumerate(self._full_symbols)}
        self._half_slots = {g: k for k, g in enumerate(self._t + self._others)}
        self._back = {g: f(x) for x in self.angles for g, f in zip(_placeholders(x), (sympy.cos, sympy.sin))}
        self._reduced: dict = {}

    @classmethod
    def of(cls, *exprs: sympy.Expr, angles: Sequence[sympy.Symbol] | None = None) -> TrigRing:
        """The ring of ``exprs``: their angles (sorted, or the given ``angles``: then any
        other angle is a ValueError), other symbols and radicals. ValueError when one is
        not a polynomial in sines and cosines of symbols (TrigAlgebra.polynomial)."""
        algebra = TrigAlgebra(())
        reduced = {}
        for expr in exprs:
            expr = as_sympy(expr)
            if expr not in reduced:
                reduced[expr] = algebra.polynomial(expr)
        symbols, radicals = set(), set()
        for p in reduced.values():
            symbols |= p.free_symbols
            radicals |= {as_sympy(a) for a in p.atoms(se.Pow) if not a.free_symbols}
        cs = {g: a.value for a in algebra.angles for g in (a.c, a.s)}
        found = {cs[g] for g in symbols if g in cs}
        key = sympy.default_sort_key
        if angles is None:
            angles = sorted(found, key=key)
        elif found - set(angles):
            extra = sorted(found - set(angles), key=key)[0]
            raise ValueError(f"not a polynomial in sin and cos of the angles: cos({extra})")
        others = sorted((algebra.symbol(g) for g in symbols if g not in cs), key=key)
        ring = cls(algebra, angles, others, sorted(radicals, key=key))
        ring._reduced = reduced
        return ring

    # -- the reduced form ------------------------------------------------------------
    def polynomial(self, expr: sympy.Expr) -> se.Basic:
        """The reduced form of ``expr``, one of the ring's expressions."""
        expr = as_sympy(expr)
        if expr not in self._reduced:
            p = self.algebra.polynomial(expr)
            if not p.free_symbols <= set(self._full_slots):
                raise ValueError(f"{expr} is not in the ring of {', '.join(map(str, self.gens))}")
            self._reduced[expr] = p
        return self._reduced[expr]

    def reduce(self, p: se.Basic) -> se.Basic:
        return self.algebra.reduce(p)

    def poly(self, p: se.Basic) -> sympy.Poly:
        """A reduced form as a sympy Poly in :attr:`gens` (for factoring and division)."""
        return self._to_poly(p, self._full_slots, self.gens)

    def _to_poly(self, p: se.Basic, slots: Mapping, gens) -> sympy.Poly:
        rep: dict = {}
        for number, powers in terms(p):
            monom = [0] * len(gens)
            for base, power in powers.items():
                monom[slots[base]] = power
            key = tuple(monom)
            rep[key] = rep.get(key, 0) + as_sympy(number)
        rep = {m: v for m, v in rep.items() if v != 0}
        return sympy.Poly.from_dict(rep or {(0,) * len(gens): 0}, *gens, domain=self.domain)

    def from_poly(self, poly: sympy.Poly) -> se.Basic:
        """A sympy Poly in :attr:`gens` back as a symengine polynomial."""
        total = se.Integer(0)
        for monom, coeff in poly.terms():
            term = self.algebra.convert(as_sympy(coeff))
            for g, e in zip(self._full_symbols, monom):
                if e:
                    term *= g ** e
            total += term
        return se.expand(total)

    def generators(self, x: sympy.Symbol) -> tuple[se.Symbol, ...]:
        """The reduced forms' symbols standing for ``x``: (c_x, s_x) for an angle, (x,) for another."""
        if x in self.angles:
            return self._cs[self.angles.index(x)]
        return (self._others[self.others.index(x)],)

    def trig_expression(self, p: se.Basic) -> sympy.Expr:
        """A reduced form back in cos and sin of the angles and the original symbols, expanded
        (no recombination: :meth:`expression` recombines sums of angles)."""
        return sympy.expand(self.poly(p).as_expr().xreplace(self._back))

    def size(self, p: se.Basic) -> int:
        """The number of terms of ``p`` as a polynomial over the ring's field."""
        return len(self.poly(p).terms())

    def expression(self, p: se.Basic) -> sympy.Expr:
        """A reduced form back in cos and sin, sums of angle products recombined (TR10i)."""
        return self._expression(self.poly(p))

    def _expression(self, poly: sympy.Poly) -> sympy.Expr:
        return TR10i(sympy.expand(poly.as_expr().xreplace(self._back)))

    def degree(self, p: se.Basic, angle: sympy.Symbol) -> int:
        """The degree in (cos angle, sin angle) of a reduced form."""
        c, s = self._cs[self.angles.index(angle)]
        return max((powers.get(c, 0) + powers.get(s, 0) for _, powers in terms(p)), default=0)

    def det(self, rows: Sequence[Sequence[se.Basic]]) -> se.Basic:
        """The reduced determinant of a square matrix of reduced forms: Laplace expansion
        along the last row of each leading block, every minor reduced and computed once."""
        minors: dict = {(): se.Integer(1)}

        def minor(columns: tuple[int, ...]) -> se.Basic:
            if columns not in minors:
                row, total = rows[len(columns) - 1], se.Integer(0)
                for i, column in enumerate(columns):
                    if row[column] != 0:
                        rest = minor(columns[:i] + columns[i + 1:])
                        if rest != 0:
                            total += (-1) ** (len(columns) - 1 - i) * row[column] * rest
                minors[columns] = self.reduce(total)
            return minors[columns]

        return minor(tuple(range(len(rows))))

    def substitutable(self, variable: sympy.Symbol, value: sympy.Expr) -> bool:
        """Can :meth:`substitute` put ``value`` in exactly (rational cosine and sine, or a rational)?"""
        value = as_sympy(value)
        if variable in self.angles:
            return sympy.cos(value).is_Rational and sympy.sin(value).is_Rational
        return variable in self.others and value.is_Rational

    def substitute(self, p: se.Basic, variable: sympy.Symbol, value: sympy.Expr) -> se.Basic:
        """``p`` at variable = value, exactly (see :meth:`substitutable`); still reduced."""
        if not self.substitutable(variable, value):
            raise ValueError(f"{variable} = {value} cannot be substituted exactly")
        value = as_sympy(value)
        if variable in self.angles:
            c, s = self._cs[self.angles.index(variable)]
            values = {c: se.sympify(sympy.cos(value)), s: se.sympify(sympy.sin(value))}
        else:
            values = {self._others[self.others.index(variable)]: se.sympify(value)}
        return se.expand(p.xreplace(values))

    # -- half angles --------------------------------------------------------------
    def half_angle(self, p: se.Basic) -> HalfAngle:
        """N(t) with p = N(t) / prod (1 + t^2)^k (t = tan(x/2), k the degree in x)."""
        degrees = {x: self.degree(p, x) for x in self.angles}
        cache: dict = {}
        total = se.Integer(0)
        for number, powers in terms(p):
            term = number
            for i, x in enumerate(self.angles):
                c, s = self._cs[i]
                key = (i, powers.get(c, 0), powers.get(s, 0))
                if key not in cache:
                    t, (a, b) = self._t[i], key[1:]
                    cache[key] = (1 - t**2) ** a * (2 * t) ** b * (1 + t**2) ** (degrees[x] - a - b)
                term *= cache[key]
            for g in self._others:
                term *= g ** powers.get(g, 0)
            total += term
        return HalfAngle(self._to_poly(total, self._half_slots, self.half_gens), degrees)

    def full_angle(self, half: sympy.Poly, halves: Mapping[sympy.Symbol, int]) -> se.Basic:
        """The reduced full-angle form of half / prod (1 + t^2)^m (m = halves[x]), through
        t^j / (1 + t^2)^m = sin^j(x/2) cos^(2m-j)(x/2) and sin^2 = (1 - c)/2, cos^2 = (1 + c)/2,
        sin cos = s/2 of the half angle."""
        n = len(self.angles)
        cache: dict = {}
        total = se.Integer(0)
        for monom, coeff in half.terms():
            term = self.algebra.convert(as_sympy(coeff))
            for i, x in enumerate(self.angles):
                j, m = monom[i], halves.get(x, 0)
                if (i, j, m) not in cache:
                    c, s = self._cs[i]
                    sin2, cos2 = (1 - c) / 2, (1 + c) / 2
                    cache[(i, j, m)] = (s / 2 * sin2 ** ((j - 1) // 2) * cos2 ** (m - (j + 1) // 2) if j % 2
                                        else sin2 ** (j // 2) * cos2 ** (m - j // 2))
                term *= cache[(i, j, m)]
            for g, e in zip(self._others, monom[n:]):
                term *= g**e
            total += term
        return self.reduce(total)

    def divides(self, divisor: se.Basic, dividend: HalfAngle) -> bool:
        """True when ``divisor`` divides the polynomial whose half-angle form is ``dividend``,
        so that it vanishes wherever ``divisor`` does.

        Trigonometric degrees add under products (Laurent polynomials in e^{ix}),
        so the division is exact when the half-angle polynomials divide and the
        dividend has at least as many roots at x = pi.
        """
        if dividend.poly.is_zero:
            return True
        small = self.half_angle(divisor)
        if any(dividend.at_pi(x) < small.at_pi(x) for x in self.angles):
            return False
        return dividend.poly.rem(small.poly).is_zero

    # -- factoring ----------------------------------------------------------------
    def factor(self, p: se.Basic, had_floats: bool = False) -> Factorization:
        """Full-angle irreducible factors of a reduced form, checked against it."""
        if p == 0:
            return Factorization(sympy.Integer(0), ())
        half = self.half_angle(p)
        _, parts = half.poly.factor_list()
        pieces = []
        for part, multiplicity in parts:
            degrees = {x: part.degree(_placeholders(x)[2]) for x in self.angles}
            pieces.extend(_Piece(part, degrees) for _ in range(multiplicity))
        for x in self.angles:
            pieces.extend(_Piece(None, {x: 1}) for _ in range(half.at_pi(x)))
        counted: dict = {}
        for group in _pair(self, pieces):
            full = _primitive(self.poly(self.full_angle(*_group_form(self, group))), had_floats)
            if not full.is_ground:
                key = full.as_expr()
                counted[key] = (full, counted.get(key, (full, 0))[1] + 1)
        product = se.Integer(1)
        factors = []
        for full, multiplicity in counted.values():
            text = self._expression(full)
            if text.could_extract_minus_sign():
                full, text = -full, -text
            reduced = self.from_poly(full)
            product = self.reduce(product * reduced**multiplicity)
            factors.append(TrigFactor(_inexact(text, had_floats), multiplicity, reduced))
        constant = _ratio(self, p, product)
        factors.sort(key=lambda f: (bool(f.expr.free_symbols & set(self.angles)), sympy.default_sort_key(f.expr)))
        return Factorization(_inexact(constant, had_floats), tuple(factors))


def factor_trig(expr: sympy.Expr) -> Factorization:
    """Factor a trigonometric polynomial (or a ratio with a constant denominator)
    into full-angle irreducible pieces (module docstring). Floats are factored as
    the rationals they denote and come back as floats."""
    expr, had_floats = exact(as_sympy(expr))
    numerator, denominator = sympy.together(expr).as_numer_denom()
    ring = TrigRing.of(numerator)
    if set(ring.angles) & denominator.free_symbols:
        raise ValueError("the expression has angles in a denominator")
    result = ring.factor(ring.polynomial(numerator), had_floats)
    return Factorization(_inexact(result.constant / denominator, had_floats), result.factors)


def _parity(piece: _Piece, angles) -> tuple[int, ...]:
    return tuple(piece.degrees.get(x, 0) % 2 for x in angles)


def _group_form(ring: TrigRing, group: Sequence[_Piece]) -> tuple[sympy.Poly, dict]:
    """(half-angle product, m per angle) of a group of pieces: the product over
    (1 + t^2)^m is the group's full-angle polynomial."""
    product = sympy.Poly(1, *ring.half_gens, domain=ring.domain)
    for piece in group:
        if piece.poly is not None:
            product = product * piece.poly
    halves = {}
    for x in ring.angles:
        total = sum(p.degrees.get(x, 0) for p in group)
        if total % 2:
            raise ValueError("odd half-angle degree in a group")
        halves[x] = total // 2
    return product, halves


def _pair(ring: TrigRing, pieces: list[_Piece]) -> list[list[_Piece]]:
    """Groups of half-angle pieces with even degree in every t: pairs of equal parity
    first (the simplest full-angle result first), the remainder as one group."""
    groups = [[p] for p in pieces if not any(_parity(p, ring.angles))]
    odd = [p for p in pieces if any(_parity(p, ring.angles))]
    while True:
        best = None
        for i, j in itertools.combinations(range(len(odd)), 2):
            if _parity(odd[i], ring.angles) != _parity(odd[j], ring.angles):
                continue
            full = ring.poly(ring.full_angle(*_group_form(ring, [odd[i], odd[j]])))
            size = (len(full.terms()), sympy.count_ops(ring._expression(full.primitive()[1])))
            if best is None or size < best[0]:
                best = (size, i, j)
        if best is None:
            break
        _, i, j = best
        groups.append([odd[i], odd[j]])
        odd = [p for k, p in enumerate(odd) if k not in (i, j)]
    if odd:
        groups.append(odd)
    return groups


def _primitive(poly: sympy.Poly, had_floats: bool) -> sympy.Poly:
    """``poly`` divided by its content (by its largest coefficient when the input had
    floats), with a positive leading coefficient."""
    _, primitive = poly.primitive() if poly.domain.is_ZZ or poly.domain.is_QQ else (1, poly)
    coeffs = primitive.coeffs()
    if had_floats and all(c.is_number for c in coeffs):
        primitive = primitive.quo_ground(max(coeffs, key=abs))
    lead = primitive.LC()
    if lead.is_number and lead < 0:
        primitive = -primitive
    return primitive


def _ratio(ring: TrigRing, p: se.Basic, product: se.Basic) -> sympy.Expr:
    """The constant K with p = K * product, checked exactly."""
    _, powers = next(iter(terms(product)))

    def coefficient(q):
        return as_sympy(sum((n for n, other in terms(q) if other == powers), se.Integer(0)))

    ratio = sympy.radsimp(coefficient(p) / coefficient(product))
    if se.expand(p - ring.algebra.convert(ratio) * product) != 0:
        raise ArithmeticError("factorization check failed")
    return ratio


def _inexact(expr: sympy.Expr, had_floats: bool) -> sympy.Expr:
    """Rationals back to floats when the input had floats (robotspec.algebra.trig.inexact)."""
    return inexact(expr) if had_floats else expr


# ----------------------------------------------------------------------------
# solving


def normalized_angle(value: sympy.Expr) -> sympy.Expr:
    """A numeric angle moved into (-pi, pi] (a float stays a float); symbolic ones stay."""
    if not value.is_number:
        return value
    if value.has(sympy.Float):
        number = math.remainder(float(value), 2 * math.pi)
        return sympy.Float(math.pi if number <= -math.pi + 1e-15 else number, 15)
    shifted = value - 2 * sympy.pi * sympy.floor((value + sympy.pi) / (2 * sympy.pi))
    return shifted + 2 * sympy.pi if shifted == -sympy.pi else shifted


def _angle_roots(a: sympy.Expr, b: sympy.Expr, c: sympy.Expr) -> list[sympy.Expr]:
    """Roots x of a cos x + b sin x + c = 0: a cos x + b sin x = r cos(x - atan2(b, a))."""
    if c == 0:
        roots = [sympy.atan2(-a, b), sympy.atan2(a, -b)]
    else:
        phase, ratio = sympy.atan2(b, a), -c / sympy.sqrt(a**2 + b**2)
        if ratio.is_number and abs(float(ratio)) > 1:
            return []
        roots = [phase + sympy.acos(ratio), phase - sympy.acos(ratio)]
    unique = []
    for root in (_simple_angle(normalized_angle(r)) for r in roots):
        if not any(_same_number(root, other) for other in unique):
            unique.append(root)
    return unique


def _same_number(a: sympy.Expr, b: sympy.Expr) -> bool:
    if a == b:
        return True
    return a.is_number and b.is_number and abs(complex(sympy.N(a - b, 30))) < 1e-20


def _simple_angle(root: sympy.Expr) -> sympy.Expr:
    """atan2(sin u, cos u) is u and atan2(-sin u, -cos u) is u + pi (the combined-angle case)."""
    if not isinstance(root, sympy.atan2):
        return root
    y, x = root.args
    for sign in (1, -1):
        if isinstance(sign * y, sympy.sin) and isinstance(sign * x, sympy.cos) and (sign * y).args == (sign * x).args:
            u = (sign * y).args[0]
            return u if sign == 1 else u + sympy.pi
    return root


def solve_for(expr: sympy.Expr, variable: sympy.Symbol) -> list[sympy.Expr] | None:
    """Closed-form roots of ``expr`` = 0 for ``variable`` (other symbols stay), or None.

    Handled: degree one in cos and sin of an angle (module docstring) and
    degree one or two in a variable outside sines and cosines.
    """
    expr, had_floats = exact(as_sympy(expr))
    roots = _exact_roots(expr, variable)
    if roots is None or not had_floats:
        return roots
    return [sympy.Float(sympy.N(r, 30), 15) if r.is_number else _inexact(r, True) for r in roots]


def _exact_roots(expr: sympy.Expr, variable: sympy.Symbol) -> list[sympy.Expr] | None:
    ring = TrigRing.of(expr)
    if variable in ring.others:
        if variable in ring.angles or sympy.degree(expr, variable) not in (1, 2):
            return None
        return [r for r in sympy.solve(expr, variable) if not (r.is_number and not r.is_real)]
    if variable not in ring.angles:
        return None
    c, s = ring._cs[ring.angles.index(variable)]
    parts: dict = {}
    for number, powers in terms(ring.polynomial(expr)):
        key = (powers.pop(c, 0), powers.pop(s, 0))
        parts[key] = parts.get(key, se.Integer(0)) + se.Mul(number, *[g ** e for g, e in powers.items()])
    coefficients = {m: ring.expression(v) for m, v in parts.items()}
    degree = max(a + b for a, b in coefficients)
    if degree == 1:
        return _angle_roots(coefficients.get((1, 0), 0), coefficients.get((0, 1), 0), coefficients.get((0, 0), 0))
    if degree == 2 and all(b == 0 for _, b in coefficients):
        return _trig_roots(coefficients, 0, lambda r: [sympy.acos(r), -sympy.acos(r)])
    if degree == 2 and all(a == 0 for a, _ in coefficients):
        return _trig_roots(coefficients, 1, lambda r: [sympy.asin(r), sympy.pi - sympy.asin(r)])
    return None


def _trig_roots(coefficients: dict, slot: int, inverse) -> list[sympy.Expr]:
    """Angles where a quadratic in cos x (slot 0) or sin x (slot 1) vanishes: its roots r
    with |r| <= 1 through ``inverse`` (acos: x = +/-acos r; asin: x = asin r, pi - asin r)."""
    u = sympy.Dummy("u")
    quadratic = sum(value * u ** monom[slot] for monom, value in coefficients.items())
    roots = []
    for r in sympy.solve(quadratic, u):
        if r.is_number and (not r.is_real or abs(float(r)) > 1):
            continue
        for root in (normalized_angle(x) for x in inverse(r)):
            if not any(_same_number(root, other) for other in roots):
                roots.append(root)
    return roots
