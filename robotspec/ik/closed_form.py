"""Closed-form inverse kinematics: the joint values that reach a pose, one joint at a time.

The equations. The target T' is the pose of frame n in frame 0 (T' = base^-1 T tool^-1,
T the world pose with the tool); forward kinematics says A_1 ... A_n = T'. Every split
of the chain gives twelve scalar equations (Paul's method; Spong sec. 3.3, Craig sec. 4.7):

    (A_1 ... A_i)^-1 T' (A_j+1 ... A_n)^-1 = A_i+1 ... A_j       0 <= i < j <= n

(the rotation entries when orientation is a task direction, the translation entries
and the squared length of the translation column when position is), each written as a
polynomial in c_k = cos q_k, s_k = sin q_k and the prismatic joint variables, reduced
modulo c_k^2 + s_k^2 = 1 (robotspec.algebra.trig), so that an unknown that cancels
(a rotation about z_i leaves a length unchanged) is seen to be absent.

The search. Repeatedly, among the equations in which exactly one joint variable is
still unknown, take (in this order of preference):

- two equations a1 c + b1 s = e1, a2 c + b2 s = e2 in one angle, with a determinant
  D = a1 b2 - a2 b1 that is not zero at consistent poses: q = atan2(S D, C D) with
  S = a1 e2 - a2 e1, C = e1 b2 - e2 b1 (Cramer: sin q = S/D, cos q = C/D; D multiplies
  both arguments, D^2 > 0, so no division), S, C, D reduced modulo c^2 + s^2 = 1;
  degenerate where D = 0. Up to three such pairs whose determinants are not proportional
  are kept (a constant D, which never degenerates, alone); an evaluation combines them
  weighted by D^2 (robotspec.ik.program);
- a prismatic variable in a linear equation a d + e = 0: d = -e/a;
- one equation a c + b s = e: q = atan2(b, a) +/- atan2(sqrt(a^2 + b^2 - e^2), e), two
  branches, real where a^2 + b^2 >= e^2, the variable free where a = b = 0;
- a prismatic variable in a quadratic a d^2 + b d + e = 0: (-b +/- sqrt(b^2 - 4ae))/2a.

Kinematic decoupling (Spong sec. 3.3). For a 6R arm whose last three axes are proved
to meet in one point (robotspec.kinematics.structure.spherical_wrist), the wrist centre w
(constant in frame 3 and in frame 6) is T' applied to its frame-6 coordinates; the
search solves H_0^3(q1, q2, q3) c = w for the arm joints (up to four solutions), then
R_3^6(q4, q5, q6) = (R_0^3)^T R' for the wrist (two: the Euler angles of the wrist axes).
Other arms (the UR family's three parallel axes, planar, SCARA, cartesian, cylindrical,
spherical) go through the search on the whole chain, with the equations of their task
directions only (x, y for a planar 2R; robotspec.compile.kinematics.task_rows, the rule of
``robotspec singular``). Where the search finds no equation to take, there is no closed
form: :class:`ClosedForm` ``found`` is False with the reason as data.

Derivation layers return frozen data: branch roles and reasons are codes that
robotspec.render.ik turns into sentences.
"""

from __future__ import annotations

import itertools
import math
import random
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import symengine as se
import sympy

from sympy.simplify.fu import TR10i

from robotspec.algebra.factoring import TrigRing, factor_trig, normalized_angle, solve_for
from robotspec.algebra.trig import terms
from robotspec.kinematics.model import angle_coordinates, link_transform
from robotspec.spec.loader import Link, RobotSpec
from robotspec.spec.expr import as_sympy

PAIR_CANDIDATES = 3
"""Pairs of equations kept per angle solved from a pair (determinants not proportional)."""
GENERIC_TOLERANCE = 1e-8
"""A coefficient counts as zero at a consistent point below this times its terms' size."""
FACTOR_TERMS = 6
"""Determinants with more terms are not factored (taken as sharing no factor)."""
SEED = 20240601
SPLITS = 3
"""Splits (A_1..A_i)^-1 T (A_j+1..A_n)^-1 with i < SPLITS and j > n - SPLITS: three joints
from either end, as many as a closed form of a 6-axis arm takes."""


