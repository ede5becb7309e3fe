"""The direct singularity of a platform on legs, by the legs' lines (Plücker coordinates).

A chain fits when every loop joint is spherical (its three position rows independent) and joins a
leg to one common link P, the platform; each leg's own passive coordinates (the columns of J_p that
only its rows touch) are two revolutes whose axes pass through one point c_g fixed in the base (a
universal joint at the base: the U of a UPS leg); and the coordinates the legs share are the six
of P's chain (X, six of them for six legs). Then, with P_g the platform's point of leg g and o the
platform's origin (world frame),

    det J_p = s * prod_g kappa_g * det J_P[:, X] * det L        on h = 0, where

    kappa_g = det(a_1, a_2, P_g - c_g)      a_1, a_2 the leg's two pivot axes (in column order)
    J_P[:, X]                               the platform's geometric Jacobian [v_o; omega] over X
    L = [P_g - c_g, (P_g - o) x (P_g - c_g)]_g   (6 x 6: row g the Plücker line of leg g,
                                                  direction and moment about o, scaled by its length)

and s = +/-1. Derivation: robotspec.loops.determinant's leg rule gives det J_p = sigma det
[n_g^T B_g]_g with n_g = t_1 x t_2 the cross product of the leg's two columns. A revolute about
a_k through c moves the leg's point p by t_k = a_k x r (r = p - c, up to the loop joint's sign
eps_g), and (a_1 x r) x (a_2 x r) = det(a_1, a_2, r) r, so n_g = kappa_g r. The shared block is
B_g = -eps_g dP_g/dX = -eps_g [I, -[P_g - o]x] J_P[:, X], and r . (w x m) = w . (m x r), so row g
is -eps_g kappa_g L_g J_P[:, X] and det [rows] = prod_g (-eps_g kappa_g) det L det J_P[:, X]
(eps_g = +1 when the platform is the loop joint's ``to`` side, -1 when it is its ``link``). On
h = 0 the leg's point is P_g, which puts L in the platform's coordinates alone. The identity
n_g = kappa_g r is checked numerically (random points) before it is used; a chain that does not
fit keeps the general route.

kappa_g vanishes where the leg's universal joint locks (its axes and the leg coplanar) or the leg
has zero length; det J_P[:, X] where the platform's coordinates are singular (Euler angles' gimbal
lock: a singularity of the coordinates, not of the mechanism); det L where the six lines are
linearly dependent (Merlet, Parallel Robots, ch. 6), which for six lines in general position does
not factor: it is kept whole and named. Its degree in the platform's slide coordinates at a fixed
orientation (a cubic, for a Gough-Stewart platform) is found by interpolation at 50 digits.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import mpmath
import numpy as np
import sympy

from robotspec.compile.numeric import compile_kernel
from robotspec.kinematics.forward import geometric_jacobian, pythagoras
from robotspec.loops.constraints import LoopEquations
from robotspec.loops.determinant import leg_normal, leg_split, structured_det

IDENTITY = 1e-9
"""n_g = kappa_g r must hold to this (relative to |n_g|) at every random point for a chain to fit."""
SAMPLES = 4
DEGREE_DIGITS = 50
DEGREE_ZERO = 1e-30
"""An interpolated coefficient below this fraction of the largest is zero (the values carry 50 digits)."""


@dataclass(frozen=True)
class LegLines:
    """det J_p = sign * prod(kappa) * platform_det * det(matrix) on h = 0 (module docstring).

    ``legs`` names the loop joints in row order, ``pivots`` their base points c_g, ``kappa`` their
    factors, ``platform`` P's link index and ``coordinates`` X; ``degree`` is det L's total degree in
    X's slide coordinates at a fixed orientation (None when an entry of L is not linear in them).
    """

    platform: int
    legs: tuple[str, ...]
    coordinates: tuple[sympy.Symbol, ...]
    sign: int
    kappa: tuple[sympy.Expr, ...]
    pivots: tuple[sympy.ImmutableMatrix, ...]
    platform_det: sympy.Expr
    matrix: sympy.ImmutableMatrix
    slides: tuple[sympy.Symbol, ...]
    degree: int | None


def _platform(spec, joints) -> int | None:
    """The link every loop joint meets (not the base), or None."""
    common = set.intersection(*({j.link, j.to} for j in joints)) - {0}
    return next(iter(common)) if len(common) == 1 else None


def leg_lines(equations: LoopEquations, values: Mapping, numbers: Mapping, rows: tuple[int, ...], Jp: sympy.Matrix,
              groups: list[list[int]]) -> LegLines | None:
    """LegLines of the chain (module docstring) from its loop ``equations`` with the parameters' ``values`` in
    (exact numbers where the spec has them), the independent ``rows``, J_p over them and the rows' ``groups``
    (one per loop joint); ``numbers`` gives every parameter a float for the numeric steps. None when the chain
    does not fit."""
    spec, fk = equations.spec, equations.fk
    names = [equations.rows[rows[g[0]]].joint for g in groups]
    joints = [next(j for j in spec.loops.joints if j.name == name) for name in names]
    if len(joints) != 6 or any(j.joint != "spherical" or len(g) != 3 for j, g in zip(joints, groups)):
        return None
    platform = _platform(spec, joints)
    split = leg_split(Jp, groups) if platform is not None else None
    if split is None:
        return None
    passive = [spec.coordinates[i] for i in equations.passive]
    X = tuple(passive[c] for c in split.shared)
    chain = spec.chain(platform)
    if set(X) != {link.joint_value for link in chain if link.joint_value in set(passive)}:
        return None
    def point(expr) -> sympy.Matrix:
        return sympy.Matrix(expr).xreplace(values)
    origin = point(fk.frame(platform)[:3, 3])
    coordinates = set(spec.coordinates)
    kappa, pivots, lines, normals, radial = [], [], [], [], []
    for joint, g, own in zip(joints, groups, split.own):
        leg = joint.to if joint.link == platform else joint.link
        leg_point = point((fk.frame(leg) * (joint.to_origin if joint.link == platform else joint.origin))[:3, 3])
        platform_point = point((fk.frame(platform) * (joint.origin if joint.link == platform else joint.to_origin))[:3, 3])
        by_value = {link.joint_value: link for link in spec.chain(leg) if link.joint == "revolute"}
        links = [by_value.get(passive[c]) for c in own]
        if len(links) != 2 or None in links:
            return None
        (a1, o1), (a2, o2) = ((point(a), point(o)) for a, o in (fk.joint_axis(link) for link in links))
        c = o1 if links[0].index < links[1].index else o2
        if c.free_symbols & coordinates:
            return None
        r = leg_point - c
        kappa.append(pythagoras(sympy.Matrix.hstack(a1, a2, r).det()))
        normals.append(sympy.Matrix(leg_normal(Jp.extract(list(g), list(own)))))
        radial.append(kappa[-1] * r)
        line = platform_point - c
        moment = (platform_point - origin).cross(line)
        lines.append([sympy.expand(x) for x in (*line, *moment)])
        pivots.append(sympy.ImmutableMatrix(c))
    if not _identity_holds(spec, numbers, normals, radial):
        return None
    columns = [spec.coordinates.index(x) for x in X]
    JP = sympy.Matrix(geometric_jacobian(fk, platform, sympy.ImmutableMatrix(origin), simplify=False)).xreplace(values)[:, columns]
    platform_det = pythagoras(structured_det(JP, [[i] for i in range(6)]))
    eps = [1 if joint.link == platform else -1 for joint in joints]
    sign = split.sign * int(np.prod([-e for e in eps]))
    matrix = sympy.ImmutableMatrix(lines)
    slides = tuple(link.joint_value for link in chain if link.joint == "prismatic" and link.joint_value in set(X))
    return LegLines(platform, tuple(names), X, sign, tuple(kappa), tuple(pivots), platform_det, matrix, slides,
                    slide_degree(matrix.xreplace(dict(numbers)), X, slides))


def _identity_holds(spec, numbers: Mapping, normals, radial) -> bool:
    """n_g = kappa_g (p_g - c_g) for every leg at SAMPLES random configurations (IDENTITY, relative)."""
    kernel = compile_kernel({"n": sympy.Matrix.vstack(*normals), "r": sympy.Matrix.vstack(*radial)}, spec.coordinates,
                            numbers)
    points = np.random.default_rng(5).uniform(-1.5, 1.5, (SAMPLES, spec.n))
    out = kernel(points)
    scale = np.maximum(np.max(np.abs(out["n"]), axis=(1, 2)), 1e-300)
    return bool(np.all(np.max(np.abs(out["n"] - out["r"]), axis=(1, 2)) <= IDENTITY * scale))


def _linear_in(entry: sympy.Expr, slides) -> bool:
    """Every term of the expanded ``entry`` has degree at most one in the ``slides`` together."""
    return all(sum(int(power) for base, power in term.as_powers_dict().items() if base in slides) <= 1
               for term in sympy.Add.make_args(entry))


def slide_degree(matrix: sympy.ImmutableMatrix, X, slides) -> int | None:
    """The total degree of det ``matrix`` in the ``slides`` with X's other coordinates at fixed random values:
    its values at 50 digits along a random line in the slides' space, interpolated (the degree along a
    generic line is the total degree); None without slides or when an entry is not linear in them."""
    if not slides or not all(_linear_in(entry, set(slides)) for entry in matrix):
        return None
    rng = np.random.default_rng(7)
    point = {x: sympy.Rational(int(rng.integers(-900, 900)), 1000) for x in X}
    direction = {x: sympy.Rational(int(rng.integers(100, 900)), 1000) for x in slides}
    size = matrix.rows

    def entries_at(node: int) -> mpmath.matrix:
        """matrix at point + node * direction (exact rationals substituted, then DEGREE_DIGITS digits)."""
        at = {x: point[x] + node * direction.get(x, 0) for x in X}
        return mpmath.matrix([[mpmath.mpf(str(sympy.N(matrix[i, j].xreplace(at), DEGREE_DIGITS)))
                               for j in range(matrix.cols)] for i in range(matrix.rows)])

    with mpmath.workdps(DEGREE_DIGITS):
        nodes = [mpmath.mpf(k) for k in range(size + 1)]
        values = [mpmath.det(entries_at(k)) for k in range(size + 1)]
        coefficients = mpmath.lu_solve(mpmath.matrix([[node ** k for k in range(size + 1)] for node in nodes]),
                                       mpmath.matrix(values))
        largest = max(abs(c) for c in coefficients)
        if largest == 0:
            return 0
        return max(k for k in range(size + 1) if abs(coefficients[k]) > DEGREE_ZERO * largest)
