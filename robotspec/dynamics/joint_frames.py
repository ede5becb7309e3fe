"""Joint frames: the robot recast on its joint axes, the common frame of every recursion.

Symbolic recursive Newton-Euler: tau(q, qd, qdd), g(q) and M(q) as straight-line programs.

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
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
import sympy

from robotspec.kinematics.model import FIXED, ROTATION, TRANSLATION, Factor, joint_factor, joint_factors, moves
from robotspec.spec.errors import RobotspecError
from robotspec.spec.expr import as_sympy
from robotspec.spec.loader import Friction, RobotSpec

INERTIAL_NAMES = ("XX", "XY", "XZ", "YY", "YZ", "ZZ", "MX", "MY", "MZ", "M")
UPPER_TRIANGLE = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))


def parents_first(frames: Sequence) -> list:
    """Parents before children (joint frames or links: anything with ``index`` and ``parent``)."""
    done, order = {0}, []
    pending = list(frames)
    while pending:
        ready = [f for f in pending if f.parent in done]
        order += ready
        done |= {f.index for f in ready}
        pending = [f for f in pending if f.index not in done]
    return order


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
    with the inertia about the centre of mass (Craig's form).
    ``carry`` is the constant transform C (R rows, P) from the link's own frame
    (where the spec gives com and inertia) to this joint frame, x_joint = R x_link + P,
    or None for the identity or a frame that carries no body.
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


def rx_rotation(alpha) -> sympy.Matrix:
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
    for link in parents_first(spec.links):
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
    centroid = (mass, *com, *(inertia[i, k] for i, k in UPPER_TRIANGLE))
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


def fixed_entries(frame: JointFrame) -> tuple:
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
