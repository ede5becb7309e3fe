"""The one-unknown search of the closed-form inverse kinematics over reduced polynomial equations.

Repeatedly, among the equations in which exactly one joint variable is still unknown,
take (in this order of preference):

- two equations a1 c + b1 s = e1, a2 c + b2 s = e2 in one angle, with a determinant
  D = a1 b2 - a2 b1 that is not zero at consistent poses: q = atan2(S D, C D) with
  S = a1 e2 - a2 e1, C = e1 b2 - e2 b1 (Cramer: sin q = S/D, cos q = C/D; D multiplies
  both arguments, D^2 > 0, so no division), S, C, D reduced modulo c^2 + s^2 = 1;
  degenerate where D = 0. Up to three such pairs whose determinants are not proportional
  are kept (a constant D, which never degenerates, alone); an evaluation combines them
  weighted by D^2 (robotspec.ik.program_lines);
- a prismatic variable in a linear equation a d + e = 0: d = -e/a;
- one equation a c + b s = e: q = atan2(b, a) +/- atan2(sqrt(a^2 + b^2 - e^2), e), two
  branches, real where a^2 + b^2 >= e^2, the variable free where a = b = 0;
- a prismatic variable in a quadratic a d^2 + b d + e = 0: (-b +/- sqrt(b^2 - 4ae))/2a.

"Not zero at consistent poses" is tested numerically at consistent points (seeded
coordinates and the target they reach, robotspec.ik.closed_form), relative to the size
of the terms (GENERIC_TOLERANCE).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping
from dataclasses import dataclass

import symengine as se
import sympy

from robotspec.algebra.factoring import TrigRing, factor_trig
from robotspec.algebra.trig import terms
from robotspec.ik.steps import Step
from robotspec.spec.loader import RobotSpec

PAIR_CANDIDATES = 3
"""Pairs of equations kept per angle solved from a pair (determinants not proportional)."""
GENERIC_TOLERANCE = 1e-8
"""A coefficient counts as zero at a consistent point below this times its terms' size."""
FACTOR_TERMS = 6
"""Determinants with more terms are not factored (taken as sharing no factor)."""


@dataclass
class Equation:
    """One scalar equation (its label, ``"H_1^3[2,3]"``) as a reduced form that equals zero."""

    label: str
    poly: object  # a reduced form (robotspec.algebra.trig, symengine)


