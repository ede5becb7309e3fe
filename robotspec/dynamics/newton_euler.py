"""Symbolic recursive Newton-Euler: tau(q, qd, qdd), g(q) and M(q) as straight-line programs.

The robot is first recast in joint frames (Craig's modified DH, Khalil's
notation), from the factors of robotspec.kinematics.model: each moving factor
becomes a joint frame on its axis (its z axis), reached from the previous joint
frame by ``F Rx(alpha) Tx(a) Rz(theta) Tz(d)``, where ``F`` is a fixed
transform (identity for DH rows) and the constant factors along the moving axis
join theta or d. A standard-DH chain (Spong) becomes one by regrouping
``A_1 A_2 ... = Rz Tz [Tx(a_1) Rx(alpha_1) Rz Tz] ...``: link j's joint frame takes
its parent's (a, alpha), and the link's centre of mass and inertia are carried
from its own frame into the joint frame through the constant factors left after
the last motion (``Tx(a_j) Rx(alpha_j)``). A link with several moving factors (a
coordinate in a or alpha) gets a massless joint frame for each but the last; a
general joint's axis u is turned onto z by a constant rotation, and its joint frame
is turned about and shifted along that axis so that its x axis lies on the common
normal to its first child's axis (:func:`normal_step`, Craig sec. 3.4); the child's
fixed transform is then a modified DH step (:func:`_craig_form`), so a URDF's
recursion costs what its DH table's does (the UR5: M 154, tau 290 operations
either way).

Each body is described by Khalil's ten standard inertial parameters about the
frame origin, linear in the dynamics: the inertia tensor J (XX XY XZ YY YZ ZZ),
the first moments MS = m c (MX MY MZ) and the mass M.

Inverse dynamics (Khalil & Dombre, "Modeling, Identification and Control of
Robots", sec. 9.5, eqs. 9.88-9.92; Craig, "Introduction to Robotics", sec. 6.5,
eqs. 6.45-6.53 in origin form), with ^jR_p the rotation from parent to child,
sigma = 1 for a prismatic joint and qd_j, qdd_j the joint rates::

    w_j   = ^jR_p w_p + (1 - sigma) qd_j z
    dw_j  = ^jR_p dw_p + (1 - sigma) (qdd_j z + (^jR_p w_p) x qd_j z)
    dv_j  = ^jR_p (dv_p + U_p ^pP_j) + sigma (qdd_j z + 2 (^jR_p w_p) x qd_j z)
    U_j   = S(dw_j) + S(w_j) S(w_j)
    F_j   = M_j dv_j + U_j MS_j
    N_j   = J_j dw_j + w_j x (J_j w_j) + MS_j x dv_j
    f_j   = F_j + sum_c ^jR_c f_c
    n_j   = N_j + sum_c (^jR_c n_c + ^jP_c x ^jR_c f_c)
    tau_j = n_j . z  (revolute),  f_j . z  (prismatic)

with dv_0 = -g (gravity as a base acceleration) and w_0 = dw_0 = 0. g(q), the
gravity forces dV_gravity/dq, is the same recursion with qd = qdd = 0. M(q) comes from the composite rigid body
algorithm (Khalil & Dombre sec. 9.4; Featherstone, "Rigid Body Dynamics
Algorithms", sec. 6.2): composite parameters are carried from child to parent
(``J' = R J R^T + M (|P|^2 1 - P P^T) + 2 (P.s) 1 - P s^T - s P^T``, ``MS' = s + M P``,
``s = R MS``), M_jj is ZZ (revolute) or M (prismatic) of the composite j, and the
composite's unit-acceleration wrench, carried toward the base, gives M_kj.

The recursions are *customized* (Khalil & Kleinfinger 1987): every vector or
matrix entry is built as an expression in which exact zeros and ones fold away,
and every entry that is not a number or a single symbol becomes a named
intermediate; equal intermediates are shared (hash-consed), so unused products
never appear and each common subexpression is computed once. Optionally the
inertial parameters are first regrouped into base parameters (Khalil & Dombre
sec. 14.5): for a revolute joint j the part ``J = diag(YY, YY, 0), MS = (0, 0, MZ),
M`` of link j, symmetric about axis j, moves into the parent link; for a prismatic
joint the whole inertia tensor does; parameters whose regressor column vanishes
at random samples are then dropped.

Joint values may be affine in the coordinates (``theta: q2 - q1``): joint rates
are ``B qd`` and the generalized forces ``B^T tau``. Link trees are supported.
Joint springs, point springs, viscous damping, friction and motor inertia add their terms
to tau (as in robotspec.dynamics.lagrange: D qdd + C qd + g + terms = tau): ``r^2 Jm qdd_j``
(also in M), ``b qd_j`` and the friction force ``fv qd_j + fc sign(qd_j) + f0`` (the spec's
Friction.force) on joint j, and the springs' gradients of
``k/2 (deflection - rest)^2`` (deflection: the joint value minus its value at q = 0)
and ``k/2 |p - p0|^2``.
"""

from __future__ import annotations

import math
import random
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
import sympy

from robotspec.spec.expr import as_sympy
from robotspec.spec.errors import RobotspecError
from robotspec.kinematics.forward import forward_kinematics
from robotspec.kinematics.model import FIXED, ROTATION, TRANSLATION, Factor, joint_factor, joint_factors, moves
from robotspec.compile.straightline import Program
from robotspec.spec.loader import Friction, RobotSpec

INERTIAL_NAMES = ("XX", "XY", "XZ", "YY", "YZ", "ZZ", "MX", "MY", "MZ", "M")
OUTPUTS = ("tau", "g", "M")
_UPPER = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))


def velocity_symbols(spec: RobotSpec) -> tuple[sympy.Symbol, ...]:
    """The symbols of qd in coordinate order: q1' for q1 (a prime keeps them apart from spec names)."""
    return tuple(sympy.Symbol(f"{c.name}'") for c in spec.coordinates)


def acceleration_symbols(spec: RobotSpec) -> tuple[sympy.Symbol, ...]:
    """The symbols of qdd in coordinate order: q1''."""
    return tuple(sympy.Symbol(f"{c.name}''") for c in spec.coordinates)