def _target_symbols(prefix: str, rows: int) -> sympy.ImmutableMatrix:
    """rows x 3 rotation-like entries prefix11.. and, for 4 rows, px, py, pz (Dummy: never a spec name)."""
    entries = [[sympy.Dummy(f"{prefix}{r + 1}{c + 1}", real=True) for c in range(3)] for r in range(3)]
    if rows == 3:
        return sympy.ImmutableMatrix(entries)
    p = [sympy.Dummy(name, real=True) for name in ("px", "py", "pz")]
    return sympy.ImmutableMatrix([[*entries[r], p[r]] for r in range(3)] + [[0, 0, 0, 1]])


@dataclass(frozen=True)
class Definition:
    """An intermediate quantity computed before the joints that use it.

    ``kind``: "wrist_centre" (w = T' c6, the point the wrist joints do not move) or
    "wrist_rotation" (M = (R_0^3)^T R', the rotation the wrist must make).
    """

    kind: str
    symbols: tuple[sympy.Symbol, ...]
    exprs: tuple[sympy.Expr, ...]


@dataclass(frozen=True)
class Step:
    """One joint variable solved from equations in which it is the only unknown.

    ``kind`` is "pair" (``options``: each (S, C, D) of two equations a1 c + b1 s = e1,
    a2 c + b2 s = e2 by Cramer's rule, S = a1 e2 - a2 e1, C = e1 b2 - e2 b1,
    D = a1 b2 - a2 b1, so sin q = S/D, cos q = C/D; an evaluation combines them weighted
    by D^2), "single"
    (``coefficients`` (a, b, e) of a c + b s = e, two branches), "linear" (``options``:
    each (a, e) of a d + e = 0, combined weighted by a^2) or "quadratic" ((a, b, e) of
    a d^2 + b d + e = 0, two branches). ``sign`` is the branch symbol (+1 or -1) of a two-branch step, ``role``
    names the branches ("shoulder", "elbow", "wrist", "reach"). ``equations`` are labels
    of the equations used (``"H_1^3[2,3]"``, ``"|H_0^3 p|^2"``).
    """

    coordinate: sympy.Symbol
    kind: str
    subproblem: str
    coefficients: tuple[sympy.Expr, ...]
    options: tuple[tuple[sympy.Expr, ...], ...]
    sign: sympy.Symbol | None
    role: str | None
    equations: tuple[str, ...]

    @property
    def branches(self) -> int:
        return 2 if self.sign is not None else 1

    @property
    def formula(self) -> sympy.Expr:
        """The value as one expression (a pair step: its first pair)."""
        if self.kind == "pair":
            s, c, d = self.options[0]
            return sympy.atan2(s * d, c * d)
        if self.kind == "single":
            a, b, e = self.coefficients
            return sympy.atan2(b, a) + self.sign * sympy.atan2(sympy.sqrt(self.discriminant), e)
        if self.kind == "linear":
            a, e = self.options[0]
            return -e / a
        a, b, e = self.coefficients
        return (-b + self.sign * sympy.sqrt(self.discriminant)) / (2 * a)

    @property
    def discriminant(self) -> sympy.Expr | None:
        """Real solutions where this is >= 0 (single and quadratic steps)."""
        if self.kind == "single":
            a, b, e = self.coefficients
            return sympy.expand(a**2 + b**2 - e**2)
        if self.kind == "quadratic":
            a, b, e = self.coefficients
            return sympy.expand(b**2 - 4 * a * e)
        return None

    @property
    def degenerate(self) -> tuple[sympy.Expr, ...]:
        """Expressions whose simultaneous vanishing makes the formula lose the variable
        (a pair: every kept determinant; single: a and b; linear and quadratic: a)."""
        if self.kind == "pair":
            if any(d.is_number and d != 0 for _, _, d in self.options):
                return ()       # a constant determinant: the formula never loses the variable
            return tuple(d for _, _, d in self.options)
        if self.kind == "single":
            return self.coefficients[:2]
        if self.kind == "linear":
            return tuple(a for a, _ in self.options)
        return self.coefficients[:1]


