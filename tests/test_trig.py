"""The one trigonometric algebra (robotspec.algebra.trig: normal form, zero test) and the
factoring and solving on it (robotspec.algebra.factoring), checked against independent
truth: numeric evaluation at random angles of the original expression against the
normal form, factorizations and determinants typed by hand, numpy's determinant."""

from __future__ import annotations

import math

import numpy as np
import pytest
import symengine as se
import sympy

from robotspec.algebra.factoring import TrigRing, factor_trig, solve_for
from robotspec.algebra.trig import TrigAlgebra, exact, is_zero, rational, terms

q1, q2, q3, a, b = sympy.symbols("q1 q2 q3 a b", real=True)
c1, s1, c2, s2, c3, s3 = (f(q) for q in (q1, q2, q3) for f in (sympy.cos, sympy.sin))
RNG = np.random.default_rng(11)


def values(count=5):
    """Random points: angles in (-pi, pi), lengths in (0.8, 2)."""
    for _ in range(count):
        yield {q1: RNG.uniform(-math.pi, math.pi), q2: RNG.uniform(-math.pi, math.pi),
               q3: RNG.uniform(-math.pi, math.pi), a: RNG.uniform(0.8, 2), b: RNG.uniform(0.8, 2)}


def evaluate(expr, point) -> float:
    return float(sympy.N(expr.xreplace({k: sympy.Float(v, 30) for k, v in point.items()}), 25))


def reduced_value(algebra, p, point) -> float:
    """A reduced symengine polynomial at ``point``: c, s of each angle as math.cos, math.sin."""
    subs = {}
    for angle in algebra.angles:
        x = evaluate(angle.value, point)
        subs[angle.c], subs[angle.s] = math.cos(x), math.sin(x)
    for symbol in p.free_symbols - set(subs):
        subs[symbol] = point[sympy.Symbol(symbol.name, real=True)]
    return float(p.xreplace({k: se.Float(v) for k, v in subs.items()}))


EXPRESSIONS = [
    sympy.cos(q1 + q2) * sympy.sin(2 * q3 - q1) + a * sympy.sin(q2) ** 5,
    (a * c1 + b * sympy.cos(q1 + q2 + sympy.pi / 4)) ** 3,
    sympy.sin(3 * q2 - sympy.pi / 6) * sympy.tan(q3) * c3,
    sympy.Float(0.316) * sympy.cos(q1 - sympy.pi / 3) ** 2 - q1 * s1,
]


@pytest.mark.parametrize("expr", EXPRESSIONS)
def test_normal_form_is_the_same_function(expr):
    algebra = TrigAlgebra((q1, q2, q3))
    p = algebra.reduce(algebra.convert(expr))
    for angle in algebra.angles:  # reduced: degree at most one in every sine
        assert all(powers.get(angle.s, 0) <= 1 for _, powers in terms(p))
    for point in values():
        assert reduced_value(algebra, p, point) == pytest.approx(evaluate(expr, point), rel=1e-12, abs=1e-12)


def test_normal_form_is_unique():
    """Two ways of writing one function reduce to the same polynomial, term for term."""
    algebra = TrigAlgebra((q1, q2))
    first = algebra.reduce(algebra.convert(sympy.cos(2 * q1) * sympy.cos(q2) ** 2))
    second = algebra.reduce(algebra.convert((1 - 2 * s1**2) * (1 - s2**2)))
    assert first == second
    assert algebra.reduce(algebra.convert(sympy.sqrt(6) - sympy.sqrt(2) * sympy.sqrt(3))) == 0
    assert algebra.reduce(algebra.convert(sympy.cos(sympy.pi / 4) ** 2 - sympy.Rational(1, 2))) == 0


def test_derivative_matches_central_differences():
    algebra = TrigAlgebra((q1, q2))
    expr = a * sympy.cos(q1 + q2) ** 3 + sympy.sin(q1) * q2**2
    p = algebra.reduce(algebra.convert(expr))
    for point in values(3):
        for k, q in enumerate((q1, q2)):
            h = 1e-6
            up, down = dict(point), dict(point)
            up[q] += h
            down[q] -= h
            finite = (evaluate(expr, up) - evaluate(expr, down)) / (2 * h)
            assert reduced_value(algebra, algebra.diff(p, k), point) == pytest.approx(finite, rel=1e-6, abs=1e-8)


def test_zero_test():
    assert is_zero(sympy.sin(q1 + q2) - s1 * c2 - c1 * s2)
    assert is_zero(sympy.cos(3 * q1) - 4 * c1**3 + 3 * c1)
    assert is_zero(sympy.sin(q1 + sympy.pi / 6) - sympy.sqrt(3) / 2 * s1 - c1 / 2)
    assert is_zero((1 - c1**2) / s1 - s1)
    assert is_zero(sympy.Float(0.1) * c1 - c1 / 10)
    assert not is_zero(s1**2 - c1**2)
    assert not is_zero(sympy.Float(1e-17) * s1)


@pytest.mark.parametrize("expr", [sympy.cos(q1 / 2) - c1, sympy.sqrt(a) * c1, sympy.atan2(a, b) + c1,
                                  sympy.cos(a * q1)])
