"""Closed-form fk and ik of a closed chain, derived from its loop equations where the structure allows.

A plan is derived once per question (fk: the passive coordinates from the actuated ones; ik:
every coordinate from a target pose T) from the equations E: the loop rows h(q) = 0
(robotspec.loops.constraints) and, for ik, the end effector's position rows p(q) - p_T = 0
and the rotation entries of its task's angular rows (R(q) - R_T, the entries that fix a
rotation about z for the row wz alone, about x for wx, about y for wy; all nine for all three).

1. Sphere elimination. Every pair of points that must meet (a loop joint's origins p_A = p_B,
   the end effector and p_T) gives, for each side, the unknown revolute coordinates R nearest
   that side on its path to the base whose axes pass through one point c (the pivot of the
   topmost of them: up to two, found by testing that |p_side - c|^2 does not change with R at
   random configurations). Two consequences of the three position rows are added:
       |p_other - c|^2 - [|p_side - c|^2]_{R=0} = 0                    (the sphere about c)
       u.(p_other - c) - [u.(p_side - c)]_{q_top=0} = 0                 (u the top axis)
   the second free of q_top because a turn about u keeps the component along u. With one
   revolute (a planar loop's passive elbow) the sphere is the circle intersection, with the
   crank's (a four-bar) Freudenstein's equation; with two (a universal joint) the sphere of a
   Delta's forearm, with a prismatic leg in the path (a Stewart-Gough leg) its length equation.
2. Triangular solving. Repeatedly, an equation of E or of step 1 in one unknown is solved by
   robotspec.algebra.factoring.solve_for (A cos x + B sin x + C: two roots; a polynomial of
   degree one or two in a length), the unknown becomes known, every root a branch.
3. Quadric intersection. When no equation has one unknown, k equations quadratic in the same k
   lengths V with one common quadratic part V^T Q V (three spheres) are intersected: their
   k - 1 differences are linear, L V = r, a line V = V0 + t n, and the first equation on it a
   quadratic in t (two branches).

When the steps leave an unknown unsolved there is no closed form (the 3-RRR's and the
Stewart-Gough platform's fk: their equations couple the platform's angle with its position):
robotspec.loops.kinematics then takes Gauss-Newton. Each branch is a candidate configuration;
robotspec.loops.kinematics keeps those that close every loop (and reach the target).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import sympy

from robotspec.algebra.factoring import solve_for
from robotspec.compile.numeric import Kernel, compile_kernel
from robotspec.kinematics.model import angle_coordinates
from robotspec.loops.check import LoopStructure
from robotspec.spec.errors import RobotspecError

INDEPENDENCE = 1e-9
"""|p_side - c|^2 does not change with R when it varies by less than this (relative) at random configurations."""
SAMPLES = 3
EQUATION_LIMIT = 600
"""Equations with more operations than this (sympy count_ops) are not solved: the work stays bounded."""
MAX_BRANCHES = 4096
"""More live branches than this after a step is an error (the work input can cause stays bounded)."""
CHECK = 1e-6
"""A branch stays while the equations it determines vanish to this (a spurious root misses by far more; a
tangent root clamped by CLAMP by about sqrt(CLAMP) rounding, 3e-8)."""
ANGULAR_ENTRIES = {("wz",): ((0, 0), (1, 0)), ("wx",): ((1, 1), (2, 1)), ("wy",): ((2, 2), (0, 2)),
                   ("wx", "wy", "wz"): tuple((i, j) for i in range(3) for j in range(3))}
"""Entries of R(q) - R_T taken as equations for the task's angular rows."""


@dataclass(frozen=True)
class Sphere:
    """Step 1 at one side: the revolute coordinates ``eliminated`` about the pivot of link ``pivot``."""

    constraint: str
    side: str
    pivot: str
    eliminated: tuple[sympy.Symbol, ...]


