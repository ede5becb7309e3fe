"""Singularities of a closed chain (Gosselin and Angeles 1990), factored, solved and verified.

With J the independent loop rows (robotspec.loops.check) split into actuated and passive
columns, J_a qd_a + J_p qd_p = 0, and J_x the task rows of the end effector's Jacobian
(robotspec.loops.kinematics.task_rows):

- direct (parallel, type II): det J_p = 0. With the actuators locked the passive
  coordinates, and so the platform, can still move: the chain gains a freedom.
- inverse (serial, type I): det [J; J_x] = 0. With the end effector held, the actuated
  coordinates can move: a leg at the boundary of its workspace, the output loses a direction.
- combined (type III): both at once.

Each determinant is taken exactly (by its block structure, robotspec.loops.determinant) on the loop equations with the parameters as the
spec gives them (numbers where it has them, symbols otherwise), brought to sines and cosines
of single angles and factored into full-angle factors (robotspec.algebra.factoring); a
factor is solved for a coordinate where it is of degree one (the same solver as ik's).
Each factor is checked numerically: Gauss-Newton on h(q) = 0 together with factor(q) = 0
finds an assembled configuration where it vanishes, and there the matrix it divides must
lose rank (smallest singular value <= 1e-6 of the largest, VERIFIED_RATIO). Combined
singularities are sought for pairs of solved factors: a factor of both determinants is combined
wherever it vanishes; more than COMBINED_PAIRS pairs of different factors are not searched (and
counted). A factor free of the coordinates is a parameter condition (a link of length zero), kept apart.

A platform on six legs that meet it at points (a Gough-Stewart platform: robotspec.loops.lines)
takes det J_p by the legs' lines: the legs' factors and the platform coordinates' determinant are
factored as above, and det L, the determinant of the six Plücker lines, is kept whole as the
factor LINES (its degree in the platform's slides printed), its zero sought and checked the same way.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import sympy

from robotspec.algebra.factoring import Factorization, TrigFactor, factor_trig, solve_for
from robotspec.algebra.trig import exact
from robotspec.compile.numeric import compile_kernel
from robotspec.kinematics.forward import geometric_jacobian
from robotspec.kinematics.structure import ROWS
from robotspec.loops.assembly import close_all, seeded_starts, wrapped
from robotspec.loops.check import LoopStructure, named_configurations
from robotspec.loops.constraints import loop_equations
from robotspec.loops.determinant import TooLarge, structured_det
from robotspec.loops.kinematics import task_rows, within_limits
from robotspec.loops.lines import LegLines, leg_lines
from robotspec.spec.errors import SpecError
from robotspec.spec.loops import located

KINDS = ("direct", "inverse")
VERIFIED_RATIO = 1e-6
"""A factor is confirmed where its matrix's smallest singular value is below this fraction of the largest:
the zero is found to |factor| <= 1e-12, which bounds the smallest singular value by about 1e-12 over the
product of the others (1e-8 for a Delta's nine)."""
FACTOR_LIMIT = 1000
"""A piece of a determinant (structured_det's blocks) with more operations than this (sympy count_ops) is kept
whole, not factored: the half-angle factorization of a Delta's 6191-operation det J_p does not finish in minutes,
nor the 3-RRR's 1423-operation one in 88 s of CPU. It is still checked like a factor."""


@dataclass(frozen=True)
class ClosedFactor:
    """One factor of det J_p (``kind`` 'direct') or det [J; J_x] ('inverse') with its roots and its check.

    ``roots`` is (coordinate, [roots]) when a coordinate's closed form was found; ``example`` an
    assembled configuration (every coordinate) where the factor vanishes, None when Gauss-Newton
    found none (then ``ratio`` is None); ``ratio`` the smallest over the largest singular value of
    the factor's matrix there.
    """

    kind: str
    expr: sympy.Expr
    multiplicity: int
    roots: tuple | None
    example: np.ndarray | None
    ratio: float | None

    @property
    def verified(self) -> bool:
        return self.ratio is not None and self.ratio <= VERIFIED_RATIO


@dataclass(frozen=True)
class ClosedSingularities:
    """The factored determinants: ``constants`` and parameter conditions per kind, the coordinate factors,
    and the configurations found where a direct and an inverse factor vanish together (``combined``)."""

    structure: LoopStructure
    task_rows: tuple[str, ...]
    determinants: dict
    constants: dict
    parameter_factors: dict
    factors: tuple[ClosedFactor, ...]
    combined: tuple[tuple[int, int, np.ndarray], ...]
    lines: LegLines | None = None
    """The legs' lines when det J_p was taken by them (robotspec.loops.lines): the factor LINES is det lines.matrix."""
    unsearched: int = 0
    """Pairs of different solved direct and inverse factors not searched for a common zero (more than
    COMBINED_PAIRS of them)."""


def _exact_values(structure: LoopStructure) -> dict:
    """The parameters the spec gives numbers, as the rationals their decimals denote (robotspec.algebra.trig.exact),
    so that the determinants factor without rounding noise."""
    spec = structure.spec
    return {p.symbol: exact(p.value)[0] for p in spec.parameters if p.value is not None}


LINES = sympy.Symbol("det(L)")
"""Stands, in a determinant's product, for det L of robotspec.loops.lines (its matrix in ClosedSingularities.lines)."""


def determinants(structure: LoopStructure) -> tuple[dict, tuple[int, ...]]:
    """({'direct': det J_p, 'inverse': det [J; J_x]} exact, in sines and cosines of single angles; task rows).
    By the legs' lines (robotspec.loops.lines) det J_p holds the factor LINES and equals det J_p on h = 0."""
    pieces, rows, lines = determinant_pieces(structure)
    dets = {kind: sympy.expand(sympy.Mul(*values)) for kind, values in pieces.items()}
    if lines is not None:
        dets["direct"] *= LINES
    return dets, rows


def determinant_pieces(structure: LoopStructure) -> tuple[dict, tuple[int, ...], LegLines | None]:
    """({kind: the factors structured_det's block rules split the determinant into, each expanded in sines and
    cosines of single angles}, task rows, the legs' lines or None): for a 3-RRR or a Delta det [J; J_x] is one
    piece per leg; for a platform on legs (robotspec.loops.lines) det J_p's pieces are its sign, the legs'
    kappa and the platform's det J_P[:, X], det L apart."""
    spec = structure.spec
    values = _exact_values(structure)
    equations = loop_equations(spec, values)
    J = sympy.Matrix(equations.J)[list(structure.rows), :]
    passive = list(equations.passive)
    rows = task_rows(structure)
    Jx = sympy.Matrix(geometric_jacobian(equations.fk, simplify=False))[list(rows), :]
    groups: dict[str, list[int]] = {}
    for position, row in enumerate(structure.rows):
        groups.setdefault(equations.rows[row].joint, []).append(position)
    loop_groups = list(groups.values())
    task_group = [list(range(len(structure.rows), len(structure.rows) + len(rows)))]
    numbers = {symbol: value for symbol, value in structure.values.items() if symbol not in set(spec.coordinates)}
    lines = leg_lines(equations, values, numbers, structure.rows, J[:, passive], loop_groups) if passive else None
    try:
        if lines is not None:
            direct = sympy.Mul(sympy.Integer(lines.sign), *lines.kappa, lines.platform_det, evaluate=False)
        else:
            direct = structured_det(J[:, passive], loop_groups) if passive else sympy.Integer(1)
        result = {"direct": direct, "inverse": structured_det(sympy.Matrix.vstack(J, Jx), loop_groups + task_group)}
    except TooLarge as exc:
        raise SpecError([located(spec.path, spec.loops.place, f"singular: the loop Jacobian's determinant has {exc}; "
                                 "expected loops whose legs have coordinates of their own (robotspec.loops.determinant)")]) \
            from None
    return {kind: tuple(sympy.expand(sympy.expand_trig(piece)) for piece in sympy.Mul.make_args(value))
            for kind, value in result.items()}, rows, lines


def _matrix_function(structure: LoopStructure, kind: str, rows: tuple[int, ...]):
    kernel = structure.kernel
    passive = list(kernel.equations.passive)

    def matrix(q):
        J = kernel.jacobian(q)[list(structure.rows)]
        if kind == "direct":
            return J[:, passive]
        return np.vstack([J, kernel.end_effector(q)[1][list(rows)]])
    return matrix


def _ratio(matrix: np.ndarray) -> float:
    values = np.linalg.svd(matrix, compute_uv=False)
    return float(values[-1] / values[0]) if values.size and values[0] > 0 else 0.0


COMBINED_PAIRS = 16
"""At most this many pairs of different solved direct and inverse factors are searched for a common zero (each
search is a Gauss-Newton run from EXAMPLE_STARTS starts); a factor in both determinants is combined wherever it
vanishes, with no search."""
EXAMPLE_STARTS = 64
"""Seeded starts (besides the generic assembly, the named configurations and those nudged) from which a factor's
vanishing configuration is sought."""
NUDGE = 0.5
"""Each named configuration with one coordinate moved by +/- this is a start too: Gauss-Newton from there tends to
end near the spec's working configurations, within its limits."""


def _vanishing(structure: LoopStructure, exprs: list[sympy.Expr], others: list[sympy.Expr],
               matrix: sympy.MatrixBase | None = None) -> np.ndarray | None:
    """An assembled configuration where every expression of ``exprs`` (and det ``matrix``, when given) vanishes,
    or None: of those found from the starts, one within the spec's limits where there is one, and of those the
    one where the ``others`` (the other factors) stay farthest from zero."""
    spec = structure.spec
    kernel = structure.kernel
    numbers = {s: v for s, v in structure.values.items() if s not in set(spec.coordinates)}
    matrices = {"f": sympy.Matrix(exprs or [0]), "others": sympy.Matrix(others or [1])}
    if matrix is not None:
        matrices["L"] = matrix
    compiled_kernel = compile_kernel(matrices, spec.coordinates, numbers)
    n = spec.n

    def compiled(Q):
        """{"f": the conditions (exprs, then det matrix), "others"}."""
        out = compiled_kernel(Q)
        f = out["f"][:, :len(exprs)]
        if matrix is not None:
            f = np.concatenate([f, np.linalg.det(out["L"])[:, None, None]], axis=1)
        return {"f": f, "others": out["others"]}

    def extra(Q):
        """The factors and their gradient by central differences (step 1e-6 |q|): the residual stays exact,
        the step only approximate, which Gauss-Newton tolerates; no symbolic gradient of a large factor."""
        steps = 1e-6 * np.maximum(1.0, np.abs(Q))
        shifted = np.repeat(Q[:, None, :], 2 * n, axis=1)
        for k in range(n):
            shifted[:, 2 * k, k] += steps[:, k]
            shifted[:, 2 * k + 1, k] -= steps[:, k]
        values = compiled(np.concatenate([Q, shifted.reshape(-1, n)]))["f"][:, :, 0]
        f, around = values[:Q.shape[0]], values[Q.shape[0]:].reshape(Q.shape[0], 2 * n, -1)
        gradient = (around[:, 0::2] - around[:, 1::2]) / (2 * steps[:, :, None])
        return f, np.transpose(gradient, (0, 2, 1))
    found = []
    named = named_configurations(spec, structure.values)
    nudged = [q + step * np.eye(n)[k] for q in named for k in range(n) for step in (-NUDGE, NUDGE)]
    starts = np.array([structure.generic, *named, *nudged]
                      + seeded_starts(kernel, [structure.generic], EXAMPLE_STARTS, seed=3))
    for attempt in close_all(kernel, starts, range(spec.n), structure.rows, extra):
        if attempt.closed and kernel.assembled(attempt.q):
            q = wrapped(kernel, attempt.q)
            found.append((float(np.min(np.abs(compiled(q[None, :])["others"][0, :, 0]))), len(found), q))
    found.sort(key=lambda item: item[:2], reverse=True)
    return next((q for _, _, q in found if within_limits(structure, q)), found[0][2] if found else None)


@lru_cache(maxsize=8)
def _factored(pieces: tuple[sympy.Expr, ...]) -> Factorization:
    """The product of ``pieces`` factored piece by piece (factor_trig of each, or a piece as one factor when it
    is larger than FACTOR_LIMIT), equal factors merged (multiplicities added)."""
    constant, merged = sympy.Integer(1), {}
    for piece in pieces:
        if sympy.count_ops(piece) > FACTOR_LIMIT:
            found = Factorization(sympy.Integer(1), (TrigFactor(piece, 1, None),))
        else:
            found = factor_trig(piece)
        constant *= found.constant
        for factor in found.factors:
            if factor.expr in merged:
                merged[factor.expr] = TrigFactor(factor.expr, merged[factor.expr].multiplicity + factor.multiplicity,
                                                 factor.poly)
            else:
                merged[factor.expr] = factor
    return Factorization(constant, tuple(merged.values()))


def _no_stage(text: str) -> None:
    """The default stage callback: nothing to report."""


def closed_singularities(structure: LoopStructure, stage=_no_stage) -> ClosedSingularities:
    """Factor, solve and check the direct and inverse singularities (module docstring). ``stage(text)`` is
    called as each step starts (robotspec.cli.progress.Stages: progress lines and the --budget's message)."""
    spec = structure.spec
    coordinates = set(spec.coordinates)
    stage("taking det J_p and det [J; J_x] exactly by their block structure")
    pieces, rows, lines = determinant_pieces(structure)
    dets = {kind: sympy.expand(sympy.Mul(*values)) for kind, values in pieces.items()}
    if lines is not None:
        dets["direct"] *= LINES
    constants, parameter_factors, factors = {}, {}, []
    for kind in KINDS:
        stage(f"factoring the {kind} determinant (pieces of {', '.join(str(sympy.count_ops(p)) for p in pieces[kind])} "
              "operations)")
        factorization = _factored(pieces[kind]) if dets[kind] != 0 else None
        if factorization is None:
            constants[kind], parameter_factors[kind] = sympy.Integer(0), ()
            continue
        constants[kind] = factorization.constant
        parameter_factors[kind] = tuple(f.expr for f in factorization.factors if not f.expr.free_symbols & coordinates)
        matrix = _matrix_function(structure, kind, rows)
        for factor in factorization.factors:
            if not factor.expr.free_symbols & coordinates:
                continue
            roots = None
            stage(f"solving and checking a {kind} factor of {sympy.count_ops(factor.expr)} operations")
            for q in spec.coordinates:
                if q in factor.expr.free_symbols and sympy.count_ops(factor.expr) <= FACTOR_LIMIT:
                    solved = solve_for(factor.expr, q)
                    if solved:
                        roots = (q, tuple(solved))
                        break
            others = [f.expr for k in KINDS for f in (_factored(pieces[k]).factors if dets[k] != 0 else ())
                      if f.expr != factor.expr and f.expr.free_symbols & coordinates and f.poly is not None]
            example = _vanishing(structure, [factor.expr], others)
            ratio = _ratio(matrix(example)) if example is not None else None
            factors.append(ClosedFactor(kind, factor.expr, factor.multiplicity, roots, example, ratio))
        if kind == "direct" and lines is not None:
            stage("seeking a configuration where the legs' lines are dependent (det L = 0) and checking it")
            others = [f.expr for k in KINDS for f in (_factored(pieces[k]).factors if dets[k] != 0 else ())
                      if f.expr.free_symbols & coordinates and f.poly is not None]
            example = _vanishing(structure, [], others, lines.matrix)
            ratio = _ratio(matrix(example)) if example is not None else None
            factors.append(ClosedFactor(kind, LINES, 1, None, example, ratio))
    combined, pairs = [], []
    stage("seeking combined singularities (a direct and an inverse factor vanishing together)")
    for i, a in enumerate(factors):
        for j, b in enumerate(factors):
            if a.kind == "direct" and b.kind == "inverse" and a.roots is not None and b.roots is not None:
                if a.expr == b.expr:
                    if a.example is not None:
                        combined.append((i, j, a.example))
                else:
                    pairs.append((i, j))
    unsearched = len(pairs) if len(pairs) > COMBINED_PAIRS else 0
    for i, j in pairs if not unsearched else ():
        example = _vanishing(structure, [factors[i].expr, factors[j].expr], [])
        if example is not None:
            combined.append((i, j, example))
    return ClosedSingularities(structure, tuple(ROWS[i] for i in rows), dets, constants, parameter_factors,
                               tuple(factors), tuple(combined), lines, unsearched)