@dataclass(frozen=True)
class JointFrame:
    """Joint frame ``index`` seen from its parent's: F Rx(alpha) Tx(a) Rz(theta) Tz(d).

    ``index`` is the link's index for the frame that carries the link's body,
    above the number of links for a massless frame of an earlier moving factor.
    ``fixed`` is F as (R rows, P), or None for the identity.

    ``rates[k]`` is d(joint value)/d(q_k), constant; ``body`` holds the ten
    inertial parameters (INERTIAL_NAMES) about the frame origin in frame axes;
    ``centroid`` the same body as (m, cx, cy, cz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz)
    with the inertia about the centre of mass (Craig's form). ``carry`` is the
    constant transform C (R rows, P) from the link's own frame (where the spec gives
    com and inertia) to this joint frame, x_joint = R x_link + P, or None for the
    identity or a frame that carries no body.
    """

    index: int
    parent: int
    prismatic: bool
    alpha: sympy.Expr
    a: sympy.Expr
    theta: sympy.Expr
    d: sympy.Expr
    rates: tuple[sympy.Expr, ...]
    body: tuple[sympy.Expr, ...]
    centroid: tuple[sympy.Expr, ...]
    motor: sympy.Expr
    damping: sympy.Expr
    spring: tuple[sympy.Expr, sympy.Expr] | None
    fixed: tuple | None = None
    friction: Friction | None = None
    carry: tuple | None = None

    @property
    def joint_value(self) -> sympy.Expr:
        return self.d if self.prismatic else self.theta


def _rx(alpha) -> sympy.Matrix:
    c, s = sympy.cos(alpha), sympy.sin(alpha)
    return sympy.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])


def origin_parameters(mass, com, inertia) -> tuple[sympy.Expr, ...]:
    """Khalil's ten parameters about the frame origin from m, c and the inertia about the COM.

    J = I_c + m (c.c 1 - c c^T) (parallel axes), MS = m c.
    """
    c = sympy.Matrix(com)
    J = sympy.Matrix(inertia) + mass * ((c.T * c)[0] * sympy.eye(3) - c * c.T)
    return (J[0, 0], J[0, 1], J[0, 2], J[1, 1], J[1, 2], J[2, 2],
            mass * c[0], mass * c[1], mass * c[2], mass)


