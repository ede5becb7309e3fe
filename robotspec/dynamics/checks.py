"""Questions asked of derived equations of motion: couplings, checks, numbers.

- :func:`couplings`: which off-diagonal entries D_kj vanish identically, and the
  parameter conditions under which the others would;
- :func:`symmetric` and :func:`skew_symmetric`: D = D^T and Ddot - 2C skew-symmetric
  (Spong property 7.5.1), proved on the unique reduced forms (every entry of the
  difference reduces to 0);
- :func:`positive_definite`: D positive definite at seeded configurations, with
  symbolic parameters given physical sampled values;
- :func:`configuration_values`, :func:`evaluate` and :func:`numeric`: the equations at
  numbers (the exact result's entries compiled, robotspec.compile.numeric).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import symengine as se
import sympy

from robotspec.algebra.trig import PolynomialFunction
from robotspec.dynamics.lagrange import ZERO, EquationsOfMotion
from robotspec.spec.configuration import coordinate_limits
from robotspec.spec.errors import RobotspecError
from robotspec.spec.expr import as_sympy
from robotspec.spec.loader import RobotSpec


@dataclass(frozen=True)
class Coupling:
    """An off-diagonal entry D_kj (0-based, k < j) and when it vanishes identically.

    ``conditions`` are (lhs, rhs) pairs of symengine polynomials in the
    parameters, lhs = rhs for each independent function of q in D_kj, that must
    all hold; ``possible`` is False when some coefficient is a nonzero number or
    the conditions contradict one another (``contradictory``), so that no
    parameter values make D_kj vanish.
    """

    k: int
    j: int
    vanishes: bool
    conditions: tuple
    possible: bool
    contradictory: bool = False


def _coefficients_in_q(eom: EquationsOfMotion, expr) -> list:
    """The coefficients of the distinct monomials in the moving angles' cos, sin and the coordinates."""
    moving = set(eom.algebra.q)
    for angle in eom.algebra.angles:
        if any(rate != 0 for rate in angle.rates):
            moving.update((angle.c, angle.s))
    groups: dict = {}
    for term in (expr.args if expr.is_Add else (expr,)):
        inside, outside = [], []
        for factor in (term.args if term.is_Mul else (term,)):
            base = factor.args[0] if factor.is_Pow else factor
            (inside if base in moving else outside).append(factor)
        key = se.Mul(*inside)
        groups.setdefault(key, []).append(se.Mul(*outside))
    return [se.Add(*parts) for parts in groups.values()]


def couplings(eom: EquationsOfMotion) -> list[Coupling]:
    """Each off-diagonal D_kj: zero identically, or the parameter conditions for it to vanish.

    The reduced form is unique, so D_kj vanishes identically exactly when the
    coefficient of every monomial in the coordinates' cosines, sines and values
    does; conditions equal up to a constant factor are listed once.
    """
    constants = _constant_angles(eom)
    result = []
    for k in range(eom.n):
        for j in range(k + 1, eom.n):
            entry = eom.D[k][j]
            if entry == 0:
                result.append(Coupling(k, j, True, (), True))
                continue
            conditions, seen, possible = {}, set(), True
            for coefficient in _coefficients_in_q(eom, entry):
                if not coefficient.free_symbols - set(constants):  # a number (cos 0.2 is one)
                    possible = possible and _vanishes(coefficient, constants)
                    continue
                number, _ = min((_split_number(term) for term in _terms(coefficient)), key=lambda pair: str(pair[1]))
                normal = se.expand(coefficient / number)
                if normal not in seen:
                    seen.add(normal)
                    conditions[str(normal)] = _equation(normal)
            contradictory = possible and not _consistent(list(seen), constants)
            conditions = [conditions[key] for key in sorted(conditions)]
            result.append(Coupling(k, j, False, tuple(conditions), possible and not contradictory, contradictory))
    return result


CONSTANT_ZERO = 1e-12  # a numeric coefficient vanishes when below this times the sum of its terms' sizes


def _constant_angles(eom: EquationsOfMotion) -> dict:
    """{c: cos value, s: sin value} (floats) of the algebra's angles that are numbers (theta = 0.2)."""
    result = {}
    for angle in eom.algebra.angles:
        if as_sympy(angle.value).is_number:
            result[angle.c] = float(sympy.cos(angle.value))
            result[angle.s] = float(sympy.sin(angle.value))
    return result