@dataclass(frozen=True)
class Step:
    """One solved step: ``kind`` 'root' (one equation, one unknown) or 'quadric' (k equations, k lengths).

    ``kernel`` maps the known symbols ``inputs`` to the roots ('roots', r x 1) or to the quadric's
    linear coefficients ('b', k x k) and constants ('c', k x 1); ``Q`` is the common quadratic part.
    """

    kind: str
    unknowns: tuple[sympy.Symbol, ...]
    equations: tuple[sympy.Expr, ...]
    inputs: tuple[sympy.Symbol, ...]
    kernel: Kernel
    Q: np.ndarray | None = None
    arguments: Kernel | None = None
    """The arguments of the roots' acos, asin and square roots, which ``kernel`` takes clamped after ``inputs``."""
    clamps: tuple[str, ...] = ()
    checks: Kernel | None = None
    """The equations whose every unknown is known after this step ('e', k x 1): a branch where one of them
    exceeds CHECK is dropped there (a spurious root), which keeps the branches few."""
    symbolic: dict | None = None
    """The matrices ``kernel``, ``arguments`` and ``checks`` were compiled from ('roots', 'arguments', 'b', 'c',
    'e'), with ``clamped`` the symbols the roots take the clamped arguments as (for generated code)."""
    clamped: tuple[sympy.Symbol, ...] = ()

    def describe(self) -> str:
        names = ", ".join(u.name for u in self.unknowns)
        if self.kind == "quadric":
            return f"{names} from {len(self.equations)} quadrics with one quadratic part (differences linear)"
        return f"{names} from an equation in it alone ({self.kernel.shapes['roots'][0]} roots)"


@dataclass(frozen=True)
class ClosedFormPlan:
    """The derived route: ``inputs`` (the actuated coordinates, or the target's 12 entries), the
    spheres of step 1 that were used, and the steps in order; ``solve`` evaluates every branch
    (dropping, after each step, those that fail an equation the step has determined)."""

    kind: str
    coordinates: tuple[sympy.Symbol, ...]
    inputs: tuple[sympy.Symbol, ...]
    spheres: tuple[Sphere, ...]
    steps: tuple[Step, ...]

    def describe(self) -> tuple[str, ...]:
        lines = [f"sphere of {s.constraint} about {s.pivot}'s joint (eliminating {', '.join(q.name for q in s.eliminated)})"
                 for s in self.spheres]
        return tuple(lines + [step.describe() for step in self.steps])

    def solve(self, given: Sequence[float], bounds: dict | None = None) -> np.ndarray:
        """Every branch's coordinates (rows) for the inputs ``given``; a branch is dropped where a root is not
        real, where it fails an equation already determined, and where a coordinate of ``bounds``
        ({symbol: (low, high, is_angle)}, an angle taken modulo 2 pi) falls outside them."""
        bounds = bounds or {}
        symbols = list(self.coordinates) + [s for s in self.inputs if s not in set(self.coordinates)]
        column = {s: k for k, s in enumerate(symbols)}
        state = np.full((1, len(symbols)), np.nan)
        state[0, [column[s] for s in self.inputs]] = np.asarray(given, dtype=float).ravel()
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            for step in self.steps:
                X = state[:, [column[s] for s in step.inputs]]
                if step.arguments is not None:
                    X = np.concatenate([X, _clamp(step.arguments(X)["arguments"][:, :, 0], step.clamps)], axis=1)
                out = step.kernel(X)
                if step.kind == "root":
                    roots = out["roots"][:, :, 0]
                    state = np.repeat(state, roots.shape[1], axis=0)
                    state[:, column[step.unknowns[0]]] = roots.ravel()
                else:
                    values = _quadric_points(step.Q, out["b"], out["c"][:, :, 0])
                    state = np.repeat(state, 2, axis=0)
                    state[:, [column[u] for u in step.unknowns]] = values.reshape(-1, len(step.unknowns))
                state = state[np.all(np.isfinite(state[:, [column[u] for u in step.unknowns]]), axis=1)]
                for u in step.unknowns:
                    if u in bounds:
                        state = state[_within(state[:, column[u]], *bounds[u])]
                if step.checks is not None and len(state):
                    residual = step.checks(state[:, [column[s] for s in step.checks.inputs]])["e"][:, :, 0]
                    state = state[np.max(np.abs(residual), axis=1) <= CHECK]
                if len(state) > MAX_BRANCHES:
                    raise RobotspecError(f"closed-form {self.kind}: more than {MAX_BRANCHES} branches survive "
                                         f"{step.describe()}; expected spurious roots to fail the equations")
        return np.real(state[:, :len(self.coordinates)])


