"""Where a robot loses a direction: the geometric Jacobian's singularities, factored,
solved, named and verified.

The geometric Jacobian J (Spong eq. 4.64; rows [v; omega]) loses rank exactly
where its determinant (square J), the determinant of its task rows (fewer than
six joints) or all its maximal minors (more joints than task rows) vanish. The
analysis:

1. Spherical wrist (Spong sec. 4.10). The last three joints are a spherical
   wrist when they are revolute and their axes meet in one point for every
   configuration. That is proved symbolically, in the frame of the link before
   the wrist where the three axes depend on the first two wrist angles only:
   the first two axes are not parallel and are coplanar, the point c where
   they meet is a constant, and the third axis passes through c; each identity
   is checked exactly by :func:`robotspec.algebra.trig.is_zero`.
2. Decoupling. With the wrist centre c as the reference point, the wrist
   joints do not move c, so J12 = 0 and det J = det J11 det J22 (J11: arm
   columns, linear rows; J22: wrist columns, angular rows). Moving the reference
   point to the end effector multiplies J by [[I, -S(p - c)], [0, I]], which
   has determinant 1, so det J is the same (checked numerically).
3. Factoring, solving (robotspec.algebra.factoring): irreducible full-angle factors;
   factors in parameters only are set aside ("nonzero unless a2 = 0"); each
   other factor is solved in closed form where it is of degree one in a
   variable.
4. Naming: at an example configuration on each condition the joint axes are
   examined (wrist axes collinear, the reference point on a joint axis, two
   parallel axes and the point in one plane, ...), and a sentence says what to
   look for on the robot.
5. Verification: at the example the numeric rank of J is lower than its
   generic rank; at a nearby configuration it is not.

Fewer than six joints: the task rows are the first rows (in the order
vx vy vz wx wy wz) that raise the numeric rank at generic configurations
(planar 2R: x, y; SCARA: x, y, z, yaw); their square block is factored. More
columns than task rows (Panda): by Cauchy-Binet det(J J^T) is the sum of the
squared maximal minors, so the rank drops exactly where every minor vanishes;
common factors of the minors are conditions on their own, and conditions of
codimension two are found by substituting the exact roots of the factors of
the smallest minor into the others.

The Jacobian for the analysis is the kinematic model's (robotspec.kinematics.model:
every moving factor's screw [w x (p - o); w] or [w; 0] times d value/dq_k, Spong
eq. 4.64 generalized), expressed in a frame chosen to keep the entries short (the
frame before the wrist, or a middle link); rank, determinant and minors do not
depend on that frame (a rotation, det 1).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace
from types import MappingProxyType

import numpy as np
import sympy

from robotspec.compile.numeric import compile_kernel
from robotspec.spec.expr import as_sympy
from robotspec.spec.errors import RobotspecError
from robotspec.kinematics.model import angle_coordinates, jacobian, joint_factors, screws
from robotspec.kinematics.structure import (ROWS, SEED, ReferencePoint, SphericalWrist, end_effector_point, exact_spec,
                                            generic_configuration, generic_parameters, numeric_rank, spherical_wrist,
                                            task_rows)
from robotspec.singular.frames import chain_axes, meeting_point
from robotspec.singular.naming import ROW_WORDS, classify
from robotspec.singular.results import Check, Example, ParameterFactor, Singularity, SingularityAnalysis
from robotspec.spec.loader import RobotSpec
from robotspec.algebra.factoring import Factorization, TrigRing, normalized_angle, solve_for
from robotspec.algebra.trig import exact, inexact

FILL_ATTEMPTS = 8          # random configurations tried for a real example on a solved condition
CHECK_TOLERANCE = 1e-9     # numeric cross-checks pass when the largest (relative) difference is below this


# ----------------------------------------------------------------------------
# the analysis


class JacobianModel:
    """The symbolic Jacobian in the analysis frame, with its numeric twin: one compiled
    kernel (robotspec.compile.numeric) of J and the geometry (joint axes, the point),
    the parameters at their check values."""

    def __init__(self, spec: RobotSpec, point: ReferencePoint, frame: int | None, check_values: Mapping):
        self.spec = spec
        self.point = point
        self.frame = frame
        self.axes, frames = chain_axes(spec, point, frame)
        self.matrix = sympy.ImmutableMatrix(jacobian(spec, screws(spec, frames, point.body), self.axes.point)
                                            .applyfunc(sympy.expand))
        self.check_values = dict(check_values)
        geometry = sympy.Matrix.hstack(*self.axes.z, *self.axes.o, self.axes.point)
        self._kernel = compile_kernel({"J": self.matrix, "geometry": geometry}, spec.coordinates, self.check_values)

    def coordinates(self, configuration: Mapping) -> np.ndarray:
        """The kernels' input row: ``configuration``'s coordinates as floats."""
        return np.array([float(sympy.N(configuration[q], 30)) for q in self.spec.coordinates])

    def jacobian(self, configuration: Mapping) -> np.ndarray:
        return self._kernel(self.coordinates(configuration))["J"][0]

    def geometry(self, configuration: Mapping):
        """(z list, o list, p) as numpy vectors at ``configuration``."""
        values = self._kernel(self.coordinates(configuration))["geometry"][0]
        k = len(self.axes.links)
        columns = [values[:, i] for i in range(values.shape[1])]
        return columns[:k], columns[k:2 * k], columns[2 * k]


def singularities(spec: RobotSpec, overrides: Mapping[str, sympy.Expr] | None = None,
                  numeric: bool = False, progress: Callable[[str], None] | None = None) -> SingularityAnalysis:
    """Factor, solve, name and verify where ``spec``'s Jacobian loses rank (module docstring).

    ``overrides`` ({parameter name: value}) are substituted first; ``numeric``
    substitutes every parameter that has a value too. ``progress(stage)`` is told each
    stage as it starts (the CLI's stage lines and budget).
    """
    progress = progress or (lambda stage: None)
    progress("building the symbolic Jacobian")
    overrides = dict(overrides or {})
    values = spec.parameter_values(overrides) if numeric else {spec.symbol(k): v for k, v in overrides.items()}
    exact_values = {k: exact(as_sympy(v))[0] for k, v in values.items()}
    work, floats, constants = exact_spec(spec, exact_values)
    floats |= any(exact(as_sympy(v))[1] for v in values.values())
    rng = np.random.default_rng(SEED)
    check_values = generic_parameters(work, rng, exact_values)
    wrist = spherical_wrist(work)
    chain = work.chain(work.end_effector)
    if wrist.spherical:
        point, frame = wrist.point(work), wrist.anchor
    else:
        point, frame = meeting_point(work), chain[(len(chain) - 1) // 2].index
    model = JacobianModel(work, point, frame, check_values)
    generics = [generic_configuration(work, rng) for _ in range(3)]
    generic_rank = max(numeric_rank(model.jacobian(g)) for g in generics)
    notes = []
    if generic_rank < 6:
        model = JacobianModel(work, point, None, check_values)
        rows = task_rows([model.jacobian(g) for g in generics])
        notes.append(f"{len(work.coordinates)} coordinates, generic rank {generic_rank}: the task rows are "
                     f"{', '.join(ROW_WORDS[r] for r in rows)} of the {point.name}, in the world frame")
    else:
        rows = ROWS
    builder = _Builder(work, model, rows, generic_rank, generics, floats, wrist, set(constants))
    if wrist.spherical and generic_rank == 6 and work.n == 6 and _decouples(work, wrist):
        progress("factoring det J11 and det J22 (decoupled at the wrist centre), solving and verifying each factor")
        builder.decoupled()
    elif generic_rank == work.n:
        progress(f"factoring the {len(rows)} x {len(rows)} determinant, solving and verifying each factor")
        builder.square()
    else:
        progress(f"factoring the {math.comb(work.n, len(rows))} {len(rows)} x {len(rows)} minors of the "
                 f"{len(rows)} x {work.n} Jacobian, solving and verifying the conditions")
        builder.redundant()
    if constants:
        notes.append("constant angles kept as symbols for the exact algebra, then put back: " + ", ".join(
            f"{symbol.name[1:]} = {_text(value)}" for symbol, value in constants.items()))
    back = _Restore(constants)
    return SingularityAnalysis(
        spec=spec, overrides=MappingProxyType(overrides), numeric=numeric, wrist=back.wrist(wrist), point=point,
        frame=model.frame, generic_rank=generic_rank, task_rows=rows, method=builder.method,
        determinant=back(builder.determinant),
        blocks=MappingProxyType({k: back(v) for k, v in builder.blocks.items()}) if builder.blocks is not None else None,
        minors=tuple((columns, back(minor)) for columns, minor in builder.minors),
        parameter_factors=tuple(replace(p, factor=back(p.factor)) for p in builder.parameter_factors),
        singularities=tuple(back.singularity(x) for x in builder.found), checks=tuple(builder.checks),
        check_values=MappingProxyType({p: check_values[p] for p in sorted(check_values, key=sympy.default_sort_key)
                                       if p not in exact_values and p not in constants
                                       and p in model.matrix.free_symbols}),
        notes=tuple(notes + builder.notes))


class _Restore:
    """Puts the constant angles of :func:`exact_spec` back into results."""

    def __init__(self, constants: Mapping):
        self.constants = dict(constants)

    def __call__(self, expr):
        return expr.xreplace(self.constants) if self.constants and expr is not None else expr

    def wrist(self, wrist: SphericalWrist) -> SphericalWrist:
        center = tuple(self(c) for c in wrist.center) if wrist.center is not None else None
        return replace(wrist, center=center)

    def singularity(self, found: Singularity) -> Singularity:
        solutions = None if found.solutions is None else _frozen_all(
            {q: self(v) for q, v in solution.items()} for solution in found.solutions)
        return replace(found, factor=self(found.factor), equations=tuple(self(e) for e in found.equations),
                       solutions=solutions)


def _decouples(spec: RobotSpec, wrist: SphericalWrist) -> bool:
    """Three wrist coordinates that no arm joint uses."""
    arm = [link for link in spec.chain(spec.end_effector) if link.index not in wrist.links]
    used = set().union(*(f.value.free_symbols for link in arm for f in joint_factors(spec, link))) if arm else set()
    return len(wrist.coordinates) == 3 and not used & set(wrist.coordinates)


class _Builder:
    """Accumulates the determinant, factors and conditions of one analysis."""

    def __init__(self, spec, model, rows, generic_rank, generics, floats, wrist, constants=frozenset()):
        self.spec, self.model, self.rows, self.constants = spec, model, rows, set(constants)
        self.generic_rank, self.generics, self.floats, self.wrist = generic_rank, generics, floats, wrist
        self.row_index = [ROWS.index(r) for r in rows]
        self.scale = max(float(np.linalg.norm(self.task(g), 2)) for g in generics)
        try:
            self.ring = TrigRing.of(*model.matrix)
            self.polys = [[self.ring.polynomial(model.matrix[r, c]) for c in range(spec.n)] for r in range(6)]
        except ValueError as exc:
            raise RobotspecError(f"{spec.name}: the Jacobian is not a polynomial in the sines and cosines of the "
                                 f"coordinates ({exc}), so its determinant cannot be factored") from None
        self.method = ""
        self.determinant = None
        self.blocks = None
        self.minors: list = []
        self.parameter_factors: list[ParameterFactor] = []
        self.found: list[Singularity] = []
        self.checks: list[Check] = []
        self.notes: list[str] = []
        self._seen_parameters: set = set()

    # -- determinants ------------------------------------------------------------
    def _det(self, rows: Sequence[int], columns: Sequence[int]) -> Factorization:
        poly = self.ring.det([[self.polys[r][c] for c in columns] for r in rows])
        return self.ring.factor(poly, self.floats)

    def decoupled(self) -> None:
        spec, wrist = self.spec, self.wrist
        wrist_columns = [spec.coordinates.index(q) for q in wrist.coordinates]
        arm_columns = [k for k in range(spec.n) if k not in wrist_columns]
        j12 = [self.polys[r][c] for r in range(3) for c in wrist_columns]
        if not all(p == 0 for p in j12):
            raise ArithmeticError("J12 is not zero at the wrist centre")
        self.checks.append(Check("J12 = 0", True, "the wrist centre lies on all three wrist axes, so the wrist "
                                 "joints do not move it: the linear rows of the wrist columns are identically 0"))
        arm = self._det(range(3), arm_columns)
        hand = self._det(range(3, 6), wrist_columns)
        permutation = arm_columns + wrist_columns
        sign = sympy.combinatorics.Permutation(permutation).signature()
        self.method = "decoupled"
        self.blocks = {"arm": _product(arm), "wrist": _product(hand)}
        self.determinant = _product(Factorization(sign * arm.constant * hand.constant, arm.factors + hand.factors))
        self._check_determinant(lambda m: sign * np.linalg.det(m[:3][:, arm_columns]) * np.linalg.det(m[3:][:, wrist_columns]),
                                "det J = det J11 det J22")
        self._end_effector_check()
        self._conditions(arm, "arm")
        self._conditions(hand, "wrist")

    def square(self) -> None:
        columns = list(range(self.spec.n))
        result = self._det(self.row_index, columns)
        self.method = "determinant"
        self.determinant = _product(result)
        self._check_determinant(lambda m: np.linalg.det(m[self.row_index, :]), "det J")
        self._conditions(result, "arm")
        if not any(f.expr.free_symbols & set(self.spec.coordinates) for f in result.factors):
            unless = " unless " + " or ".join(p.condition for p in self.parameter_factors) \
                if self.parameter_factors else ""
            self.notes.append(f"no singular configuration: the determinant does not depend on the coordinates "
                              f"and is nonzero{unless}")

    def _check_determinant(self, numeric_det, what: str) -> None:
        rng = np.random.default_rng(SEED + 1)
        symbolic = compile_kernel({"det": sympy.Matrix([[self.determinant]])}, self.spec.coordinates,
                                  self.model.check_values)
        worst = 0.0
        for _ in range(3):
            configuration = generic_configuration(self.spec, rng)
            m = self.model.jacobian(configuration)
            expected = numeric_det(m)
            got = float(symbolic(self.model.coordinates(configuration))["det"][0, 0, 0])
            worst = max(worst, abs(got - expected) / max(1.0, abs(expected)))
        self.checks.append(Check(what, bool(worst < CHECK_TOLERANCE), "factored form vs numeric determinant at 3 "
                                 f"random configurations: {_agreement(worst)} (relative)", worst))

    def _end_effector_check(self) -> None:
        """det J is the same with the end effector as the reference point (unimodular change of point)."""
        spec = self.spec
        end = JacobianModel(spec, end_effector_point(spec), self.model.frame, self.model.check_values)
        rng = np.random.default_rng(SEED + 2)
        worst, j12 = 0.0, 0.0
        wrist_columns = [spec.coordinates.index(q) for q in self.wrist.coordinates]
        for _ in range(3):
            configuration = generic_configuration(spec, rng)
            at_center, at_end = self.model.jacobian(configuration), end.jacobian(configuration)
            _, _, c = self.model.geometry(configuration)
            _, _, p = end.geometry(configuration)
            shift = np.block([[np.eye(3), -_skew(p - c)], [np.zeros((3, 3)), np.eye(3)]])
            worst = max(worst, float(np.max(np.abs(shift @ at_center - at_end))),
                        abs(np.linalg.det(at_end) - np.linalg.det(at_center)) / max(1.0, abs(np.linalg.det(at_center))))
            j12 = max(j12, float(np.max(np.abs(at_end[:3][:, wrist_columns]))))
        self.checks.append(Check(
            "end effector point", bool(worst < CHECK_TOLERANCE),
            "J at the end effector = [[I, -S(p - c)], [0, I]] J at the wrist centre, a matrix of determinant 1, "
            f"so det J is the same (checked at 3 random configurations: {_agreement(worst)}); "
            + (f"there J12 is not zero (largest entry {j12:.3g})" if j12 > 1e-12 else
               "there J12 is zero too: the end effector is at the wrist centre"), worst))

    # -- conditions -----------------------------------------------------------------
    def _conditions(self, factorization: Factorization, block: str) -> None:
        coordinates = set(self.spec.coordinates)
        for factor in factorization.factors:
            if factor.expr.free_symbols <= self.constants:
                continue  # a number: part of the constant
            if not factor.expr.free_symbols & coordinates:
                self._parameter_factor(factor.expr)
                continue
            self.found.append(self._condition(factor.expr, block))

    def _parameter_factor(self, expr: sympy.Expr) -> None:
        if expr in self._seen_parameters:
            return
        self._seen_parameters.add(expr)
        symbols = sorted(expr.free_symbols, key=sympy.default_sort_key)
        condition = f"{_text(expr)} = 0"
        for symbol in symbols:
            roots = solve_for(expr, symbol)
            if roots and len(roots) == 1 and sympy.degree(expr, symbol) == 1:
                condition = f"{symbol} = {_text(roots[0])}"
                break
        self.parameter_factors.append(ParameterFactor(expr, condition))

    def _condition(self, expr: sympy.Expr, block: str) -> Singularity:
        variable, solutions = _solve(expr, self.spec.coordinates)
        branches = [{variable: s} for s in solutions] if solutions is not None else None
        examples = self._examples(expr, branches)
        kind, name, meaning = classify(self, block, examples)
        return Singularity(kind, name, expr, (expr,), variable, _frozen_all(branches),
                           meaning, tuple(examples), self.generic_rank)

    def task(self, configuration) -> np.ndarray:
        return self.model.jacobian(configuration)[self.row_index, :]

    def _examples(self, expr, branches) -> list[Example]:
        if branches is None:
            root = self._numeric_root(expr, self._fill({}))
            if root is None:
                return []
            branches = [{root[0]: root[1]}]
        filled = [(self._fill(branch), list(branch)) for branch in branches]
        return [self._example(configuration, moved) for configuration, moved in filled if configuration is not None]

    def _example(self, configuration, moved) -> Example:
        rank = numeric_rank(self.task(configuration), self.scale)
        nearby, nearby_rank = configuration, rank
        for step in (sympy.Rational(1, 10), sympy.Rational(-1, 10), sympy.Rational(1, 4), sympy.Rational(1, 2)):
            trial = dict(configuration)
            for q in moved:
                trial[q] = configuration[q] + step
            trial_rank = numeric_rank(self.task(trial), self.scale)
            if trial_rank == self.generic_rank:
                nearby, nearby_rank = trial, trial_rank
                break
        return Example(MappingProxyType(dict(configuration)), rank, MappingProxyType(dict(nearby)), nearby_rank)

    def _numeric_root(self, expr, base):
        """A root of a factor without closed form, by bisection along one of its coordinates."""
        parameters = self.model.check_values
        for q in [c for c in self.spec.coordinates if c in expr.free_symbols]:
            others = {c: sympy.Float(v, 17) for c, v in base.items() if c != q}
            kernel = compile_kernel({"f": sympy.Matrix([[expr]])}, [q], {**others, **parameters})

            def f(x):
                return kernel(np.asarray(x, dtype=float).reshape(-1, 1))["f"][:, 0, 0]

            grid = np.linspace(-math.pi, math.pi, 181)
            samples = f(grid)
            for (x0, f0), (x1, f1) in zip(zip(grid, samples), zip(grid[1:], samples[1:])):
                if f0 == 0:
                    return q, sympy.Float(x0, 17)
                if f0 * f1 < 0:
                    lo, hi = x0, x1
                    for _ in range(200):
                        mid = (lo + hi) / 2
                        low, middle = f([lo, mid])
                        if low * middle <= 0:
                            hi = mid
                        else:
                            lo = mid
                    return q, sympy.Float((lo + hi) / 2, 17)
        return None

    # -- more columns than task rows ------------------------------------------------------
    def redundant(self) -> None:
        r, n = len(self.rows), self.spec.n
        self.method = "minors"
        subsets = list(itertools.combinations(range(n), r))
        polys = []
        for columns in subsets:
            poly = self.ring.det([[self.polys[i][c] for c in columns] for i in self.row_index])
            polys.append(poly)
            self.minors.append((tuple(self.spec.coordinates[c] for c in columns),
                                self.ring.expression(poly) if not self.floats else inexact(self.ring.expression(poly))))
        self.notes.append(f"{n} columns and {r} task rows: by Cauchy-Binet det(J J^T) = sum of the squares of the "
                          f"{len(subsets)} {r}x{r} minors, so the rank drops exactly where all of them vanish; "
                          "det(J J^T) itself is not expanded, the minors are factored instead")
        self._redundant_conditions(polys)
        if not any(len(s.equations) == 1 for s in self.found):
            self.notes.append("no factor is common to all the minors, so no single equation makes the rank drop; "
                              "the conditions of two equations were found from the exact roots of the factors of "
                              "the smallest minor (a search, not a proof that there are no others)")

    def _redundant_conditions(self, polys) -> None:
        """Factors of the smallest minor that divide every minor are conditions on their own;
        at each exact root of the other factors, the factors of the smallest minor left that
        divide every minor left give conditions of two equations."""
        ring, coordinates = self.ring, set(self.spec.coordinates)
        minors = [p for p in polys if p != 0]
        if not minors:
            return
        halves = [ring.half_angle(p) for p in minors]
        pairs: dict = {}
        for factor in ring.factor(min(minors, key=ring.size), self.floats).factors:
            if not factor.expr.free_symbols & coordinates:
                continue
            if all(ring.divides(factor.poly, h) for h in halves):
                self.found.append(self._condition(factor.expr, "arm"))
                continue
            variable, solutions = _solve(factor.expr, self.spec.coordinates)
            found: dict = {}
            for value in [v for v in solutions or [] if ring.substitutable(variable, v)]:
                left = [q for q in (ring.substitute(p, variable, value) for p in minors) if q != 0]
                if not left:
                    found.setdefault(None, []).append({variable: value})
                    continue
                left_halves = [ring.half_angle(p) for p in left]
                for second in ring.factor(min(left, key=ring.size), self.floats).factors:
                    if second.expr.free_symbols & coordinates and all(ring.divides(second.poly, h)
                                                                      for h in left_halves):
                        found.setdefault(second.expr, []).append({variable: value})
            for second, branches in found.items():
                if len(branches) == len(solutions):
                    pairs[(factor.expr, second)] = branches
                else:
                    for branch in branches:
                        (q, value), = branch.items()
                        pairs[(q - value, second)] = [branch]
        for (first, second), branches in pairs.items():
            self.found.append(self._joint_condition(first, second, branches))

    def _joint_condition(self, first, second, branches) -> Singularity:
        """The condition first = 0 and second = 0 (second None: first alone)."""
        equations = (first,) if second is None else (first, second)
        solutions = []
        for branch in branches:
            variable, roots = (None, None) if second is None else _solve(second, self.spec.coordinates)
            if second is None:
                solutions.append(branch)
            elif roots is not None:
                solutions.extend({**branch, variable: r} for r in roots)
        examples = []
        for solution in solutions:
            configuration = self._fill(solution)
            if configuration is not None:
                examples.append(self._example(configuration, list(solution)))
        if second is not None and not examples:
            for branch in branches:
                base = self._fill(branch)
                root = None if base is None else self._numeric_root(second, base)
                if root is not None:
                    examples.append(self._example({**base, root[0]: root[1]}, [*branch, root[0]]))
        kind, name, meaning = classify(self, "arm", examples)
        return Singularity(kind, name, None, equations, None, _frozen_all(solutions or None), meaning,
                           tuple(examples), self.generic_rank)

    def _fill(self, solution) -> dict | None:
        """A generic configuration with ``solution``'s coordinates evaluated on it: the first of
        FILL_ATTEMPTS random ones where every solved coordinate is real (a root such as
        acos(x) is complex where |x| > 1 there); None when there is none."""
        angles = angle_coordinates(self.spec)
        for attempt in range(FILL_ATTEMPTS):
            configuration = generic_configuration(self.spec, np.random.default_rng(SEED + 3 + attempt))
            values = {**configuration, **self.model.check_values}
            solved = {q: as_sympy(v).xreplace(values) for q, v in solution.items()}
            if all(sympy.N(value, 30).is_real for value in solved.values()):
                for q, value in solved.items():
                    value = _tidy(value)
                    configuration[q] = normalized_angle(value) if q in angles else value
                return configuration
        return None


# ----------------------------------------------------------------------------
# helpers


def _agreement(worst: float) -> str:
    """A numeric check's outcome in words that rounding does not change: the bound it met,
    or the difference that broke it."""
    if worst < CHECK_TOLERANCE:
        return f"they agree to {CHECK_TOLERANCE:.0e}"
    return f"largest difference {worst:.1e}, above {CHECK_TOLERANCE:.0e}"


def _frozen_all(mappings) -> tuple | None:
    """Read-only copies of a list of dicts (None stays None)."""
    return None if mappings is None else tuple(MappingProxyType(dict(m)) for m in mappings)


def _skew(v) -> np.ndarray:
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0.0]])


def _product(result: Factorization) -> sympy.Expr:
    """constant * prod factors, unevaluated so the factors stay visible."""
    pieces = [f.expr if f.multiplicity == 1 else sympy.Pow(f.expr, f.multiplicity, evaluate=False)
              for f in result.factors]
    if result.constant != 1 or not pieces:
        pieces.insert(0, result.constant)
    return pieces[0] if len(pieces) == 1 else sympy.Mul(*pieces, evaluate=False)


def _text(expr) -> str:
    from robotspec.algebra.canonical import expression_text
    return expression_text(expr)


def _tidy(value: sympy.Expr) -> sympy.Expr:
    """An exact number stays exact when it is simple (0, pi/2, 1/2), else becomes a float."""
    value = as_sympy(value)
    if value.is_Rational or (value / sympy.pi).is_Rational:
        return value
    return sympy.Float(sympy.N(value, 30), 17)


def _solve(expr: sympy.Expr, coordinates) -> tuple[sympy.Symbol | None, list | None]:
    """The coordinate to solve a factor for and its closed-form roots: homogeneous
    (A cos + B sin) first, then the shortest roots, then coordinate order."""
    best = None
    for order, q in enumerate(coordinates):
        if q not in expr.free_symbols:
            continue
        roots = solve_for(expr, q)
        if roots is None:
            continue
        score = (any(r.has(sympy.acos) for r in roots), sum(sympy.count_ops(r) for r in roots), order)
        if best is None or score < best[0]:
            best = (score, q, roots)
    if best is None:
        return None, None
    return best[1], best[2]