@dataclass(frozen=True)
class ClosedForm:
    """The inverse kinematics of a spec: definitions and steps in evaluation order.

    ``target``: the symbols of T' (4 x 4; the pose of frame n in frame 0, base and
    tool removed) or of the point (3 x 1) for position-only arms; ``point``: that
    point in frame n (the tool's origin) when the target is a point. ``order`` lists
    the Definitions and Steps as they are evaluated. ``method`` is "decoupled"
    (spherical wrist), "wrist" (a spherical wrist alone) or "chain"; ``task`` the
    task directions. ``found`` False: no closed form, ``reason`` a code
    ("redundant", "stuck", "structure") and ``unsolved`` the variables left.
    """

    spec: RobotSpec
    method: str
    task: tuple[str, ...]
    target: sympy.ImmutableMatrix
    point: tuple[sympy.Expr, ...] | None
    order: tuple[Definition | Step, ...]
    found: bool
    reason: str | None
    unsolved: tuple[sympy.Symbol, ...]
    values: Mapping[sympy.Symbol, sympy.Expr]
    families: tuple[tuple[sympy.Symbol, sympy.Expr, sympy.Expr], ...] = ()

    @property
    def steps(self) -> tuple[Step, ...]:
        return tuple(item for item in self.order if isinstance(item, Step))

    @property
    def definitions(self) -> tuple[Definition, ...]:
        return tuple(item for item in self.order if isinstance(item, Definition))

    @property
    def signs(self) -> tuple[sympy.Symbol, ...]:
        return tuple(step.sign for step in self.steps if step.sign is not None)

    @property
    def solutions(self) -> int:
        """The number of branches: 2 per two-branch step."""
        return 2 ** len(self.signs)

    def branch_signs(self) -> list[tuple[int, ...]]:
        """Every sign combination, in the order of the generated code's solutions (+ first)."""
        return list(itertools.product((1, -1), repeat=len(self.signs)))


# ----------------------------------------------------------------------------
# equations


def _inverse(h: sympy.Matrix) -> sympy.Matrix:
    """[R p; 0 1]^-1 = [R^T -R^T p; 0 1] (exact, no division)."""
    r = h[:3, :3].T
    return sympy.Matrix(sympy.BlockMatrix([[r, -r * h[:3, 3]], [sympy.zeros(1, 3), sympy.ones(1, 1)]]))


def _product(transforms, i: int, j: int) -> sympy.Matrix:
    out = sympy.eye(4)
    for t in transforms[i:j]:
        out = out * t
    return out.applyfunc(sympy.expand)


@dataclass
class _Equation:
    label: str
    poly: object  # a reduced form (robotspec.algebra.trig, symengine)