def _term_numbers(expr, constants: Mapping) -> list[tuple[float, se.Basic]]:
    """(number, monomial in the symbols left) of each term of ``expr``, the constant angles evaluated."""
    result = []
    for term in _terms(se.expand(expr)):
        number, rest = 1.0, []
        for factor in (term.args if term.is_Mul else (term,)):
            value = factor.xreplace({c: se.Float(v) for c, v in constants.items()}) if factor.free_symbols else factor
            if value.free_symbols:
                rest.append(factor)
            else:
                number *= float(value)
        result.append((number, se.Mul(*rest)))
    return result


def _vanishes(coefficient, constants: Mapping) -> bool:
    """True when a coefficient free of parameters is zero (to CONSTANT_ZERO of its terms' sizes)."""
    terms = [number for number, _ in _term_numbers(coefficient, constants)]
    return abs(sum(terms)) <= CONSTANT_ZERO * max(1.0, sum(abs(t) for t in terms))


def _consistent(conditions: list, constants: Mapping) -> bool:
    """False when the conditions (each = 0) cannot hold together: linearized, each distinct monomial
    of the parameters an unknown of its own, the system A x = b has rank A < rank [A b] (numeric
    rank, tolerance CONSTANT_ZERO). A solution of the conditions solves the linearized system, so
    False is a proof; True may still hide a contradiction of higher degree."""
    import numpy as np
    if not conditions:
        return True
    rows = [_term_numbers(c, constants) for c in conditions]
    monomials = sorted({m for row in rows for _, m in row if m != 1}, key=str)
    index = {m: i for i, m in enumerate(monomials)}
    A, b = np.zeros((len(rows), len(monomials))), np.zeros(len(rows))
    for r, row in enumerate(rows):
        for number, monomial in row:
            if monomial == 1:
                b[r] -= number
            else:
                A[r, index[monomial]] += number
    scale = max(1.0, float(np.abs(A).max(initial=0)), float(np.abs(b).max()))

    def rank(matrix):
        return int(np.sum(np.linalg.svd(matrix, compute_uv=False) > CONSTANT_ZERO * scale)) if matrix.size else 0
    return rank(A) == rank(np.column_stack([A, b]))


def _terms(expr) -> tuple:
    return expr.args if expr.is_Add else (expr,)


def _split_number(term) -> tuple:
    """(numeric factor, the rest) of one term of an expanded sum."""
    factors = term.args if term.is_Mul else (term,)
    number = next((f for f in factors if f.is_Number), se.Integer(1))
    return number, se.expand(term / number)


def _equation(expr) -> tuple:
    """expr = 0 as (lhs, rhs) with the negative terms moved right: m3 l2 lc3 = m4 l1 lc4."""
    positive, negative = [], []
    for term in _terms(expr):
        (negative if _split_number(term)[0] < 0 else positive).append(term)
    if not positive:
        return se.expand(-se.Add(*negative)), ZERO
    return se.Add(*positive), se.expand(-se.Add(*negative))


def symmetric(eom: EquationsOfMotion) -> bool:
    """D_kj - D_jk reduces to 0 for every pair (a symbolic proof: the reduced form is unique)."""
    return all(eom.algebra.reduce(eom.D[k][j] - eom.D[j][k]) == 0 for k in range(eom.n) for j in range(k))


def skew_symmetric(eom: EquationsOfMotion) -> bool:
    """N = Ddot - 2C satisfies N + N^T = 0 identically in q and qd (Spong property 7.5.1).

    Ddot_kj = sum_i dD_kj/dq_i qd_i; each entry of N + N^T is reduced, so the
    answer is a proof, not a sample.
    """
    algebra, n, qd = eom.algebra, eom.n, eom.velocities
    rate = [[sum((algebra.diff(eom.D[k][j], i) * qd[i] for i in range(n)), ZERO) for j in range(n)] for k in range(n)]
    return all(algebra.reduce(rate[k][j] - 2 * eom.C[k][j] + rate[j][k] - 2 * eom.C[j][k]) == 0
               for k in range(n) for j in range(k, n))


# ----------------------------------------------------------------------------
# numbers