class Search:
    """The one-unknown search over reduced polynomial equations (module docstring).

    Elements are reduced forms of robotspec.algebra.trig (symengine expressions in the
    c_k, s_k of the angles and the other symbols, s_k^2 rewritten as 1 - c_k^2): the one
    normal form of the package, through the search's :class:`TrigRing`.
    """

    def __init__(self, spec: RobotSpec, ring: TrigRing, points: list[Mapping]):
        self.spec = spec
        self.ring = ring
        self.zero, self.one = se.Integer(0), se.Integer(1)
        self.angle_slots = {x: ring.generators(x) for x in ring.angles}
        self.other_slots = {x: ring.generators(x) for x in ring.others}
        self.points = [self._point(p) for p in points]
        self.factor_cache: dict = {}

    def _point(self, values: Mapping) -> dict:
        """The ring's symbols at one consistent numeric point (coordinates, target, parameters)."""
        out = {}
        for x, (c, s) in self.angle_slots.items():
            out[c], out[s] = math.cos(values[x]), math.sin(values[x])
        for x, (g,) in self.other_slots.items():
            out[g] = float(values[x])
        return out

    def value(self, element, point) -> tuple[float, float]:
        """(value, magnitude: the sum of the terms' absolute values) of ``element`` at ``point``."""
        total = scale = 0.0
        for number, powers in terms(element):
            term = float(number)
            for base, power in powers.items():
                term *= point[base] ** power
            total += term
            scale += abs(term)
        return total, scale

    def generic(self, *elements) -> bool:
        """True when the sum of squares of ``elements`` is not zero at the consistent points:
        the coefficients of a solving formula that does not degenerate generically."""
        for point in self.points:
            values = [self.value(e, point) for e in elements]
            scale = max((s for _, s in values), default=0.0)
            if scale == 0.0 or max(abs(v) for v, _ in values) <= GENERIC_TOLERANCE * scale:
                return False
        return True

    def reduce(self, element):
        """The normal form (robotspec.algebra.trig.TrigAlgebra.reduce)."""
        return self.ring.reduce(element)

    def matrix(self, matrix) -> list[list]:
        """A sympy matrix's entries as reduced forms."""
        return [[self.ring.polynomial(matrix[r, col]) for col in range(matrix.shape[1])]
                for r in range(matrix.shape[0])]

    def multiply(self, a: list[list], b: list[list]) -> list[list]:
        """The reduced product of two matrices of reduced forms."""
        out = []
        for row in a:
            out.append([])
            for col in range(len(b[0])):
                products = [x * b[k][col] for k, x in enumerate(row) if x != 0 and b[k][col] != 0]
                out[-1].append(self.reduce(se.Add(*products)) if products else self.zero)
        return out

    def invert(self, h: list[list]) -> list[list]:
        """[R p; 0 1]^-1 = [R^T -R^T p; 0 1]."""
        rt = [[h[c][r] for c in range(3)] for r in range(3)]
        p = [[h[r][3]] for r in range(3)]
        minus = self.multiply(rt, p)
        return [rt[r] + [-minus[r][0]] for r in range(3)] + [h[3]]

    def factors(self, det) -> frozenset:
        """The trigonometric factors of a determinant (cached; large ones count as one factor)."""
        expr = self.expr(det)
        if expr not in self.factor_cache:
            self.factor_cache[expr] = _trig_factors(expr) if self.size(det) <= FACTOR_TERMS else frozenset({expr})
        return self.factor_cache[expr]

    @staticmethod
    def size(element) -> int:
        """The number of terms of a reduced form."""
        if element == 0:
            return 0
        return len(element.args) if isinstance(element, se.Add) else 1

    @staticmethod
    def ground(element) -> bool:
        """A constant (no symbol)."""
        return not element.free_symbols

    @staticmethod
    def proportional(a, b) -> bool:
        """a = k b for a number k (the same monomials, in the same ratio)."""
        ta = {tuple(sorted(p.items(), key=str)): n for n, p in terms(a)}
        tb = {tuple(sorted(p.items(), key=str)): n for n, p in terms(b)}
        if not ta or ta.keys() != tb.keys():
            return False
        key = next(iter(ta))
        return all(se.expand(ta[m] * tb[key] - tb[m] * ta[key]) == 0 for m in ta)

    def make(self, label: str, element) -> Equation | None:
        return Equation(label, element) if element != 0 else None

    def slots(self, x: sympy.Symbol) -> tuple:
        return self.angle_slots[x] if x in self.angle_slots else self.other_slots[x]

    def unknowns_of(self, element, unknowns) -> list[sympy.Symbol]:
        free = element.free_symbols
        return [x for x in unknowns if free & set(self.slots(x))]

    def expr(self, element) -> sympy.Expr:
        """A reduced form back as an expression in cos and sin of the angles."""
        if element == 0:
            return sympy.Integer(0)
        return self.ring.trig_expression(element)

    def split(self, element, x: sympy.Symbol) -> dict | None:
        """{degree pattern: coefficient (reduced form)} of ``element`` in x, or None when of the
        wrong shape.

        An angle: patterns (1, 0) c, (0, 1) s, (0, 0) 1, total degree <= 1.
        A prismatic variable: patterns 0, 1, 2 (degree <= 2).
        """
        slots = self.slots(x)
        parts: dict = {}
        for number, powers in terms(element):
            key = tuple(powers.get(g, 0) for g in slots)
            if sum(key) > (1 if len(slots) == 2 else 2):
                return None
            rest = number
            for base, power in powers.items():
                if base not in slots:
                    rest = rest * base ** power
            k = key if len(slots) == 2 else key[0]
            parts[k] = parts.get(k, self.zero) + rest
        return parts

    def run(self, equations: list[Equation], unknowns: list[sympy.Symbol], subproblem: str,
            roles: Mapping[sympy.Symbol, str]) -> tuple[list[Step], list[sympy.Symbol]]:
        """Steps solving ``unknowns`` from ``equations``; the variables left when it stalls."""
        unknowns = list(unknowns)
        steps: list[Step] = []
        while unknowns:
            best = self._best(equations, unknowns)
            if best is None:
                break
            _, _, x, kind, coefficients, pairs, labels = best
            two = kind in ("single", "quadratic")
            sign = sympy.Dummy(f"sigma_{x.name}") if two else None
            coefficients = tuple(self.expr(c) for c in coefficients)
            pairs = tuple(tuple(self.expr(c) for c in pair) for pair in pairs)
            steps.append(Step(x, kind, subproblem, coefficients, pairs, sign, roles.get(x) if two else None, labels))
            unknowns.remove(x)
        return steps, unknowns

    def _best(self, equations, unknowns):
        zero = self.zero
        singles: dict = {}
        linears: dict = {}
        candidates = []
        for eq in equations:
            involved = self.unknowns_of(eq.poly, unknowns)
            if len(involved) != 1:
                continue
            x = involved[0]
            parts = self.split(eq.poly, x)
            if parts is None:
                continue
            size = self.size(eq.poly)
            if x in self.angle_slots:
                a, b, e = parts.get((1, 0), zero), parts.get((0, 1), zero), -parts.get((0, 0), zero)
                if not self.generic(a, b):
                    continue
                singles.setdefault(x, []).append((size, eq.label, (a, b, e)))
                candidates.append((2, size, x, "single", (a, b, e), (), (eq.label,)))
            elif 2 in parts:
                if self.generic(parts[2]):
                    candidates.append((3, size, x, "quadratic", (parts[2], parts.get(1, zero), parts.get(0, zero)),
                                       (), (eq.label,)))
            elif self.generic(parts[1]):
                linears.setdefault(x, []).append((size, eq.label, (parts[1], parts.get(0, zero))))
        for x, found in linears.items():
            kept = self._diverse([(size, f, (label,), self.reduce(f[0])) for size, label, f in found])
            candidates.append((1, kept[0][0], x, "linear", (), tuple(f for _, f, _ in kept),
                               tuple(label for _, _, ls in kept for label in ls)))
        for x, found in singles.items():
            kept = self._pairs(found)
            if kept:
                candidates.append((0, kept[0][0], x, "pair", (), tuple(p for _, p, _ in kept),
                                   tuple(label for _, _, ls in kept for label in ls)))
        if not candidates:
            return None
        order = {x: k for k, x in enumerate(self.spec.coordinates)}
        candidates.sort(key=lambda c: (c[0], c[1], order[c[2]]))
        return candidates[0]

    def _pairs(self, found) -> list:
        """Pairs of single equations in one angle with a determinant that is not zero at the
        consistent points, kept by :meth:`_diverse`."""
        found = sorted(found, key=lambda item: (not (self.ground(item[2][0]) and self.ground(item[2][1])), item[0],
                                                item[1]))[:20]   # constant a, b first: their pairs' D is constant
        pairs = []
        for (s1, l1, f1), (s2, l2, f2) in itertools.combinations(found, 2):
            (a1, b1, e1), (a2, b2, e2) = f1, f2
            det = self.reduce(a1 * b2 - a2 * b1)
            if det != 0 and self.generic(det):
                sine, cosine = self.reduce(a1 * e2 - a2 * e1), self.reduce(e1 * b2 - e2 * b1)
                pairs.append((self.size(sine) + self.size(cosine) + self.size(det), (sine, cosine, det), (l1, l2), det))
        return self._diverse(pairs)

    def _diverse(self, options) -> list:
        """Up to PAIR_CANDIDATES of (size, formula, labels, determinant), simplest first: a
        constant determinant (it never degenerates: the PUMA's q6 from (R_3^5)^T R_3^6 = R_5^6,
        valid at q5 = 0 too) alone, else the simplest, then each next one whose determinant
        does not share every trigonometric factor of those kept (so that where one degenerates
        another may not), never two with proportional determinants."""
        options = sorted(options, key=lambda item: (not self.ground(item[3]), item[0], item[2]))   # D = const first
        kept, common = [], None
        for size, formula, labels, det in options:
            if any(self.proportional(det, other) for *_, other in kept):
                continue
            factors = self.factors(det)
            if common is not None and common & factors == common:
                continue
            common = factors if common is None else common & factors
            kept.append((size, formula, labels, det))
            if len(kept) == PAIR_CANDIDATES or not common:
                break
        return [(size, formula, labels) for size, formula, labels, _ in kept]


def _trig_factors(expr: sympy.Expr) -> frozenset:
    """The non-constant trigonometric factors of ``expr`` (robotspec.algebra.factoring.factor_trig)."""
    try:
        return frozenset(f.expr for f in factor_trig(expr).factors)
    except (ValueError, ArithmeticError):
        return frozenset({expr})