def _z_to(u) -> sympy.Matrix:
    """A constant rotation taking e_z to the unit vector u (Rodrigues about e_z x u)."""
    u = sympy.Matrix(u)
    if list(u) == [0, 0, 1]:
        return sympy.eye(3)
    if list(u) == [0, 0, -1]:
        return sympy.diag(1, -1, -1)
    v = sympy.Matrix([-u[1], u[0], 0])
    skew = sympy.Matrix([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return (sympy.eye(3) + skew + skew * skew / (1 + u[2])).applyfunc(sympy.simplify)


def _along(factor: Factor, axis: int) -> bool:
    """A constant screw factor about/along local coordinate axis ``axis``."""
    return factor.kind != FIXED and factor.coordinate_axis == axis


def _product(factors) -> sympy.Matrix:
    product = sympy.eye(4)
    for factor in factors:
        product = product * factor.transform()
    return product


def _rotation_factor(matrix: sympy.Matrix) -> Factor:
    transform = sympy.eye(4)
    transform[:3, :3] = matrix
    return Factor(FIXED, "axis", matrix=sympy.ImmutableMatrix(transform))


CRAIG_TOLERANCE = 1e-12
"""How close a numeric fixed transform must come to Rx(alpha) Tx(a) Rz(theta) Tz(d) to be taken as one."""


def _quarter(angle: sympy.Expr) -> sympy.Expr:
    """A numeric angle within CRAIG_TOLERANCE of a multiple of pi/2 as that exact multiple."""
    k = round(float(angle) / (math.pi / 2))
    return k * sympy.pi / 2 if abs(float(angle) - k * math.pi / 2) < CRAIG_TOLERANCE else angle


def _craig_form(F: sympy.Matrix) -> tuple[sympy.Expr, sympy.Expr, sympy.Expr, sympy.Expr] | None:
    """(alpha, a, theta, d) with F = Rx(alpha) Tx(a) Rz(theta) Tz(d) (Craig eq. 3.6), for a numeric F, or None.

    That form has R = Rx(alpha) Rz(theta), so R[0, 2] = 0, alpha = atan2(-R[1, 2], R[2, 2]),
    theta = atan2(-R[0, 1], R[0, 0]), and P = (a, -sin(alpha) d, cos(alpha) d). A URDF origin
    between consecutive joints is often one (the UR5's shoulder: rpy (0, pi/2, 0), xyz on one
    axis); then the recursion uses the two-parameter step instead of a full fixed transform.
    Example: Tz(0.089) gives (0, 0, 0, 0.089).
    """
    if not all(entry.is_number for entry in F):
        return None
    R, P = F[:3, :3], F[:3, 3]
    exact = not F.has(sympy.Float)     # exact entries stay exact: no snapping, an exact check
    if (R[0, 2] != 0) if exact else abs(float(R[0, 2])) > CRAIG_TOLERANCE:
        return None
    alpha, theta = sympy.atan2(-R[1, 2], R[2, 2]), sympy.atan2(-R[0, 1], R[0, 0])
    if not exact:
        alpha, theta = _quarter(alpha), _quarter(theta)
    a = P[0]
    d = P[2] * sympy.cos(alpha) - P[1] * sympy.sin(alpha)
    step = _product([Factor(ROTATION, "alpha", (1, 0, 0), alpha), Factor(TRANSLATION, "a", (1, 0, 0), a),
                     Factor(ROTATION, "theta", (0, 0, 1), theta), Factor(TRANSLATION, "d", (0, 0, 1), d)])
    if exact:
        d = sympy.simplify(d)
        if any(sympy.simplify(x) != 0 for x in (step - F)):
            return None
    elif max(abs(float(x)) for x in (step - F)) > CRAIG_TOLERANCE:
        return None
    return alpha, a, theta, d


def _general_turn(link) -> sympy.Matrix:
    """The constant rotation that lays a general joint's joint frame z on its axis u."""
    return sympy.eye(3) if tuple(link.axis) == (0, 0, 1) else _z_to(link.axis)


def _number(value: float) -> sympy.Expr:
    """A float as 0 when within CRAIG_TOLERANCE of it, else a Float."""
    return sympy.Integer(0) if abs(value) < CRAIG_TOLERANCE else sympy.Float(value, 17)


def normal_step(spec: RobotSpec, link, values: Mapping, d: sympy.Expr) -> tuple[sympy.Expr, sympy.Expr]:
    """(phi, delta): the turn and shift along a general joint's own axis that put its joint frame's
    x axis on the common normal to its first child's axis (Craig sec. 3.4's frame placement), so
    the child's fixed transform becomes a modified DH step Rx(alpha) Tx(a) Rz(theta) Tz(d)
    (:func:`_craig_form`). (0, 0) where there is no general-joint child or a value is symbolic.

    The child's axis, at q = 0 in this joint frame: the line through p along v, the z axis of
    turn^T Origin_child turn_child. Parallel axes: x toward p, and delta = -d (the frame's own
    offset ``d`` along the axis moves on to the child, as DH's "d_i = 0 between parallel axes"
    does); otherwise x along the common normal, from its foot delta on z, or along z x v where
    the axes meet.
    """
    zero = sympy.Integer(0)
    child = next((c for c in spec.links if c.parent == link.index and c.origin is not None), None)
    if link.origin is None or child is None:
        return zero, zero
    turn, child_turn = sympy.eye(4), sympy.eye(4)
    turn[:3, :3], child_turn[:3, :3] = _general_turn(link).T, _general_turn(child)
    M = (turn * child.origin * child_turn).xreplace(values)
    if not all(x.is_number for x in M):
        return zero, zero
    p, v = (np.array([float(x) for x in M[:3, column]]) for column in (3, 2))
    if math.hypot(v[0], v[1]) < CRAIG_TOLERANCE:          # parallel (or collinear) axes
        normal, shift = np.array([p[0], p[1], 0.0]), -d if d.is_number else zero
    else:
        vz = v[2]
        delta = (p[2] - vz * v.dot(p)) / (1 - vz * vz)     # the foot on z of the common normal
        s = (vz * p[2] - v.dot(p)) / (1 - vz * vz)
        normal = p + s * v - np.array([0.0, 0.0, delta])
        if np.linalg.norm(normal) < CRAIG_TOLERANCE:      # the axes meet
            normal = np.cross([0.0, 0.0, 1.0], v)
        shift = _number(delta)
    if math.hypot(normal[0], normal[1]) < CRAIG_TOLERANCE:
        phi = zero
    else:
        phi = math.atan2(normal[1], normal[0])
        if abs(phi) > math.pi / 2 + CRAIG_TOLERANCE:   # the normal's other sense: the smaller turn
            phi -= math.copysign(math.pi, phi)
        phi = _quarter(sympy.Float(phi, 17))
    if not M.has(sympy.Float) and (phi.has(sympy.Float) or shift.has(sympy.Float)):
        return zero, zero       # exact geometry stays exact: no float turn or shift brought in
    return phi, shift


def joint_frames(spec: RobotSpec, values: Mapping | None = None) -> tuple[JointFrame, ...]:
    """The spec's links as joint frames, with ``values`` substituted; see the module docstring.

    Raises RobotspecError when a moving factor's value is not affine in the coordinates.
    """
    values = dict(values or {})
    coordinates = set(spec.coordinates)
    zero = sympy.Integer(0)
    frames = []
    carry: dict[int, list] = {0: []}   # constant factors from a link's last joint frame to its frame
    frame_of: dict[int, int] = {0: 0}  # the joint frame a link's frame hangs on
    virtual = len(spec.links)
    for link in _order(spec.links):
        factors = joint_factors(spec, link)
        moving = [k for k, f in enumerate(factors) if moves(f, coordinates)]
        own = joint_factor(spec, link)
        pending = list(carry[link.parent])
        parent = frame_of[link.parent]
        k = 0
        while k < len(factors):
            factor = factors[k]
            if k not in moving:
                if factor.kind == FIXED or factor.value != 0:
                    pending.append(factor)
                k += 1
                continue
            position = k
            moving_with = factor.value.free_symbols
            rates = tuple(sympy.diff(factor.value, q) if q in moving_with else zero for q in spec.coordinates)
            if any(rate.free_symbols & coordinates for rate in rates):
                raise RobotspecError(f"link {link.index} ({link.name}): {factor.name} = {factor.value} is not affine "
                                     "in the coordinates; the Newton-Euler route needs constant + linear combination "
                                     "of them")
            post = []
            if factor.coordinate_axis != 2:
                turn = _z_to(factor.axis)
                pending.append(_rotation_factor(turn))
                post = [_rotation_factor(turn.T)]
            theta, d = zero, zero
            while pending and _along(pending[-1], 2):  # Rz, Tz commute with the motion about z
                last = pending.pop()
                theta, d = (theta + last.value, d) if last.kind == ROTATION else (theta, d + last.value)
            if factor.kind == ROTATION:
                theta = factor.value + theta
            else:
                d = factor.value + d
            k += 1
            while not post and k < len(factors) and k not in moving and _along(factors[k], 2):
                theta, d = (theta + factors[k].value, d) if factors[k].kind == ROTATION else (theta, d + factors[k].value)
                k += 1
            if all(_along(f, 0) for f in pending):  # Rx, Tx commute: alpha, a
                alpha = sum((f.value for f in pending if f.kind == ROTATION), zero)
                a = sum((f.value for f in pending if f.kind == TRANSLATION), zero)
                fixed = None
            else:
                alpha, a = zero, zero
                F = _product(pending)
                craig = _craig_form(F.xreplace(values) if values else F)
                if craig is not None:   # a general joint's origin that is already a modified DH step
                    alpha, a, theta0, d0 = craig
                    theta, d, fixed = theta + theta0, d + d0, None
                else:
                    fixed = (tuple(tuple(F[r, c] for c in range(3)) for r in range(3)),
                             tuple(F[r, 3] for r in range(3)))
            last = k > moving[-1]
            if last and link.origin is not None:
                phi, delta = normal_step(spec, link, values, d.xreplace(values))
                if phi != 0 or delta != 0:    # the joint frame turned and shifted along its own axis
                    theta, d = theta + phi, d + delta
                    post = [Factor(TRANSLATION, "normal", (0, 0, 1), -delta),
                            Factor(ROTATION, "normal", (0, 0, 1), -phi)] + post
            if last:
                index = link.index
                C = _product(post + [f for f in factors[k:] if f.kind == FIXED or f.value != 0])
                R = C[:3, :3]
                com = R * sympy.Matrix(link.com) + C[:3, 3]
                inertia = R * sympy.Matrix(link.inertia) * R.T
                mass = link.mass
                to_joint = None if C == sympy.eye(4) else (tuple(tuple(R[r, c] for c in range(3)) for r in range(3)),
                                                         tuple(C[r, 3] for r in range(3)))
            else:
                virtual += 1
                index, mass = virtual, zero
                com, inertia, to_joint = sympy.zeros(3, 1), sympy.zeros(3, 3), None
            frames.append(replace(_frame(link, index, parent, factor, alpha, a, theta, d, rates, mass, com, inertia,
                                         fixed, own_joint=position == own, values=values),
                                  carry=_substituted_transform(to_joint, values)))
            parent = index
            pending = post
        carry[link.index] = pending
        frame_of[link.index] = link.index
    return tuple(frames)


def _frame(link, index, parent, factor, alpha, a, theta, d, rates, mass, com, inertia, fixed, own_joint, values):
    """One JointFrame; the link's motor, damping and spring go with its own joint factor."""
    zero = sympy.Integer(0)
    body = origin_parameters(mass, com, inertia)
    motor = link.motor.gear_ratio ** 2 * link.motor.inertia if link.motor and own_joint else zero
    spring = (link.spring.k, link.spring.rest) if link.spring and own_joint else None
    damping = link.damping if link.damping is not None and own_joint else zero
    friction = link.friction if own_joint else None
    centroid = (mass, *com, *(inertia[i, k] for i, k in _UPPER))
    frame = JointFrame(index, parent, factor.kind == TRANSLATION, alpha, a, theta, d, rates,
                       tuple(sympy.expand(e) for e in body), tuple(sympy.expand(e) for e in centroid), motor,
                       damping, spring, fixed, friction)
    return _substitute(frame, values) if values else frame


def _substituted_transform(transform, values: Mapping):
    """A (R rows, P) transform with ``values`` substituted (None stays None)."""
    if transform is None or not values:
        return transform
    return (tuple(tuple(as_sympy(x).subs(values) for x in row) for row in transform[0]),
            tuple(as_sympy(x).subs(values) for x in transform[1]))


def _substitute(frame: JointFrame, values: Mapping) -> JointFrame:
    def sub(e):
        return as_sympy(e).subs(values)
    spring = (sub(frame.spring[0]), sub(frame.spring[1])) if frame.spring else None
    fixed = _substituted_transform(frame.fixed, values)
    friction = frame.friction
    if friction is not None:
        friction = Friction(*(None if x is None else sub(x) for x in
                              (friction.viscous, friction.coulomb, friction.offset, friction.smooth)))
    return replace(frame, friction=friction, alpha=sub(frame.alpha), a=sub(frame.a), theta=sub(frame.theta), d=sub(frame.d),
                   rates=tuple(sub(r) for r in frame.rates), body=tuple(sub(e) for e in frame.body),
                   centroid=tuple(sub(e) for e in frame.centroid),
                   motor=sub(frame.motor), damping=sub(frame.damping), spring=spring, fixed=fixed)


def base_gravity(spec: RobotSpec, values: Mapping | None = None) -> tuple[sympy.Expr, ...]:
    """Gravity in frame 0 (the base transform's frame): R_base^T g."""
    g = spec.base[:3, :3].T * sympy.Matrix(spec.gravity)
    return tuple(as_sympy(e).subs(values) if values else e for e in g)


# ----------------------------------------------------------------------------
# arithmetic: symbolic (customized, named intermediates) or plain floats


class Symbolic:
    """Builds straight-line code: each non-trivial entry becomes a shared named intermediate."""

    def __init__(self, prefix: str = "t", name_all: bool = True):
        self.prefix = prefix
        self.name_all = name_all
        self.assignments: list[tuple[sympy.Symbol, sympy.Expr]] = []
        self._names: dict[sympy.Expr, sympy.Symbol] = {}

    def let(self, expr):
        expr = as_sympy(expr)
        if not self.name_all or expr.is_Atom or (-expr).is_Atom:
            return expr
        if expr in self._names:
            return self._names[expr]
        negated = -expr
        if negated in self._names:
            return -self._names[negated]
        symbol = sympy.Symbol(f"{self.prefix}{len(self.assignments)}")
        self.assignments.append((symbol, expr))
        self._names[expr] = symbol
        return symbol

    def cos(self, x):
        return self.let(sympy.cos(x))

    def sin(self, x):
        return self.let(sympy.sin(x))

    def sign(self, x):
        return self.let(sympy.sign(x))

    def tanh(self, x):
        return self.let(sympy.tanh(x))

    @staticmethod
    def is_number(x) -> bool:
        return as_sympy(x).is_number


class Numeric:
    """The same recursions on floats (for the regressor tests of base-parameter grouping)."""

    @staticmethod
    def let(x):
        return x

    cos = staticmethod(math.cos)
    sin = staticmethod(math.sin)
    tanh = staticmethod(math.tanh)

    @staticmethod
    def sign(x) -> float:
        return float((x > 0) - (x < 0))

    @staticmethod
    def is_number(x) -> bool:
        return True


# ----------------------------------------------------------------------------
# small vector algebra on 3-lists through a builder


def _cross(b, u, v):
    return [b.let(u[1] * v[2] - u[2] * v[1]), b.let(u[2] * v[0] - u[0] * v[2]), b.let(u[0] * v[1] - u[1] * v[0])]


def _add(b, *vectors):
    return [b.let(sum(v[i] for v in vectors)) for i in range(3)]


def _matvec(b, m, v):
    return [b.let(sum(m[i][k] * v[k] for k in range(3))) for i in range(3)]


def _symmetric(body):
    xx, xy, xz, yy, yz, zz = body[:6]
    return [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]


class _Joint:
    """Trig of one joint frame's rotation ^pR_j = R_F Rx(alpha) Rz(theta), through a builder."""

    def __init__(self, b, frame: JointFrame):
        self.b = b
        theta, alpha = frame.theta, frame.alpha
        self.ct, self.st = b.cos(theta), b.sin(theta)
        self.ca, self.sa = b.cos(alpha), b.sin(alpha)
        self.a, self.d = frame.a, frame.d
        self.fixed = frame.fixed

    def to_child(self, v):
        """^jR_p v = Rz(theta)^T Rx(alpha)^T R_F^T v."""
        b, ca, sa, ct, st = self.b, self.ca, self.sa, self.ct, self.st
        if self.fixed is not None:
            v = _matvec(b, [list(row) for row in zip(*self.fixed[0])], v)
        w = [v[0], b.let(ca * v[1] + sa * v[2]), b.let(ca * v[2] - sa * v[1])]
        return [b.let(ct * w[0] + st * w[1]), b.let(ct * w[1] - st * w[0]), w[2]]

    def to_parent(self, v):
        """^pR_j v = R_F Rx(alpha) Rz(theta) v."""
        b, ca, sa, ct, st = self.b, self.ca, self.sa, self.ct, self.st
        w = [b.let(ct * v[0] - st * v[1]), b.let(st * v[0] + ct * v[1]), v[2]]
        w = [w[0], b.let(ca * w[1] - sa * w[2]), b.let(sa * w[1] + ca * w[2])]
        return w if self.fixed is None else _matvec(b, self.fixed[0], w)

    def origin(self):
        """^pP_j = P_F + R_F Rx(alpha) [a, 0, d]."""
        b = self.b
        P = [b.let(self.a), b.let(-self.sa * self.d), b.let(self.ca * self.d)]
        if self.fixed is None:
            return P
        return _add(b, self.fixed[1], _matvec(b, self.fixed[0], P))

    def rotate_tensor(self, J):
        """^pR_j J ^pR_j^T of a symmetric tensor: about z by theta, then about x by alpha, then R_F."""
        J = _rotate_plane(self.b, _rotate_plane(self.b, J, self.ct, self.st, (0, 1, 2)), self.ca, self.sa, (1, 2, 0))
        if self.fixed is None:
            return J
        b, R = self.b, self.fixed[0]
        RJ = [_matvec(b, [list(row) for row in zip(*J)], list(R[i])) for i in range(3)]  # rows of R J
        out = [[0] * 3 for _ in range(3)]
        for i in range(3):
            for k in range(i, 3):
                out[i][k] = out[k][i] = b.let(sum(RJ[i][t] * R[k][t] for t in range(3)))
        return out


def _rotate_plane(b, J, c, s, axes):
    """R J R^T for a rotation by (c, s) in the plane of axes (i, k), the third axis l fixed.

    Entries: J'_ii = J_ii - s^2 D - 2cs J_ik, J'_kk = J_kk + s^2 D + 2cs J_ik,
    J'_ik = cs D + (c^2 - s^2) J_ik with D = J_ii - J_kk; J'_il = c J_il - s J_kl,
    J'_kl = s J_il + c J_kl. With exact c, s the direct products fold instead.
    """
    i, k, l = axes
    out = [row[:] for row in J]
    if b.is_number(c) and b.is_number(s):
        ii = b.let(c * c * J[i][i] - 2 * c * s * J[i][k] + s * s * J[k][k])
        kk = b.let(s * s * J[i][i] + 2 * c * s * J[i][k] + c * c * J[k][k])
        ik = b.let(c * s * (J[i][i] - J[k][k]) + (c * c - s * s) * J[i][k])
    else:
        ss, cs = b.let(s * s), b.let(c * s)
        s2, c2 = b.let(2 * cs), b.let(1 - 2 * ss)
        diff = b.let(J[i][i] - J[k][k])
        shift = b.let(ss * diff + s2 * J[i][k])
        ii, kk = b.let(J[i][i] - shift), b.let(J[k][k] + shift)
        ik = b.let(cs * diff + c2 * J[i][k])
    il = b.let(c * J[i][l] - s * J[k][l])
    kl = b.let(s * J[i][l] + c * J[k][l])
    out[i][i], out[k][k] = ii, kk
    out[i][k] = out[k][i] = ik
    out[i][l] = out[l][i] = il
    out[k][l] = out[l][k] = kl
    return out


def _order(frames: Sequence) -> list:
    """Parents before children (joint frames or links: anything with ``index`` and ``parent``)."""
    done, order = {0}, []
    pending = list(frames)
    while pending:
        ready = [f for f in pending if f.parent in done]
        order += ready
        done |= {f.index for f in ready}
        pending = [f for f in pending if f.index not in done]
    return order


def _rates(b, frames, qd):
    return {f.index: b.let(sum(r * v for r, v in zip(f.rates, qd))) for f in frames}


# ----------------------------------------------------------------------------
# the recursions


def rnea(b, frames: Sequence[JointFrame], gravity, qd, qdd) -> list:
    """Joint-space forces tau_j (in link order) by the customized Newton-Euler recursion above."""
    order = _order(frames)
    joints = {f.index: _Joint(b, f) for f in order}
    rate, accel = _rates(b, frames, qd), _rates(b, frames, qdd)
    zero = [0, 0, 0]
    w, dw, dv = {0: zero}, {0: zero}, {0: [b.let(-g) for g in gravity]}
    force, moment = {}, {}
    for f in order:
        j, p, joint = f.index, f.parent, joints[f.index]
        w_in = joint.to_child(w[p])
        dw_in = joint.to_child(dw[p])
        dv[j] = joint.to_child(_add(b, dv[p], _u_times(b, w[p], dw[p], joint.origin())))
        qd_j, qdd_j = rate[j], accel[j]
        if f.prismatic:
            w[j], dw[j] = w_in, dw_in
            dv[j] = [b.let(dv[j][0] + 2 * w_in[1] * qd_j), b.let(dv[j][1] - 2 * w_in[0] * qd_j),
                     b.let(dv[j][2] + qdd_j)]
        else:
            w[j] = [w_in[0], w_in[1], b.let(w_in[2] + qd_j)]
            dw[j] = [b.let(dw_in[0] + w_in[1] * qd_j), b.let(dw_in[1] - w_in[0] * qd_j), b.let(dw_in[2] + qdd_j)]
        body = f.body
        J, ms, mass = _symmetric(body), body[6:9], body[9]
        u_ms = _u_times(b, w[j], dw[j], ms)
        force[j] = [b.let(mass * dv[j][i] + u_ms[i]) for i in range(3)]
        moment[j] = _add(b, _matvec(b, J, dw[j]), _cross(b, w[j], _matvec(b, J, w[j])), _cross(b, ms, dv[j]))
    tau = {}
    for f in reversed(order):
        j, p = f.index, f.parent
        tau[j] = force[j][2] if f.prismatic else moment[j][2]
        tau[j] = b.let(tau[j] + f.motor * accel[j] + f.damping * rate[j] + friction_force(b, f, rate[j]))
        if p:
            joint = joints[j]
            f_p = joint.to_parent(force[j])
            n_p = _add(b, joint.to_parent(moment[j]), _cross(b, joint.origin(), f_p))
            force[p] = _add(b, force[p], f_p)
            moment[p] = _add(b, moment[p], n_p)
    return [tau[f.index] for f in frames]


def friction_force(b, frame: JointFrame, rate):
    """The joint's friction force at joint rate ``rate`` (0 without friction), through builder ``b``."""
    if frame.friction is None:
        return 0
    return b.let(frame.friction.force(rate, b.sign, b.tanh))


def _u_times(b, w, dw, r):
    """U r = dw x r + w x (w x r) with U = S(dw) + S(w)^2 built entry by entry (Khalil eq. 9.90)."""
    if all(x == 0 for x in r):
        return [0, 0, 0]
    sq = [b.let(x * x) for x in w]
    p01, p02, p12 = b.let(w[0] * w[1]), b.let(w[0] * w[2]), b.let(w[1] * w[2])
    u = [[b.let(-(sq[1] + sq[2])), b.let(p01 - dw[2]), b.let(p02 + dw[1])],
         [b.let(p01 + dw[2]), b.let(-(sq[0] + sq[2])), b.let(p12 - dw[0])],
         [b.let(p02 - dw[1]), b.let(p12 + dw[0]), b.let(-(sq[0] + sq[1]))]]
    return _matvec(b, u, r)


def crba(b, frames: Sequence[JointFrame]) -> list[list]:
    """Joint-space inertia matrix by the composite rigid body algorithm (module docstring)."""
    order = _order(frames)
    joints = {f.index: _Joint(b, f) for f in order}
    composite = {f.index: list(f.body) for f in frames}
    for f in reversed(order):
        if f.parent:
            carried = _transfer(b, composite[f.index], joints[f.index])
            composite[f.parent] = [b.let(x + y) for x, y in zip(composite[f.parent], carried)]
    index = {f.index: k for k, f in enumerate(frames)}
    n = len(frames)
    M = [[0] * n for _ in range(n)]
    for f in frames:
        XX, XY, XZ, YY, YZ, ZZ, MX, MY, MZ, mass = composite[f.index]
        if f.prismatic:
            force, moment = [0, 0, mass], [MY, -MX, 0]
        else:
            force, moment = [-MY, MX, 0], [XZ, YZ, ZZ]
        k = index[f.index]
        M[k][k] = b.let((force if f.prismatic else moment)[2] + f.motor)
        child = f
        while child.parent:
            joint = joints[child.index]
            force = joint.to_parent(force)
            moment = _add(b, joint.to_parent(moment), _cross(b, joint.origin(), force))
            child = next(x for x in frames if x.index == child.parent)
            entry = force[2] if child.prismatic else moment[2]
            M[index[child.index]][k] = M[k][index[child.index]] = entry
    return M


def carry_to_joint_frame(b, body, alpha, a) -> list:
    """A body's ten parameters about standard-DH frame i, carried into joint frame i.

    Frame i sits at Tx(a_i) Rx(alpha_i) in joint frame i (module docstring), so
    this is the parallel-axis transfer of :func:`_transfer` with theta = d = 0.
    """
    zero = sympy.Integer(0)
    frame = JointFrame(0, 0, False, alpha, a, zero, zero, (), (), (), zero, zero, None)
    return _transfer(b, body, _Joint(b, frame))


def carry_body(b, body, carry) -> list:
    """A body's ten parameters about a link's own frame, carried into its joint frame through
    JointFrame.carry (R, P): the parallel-axis transfer of :func:`_transfer` (the identity for None)."""
    if carry is None:
        return list(body)
    zero = sympy.Integer(0)
    frame = JointFrame(0, 0, False, zero, zero, zero, zero, (), (), (), zero, zero, None, fixed=carry)
    return _transfer(b, body, _Joint(b, frame))


def _transfer(b, body, joint: _Joint):
    """A body's ten parameters carried from its frame into the parent frame (parallel axes)."""
    J = joint.rotate_tensor(_symmetric(body))
    s = joint.to_parent(list(body[6:9]))
    mass = body[9]
    P = joint.origin()
    pp = [[b.let(P[i] * P[k]) for k in range(3)] for i in range(3)]
    ps = [[b.let(P[i] * s[k] + P[k] * s[i]) for k in range(3)] for i in range(3)]

    def diagonal(i):
        k, l = [x for x in range(3) if x != i]
        return b.let(J[i][i] + mass * b.let(pp[k][k] + pp[l][l]) + ps[k][k] + ps[l][l])

    def off(i, k):
        return b.let(J[i][k] - mass * pp[i][k] - ps[i][k])

    # ps[i][i] is 2 P_i s_i: the diagonal terms 2 (P.s) - 2 P_i s_i
    out = [diagonal(0), off(0, 1), off(0, 2), diagonal(1), off(1, 2), diagonal(2)]
    out += [b.let(s[i] + mass * P[i]) for i in range(3)]
    return out + [mass]


# ----------------------------------------------------------------------------
# base parameters


def group_base_parameters(frames: Sequence[JointFrame]) -> tuple[JointFrame, ...]:
    """Regroup inertial parameters into the parents' (Khalil & Dombre sec. 14.5.3).

    Revolute joint j: the part diag(YY, YY, 0), (0, 0, MZ), M of link j is
    symmetric about axis j, so it moves with link j or with its parent alike;
    it is carried into the parent's frame (any theta) and dropped at the base.
    Prismatic joint j: link j turns with its parent, so its whole inertia tensor
    moves. The dynamics are unchanged; the parameters left are fewer.
    """
    b = Symbolic(name_all=False)
    bodies = {f.index: list(f.body) for f in frames}
    for f in reversed(_order(frames)):
        body = bodies[f.index]
        XX, XY, XZ, YY, YZ, ZZ, MX, MY, MZ, mass = body
        if f.prismatic:
            moved = [XX, XY, XZ, YY, YZ, ZZ, 0, 0, 0, 0]
            bodies[f.index] = [0] * 6 + [MX, MY, MZ, mass]
            frame = f
        else:
            moved = [YY, 0, 0, YY, 0, 0, 0, 0, MZ, mass]
            bodies[f.index] = [XX - YY, XY, XZ, 0, YZ, ZZ, MX, MY, 0, 0]
            frame = replace(f, theta=sympy.Integer(0))
        if f.parent:
            carried = _transfer(b, moved, _Joint(b, frame))
            bodies[f.parent] = [sympy.expand(x + y) for x, y in zip(bodies[f.parent], carried)]
    return tuple(replace(f, body=tuple(sympy.expand(e) for e in bodies[f.index])) for f in frames)


def drop_ineffective(frames: Sequence[JointFrame], gravity, coordinates, evaluate, samples: int = 3,
                     seed: int = 7) -> tuple[JointFrame, ...]:
    """Zero every inertial parameter whose regressor column of ``evaluate`` vanishes.

    The dynamics are linear in the parameters: with one parameter 1 and the
    others 0 (and motor inertia and damping left out), ``evaluate(Numeric,
    frames, gravity, qd, qdd)`` is its column. A
    column that is zero (|x| < 1e-10) at ``samples`` random configurations,
    rates and geometry values is identically zero (a nonzero trigonometric
    polynomial vanishes only on a set of measure zero).
    """
    rng = random.Random(seed)
    free = set().union(*(as_sympy(e).free_symbols for f in frames for e in
                         (f.alpha, f.a, f.theta, f.d, *f.rates, f.motor, f.damping, *fixed_entries(f))),
                       *(as_sympy(g).free_symbols for g in gravity))
    draws = []
    for _ in range(samples):
        point = {s: rng.uniform(0.3, 1.3) for s in sorted(free, key=str)}
        point.update({q: rng.uniform(-math.pi, math.pi) for q in coordinates})
        qd = [rng.uniform(-1, 1) for _ in coordinates]
        qdd = [rng.uniform(-1, 1) for _ in coordinates]
        draws.append((point, qd, qdd))
    effective = {f.index: [False] * 10 for f in frames}
    for point, qd, qdd in draws:
        numeric = [replace(numeric_geometry(f, point), motor=0.0, damping=0.0) for f in frames]
        g = [float(as_sympy(x).subs(point)) for x in gravity]
        for f in frames:
            for k in range(10):
                if effective[f.index][k] or f.body[k] == 0:
                    continue
                unit = [replace(x, body=tuple(float(x.index == f.index and i == k) for i in range(10)))
                        for x in numeric]
                column = evaluate(Numeric, unit, g, qd, qdd)
                values = [x for row in column for x in (row if isinstance(row, list) else [row])]
                effective[f.index][k] = max(abs(x) for x in values) > 1e-10
    return tuple(replace(f, body=tuple(e if effective[f.index][k] else sympy.Integer(0)
                                       for k, e in enumerate(f.body))) for f in frames)


def fixed_entries(frame: JointFrame) -> tuple:
    """The entries of a frame's fixed transform F: R row by row, then P (none for the identity)."""
    return () if frame.fixed is None else (*(x for row in frame.fixed[0] for x in row), *frame.fixed[1])


def numeric_geometry(frame: JointFrame, point: Mapping) -> JointFrame:
    """The joint frame with its geometry (alpha, a, theta, d, rates, the fixed transform) as floats
    at ``point`` (symbols to numbers); its inertial entries, motor and damping as they are."""
    def number(e):
        return float(sympy.N(as_sympy(e).xreplace(point), 17))
    fixed = None if frame.fixed is None else (tuple(tuple(number(x) for x in row) for row in frame.fixed[0]),
                                              tuple(number(x) for x in frame.fixed[1]))
    return replace(frame, alpha=number(frame.alpha), a=number(frame.a), theta=number(frame.theta),
                   d=number(frame.d), rates=tuple(number(r) for r in frame.rates), fixed=fixed)


# ----------------------------------------------------------------------------
# plain Newton-Euler (Craig's centre-of-mass form, no customization): the baseline


def craig_rnea(b, frames: Sequence[JointFrame], gravity, qd, qdd) -> list:
    """Craig's eqs. 6.45-6.53 with full rotation matrices and centre-of-mass parameters.

    Outward: w, dw as above; dv_j = R^T (dw_p x P + w_p x (w_p x P) + dv_p);
    dv_c = dw x P_c + w x (w x P_c) + dv; F = m dv_c; N = I_c dw + w x I_c w.
    Inward: f_j = F_j + sum_c R_c f_c; n_j = N_j + sum_c R_c n_c + P_c x F_j + sum_c P_c x R_c f_c.
    """
    order = _order(frames)
    rate, accel = _rates(b, frames, qd), _rates(b, frames, qdd)
    rotation, origin = {}, {}
    for f in order:
        R = _rx(f.alpha) * sympy.Matrix([[b.cos(f.theta), -b.sin(f.theta), 0], [b.sin(f.theta), b.cos(f.theta), 0],
                                         [0, 0, 1]])
        P = sympy.Matrix([f.a, -sympy.sin(f.alpha) * f.d, sympy.cos(f.alpha) * f.d])
        if f.fixed is not None:
            R, P = sympy.Matrix(f.fixed[0]) * R, sympy.Matrix(f.fixed[1]) + sympy.Matrix(f.fixed[0]) * P
        rotation[f.index] = [[R[i, k] for k in range(3)] for i in range(3)]
        origin[f.index] = list(P)
    zero = [0, 0, 0]
    w, dw, dv = {0: zero}, {0: zero}, {0: [-g for g in gravity]}
    force, moment = {}, {}
    for f in order:
        j, p = f.index, f.parent
        Rt = [list(row) for row in zip(*rotation[j])]
        P = origin[j]
        w_in, dw_in = _matvec(b, Rt, w[p]), _matvec(b, Rt, dw[p])
        dv[j] = _matvec(b, Rt, _add(b, _cross(b, dw[p], P), _cross(b, w[p], _cross(b, w[p], P)), dv[p]))
        zq = [0, 0, rate[j]]
        if f.prismatic:
            w[j], dw[j] = w_in, dw_in
            dv[j] = _add(b, dv[j], [0, 0, accel[j]], [2 * x for x in _cross(b, w_in, zq)])
        else:
            w[j] = _add(b, w_in, zq)
            dw[j] = _add(b, dw_in, _cross(b, w_in, zq), [0, 0, accel[j]])
        mass, com = f.centroid[0], f.centroid[1:4]
        inertia = _symmetric(f.centroid[4:])
        dv_c = _add(b, _cross(b, dw[j], com), _cross(b, w[j], _cross(b, w[j], com)), dv[j])
        force[j] = [mass * x for x in dv_c]
        moment[j] = _add(b, _matvec(b, inertia, dw[j]), _cross(b, w[j], _matvec(b, inertia, w[j])),
                         _cross(b, com, force[j]))
    tau = {}
    for f in reversed(order):
        j, p = f.index, f.parent
        tau[j] = (force[j] if f.prismatic else moment[j])[2] + f.motor * accel[j] + f.damping * rate[j] \
            + friction_force(b, f, rate[j])
        if p:
            f_p = _matvec(b, rotation[j], force[j])
            force[p] = _add(b, force[p], f_p)
            moment[p] = _add(b, moment[p], _matvec(b, rotation[j], moment[j]), _cross(b, origin[j], f_p))
    return [tau[f.index] for f in frames]


# ----------------------------------------------------------------------------
# springs and the coordinate map


def spring_forces(spec: RobotSpec, frames: Sequence[JointFrame], values: Mapping | None = None) -> list:
    """dV/dq of the joint springs k/2 (deflection - rest)^2 and the point springs k/2 |p - p0|^2.

    A joint's deflection is its joint value minus that value at q = 0 (the joint
    variable itself when theta = q + offset), as in robotspec.dynamics.lagrange.

    A point spring's ``point`` is in its link's frame, its ``anchor`` in the world
    frame (the frame of fk, base transform included).
    """
    potential = sympy.Integer(0)
    zero = {c: 0 for c in spec.coordinates}
    for f in frames:
        if f.spring:
            k, rest = f.spring
            deflection = f.joint_value - f.joint_value.subs(zero)
            potential += k / 2 * (deflection - rest) ** 2
    if spec.springs:
        fk = forward_kinematics(spec, values)
        for spring in spec.springs:
            point = fk.frames[spring.link - 1] * sympy.Matrix([*spring.point, 1])
            gap = point[:3, 0] - sympy.Matrix(spring.anchor)
            k = spring.k.subs(values) if values else spring.k
            potential += k / 2 * (gap.T * gap)[0]
    if values:
        potential = potential.subs(values)
    return [sympy.expand(sympy.diff(potential, q)) for q in spec.coordinates]


def generalized_forces(b, frames, joint_forces):
    """B^T tau: joint-space forces to generalized forces (B_jk = d q_j / d coordinate k)."""
    n = len(frames[0].rates) if frames else 0
    return [b.let(sum(f.rates[k] * t for f, t in zip(frames, joint_forces))) for k in range(n)]


def _generalized_matrix(b, frames, M):
    """B^T M B, symmetric by construction."""
    n = len(frames[0].rates) if frames else 0
    B = [[f.rates[k] for k in range(n)] for f in frames]
    if all(B[j][k] == (1 if j == k else 0) for j in range(len(frames)) for k in range(n)):
        return M
    BM = [[b.let(sum(B[j][r] * M[j][c] for j in range(len(frames)))) for c in range(len(frames))] for r in range(n)]
    out = [[0] * n for _ in range(n)]
    for r in range(n):
        for c in range(r, n):
            out[r][c] = out[c][r] = b.let(sum(BM[r][j] * B[j][c] for j in range(len(frames))))
    return out


# ----------------------------------------------------------------------------
# programs


def dynamics_program(spec: RobotSpec, values: Mapping | None = None, outputs: Sequence[str] = OUTPUTS,
                     base_parameters: bool = True, prefix: str = "t") -> Program:
    """tau(q, qd, qdd), g(q) and M(q) by the customized recursions, as one straight-line Program.

    ``values`` ({symbol: value}) is substituted first (baked parameters); the
    symbols left are the coordinates, velocity_symbols, acceleration_symbols and
    the spec's parameters. ``base_parameters`` regroups the inertial parameters
    first and drops, per output, those without effect on it.
    """
    frames = joint_frames(spec, values)
    gravity = base_gravity(spec, values)
    n = spec.n
    qd, qdd = velocity_symbols(spec), acceleration_symbols(spec)
    zeros = [0] * n
    routes = {
        "tau": lambda b, fr, g: rnea(b, fr, g, qd, qdd),
        "g": lambda b, fr, g: rnea(b, fr, g, zeros, zeros),
        "M": lambda b, fr, g: crba(b, fr),
    }
    numeric_routes = {
        "tau": lambda b, fr, g, v, a: rnea(b, fr, g, v, a),
        "g": lambda b, fr, g, v, a: rnea(b, fr, g, [0.0] * n, [0.0] * n),
        "M": lambda b, fr, g, v, a: crba(b, fr),
    }
    grouped = group_base_parameters(frames) if base_parameters else frames
    springs = spring_forces(spec, frames, values) if "tau" in outputs else None
    b = Symbolic(prefix)
    result = {}
    for name in outputs:
        if name not in routes:
            raise RobotspecError(f"unknown dynamics output '{name}'; expected one of {', '.join(OUTPUTS)}")
        used = drop_ineffective(grouped, gravity, spec.coordinates, numeric_routes[name]) if base_parameters \
            else grouped
        joint_space = routes[name](b, used, gravity)
        if name == "M":
            M = _generalized_matrix(b, frames, joint_space)
            result[name] = sympy.ImmutableMatrix(M)
        else:
            forces = generalized_forces(b, frames, joint_space)
            if name == "tau":
                forces = [b.let(x + s) for x, s in zip(forces, springs)]
            result[name] = sympy.ImmutableMatrix(forces)
    return Program(tuple(b.assignments), result)


def plain_program(spec: RobotSpec, values: Mapping | None = None, outputs: Sequence[str] = OUTPUTS) -> Program:
    """The baseline: Craig's plain Newton-Euler as expression trees, then one sympy CSE pass.

    tau = NE(q, qd, qdd); g = NE(q, 0, 0); column k of M = NE(q, 0, e_k) without gravity.
    """
    frames = joint_frames(spec, values)
    gravity = base_gravity(spec, values)
    n = spec.n
    qd, qdd = velocity_symbols(spec), acceleration_symbols(spec)
    b = Symbolic(name_all=False)
    zeros = [0] * n
    springs = spring_forces(spec, frames, values)
    entries = {}
    for name in outputs:
        if name == "tau":
            entries[name] = [x + s for x, s in zip(generalized_forces(b, frames, craig_rnea(b, frames, gravity, qd, qdd)),
                                                   springs)]
        elif name == "g":
            entries[name] = generalized_forces(b, frames, craig_rnea(b, frames, gravity, zeros, zeros))
        elif name == "M":
            columns = [generalized_forces(b, frames, craig_rnea(b, frames, [0, 0, 0], zeros,
                                                          [int(i == k) for i in range(n)])) for k in range(n)]
            entries[name] = [columns[c][r] for r in range(n) for c in range(n)]
        else:
            raise RobotspecError(f"unknown dynamics output '{name}'; expected one of {', '.join(OUTPUTS)}")
    flat = [e for name in outputs for e in entries[name]]
    replacements, reduced = sympy.cse(flat, symbols=sympy.numbered_symbols("p"), optimizations=None)
    result, at = {}, 0
    for name in outputs:
        size = len(entries[name])
        shape = (n, n) if name == "M" else (n, 1)
        result[name] = sympy.ImmutableMatrix(*shape, reduced[at:at + size])
        at += size
    return Program(tuple(replacements), result)