def configuration_values(eom: EquationsOfMotion, at: Mapping) -> dict:
    """{symbol: value} (symengine) that evaluates results at coordinates ``at`` ({sympy symbol: value}).

    Values may use the spec's parameters (``12*inch``); those the derivation
    substituted are substituted in them too.
    """
    at = {as_sympy(key): as_sympy(value).xreplace(eom.values) for key, value in at.items()}
    values = {se.Symbol(key.name): se.sympify(value) for key, value in at.items()}
    values.update(eom.barycentric)
    for angle in eom.algebra.angles:
        value = as_sympy(angle.value).xreplace(at)
        values[angle.c] = se.sympify(sympy.cos(value))
        values[angle.s] = se.sympify(sympy.sin(value))
    return values


def evaluate(expr, values: Mapping):
    """``expr`` at ``values`` (from configuration_values, plus velocities/accelerations), expanded."""
    return se.expand(se.sympify(expr).xreplace(values))


def numeric(eom: EquationsOfMotion):
    """f(q, qd, qdd) -> (D, C qd, g, sum of terms, tau) as numpy arrays, for numeric parameters.

    Every result is a polynomial in the coordinates, the angles' cosines and
    sines, and the velocities (robotspec.algebra.trig.PolynomialFunction), so a loop
    over configurations evaluates arrays of monomials, not expression trees; the
    angles themselves come from a compiled kernel (robotspec.compile.numeric).
    Raises RobotspecError naming the parameters that have no value.
    """
    import numpy as np

    n = eom.n
    algebra = eom.algebra
    keys = sorted(eom.christoffel)
    polynomial_terms = {name: vector for name, vector in eom.terms.items() if name != "friction"}
    extra = [sum((vector[k] for vector in polynomial_terms.values()), ZERO) for k in range(n)]
    outputs = [x for row in eom.D for x in row] + [eom.christoffel[key] for key in keys] + list(eom.gravity) + extra
    outputs = [eom.expanded(x) for x in outputs]
    known = set(algebra.q) | set(eom.velocities) | {s for a in algebra.angles for s in (a.c, a.s)}
    free = set().union(*(se.sympify(x).free_symbols for x in outputs)) - known
    free |= set().union(*(se.sympify(algebra.convert(a.value)).free_symbols for a in algebra.angles)) - set(algebra.q)
    if free:
        raise RobotspecError("numbers need a value for every parameter; without one: "
                             + ", ".join(sorted(str(s) for s in free)))
    variables = list(algebra.q) + list(eom.velocities)
    variables += [a.c for a in algebra.angles] + [a.s for a in algebra.angles]
    polynomial = PolynomialFunction(outputs, variables)
    from robotspec.compile.numeric import compile_kernel
    angle_values = sympy.Matrix([[as_sympy(algebra.convert(a.value)) for a in algebra.angles]])
    angles = compile_kernel({"angles": angle_values}, [sympy.Symbol(q.name) for q in algebra.q])
    pairs = [(i, j, k, 1.0 if i == j else 2.0) for i, j, k in keys]
    friction = None
    if "friction" in eom.terms:  # sign and tanh of the rates: not polynomials, compiled as a kernel
        arguments = [sympy.Symbol(q.name) for q in algebra.q] + [sympy.Symbol(v.name) for v in eom.velocities]
        names = {**eom.algebra.to_sympy_functions()}
        friction = compile_kernel({"friction": sympy.Matrix([[as_sympy(x).xreplace(names)
                                                               for x in eom.terms["friction"]]])}, arguments)

    def evaluate_at(q, qd, qdd):
        q, qd, qdd = (np.asarray(x, dtype=float).reshape(n) for x in (q, qd, qdd))
        theta = angles(q)["angles"].reshape(-1)
        values = polynomial(np.concatenate([q, qd, np.cos(theta), np.sin(theta)]))
        D = values[: n * n].reshape(n, n)
        symbols = values[n * n: n * n + len(keys)]
        g = values[n * n + len(keys): n * n + len(keys) + n]
        e = values[n * n + len(keys) + n:]
        if friction is not None:
            e = e + friction(np.concatenate([q, qd]))["friction"].reshape(n)
        c = np.zeros(n)
        for (i, j, k, weight), value in zip(pairs, symbols):
            c[k] += weight * value * qd[i] * qd[j]
        return D, c, g, e, D @ qdd + c + g + e

    return evaluate_at