class _Search:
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
            self.factor_cache[expr] = _factors(expr) if self.size(det) <= FACTOR_TERMS else frozenset({expr})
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

    def make(self, label: str, element) -> _Equation | None:
        return _Equation(label, element) if element != 0 else None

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

    def run(self, equations: list[_Equation], unknowns: list[sympy.Symbol], subproblem: str,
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


def _factors(expr: sympy.Expr) -> frozenset:
    """The non-constant trigonometric factors of ``expr`` (robotspec.algebra.factoring.factor_trig)."""
    try:
        return frozenset(f.expr for f in factor_trig(expr).factors)
    except (ValueError, ArithmeticError):
        return frozenset({expr})


def _chain_products(search: _Search, transforms):
    """Each A_i and its inverse as matrices of ring elements."""
    forward = [search.matrix(t) for t in transforms]
    return forward, [search.invert(a) for a in forward]


def _split_equations(search: _Search, transforms, target: sympy.Matrix, name: str, offset: int,
                     rotation: bool, position: bool) -> list[_Equation]:
    """The equations (A_1..A_i)^-1 T (A_j+1..A_m)^-1 = A_i+1..A_j (module docstring), i < SPLITS
    and j > m - SPLITS, computed on reduced forms."""
    m = len(transforms)
    forward, inverses = _chain_products(search, transforms)
    t = search.matrix(target)
    one = [[search.one if r == c else search.zero for c in range(4)] for r in range(4)]
    entries = ([(r, c) for r in range(3) for c in range(3)] if rotation else []) + \
              ([(r, 3) for r in range(3)] if position else [])
    equations = []
    left = t
    for i in range(min(m, SPLITS)):
        if i:
            left = search.multiply(inverses[i - 1], left)
        right, lhs = one, left
        rhs_full = one
        for a in forward[i:]:
            rhs_full = search.multiply(rhs_full, a)
        rhs = rhs_full
        for j in range(m, max(i, m - SPLITS), -1):
            if j < m:
                right = search.multiply(right, inverses[j])
                lhs = search.multiply(left, right)
                rhs = one
                for a in forward[i:j]:
                    rhs = search.multiply(rhs, a)
            label = f"{name}_{i + offset}^{j + offset}"
            for r, col in entries:
                eq = search.make(f"{label}[{r + 1},{col + 1}]", lhs[r][col] - rhs[r][col])
                if eq is not None:
                    equations.append(eq)
            if position:
                norm = sum((lhs[r][3] ** 2 - rhs[r][3] ** 2 for r in range(3)), search.zero)
                eq = search.make(f"|{label} p|^2", search.reduce(norm))
                if eq is not None:
                    equations.append(eq)
    return equations


def _point_equations(search: _Search, transforms, point, target_point, offset: int) -> list[_Equation]:
    """(A_1..A_i)^-1 w = A_i+1..A_m c for every i, components and squared lengths."""
    m = len(transforms)
    forward, inverses = _chain_products(search, transforms)
    c = search.matrix(sympy.Matrix([*point, 1]))
    lhs = search.matrix(sympy.Matrix([*target_point, 1]))
    equations = []
    for i in range(m):
        if i:
            lhs = search.multiply(inverses[i - 1], lhs)
        rhs = c
        for a in forward[i:][::-1]:
            rhs = search.multiply(a, rhs)
        label = f"H_{i + offset}^{m + offset}"
        for r in range(3):
            eq = search.make(f"{label} c[{r + 1}]", lhs[r][0] - rhs[r][0])
            if eq is not None:
                equations.append(eq)
        norm = sum((lhs[r][0] ** 2 - rhs[r][0] ** 2 for r in range(3)), search.zero)
        eq = search.make(f"|{label} c|^2", search.reduce(norm))
        if eq is not None:
            equations.append(eq)
    return equations


# ----------------------------------------------------------------------------
# the derivation


def _roles(spec: RobotSpec, wrist: tuple[sympy.Symbol, ...]) -> dict:
    """Branch role of each coordinate: the first joint "shoulder", wrist joints (a spherical
    wrist's, or the last three of a 6-axis arm) "wrist", other revolute joints "elbow",
    prismatic ones "reach"."""
    roles = {}
    for k, link in enumerate(spec.chain(spec.end_effector)):
        variable = link.joint_value
        for q in spec.coordinates:
            if not variable.has(q) or q in roles:
                continue
            if link.joint == "prismatic":
                roles[q] = "reach"
            elif q in wrist:
                roles[q] = "wrist"
            elif k == 0:
                roles[q] = "shoulder"
            else:
                roles[q] = "elbow"
    return roles


def _ring(spec: RobotSpec, exprs) -> TrigRing:
    angles = angle_coordinates(spec)
    revolute = tuple(q for q in spec.coordinates if q in angles)
    return TrigRing.of(*exprs, angles=revolute)


def _samples(spec: RobotSpec, transforms, count: int = 2) -> list[dict]:
    """Consistent numeric points: seeded generic coordinates (angles in (-3, 3), prismatic
    values in (0.3, 1.3)), parameters left symbolic given values in (0.3, 1.3)."""
    rng = random.Random(SEED)
    free = set().union(*(e.free_symbols for t in transforms for e in t)) - set(spec.coordinates)
    samples = []
    for _ in range(count):
        point = {}
        for link in spec.links:
            for q in spec.coordinates:
                if link.joint_value.has(q) and q not in point:
                    point[q] = rng.uniform(-3, 3) if link.joint == "revolute" else rng.uniform(0.3, 1.3)
        for q in spec.coordinates:
            point.setdefault(q, rng.uniform(-3, 3))
        for symbol in sorted(free, key=sympy.default_sort_key):
            point[symbol] = rng.uniform(0.3, 1.3)
        samples.append(point)
    return samples


def _numeric(matrix, point: Mapping) -> sympy.Matrix:
    return sympy.Matrix(matrix).xreplace({k: sympy.Float(v, 17) for k, v in point.items()}).evalf(17)


def derive(spec: RobotSpec, task: tuple[str, ...], values: Mapping | None = None) -> ClosedForm:
    """The closed-form inverse kinematics of ``spec`` for the task directions ``task``
    (names of robotspec.kinematics.structure.ROWS), ``values`` substituted first.

    ``spec`` must already be exact (robotspec.kinematics.structure.exact_spec). Entries
    that are not polynomials in sines and cosines of the coordinates (a constant angle
    whose cosine is not algebraic, a symbolic twist) give no closed form, reason "algebra".
    """
    try:
        return _derive(spec, task, values)
    except (ValueError, sympy.PolynomialError, sympy.polys.polyerrors.CoercionFailed):
        return ClosedForm(spec, "chain", task, _target_symbols("r", 4), None, (), False, "algebra",
                          tuple(spec.coordinates), dict(values or {}))


def _derive(spec: RobotSpec, task: tuple[str, ...], values: Mapping | None = None) -> ClosedForm:
    from robotspec.kinematics.structure import spherical_wrist

    values = dict(values or {})
    chain = spec.chain(spec.end_effector)
    coordinates = list(spec.coordinates)
    dof = len(task)

    def transforms_of(links: tuple[Link, ...]):
        return [sympy.Matrix(link_transform(spec, link, values)) for link in links]

    def result(method, order, found, reason, unsolved, target, point=None, families=()) -> ClosedForm:
        return ClosedForm(spec, method, task, target, point, tuple(order), found, reason, tuple(unsolved), values,
                          tuple(families))

    if len(chain) != spec.n or any(link.parent != k for k, link in enumerate(chain)):
        return result("chain", [], False, "structure", coordinates, _target_symbols("r", 4))
    if spec.n > dof:
        return result("chain", [], False, "redundant", coordinates, _target_symbols("r", 4))
    wrist = spherical_wrist(spec)
    last = tuple(q for q in spec.coordinates if any(link.joint_value.has(q) for link in chain[-3:]))
    roles = _roles(spec, wrist.coordinates if wrist.spherical else last if spec.n == 6 else ())
    angular = any(t.startswith("w") for t in task)
    linear = any(t.startswith("v") for t in task)
    transforms = transforms_of(chain)
    samples = _samples(spec, transforms)
    if wrist.spherical and spec.n == 6 and dof == 6:
        return _decoupled(spec, values, wrist, roles, transforms_of, result, samples)
    poses = [_numeric(_product(transforms, 0, len(transforms)), s) for s in samples]
    if linear and not angular:
        target = sympy.ImmutableMatrix([sympy.Dummy(name, real=True) for name in ("px", "py", "pz")])
        point = tuple(spec.tool[:3, 3].subs(values)) if values else tuple(spec.tool[:3, 3])
        points = [{**s, **dict(zip(target, _numeric(pose * sympy.Matrix([*point, 1]), s)[:3]))}
                  for s, pose in zip(samples, poses)]
        search = _Search(spec, _ring(spec, [e for t in transforms for e in t] + list(point) + list(target)), points)
        equations = _point_equations(search, transforms, point, tuple(target), 0)
        steps, left = search.run(equations, coordinates, "position", roles)
        return result("chain", steps, not left, "stuck" if left else None, left, target, point)
    target = _target_symbols("r", 4)
    points = [{**s, **{target[r, c]: pose[r, c] for r in range(3) for c in range(4)}}
              for s, pose in zip(samples, poses)]
    search = _Search(spec, _ring(spec, [e for t in transforms for e in t] + list(target)), points)
    method = "wrist" if wrist.spherical and spec.n == 3 else "chain"
    equations = _split_equations(search, transforms, sympy.Matrix(target), "H", 0, angular, linear)
    steps, left = search.run(equations, coordinates, "orientation" if not linear else "pose", roles)
    families = chain_families(transforms, steps, target, samples) if not left and angular else ()
    return result(method, steps, not left, "stuck" if left else None, left, target, families=families)


def _decoupled(spec, values, wrist, roles, transforms_of, result, samples) -> ClosedForm:
    """Spherical wrist: wrist centre, the arm's position problem, then the wrist's rotation."""
    chain = spec.chain(spec.end_effector)
    arm, hand = chain[:3], chain[3:]
    target = _target_symbols("r", 4)
    arm_t, hand_t = transforms_of(arm), transforms_of(hand)
    c3 = sympy.Matrix([*[as_sympy(v).subs(values) for v in wrist.center], 1])
    # the centre in frame 6: constant (it lies on all three wrist axes), so read it at q = 0
    zero = {q: 0 for q in wrist.coordinates}
    c6 = (_inverse(_product(hand_t, 0, 3).subs(zero)) * c3).applyfunc(sympy.nsimplify)
    w_symbols = tuple(sympy.Dummy(name, real=True) for name in ("wx", "wy", "wz"))
    w_exprs = tuple(sympy.expand((sympy.Matrix(target) * c6)[r]) for r in range(3))
    arm_q = [q for q in spec.coordinates if q not in wrist.coordinates]
    hand_q = list(wrist.coordinates)
    order: list = [Definition("wrist_centre", w_symbols, w_exprs)]
    r03 = _product(arm_t, 0, 3)
    m_symbols = _target_symbols("m", 3)
    m_exprs = (r03[:3, :3].T * sympy.Matrix(target)[:3, :3]).applyfunc(sympy.expand)
    points, wrist_points = [], []
    for s in samples:
        pose = _numeric(_product(arm_t + hand_t, 0, 6), s)
        centre = _numeric(r03 * c3, s)
        rotation = _numeric(r03[:3, :3].T * pose[:3, :3], s)
        points.append({**s, **dict(zip(w_symbols, centre[:3]))})
        wrist_points.append({**s, **{m_symbols[r, c]: rotation[r, c] for r in range(3) for c in range(3)}})
    search = _Search(spec, _ring(spec, [e for t in arm_t for e in t] + list(c3) + list(w_symbols)), points)
    equations = _point_equations(search, arm_t, tuple(c3[:3]), w_symbols, 0)
    steps, left = search.run(equations, arm_q, "position", roles)
    order += steps
    if left:
        return result("decoupled", order, False, "stuck", left + hand_q, target)
    order.append(Definition("wrist_rotation", tuple(m_symbols), tuple(m_exprs)))
    m4 = sympy.Matrix(sympy.BlockMatrix([[m_symbols, sympy.zeros(3, 1)], [sympy.zeros(1, 3), sympy.ones(1, 1)]]))
    search = _Search(spec, _ring(spec, [e for t in hand_t for e in t] + list(m_symbols)), wrist_points)
    equations = _split_equations(search, hand_t, m4, "R", 3, True, False)
    steps, left = search.run(equations, hand_q, "orientation", roles)
    order += steps
    return result("decoupled", order, not left, "stuck" if left else None, left, target,
                  families=wrist_families(hand_t, hand_q))


def chain_families(transforms, steps, target, samples) -> list[tuple[sympy.Symbol, sympy.Expr, sympy.Expr]]:
    """Where a pair step of a whole-chain solution loses its variable x for good: a
    determinant's factor in one earlier joint q, solved (robotspec.algebra.factoring.solve_for),
    at whose root every determinant of the step vanishes at a consistent pose (checked at a
    sample configuration), and the one combination of x with other joints that R_0^n then
    depends on (the UR5 at q5 = 0: joints 2, 3, 4, 6 parallel, only q2 + q3 + q4 + q6 fixed)."""
    solved, out = [], []
    for step in steps:
        x = step.coordinate
        if step.kind == "pair" and step.degenerate:
            for d in step.degenerate:
                if as_sympy(d).free_symbols & set(target):
                    continue        # a factor in one joint alone comes from a determinant of the joints
                try:
                    factors = factor_trig(d).factors
                except (ValueError, ArithmeticError):
                    continue
                for factor in factors:
                    moving = factor.expr.free_symbols & set(solved)
                    if len(moving) != 1 or factor.expr.free_symbols - moving:
                        continue
                    q = moving.pop()
                    for root in solve_for(factor.expr, q) or []:
                        root = normalized_angle(root)
                        if not root.is_real or any(q == k and root == r for k, r, _ in out):
                            continue
                        combo = _degenerate_combination(transforms, steps, target, samples, step, q, root)
                        if combo is not None:
                            out.append((q, root, combo))
        solved.append(x)
    return out


def _rotation_at(transforms, point) -> np.ndarray:
    """R_0^n at ``point`` (numbers), the link transforms evaluated one by one and multiplied."""
    product = np.eye(4)
    for transform in transforms:
        product = product @ np.array(_numeric(transform, point).tolist(), dtype=float)
    return product[:3, :3]


def _degenerate_combination(transforms, steps, target, samples, step, q, root):
    """x + sum of +-y over the joints y that can move against step's variable x without turning
    R_0^n, at q = root (numerically, at two sample configurations), when every determinant of
    ``step`` vanishes at the pose of such a configuration; None otherwise."""
    x = step.coordinate
    point = {**samples[0], q: float(root)}
    pose = _rotation_at(transforms, point)
    at = {**point, **{target[r, c]: pose[r, c] for r in range(3) for c in range(3)}}
    if any(abs(complex(as_sympy(d).xreplace(at).evalf())) > 1e-9 for d in step.degenerate):
        return None
    found = None
    for sample in samples[:2]:
        point = {**sample, q: float(root)}
        still = _rotation_at(transforms, point)
        signs = {}
        for y in (s.coordinate for s in steps if s.coordinate not in (x, q)):
            for sign in (1, -1):
                turned = _rotation_at(transforms, {**point, x: point[x] + 0.3, y: point[y] - sign * 0.3})
                if np.abs(turned - still).max() < 1e-9:
                    signs[y] = sign
        if not signs or (found is not None and signs != found):
            return None
        found = signs
    combo = x + sum(sign * y for y, sign in found.items())
    return -combo if sum(sign for sign in found.values()) < 0 else combo


def wrist_families(transforms, coordinates) -> list[tuple[sympy.Symbol, sympy.Expr, sympy.Expr]]:
    """Where the first and last wrist axes line up (z_5 . z_3 = +/-1 in frame 3, solved for the
    middle wrist coordinate) and the combination of the other two that R_3^6 then depends on
    (q5 = 0: R_3^6 is a function of q4 + q6): the wrist singularity of robotspec.singular."""
    first, middle, last = coordinates
    r35 = _product(transforms, 0, 2)
    r36 = _product(transforms, 0, 3)[:3, :3]
    out = []
    for side in (1, -1):
        for root in sympy.solve(sympy.Eq(r35[2, 2], side), middle):
            root = normalized_angle(root)
            if not root.is_real or any(root == known for _, known, _ in out):
                continue
            at = r36.subs(middle, root).applyfunc(lambda e: TR10i(sympy.expand(sympy.expand_trig(e))))
            arguments = {a.args[0] for e in at for a in e.atoms(sympy.sin, sympy.cos) if a.args[0].has(first, last)}
            combos = {sympy.expand(a - a.as_independent(first, last, as_Add=True)[0]) for a in arguments}
            if len(combos) == 1:
                combo = combos.pop()
                if combo.could_extract_minus_sign():
                    combo = -combo
                out.append((middle, root, combo))
    return out