def test_zero_test_refuses_what_it_cannot_decide(expr):
    with pytest.raises(ValueError):
        is_zero(expr)


def test_floats_are_the_decimals_written():
    assert rational(sympy.Float(0.316)) == sympy.Rational(79, 250)
    assert exact(sympy.Float(0.0825) * a) == (sympy.Rational(33, 400) * a, True)


# ----------------------------------------------------------------------------
# factoring, determinants, solving


def product_of(result):
    return result.constant * sympy.Mul(*[f.expr ** f.multiplicity for f in result.factors])


@pytest.mark.parametrize("product, factors", [
    (2 * s1 * c1, {sympy.sin(q1): 1, sympy.cos(q1): 1}),
    (1 - c1, {sympy.cos(q1) - 1: 1}),  # sign: the one that does not start with a minus
    ((a * c2 + b * sympy.cos(q2 + q3)) * s3 ** 2, {a * sympy.cos(q2) + b * sympy.cos(q2 + q3): 1, sympy.sin(q3): 2}),
    (sympy.sin(q1 + q2) * sympy.cos(q1 - q2) * a, {a: 1, sympy.sin(q1 + q2): 1, sympy.cos(q1 - q2): 1}),
    (sympy.sin(2 * q1), {sympy.sin(q1): 1, sympy.cos(q1): 1}),
])
def test_known_factorizations(product, factors):
    expanded = sympy.expand(sympy.expand_trig(product))
    result = factor_trig(expanded)
    assert {f.expr: f.multiplicity for f in result.factors} == factors
    for point in values(3):
        assert evaluate(product_of(result), point) == pytest.approx(evaluate(product, point), rel=1e-12, abs=1e-12)


def test_determinant_against_numpy():
    matrix = sympy.Matrix([[c1, -s1 * c2, a * s2], [s1 + b, c1 * c2, q3 * c3],
                           [0, s2 * a, sympy.cos(q2 + q3)]])
    ring = TrigRing.of(*matrix)
    det = ring.det([[ring.polynomial(matrix[r, c]) for c in range(3)] for r in range(3)])
    for point in values(3):
        numeric = np.array([[evaluate(e, point) for e in row] for row in matrix.tolist()])
        assert evaluate(ring.expression(det), point) == pytest.approx(np.linalg.det(numeric), rel=1e-12, abs=1e-12)


def test_half_angle_form():
    """N(t) / (1 + t^2)^k is the polynomial itself at t = tan(x/2)."""
    ring = TrigRing.of(a * c1 + s1 * c1 + b)
    half = ring.half_angle(ring.polynomial(a * c1 + s1 * c1 + b))
    assert half.degrees == {q1: 2}
    t = sympy.Symbol("_t[q1]", real=True)
    for point in values(3):
        x = point[q1]
        at = {t: math.tan(x / 2), a: point[a], b: point[b]}
        value = float(half.poly.as_expr().xreplace(at)) / (1 + math.tan(x / 2) ** 2) ** 2
        assert value == pytest.approx(point[a] * math.cos(x) + math.sin(x) * math.cos(x) + point[b])


def test_substitution_is_exact():
    ring = TrigRing.of(a * c1 + s1 * c2, q3 * c1)
    p = ring.polynomial(a * c1 + s1 * c2)
    assert ring.substitute(p, q1, sympy.pi / 2) == ring.polynomial(c2)
    assert not ring.substitutable(q1, sympy.pi / 3)  # cos = 1/2, sin = sqrt(3)/2: not rational


def test_roots_solve_their_equation():
    for expr, variable in ((a * c1 + b * s1 - 1, q1), (c2 ** 2 - sympy.Rational(1, 4), q2), (q3**2 - a * q3 - b, q3)):
        roots = solve_for(expr, variable)
        assert roots
        for point in values(2):
            for root in roots:
                at = dict(point)
                at[variable] = evaluate(root, point)
                assert abs(evaluate(expr, at)) < 1e-12
    assert solve_for(2 + c1, q1) == []


def test_factoring_over_the_square_roots():
    """Coefficients in QQ(sqrt 2, sqrt 3): three factors, their product the polynomial."""
    product = sympy.cos(q1 + sympy.pi / 4) * sympy.sin(q2) * (a + sympy.sqrt(3))
    result = factor_trig(sympy.expand(sympy.expand_trig(product)))
    assert len(result.factors) == 3
    assert {frozenset(f.expr.free_symbols) for f in result.factors} == {frozenset({a}), frozenset({q1}), frozenset({q2})}
    for point in values(3):
        assert evaluate(product_of(result), point) == pytest.approx(evaluate(product, point), rel=1e-12)


def test_a_ring_of_given_angles_refuses_another():
    """inverse kinematics' ring: the joint angles only; a symbolic twist is not one of them."""
    with pytest.raises(ValueError):
        TrigRing.of(c1 * sympy.cos(a), angles=(q1,))
    ring = TrigRing.of(c1 * b, angles=(q1, q2))
    assert ring.gens[:4] == tuple(sympy.Symbol(f"_{f}[{q}]", real=True) for q in ("q1", "q2") for f in "cs")
    assert ring.poly(ring.polynomial(c1 * b)).as_expr() == sympy.Symbol("_c[q1]", real=True) * b