def _within(values: np.ndarray, low: float, high: float, angle: bool, tolerance: float = 1e-9) -> np.ndarray:
    """Which values lie in [low, high] (within ``tolerance``; an angle also after a turn either way)."""
    shifts = (-2 * np.pi, 0.0, 2 * np.pi) if angle else (0.0,)
    return np.any([(values + k >= low - tolerance) & (values + k <= high + tolerance) for k in shifts], axis=0)


CLAMP = 1e-9
"""An acos or asin argument within this beyond +/-1, a square root's within this below 0, is taken at the
bound: a tangency (a double root) that rounding pushed out; the branch is verified like every other."""


def _clamped(roots: Sequence[sympy.Expr]):
    """(roots with each acos, asin and square root taken of a new symbol, those symbols, [(argument, kind)])."""
    found: dict = {}
    for root in roots:
        for atom in sympy.preorder_traversal(root):
            if isinstance(atom, (sympy.acos, sympy.asin)) or (isinstance(atom, sympy.Pow) and atom.exp == sympy.S.Half):
                kind = "sqrt" if isinstance(atom, sympy.Pow) else "unit"
                found.setdefault(atom, (atom.base if kind == "sqrt" else atom.args[0], kind))
    replacement, symbols, kinds = {}, [], []
    for k, (atom, (argument, kind)) in enumerate(found.items()):
        symbol = sympy.Dummy(f"clamped{k}", real=True)
        replacement[atom] = atom.func(symbol) if kind == "unit" else sympy.sqrt(symbol)
        symbols.append(symbol)
        kinds.append((argument, kind))
    return [r.xreplace(replacement) for r in roots], tuple(symbols), kinds


def _clamp(values: np.ndarray, kinds: Sequence[str]) -> np.ndarray:
    out = values.copy()
    for k, kind in enumerate(kinds):
        column = out[:, k]
        if kind == "unit":
            near = (np.abs(column) > 1) & (np.abs(column) <= 1 + CLAMP)
            column[near] = np.sign(column[near])
        else:
            column[(column < 0) & (column >= -CLAMP)] = 0.0
    return out


