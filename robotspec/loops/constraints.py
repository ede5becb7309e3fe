"""The loop equations h(q) = 0 of a closed chain, their Jacobian and its time derivative.

Each loop joint joins frame A = H_0^link O_A to frame B = H_0^to O_B (robotspec.spec.loops).
With p_A, p_B their origins and R_A, R_B their rotations in the world frame, its rows are

    position (every type but prismatic)  p_A - p_B                                   3 rows
    revolute   u_B . (R_A v_1), u_B . (R_A v_2)     u_B = R_B u, v_1 v_2 normal to u   2 rows
    universal  (R_A u) . (R_B v)                                                       1 row
    prismatic  vee(R_A^T R_B - R_B^T R_A) / 2, (p_B - p_A) . (R_A v_k), k = 1, 2       5 rows
    fixed      position and vee(R_A^T R_B - R_B^T R_A) / 2                             6 rows

so that h = 0 exactly when the joint is assembled (the orientation rows vanish at
R_A^T R_B = I; robotspec.loops.assembly refuses their half-turn roots). The Jacobian
J = dh/dq is exact (sympy's derivative of h); gamma(q, qd) = (d/dq (J qd)) qd is the
velocity product term of the acceleration constraint J qdd + gamma = 0.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import sympy

from robotspec.compile.numeric import Kernel, compile_kernel
from robotspec.kinematics.forward import ForwardKinematics, forward_kinematics, geometric_jacobian
from robotspec.spec.errors import RobotspecError
from robotspec.spec.loader import RobotSpec
from robotspec.spec.loops import LoopJoint


@dataclass(frozen=True)
class Row:
    """One loop equation: the joint it belongs to and what it holds (x, y, z, align, ...)."""

    joint: str
    what: str

    def __str__(self) -> str:
        return f"{self.joint}.{self.what}"


def _normals(u) -> tuple[sympy.Matrix, sympy.Matrix]:
    """Two unit vectors normal to the unit vector u and to each other (constant, exact when u is)."""
    u = sympy.Matrix(u)
    numeric = [abs(float(sympy.N(x))) if x.is_number else 0.0 for x in u]
    helper = sympy.Matrix([1, 0, 0]) if numeric[0] <= 0.9 else sympy.Matrix([0, 1, 0])
    v1 = u.cross(helper)
    v1 = v1 / sympy.sqrt(sympy.simplify(v1.dot(v1)))
    return v1.applyfunc(sympy.simplify), u.cross(v1).applyfunc(sympy.simplify)


def _vee_antisymmetric(M: sympy.Matrix) -> list:
    """vee((M - M^T) / 2): the axis times sin(angle) of the rotation M."""
    return [(M[2, 1] - M[1, 2]) / 2, (M[0, 2] - M[2, 0]) / 2, (M[1, 0] - M[0, 1]) / 2]


def joint_rows(fk: ForwardKinematics, joint: LoopJoint) -> list[tuple[Row, sympy.Expr]]:
    """The equations of one loop joint, as (Row, expression) pairs (the table in the module docstring)."""
    A = fk.frame(joint.link) * joint.origin
    B = fk.frame(joint.to) * joint.to_origin
    pA, pB, RA, RB = A[:3, 3], B[:3, 3], A[:3, :3], B[:3, :3]
    rows = []
    if joint.joint != "prismatic":
        rows += [(Row(joint.name, axis), pA[k] - pB[k]) for k, axis in enumerate("xyz")]
    if joint.joint == "revolute":
        uB = RB * sympy.Matrix(joint.axis)
        v1, v2 = _normals(joint.axis)
        rows += [(Row(joint.name, "align1"), uB.dot(RA * v1)), (Row(joint.name, "align2"), uB.dot(RA * v2))]
    elif joint.joint == "universal":
        rows.append((Row(joint.name, "cross"), (RA * sympy.Matrix(joint.axis)).dot(RB * sympy.Matrix(joint.axis2))))
    if joint.joint in ("prismatic", "fixed"):
        rows += [(Row(joint.name, f"r{axis}"), entry)
                 for axis, entry in zip("xyz", _vee_antisymmetric(RA.T * RB))]
    if joint.joint == "prismatic":
        v1, v2 = _normals(joint.axis)
        gap = pB - pA
        rows += [(Row(joint.name, "slide1"), gap.dot(RA * v1)), (Row(joint.name, "slide2"), gap.dot(RA * v2))]
    return [(row, sympy.expand(expr)) for row, expr in rows]


def joint_sense(fk: ForwardKinematics, joint: LoopJoint) -> sympy.Expr:
    """Positive at a true assembly, negative at the spurious roots of the orientation rows:
    u_A . u_B for a revolute joint (1 when assembled, -1 with the axes opposed), trace(R_A^T R_B) + 1
    for prismatic and fixed joints (4 when assembled, 0 at a half turn), 1 otherwise."""
    A = fk.frame(joint.link) * joint.origin
    B = fk.frame(joint.to) * joint.to_origin
    RA, RB = A[:3, :3], B[:3, :3]
    if joint.joint == "revolute":
        u = sympy.Matrix(joint.axis)
        return sympy.expand((RA * u).dot(RB * u))
    if joint.joint in ("prismatic", "fixed"):
        return sympy.expand((RA.T * RB).trace() + 1)
    return sympy.Integer(1)


@dataclass(frozen=True)
class LoopEquations:
    """h(q) of every loop joint (symbolic in the coordinates and parameters) and J = dh/dq.

    ``actuated`` and ``passive`` index the coordinates (spec order); ``J[:, actuated]`` is J_a,
    ``J[:, passive]`` J_p (before the choice of independent rows).
    """

    spec: RobotSpec
    fk: ForwardKinematics
    rows: tuple[Row, ...]
    h: sympy.ImmutableMatrix
    sense: sympy.ImmutableMatrix
    """joint_sense of each loop joint: positive where the joint is truly assembled."""

    @cached_property
    def J(self) -> sympy.ImmutableMatrix:
        return sympy.ImmutableMatrix(self.h.jacobian(sympy.Matrix(self.spec.coordinates)))

    @property
    def actuated(self) -> tuple[int, ...]:
        chosen = set(self.spec.loops.actuated)
        return tuple(i for i, q in enumerate(self.spec.coordinates) if q in chosen)

    @property
    def passive(self) -> tuple[int, ...]:
        chosen = set(self.spec.loops.actuated)
        return tuple(i for i, q in enumerate(self.spec.coordinates) if q not in chosen)


def loop_equations(spec: RobotSpec, values: Mapping | None = None) -> LoopEquations:
    """The loop equations of ``spec`` (which has loops), with ``values`` substituted when given."""
    if spec.loops is None:
        raise RobotspecError(f"{spec.path}: the spec has no loops")
    fk = forward_kinematics(spec, values)
    pairs = [pair for joint in spec.loops.joints for pair in joint_rows(fk, joint)]
    sense = [joint_sense(fk, joint) for joint in spec.loops.joints]
    if values:
        pairs = [(row, sympy.expand(expr.xreplace(dict(values)))) for row, expr in pairs]
        sense = [expr.xreplace(dict(values)) for expr in sense]
    return LoopEquations(spec, fk, tuple(row for row, _ in pairs), sympy.ImmutableMatrix([e for _, e in pairs]),
                         sympy.ImmutableMatrix(sense))


@dataclass(frozen=True)
class LoopKernel:
    """h, J and gamma compiled in floats for numbers of every parameter (robotspec.compile.numeric)."""

    equations: LoopEquations
    kernel: Kernel
    gamma_kernel: Kernel | None

    def residual(self, q) -> np.ndarray:
        return self.kernel(np.atleast_2d(q))["h"][0, :, 0]

    def jacobian(self, q) -> np.ndarray:
        return self.kernel(np.atleast_2d(q))["J"][0]

    def end_effector(self, q) -> tuple[np.ndarray, np.ndarray]:
        """(H_0^e 4 x 4, the geometric Jacobian [J_v; J_omega] 6 x n) of the end effector at q, as a tree."""
        out = self.kernel(np.atleast_2d(q))
        return out["H"][0], out["Jx"][0]

    def assembled(self, q) -> bool:
        """Every loop joint's sense positive at q (not a spurious root of the orientation rows)."""
        return bool(np.all(self.kernel(np.atleast_2d(q))["sense"][0, :, 0] > 0.5))

    def gamma(self, q, qd) -> np.ndarray:
        """(d/dq (J qd)) qd: J qdd + gamma = 0 along every motion that keeps h = 0."""
        if self.gamma_kernel is None:
            raise RobotspecError("the loop kernel was compiled without gamma")
        return self.gamma_kernel(np.atleast_2d(np.concatenate([q, qd])))["gamma"][0, :, 0]


