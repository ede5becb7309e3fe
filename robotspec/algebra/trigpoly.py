"""Trigonometric polynomials in angles: canonical form, zero test, factoring, solving.

A trigonometric polynomial here is a polynomial in cos(x), sin(x) of some angle
symbols x and in other symbols (lengths, prismatic joint variables).

- Canonical form. Write c_x = cos x, s_x = sin x and reduce modulo
  c_x^2 + s_x^2 - 1 by s_x^2 -> 1 - c_x^2. These relations are a Groebner basis
  (their leading terms s_x^2 are coprime), so the normal form is unique: two
  trigonometric polynomials are the same function exactly when their normal
  forms agree (Cox, Little & O'Shea, Ideals, Varieties, and Algorithms, 2.6).
  :func:`is_zero` is that test.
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

import sympy
from sympy.polys.matrices import DomainMatrix
from sympy.polys.rings import PolyRing
from sympy.simplify.fu import TR10i

from robotspec.spec.expr import as_sympy


@lru_cache(maxsize=None)
def _placeholders(angle: sympy.Symbol) -> tuple[sympy.Symbol, sympy.Symbol, sympy.Symbol]:
    """(c, s, t) stand-ins for cos(angle), sin(angle), tan(angle/2); not valid user names."""
    name = angle.name
    return (sympy.Symbol(f"_c[{name}]", real=True), sympy.Symbol(f"_s[{name}]", real=True),
            sympy.Symbol(f"_t[{name}]", real=True))


_CONSTANT = sympy.Symbol("_constant")


def exact(expr: sympy.Expr) -> tuple[sympy.Expr, bool]:
    """``expr`` with every Float replaced by the rational it denotes, and whether there was one."""
    floats = expr.atoms(sympy.Float)
    if not floats:
        return expr, False
    return expr.xreplace({f: sympy.nsimplify(f, rational=True) for f in floats}), True




@dataclass(frozen=True)
class TrigFactor:
    """One full-angle factor (primitive, sign fixed), its multiplicity, and its exact
    reduced polynomial in the ring that factored it."""

    expr: sympy.Expr
    multiplicity: int
    poly: sympy.Poly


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


@dataclass(frozen=True)
class TrigRing:
    """Polynomials in c_x, s_x of ``angles`` and in the ``others`` symbols (those that occur
    outside sines and cosines; an angle may be one too, as x and cos x are independent)."""

    angles: tuple[sympy.Symbol, ...]
    others: tuple[sympy.Symbol, ...]
    radicals: tuple[sympy.Expr, ...] = ()

    @classmethod
    def of(cls, *exprs: sympy.Expr) -> TrigRing:
        """The ring of ``exprs``: their angles, other symbols, and the square roots (or other
        radicals of rationals, as cos(pi/4) = sqrt(2)/2 brings) the coefficients need."""
        found, free, radicals = set(), set(), set()
        for expr in exprs:
            expanded = sympy.expand(expr, trig=True)
            trig = expanded.atoms(sympy.sin, sympy.cos)
            for atom in trig:
                found |= atom.args[0].free_symbols
            stand_ins = {atom: sympy.Dummy() for atom in trig}
            free |= expanded.xreplace(stand_ins).free_symbols - set(stand_ins.values())
            radicals |= {a for a in expanded.atoms(sympy.Pow) if a.base.is_Rational and not a.exp.is_Integer}
        key = sympy.default_sort_key
        return cls(tuple(sorted(found, key=key)), tuple(sorted(free, key=key)), tuple(sorted(radicals, key=key)))

    @property
    def domain(self):
        """QQ, or the algebraic number field of the radicals (exact: sqrt(2)**2 is 2)."""
        return sympy.QQ.algebraic_field(*self.radicals) if self.radicals else sympy.QQ

    @property
    def gens(self) -> tuple[sympy.Symbol, ...]:
        """c_x, s_x of each angle, then the others (a stand-in when there are none: constants)."""
        cs = [g for x in self.angles for g in _placeholders(x)[:2]]
        return (tuple(cs) + self.others) or (_CONSTANT,)

    @property
    def half_gens(self) -> tuple[sympy.Symbol, ...]:
        """t_x = tan(x/2) of each angle, then the others."""
        return tuple(_placeholders(x)[2] for x in self.angles) + self.others or (_CONSTANT,)

    # -- canonical form ---------------------------------------------------------
    def polynomial(self, expr: sympy.Expr) -> sympy.Poly:
        """The canonical (reduced) polynomial of a trigonometric polynomial ``expr``."""
        expanded = sympy.expand(expr, trig=True)
        replacements = {}
        for x in self.angles:
            c, s, _ = _placeholders(x)
            replacements[sympy.cos(x)] = c
            replacements[sympy.sin(x)] = s
        body = expanded.xreplace(replacements)
        leftover = [a for a in body.atoms(sympy.sin, sympy.cos) if a.args[0].free_symbols & set(self.angles)]
        if leftover:
            raise ValueError(f"not a polynomial in sin and cos of the angles: {leftover[0]}")
        return self.reduce(sympy.Poly(body, *self.gens, domain=self.domain))

    def reduce(self, poly: sympy.Poly) -> sympy.Poly:
        """Normal form modulo c^2 + s^2 - 1: every s^k with k >= 2 becomes s^(k mod 2) (1 - c^2)^(k // 2)."""
        k = len(self.angles)
        if not any(monom[2 * i + 1] >= 2 for monom in poly.monoms() for i in range(k)):
            return poly
        ring, gens = _ring(poly.gens, poly.domain)
        total = ring.zero
        for monom, coeff in poly.as_dict(native=True).items():
            term = ring({monom: coeff}) if all(monom[2 * i + 1] < 2 for i in range(k)) else None
            if term is None:
                base = list(monom)
                term = ring.one * coeff
                for i in range(k):
                    power = base[2 * i + 1]
                    if power >= 2:
                        base[2 * i + 1] = power % 2
                        term *= (1 - gens[2 * i] ** 2) ** (power // 2)
                term *= ring({tuple(base): ring.domain.one})
            total += term
        return sympy.Poly.from_dict(dict(total) or {(0,) * len(poly.gens): 0}, *poly.gens, domain=poly.domain)

    def expression(self, poly: sympy.Poly) -> sympy.Expr:
        """A polynomial back in cos and sin, sums of angle products recombined (TR10i)."""
        back = {}
        for x in self.angles:
            c, s, _ = _placeholders(x)
            back[c] = sympy.cos(x)
            back[s] = sympy.sin(x)
        return TR10i(sympy.expand(poly.as_expr().xreplace(back)))

    def degree(self, poly: sympy.Poly, angle: sympy.Symbol) -> int:
        """The degree in (cos angle, sin angle) of a reduced polynomial."""
        i = self.angles.index(angle)
        return max((m[2 * i] + m[2 * i + 1] for m in poly.monoms()), default=0)

    def det(self, rows: Sequence[Sequence[sympy.Poly]]) -> sympy.Poly:
        """The reduced determinant of a square matrix of polynomials (fraction-free, in the ring)."""
        n = len(rows)
        ring = self.domain[self.gens]
        matrix = DomainMatrix([[ring.from_sympy(p.as_expr()) for p in row] for row in rows], (n, n), ring)
        return self.reduce(sympy.Poly(ring.to_sympy(matrix.det()), *self.gens, domain=self.domain))

    def substitutable(self, variable: sympy.Symbol, value: sympy.Expr) -> bool:
        """Can :meth:`substitute` put ``value`` in exactly (rational cosine and sine, or a rational)?"""
        value = as_sympy(value)
        if variable in self.angles:
            return sympy.cos(value).is_Rational and sympy.sin(value).is_Rational
        return variable in self.others and value.is_Rational

    def substitute(self, poly: sympy.Poly, variable: sympy.Symbol, value: sympy.Expr) -> sympy.Poly:
        """``poly`` at variable = value, exactly (see :meth:`substitutable`)."""
        if not self.substitutable(variable, value):
            raise ValueError(f"{variable} = {value} cannot be substituted exactly")
        domain = poly.domain
        if variable in self.angles:
            i = 2 * self.angles.index(variable)
            cosine, sine = sympy.cos(value), sympy.sin(value)
            slots = (i, i + 1)
            weigh = lambda monom: cosine ** monom[i] * sine ** monom[i + 1]  # noqa: E731
        else:
            i = 2 * len(self.angles) + self.others.index(variable)
            slots = (i,)
            weigh = lambda monom: as_sympy(value) ** monom[i]  # noqa: E731
        result: dict = {}
        for monom, coeff in poly.as_dict(native=True).items():
            weight = domain.convert(weigh(monom))
            if weight:
                key = tuple(0 if k in slots else e for k, e in enumerate(monom))
                result[key] = result.get(key, domain.zero) + coeff * weight
        result = {m: v for m, v in result.items() if v}
        return sympy.Poly.from_dict(result or {(0,) * len(poly.gens): 0}, *poly.gens, domain=domain)

    # -- half angles --------------------------------------------------------------
    def half_angle(self, poly: sympy.Poly) -> HalfAngle:
        """N(t) with poly = N(t) / prod (1 + t^2)^k (t = tan(x/2), k the degree in x)."""
        degrees = {x: self.degree(poly, x) for x in self.angles}
        n = len(self.angles)
        ring, gens = _ring(self.half_gens, _field(poly.domain))
        cache: dict = {}
        total = ring.zero
        for monom, coeff in poly.as_dict(native=True).items():
            term = ring.one * ring.domain.convert(coeff, poly.domain)
            for i, x in enumerate(self.angles):
                key = (i, monom[2 * i], monom[2 * i + 1])
                if key not in cache:
                    t, (a, b) = gens[i], key[1:]
                    cache[key] = (1 - t**2) ** a * (2 * t) ** b * (1 + t**2) ** (degrees[x] - a - b)
                term *= cache[key]
            for g, e in zip(gens[n:], monom[2 * n:]):
                term *= g**e
            total += term
        half = sympy.Poly.from_dict(dict(total) or {(0,) * len(gens): 0}, *self.half_gens, domain=ring.domain)
        return HalfAngle(half, degrees)

    def full_angle(self, half: sympy.Poly, halves: Mapping[sympy.Symbol, int]) -> sympy.Poly:
        """The reduced full-angle polynomial of half / prod (1 + t^2)^m (m = halves[x]), through
        t^j / (1 + t^2)^m = sin^j(x/2) cos^(2m-j)(x/2) and sin^2 = (1 - c)/2, cos^2 = (1 + c)/2,
        sin cos = s/2 of the half angle."""
        n = len(self.angles)
        ring, gens = _ring(self.gens, _field(half.domain))
        half_one = ring.domain.one / 2
        cache: dict = {}
        total = ring.zero
        for monom, coeff in half.as_dict(native=True).items():
            term = ring.one * ring.domain.convert(coeff, half.domain)
            for i, x in enumerate(self.angles):
                j, m = monom[i], halves.get(x, 0)
                if (i, j, m) not in cache:
                    c, s = gens[2 * i], gens[2 * i + 1]
                    sin2, cos2 = (1 - c) * half_one, (1 + c) * half_one
                    cache[(i, j, m)] = (s * half_one * sin2 ** ((j - 1) // 2) * cos2 ** (m - (j + 1) // 2) if j % 2
                                        else sin2 ** (j // 2) * cos2 ** (m - j // 2))
                term *= cache[(i, j, m)]
            for g, e in zip(gens[2 * n:], monom[n:]):
                term *= g**e
            total += term
        full = sympy.Poly.from_dict(dict(total) or {(0,) * len(gens): 0}, *self.gens, domain=ring.domain)
        return self.reduce(full)

    def divides(self, divisor: sympy.Poly, dividend: HalfAngle) -> bool:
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
        big_poly, small_poly = dividend.poly, small.poly
        domain = big_poly.domain.unify(small_poly.domain)
        return big_poly.set_domain(domain).rem(small_poly.set_domain(domain)).is_zero

    # -- factoring ----------------------------------------------------------------
    def factor(self, poly: sympy.Poly, had_floats: bool = False) -> Factorization:
        """Full-angle irreducible factors of a reduced polynomial, checked against it."""
        if poly.is_zero:
            return Factorization(sympy.Integer(0), ())
        half = self.half_angle(poly)
        _, parts = half.poly.factor_list()
        pieces = []
        for part, multiplicity in parts:
            degrees = {x: part.degree(_placeholders(x)[2]) for x in self.angles}
            pieces.extend(_Piece(part, degrees) for _ in range(multiplicity))
        for x in self.angles:
            pieces.extend(_Piece(None, {x: 1}) for _ in range(half.at_pi(x)))
        counted: dict = {}
        for group in _pair(self, pieces):
            full = _primitive(self.full_angle(*_group_form(self, group)), had_floats)
            if not full.is_ground:
                key = full.as_expr()
                counted[key] = (full, counted.get(key, (full, 0))[1] + 1)
        product = sympy.Poly(1, *self.gens, domain=self.domain)
        factors = []
        for full, multiplicity in counted.values():
            text = self.expression(full)
            if text.could_extract_minus_sign():
                full, text = -full, -text
            product = self.reduce(product * full**multiplicity)
            factors.append(TrigFactor(_inexact(text, had_floats), multiplicity, full))
        constant = _ratio(poly, product)
        factors.sort(key=lambda f: (bool(f.expr.free_symbols & set(self.angles)), sympy.default_sort_key(f.expr)))
        return Factorization(_inexact(constant, had_floats), tuple(factors))


def _ring(gens, domain):
    """A sparse polynomial ring over ``domain`` and its generators."""
    ring = PolyRing(gens, domain)
    return ring, ring.gens


def _field(domain):
    return domain.get_field() if domain.is_ZZ else domain


def is_zero(expr: sympy.Expr) -> bool:
    """True when ``expr`` (a rational function of sines, cosines and symbols) is identically zero.

    Exact: the numerator's canonical form must vanish (module docstring).
    """
    expr = as_sympy(expr)
    if expr == 0:
        return True
    numerator, _ = sympy.together(expr).as_numer_denom()
    numerator, _ = exact(numerator)
    return TrigRing.of(numerator).polynomial(numerator).is_zero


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
            full = ring.full_angle(*_group_form(ring, [odd[i], odd[j]]))
            size = (len(full.terms()), sympy.count_ops(ring.expression(full.primitive()[1])))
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


def _ratio(poly: sympy.Poly, product: sympy.Poly) -> sympy.Expr:
    """The constant K with poly = K * product, checked term by term."""
    monom = product.monoms()[0]
    ratio = as_sympy(poly.as_dict().get(monom, 0)) / as_sympy(product.as_dict()[monom])
    domain = poly.domain.unify(product.domain)
    if not (poly.set_domain(domain) - product.set_domain(domain).mul_ground(ratio)).is_zero:
        raise ArithmeticError("factorization check failed")
    return ratio


def _inexact(expr: sympy.Expr, had_floats: bool) -> sympy.Expr:
    """Rationals back to floats when the input had floats (see :func:`inexact`)."""
    return inexact(expr) if had_floats else expr


def inexact(expr: sympy.Expr) -> sympy.Expr:
    """Non-integer rationals as floats, except in exponents and inside sines and cosines
    (sqrt stays sqrt, sin(q + pi/6) stays)."""
    if expr.is_Rational:
        return expr if expr.is_Integer else sympy.Float(expr, 15)
    if isinstance(expr, (sympy.sin, sympy.cos)) or not expr.args:
        return expr
    if expr.is_Pow:
        return sympy.Pow(inexact(expr.base), expr.exp)
    return expr.func(*[inexact(arg) for arg in expr.args])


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
    c, s, _ = _placeholders(variable)
    parts = sympy.Poly(ring.polynomial(expr).as_expr(), c, s)
    coefficients = {m: ring.expression(sympy.Poly(v, *ring.gens)) for m, v in parts.terms()}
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
