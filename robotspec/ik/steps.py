"""The closed form as data: the definitions and steps of an inverse kinematics, in evaluation order.

A :class:`Step` is one joint variable solved from equations in which it is the only
unknown (robotspec.ik.search); a :class:`Definition` an intermediate quantity (the wrist
centre, the wrist's rotation) computed before the steps that use it; a :class:`ClosedForm`
the whole derivation (robotspec.ik.closed_form.derive) with the symbols of its target.
Codes, not sentences: robotspec.render.ik does the wording.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from dataclasses import dataclass

import sympy

from robotspec.spec.loader import RobotSpec


def target_symbols(prefix: str, rows: int) -> sympy.ImmutableMatrix:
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