def _quadric_points(Q: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """(N, 2, k): the two points where V^T Q V + b_i V + c_i = 0 (i = 1..k, N batches) meet (module docstring,
    step 3); NaN where they do not (complex roots, or differences not of rank k - 1)."""
    N, k, _ = b.shape
    points = np.full((N, 2, k), np.nan)
    for row in range(N):
        L, r = b[row, 1:] - b[row, 0], c[row, 0] - c[row, 1:]
        if not (np.all(np.isfinite(L)) and np.all(np.isfinite(r))):
            continue
        _, values, Vt = np.linalg.svd(L)
        if values.size < k - 1 or values[-1] <= 1e-12 * max(values[0], 1.0):
            continue
        V0 = np.linalg.lstsq(L, r, rcond=None)[0]
        n = Vt[-1]
        a2 = n @ Q @ n
        a1 = 2 * V0 @ Q @ n + b[row, 0] @ n
        a0 = V0 @ Q @ V0 + b[row, 0] @ V0 + c[row, 0]
        discriminant = a1 * a1 - 4 * a2 * a0
        if abs(a2) <= 1e-14 or discriminant < 0:
            continue
        root = np.sqrt(discriminant)
        # the two roots without cancellation: t1 = (-a1 - sign(a1) root) / (2 a2), t2 = a0 / (a2 t1)
        t1 = (-a1 - np.copysign(root, a1)) / (2 * a2)
        t2 = a0 / (a2 * t1) if t1 != 0 else -a1 / a2
        points[row, 0], points[row, 1] = V0 + t1 * n, V0 + t2 * n
    return points


def _independent_of(expr: sympy.Expr, varied: Sequence[sympy.Symbol], symbols, rng) -> bool:
    """expr does not change with the ``varied`` symbols at random points (INDEPENDENCE, relative)."""
    symbols = list(symbols)
    points = rng.uniform(-1.5, 1.5, (SAMPLES, len(symbols)))
    moved = points.copy()
    moved[:, [symbols.index(s) for s in varied]] = rng.uniform(-3, 3, (SAMPLES, len(varied)))
    values = compile_kernel({"f": sympy.Matrix([expr])}, symbols)(np.vstack([points, moved]))["f"][:, 0, 0]
    base = values[:SAMPLES]
    return bool(np.all(np.abs(values[SAMPLES:] - base) <= INDEPENDENCE * np.maximum(1.0, np.abs(base))))


def _spheres(structure: LoopStructure, name: str, side: int, p_side, p_other, unknown: set, symbols, rng):
    """Step 1 at one side (module docstring): (Sphere, [equations]) for the largest pivot found, or None."""
    spec = structure.spec
    fk = structure.kernel.equations.fk
    best = None
    eliminated: list[sympy.Symbol] = []
    for link in reversed(spec.chain(side)):
        value = link.joint_value
        if link.joint != "revolute":
            if value.free_symbols & unknown and not isinstance(value, sympy.Symbol):
                break
            continue
        if value not in unknown:
            break
        if not isinstance(value, sympy.Symbol):
            break
        eliminated.append(value)
        if len(eliminated) > 2:
            break
        axis, pivot = fk.joint_axis(link)
        axis, pivot = sympy.Matrix(axis), sympy.Matrix(pivot)
        radius = (p_side - pivot).dot(p_side - pivot)
        if _independent_of(radius, eliminated, symbols, rng):
            best = (link, tuple(eliminated), axis, pivot, radius)
    if best is None:
        return None
    link, eliminated, axis, pivot, radius = best
    at_zero = {q: sympy.Integer(0) for q in eliminated}
    top = {eliminated[-1]: sympy.Integer(0)}
    sphere = (p_other - pivot).dot(p_other - pivot) - radius.xreplace(at_zero)
    axial = axis.dot(p_other - pivot) - axis.dot(p_side - pivot).xreplace(top)
    equations = [sympy.expand(sphere), sympy.expand(axial)]
    return Sphere(name, spec.links[side - 1].name, link.name, eliminated), equations


def _point_pairs(structure: LoopStructure, kind: str, target: sympy.Matrix | None):
    """(name, link A, p_A, link B, p_B) for every pair of points that must meet."""
    spec = structure.spec
    fk = structure.kernel.equations.fk
    numbers = {s: v for s, v in structure.values.items() if s not in set(spec.coordinates)}
    pairs = []
    for joint in spec.loops.joints:
        if joint.joint == "prismatic":
            continue
        pA = (fk.frame(joint.link) * joint.origin)[:3, 3]
        pB = (fk.frame(joint.to) * joint.to_origin)[:3, 3]
        pairs.append((joint.name, joint.link, sympy.Matrix(pA).xreplace(numbers), joint.to,
                      sympy.Matrix(pB).xreplace(numbers)))
    if kind == "ik":
        pairs.append(("the target", spec.end_effector, sympy.Matrix(fk.position), 0, target[:3, 3]))
    return pairs


_PLACEHOLDERS = tuple(sympy.Symbol(f"_coefficient{k}", real=True) for k in range(3))


def _placed(generic: sympy.Expr, variable: sympy.Symbol, coefficients) -> list[sympy.Expr] | None:
    """solve_for of ``generic`` (written in _PLACEHOLDERS, so that its cache serves every equation of one
    shape), with the placeholders then replaced by ``coefficients``."""
    roots = solve_for(generic, variable)
    if roots is None:
        return None
    back = dict(zip(_PLACEHOLDERS, coefficients))
    return [root.xreplace(back) for root in roots]


def _roots(expr: sympy.Expr, variable: sympy.Symbol, angles: set) -> list[sympy.Expr] | None:
    """Roots of ``expr`` = 0 for ``variable`` by solve_for, taken on the equation's shape with placeholder
    coefficients (a_2 v^2 + a_1 v + a_0 for a length, a_0 cos v + a_1 sin v + a_2 for an angle), the
    coefficients put back after: solve_for on a large expression itself takes minutes (the Stewart-Gough
    platform's). Other shapes go to solve_for whole when small (EQUATION_LIMIT)."""
    a = _PLACEHOLDERS
    if variable in angles:
        c, s = sympy.Dummy("c"), sympy.Dummy("s")
        replaced = expr.xreplace({sympy.cos(variable): c, sympy.sin(variable): s})
        if variable not in replaced.free_symbols:
            poly = sympy.Poly(replaced, c, s)
            if poly.total_degree() == 1:
                coefficients = [poly.coeff_monomial(c), poly.coeff_monomial(s), poly.coeff_monomial(1)]
                return _placed(a[0] * sympy.cos(variable) + a[1] * sympy.sin(variable) + a[2], variable, coefficients)
        return solve_for(expr, variable) if sympy.count_ops(expr) <= EQUATION_LIMIT else None
    try:
        poly = sympy.Poly(expr, variable)
    except sympy.PolynomialError:
        return None
    if poly.degree() not in (1, 2) or any(variable in k.free_symbols for k in poly.all_coeffs()):
        return None
    coefficients = list(reversed(poly.all_coeffs()))
    return _placed(sum(a[k] * variable ** k for k in range(len(coefficients))), variable, coefficients)


def _one_unknown(equations, unknown: set, known: set, angles: set):
    """The first equation in exactly one unknown (all its other symbols known) that solve_for solves,
    preferring fewer roots: (equation, unknown, roots) or None."""
    best = None
    for expr in equations:
        free = expr.free_symbols
        open_ = free & unknown
        if len(open_) != 1 or not free - open_ <= known:
            continue
        variable = next(iter(open_))
        roots = _roots(expr, variable, angles)
        if not roots:
            continue
        if best is None or len(roots) < len(best[2]):
            best = (expr, variable, roots)
            if len(roots) == 1:
                break
    return best


def _quadric(equations, unknown: set, known: set, angles: set):
    """k equations quadratic in the same k lengths with one quadratic part (module docstring, step 3):
    (equations, lengths, Q, b rows, c) or None."""
    groups: dict[frozenset, list] = {}
    for expr in equations:
        open_ = expr.free_symbols & unknown
        if open_ and not open_ & angles and expr.free_symbols - open_ <= known:
            groups.setdefault(frozenset(open_), []).append(expr)
    for lengths, members in sorted(groups.items(), key=lambda item: len(item[0])):
        V = sorted(lengths, key=lambda s: s.name)
        k = len(V)
        if k < 2 or len(members) < k:
            continue
        chosen, quadratic = [], None
        for expr in members:
            poly = sympy.Poly(expr, *V)
            if poly.total_degree() != 2:
                continue
            Q = np.zeros((k, k))
            numeric = True
            for i in range(k):
                for j in range(i, k):
                    monomial = [0] * k
                    monomial[i] += 1
                    monomial[j] += 1
                    coefficient = poly.coeff_monomial(tuple(monomial))
                    if not coefficient.is_number:
                        numeric = False
                        break
                    Q[i, j] = Q[j, i] = float(coefficient) if i == j else float(coefficient) / 2
                if not numeric:
                    break
            if not numeric or not np.any(Q):
                continue
            scale = Q.flat[np.argmax(np.abs(Q))]
            if quadratic is None:
                quadratic = Q / scale
            elif not np.allclose(Q / scale, quadratic, rtol=1e-12, atol=1e-12):
                continue
            linear = [poly.coeff_monomial(tuple(1 if m == i else 0 for m in range(k))) / scale for i in range(k)]
            chosen.append((expr, linear, poly.coeff_monomial((0,) * k) / scale))
            if len(chosen) == k:
                return ([c[0] for c in chosen], tuple(V), quadratic,
                        sympy.Matrix([c[1] for c in chosen]), sympy.Matrix([c[2] for c in chosen]))
    return None


def _angular_equations(fk, target: sympy.Matrix, task_rows: Sequence[str]) -> list[sympy.Expr]:
    angular = tuple(r for r in ("wx", "wy", "wz") if r in task_rows)
    entries = ANGULAR_ENTRIES.get(angular, ())
    return [sympy.expand(fk.rotation[i, j] - target[i, j]) for i, j in entries]


def derive_plan(structure: LoopStructure, kind: str, task_rows: Sequence[str] = ()) -> ClosedFormPlan | None:
    """The closed-form route for ``kind`` 'fk' or 'ik' (module docstring), or None where there is none."""
    spec = structure.spec
    equations_ = structure.kernel.equations
    coordinates = tuple(spec.coordinates)
    fk = equations_.fk
    target = None
    if kind == "fk":
        inputs = tuple(coordinates[i] for i in equations_.actuated)
        unknown = {coordinates[i] for i in equations_.passive}
    else:
        target = sympy.Matrix(3, 4, lambda i, j: sympy.Dummy(f"T{i}{j}", real=True))
        inputs = tuple(target)
        unknown = set(coordinates)
    rows = [e for e in equations_.h if e != 0]
    if kind == "ik":
        rows += [sympy.expand(fk.position[k] - target[k, 3]) for k in range(3)]
        rows += _angular_equations(fk, target, task_rows)
    rows = [e for e in rows if e.free_symbols & unknown]
    rng = np.random.default_rng(7)
    symbols = list(coordinates) + [s for s in inputs if s not in set(coordinates)]
    spheres: dict[sympy.Expr, Sphere] = {}
    for name, link_a, p_a, link_b, p_b in _point_pairs(structure, kind, target):
        for side, p_side, p_other in ((link_a, p_a, p_b), (link_b, p_b, p_a)):
            if side == 0:
                continue
            found = _spheres(structure, name, side, p_side, p_other, unknown, symbols, rng)
            if found is not None:
                for e in found[1]:
                    if e.free_symbols & unknown:
                        rows.append(e)
                        spheres[e] = found[0]
    every = list(rows)
    checked: set = set()

    def checks_after() -> tuple[Kernel | None, dict]:
        ready = [e for e in every if e not in checked and e.free_symbols & unknown and e.free_symbols <= known]
        checked.update(ready)
        if not ready:
            return None, {}
        ins = tuple(sorted(set().union(*(e.free_symbols for e in ready)), key=symbols.index))
        return compile_kernel({"e": sympy.Matrix(ready)}, ins), {"e": sympy.ImmutableMatrix(ready)}
    angles = set(angle_coordinates(spec)) & unknown
    known = set(inputs)
    steps: list[Step] = []
    used: list[Sphere] = []
    while unknown - known:
        open_ = unknown - known
        single = _one_unknown(rows, open_, known, angles)
        if single is not None:
            expr, variable, roots = single
            ins = tuple(sorted(expr.free_symbols - {variable}, key=symbols.index))
            roots, clamped, kinds = _clamped(roots)
            kernel = compile_kernel({"roots": sympy.Matrix(roots)}, ins + clamped)
            arguments = compile_kernel({"arguments": sympy.Matrix([a for a, _ in kinds])}, ins) if kinds else None
            known.add(variable)
            checks, check_matrix = checks_after()
            symbolic = {"roots": sympy.ImmutableMatrix(roots), **check_matrix}
            if kinds:
                symbolic["arguments"] = sympy.ImmutableMatrix([a for a, _ in kinds])
            steps.append(Step("root", (variable,), (expr,), ins, kernel, None, arguments,
                              tuple(kind for _, kind in kinds), checks, symbolic, clamped))
        else:
            quadric = _quadric(rows, open_, known, angles)
            if quadric is None:
                return None
            members, lengths, Q, b, c = quadric
            ins = tuple(sorted(set().union(*(e.free_symbols for e in members)) - set(lengths), key=symbols.index))
            kernel = compile_kernel({"b": b, "c": c}, ins)
            known |= set(lengths)
            checks, check_matrix = checks_after()
            steps.append(Step("quadric", lengths, tuple(members), ins, kernel, Q, checks=checks,
                              symbolic={"b": sympy.ImmutableMatrix(b), "c": sympy.ImmutableMatrix(c), **check_matrix}))
        rows = [e for e in rows if e.free_symbols & (unknown - known)]
    for step in steps:
        for expr in step.equations:
            if expr in spheres and spheres[expr] not in used:
                used.append(spheres[expr])
    return ClosedFormPlan(kind, coordinates, inputs, tuple(used), tuple(steps))