@dataclass(frozen=True)
class Definiteness:
    """D at sampled configurations: the smallest eigenvalue found, or why the check was skipped.

    ``sampled`` lists parameters that had no value and were drawn from [0.5, 1.5]
    (redrawn until every link's mass is >= 0 and its inertia positive semi-definite).
    """

    configurations: int
    minimum: float | None
    sampled: Mapping
    skipped: str | None = None

    @property
    def positive(self) -> bool:
        return self.skipped is None and self.minimum is not None and self.minimum > 0


def positive_definite(eom: EquationsOfMotion, samples: int = 8, seed: int = 0) -> Definiteness:
    """The smallest eigenvalue of D over ``samples`` random configurations (within limits when given)."""
    import numpy as np

    spec, algebra = eom.spec, eom.algebra
    rng = np.random.default_rng(seed)
    known = {se.Symbol(p.name): se.sympify(p.value) for p in spec.parameters if p.value is not None}
    known.update({se.Symbol(str(k)): se.sympify(v) for k, v in eom.values.items()})
    inputs = [eom.expanded(x) for row in eom.D for x in row] + [algebra.convert(a.value) for a in algebra.angles]
    variables = set(algebra.q) | {s for a in algebra.angles for s in (a.c, a.s)}
    free = sorted(set().union(*(se.sympify(x).free_symbols for x in inputs)) - variables - set(known), key=str)
    sampled = {}
    for _ in range(100 if free else 1):
        sampled = {symbol: se.Rational(int(rng.integers(50, 151)), 100) for symbol in free}
        if _physical(eom, {**known, **sampled}):
            break
    else:
        return Definiteness(0, None, {}, skipped="no sampled parameter values give every link a mass >= 0 and a "
                            "positive semi-definite inertia; give values with --set")
    values = {**known, **sampled}
    D = [[se.expand(eom.expanded(x).xreplace(values)) for x in row] for row in eom.D]
    angle_values = [se.expand(algebra.convert(a.value).xreplace(values)) for a in algebra.angles]
    order = list(algebra.q) + [a.c for a in algebra.angles] + [a.s for a in algebra.angles]
    function = PolynomialFunction([x for row in D for x in row], order)
    angle_function = PolynomialFunction(angle_values, list(algebra.q))
    lows, highs = _sample_ranges(spec, values)
    minimum = None
    for _ in range(samples):
        q = rng.uniform(lows, highs)
        theta = angle_function(q)
        matrix = function(np.concatenate([q, np.cos(theta), np.sin(theta)])).reshape(eom.n, eom.n)
        smallest = float(np.linalg.eigvalsh((matrix + matrix.T) / 2).min())
        minimum = smallest if minimum is None else min(minimum, smallest)
    return Definiteness(samples, minimum, {str(k): v for k, v in sampled.items()})


def _physical(eom: EquationsOfMotion, values) -> bool:
    import numpy as np

    for link in eom.spec.links:
        convert = eom.algebra.convert
        mass = se.expand(convert(link.mass).xreplace(values))
        inertia = [[se.expand(convert(link.inertia[r, s]).xreplace(values)) for s in range(3)] for r in range(3)]
        if not mass.is_Number or any(not x.is_Number for row in inertia for x in row):
            return False
        if float(mass) < 0 or np.linalg.eigvalsh(np.array(inertia, dtype=float)).min() < -1e-12:
            return False
    return True


def _sample_ranges(spec: RobotSpec, values) -> tuple[list, list]:
    """Per coordinate: its limits (``coordinate_limits``) when they are numbers with ``values`` (symengine
    symbols to numbers), else +-pi, or [0, 1] for a coordinate whose joint is prismatic."""
    import math

    named = {spec.symbol(str(symbol)): as_sympy(value) for symbol, value in values.items()}
    limits = coordinate_limits(spec, {symbol: value for symbol, value in named.items() if symbol is not None},
                               required=False)
    lows, highs = [], []
    for joints, bounds in zip(spec.coordinate_joints, limits):
        prismatic = bool(joints) and joints[0].joint == "prismatic"
        low, high = bounds if bounds is not None else ((0.0, 1.0) if prismatic else (-math.pi, math.pi))
        lows.append(low)
        highs.append(high)
    return lows, highs