def velocity_product(equations: LoopEquations) -> tuple[sympy.ImmutableMatrix, tuple[sympy.Symbol, ...]]:
    """(gamma, the rate symbols qd_i): gamma = sum_k d(J qd)/dq_k qd_k, exact."""
    rates = tuple(sympy.Symbol(f"{q.name}_dot", real=True) for q in equations.spec.coordinates)
    Jqd = equations.J * sympy.Matrix(rates)
    gamma = sum((Jqd.diff(q) * r for q, r in zip(equations.spec.coordinates, rates)),
                sympy.zeros(len(equations.rows), 1))
    return sympy.ImmutableMatrix(gamma.applyfunc(sympy.expand)), rates


def loop_kernel(spec: RobotSpec, values: Mapping, with_gamma: bool = False) -> LoopKernel:
    """Compile h and J (and gamma) of ``spec``'s loops with the parameters' ``values`` (numbers)."""
    numbers = {symbol: value for symbol, value in values.items() if symbol not in set(spec.coordinates)}
    equations = loop_equations(spec, numbers)
    kernel = compile_kernel({"h": equations.h, "J": equations.J, "sense": equations.sense,
                             "H": equations.fk.end_effector,
                             "Jx": geometric_jacobian(equations.fk, simplify=False)}, spec.coordinates)
    gamma_kernel = None
    if with_gamma:
        gamma, rates = velocity_product(equations)
        gamma_kernel = compile_kernel({"gamma": gamma}, (*spec.coordinates, *rates))
    return LoopKernel(equations, kernel, gamma_kernel)
