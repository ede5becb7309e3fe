"""Recursive Newton-Euler and the composite-rigid-body algorithm on joint frames, customized.

The joint frames are robotspec.dynamics.joint_frames' (Craig's modified DH, Khalil's
notation); each body carries Khalil's ten standard inertial parameters about the frame origin.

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
from collections.abc import Mapping, Sequence
from dataclasses import replace

import sympy

from robotspec.dynamics.joint_frames import JointFrame, parents_first, rx_rotation
from robotspec.kinematics.forward import forward_kinematics
from robotspec.spec.expr import as_sympy
from robotspec.spec.loader import RobotSpec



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


def cross(b, u, v):
    return [b.let(u[1] * v[2] - u[2] * v[1]), b.let(u[2] * v[0] - u[0] * v[2]), b.let(u[0] * v[1] - u[1] * v[0])]


def add(b, *vectors):
    return [b.let(sum(v[i] for v in vectors)) for i in range(3)]


def matvec(b, m, v):
    return [b.let(sum(m[i][k] * v[k] for k in range(3))) for i in range(3)]


def _symmetric(body):
    xx, xy, xz, yy, yz, zz = body[:6]
    return [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]


class JointRotation:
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
            v = matvec(b, [list(row) for row in zip(*self.fixed[0])], v)
        w = [v[0], b.let(ca * v[1] + sa * v[2]), b.let(ca * v[2] - sa * v[1])]
        return [b.let(ct * w[0] + st * w[1]), b.let(ct * w[1] - st * w[0]), w[2]]

    def to_parent(self, v):
        """^pR_j v = R_F Rx(alpha) Rz(theta) v."""
        b, ca, sa, ct, st = self.b, self.ca, self.sa, self.ct, self.st
        w = [b.let(ct * v[0] - st * v[1]), b.let(st * v[0] + ct * v[1]), v[2]]
        w = [w[0], b.let(ca * w[1] - sa * w[2]), b.let(sa * w[1] + ca * w[2])]
        return w if self.fixed is None else matvec(b, self.fixed[0], w)

    def origin(self):
        """^pP_j = P_F + R_F Rx(alpha) [a, 0, d]."""
        b = self.b
        P = [b.let(self.a), b.let(-self.sa * self.d), b.let(self.ca * self.d)]
        if self.fixed is None:
            return P
        return add(b, self.fixed[1], matvec(b, self.fixed[0], P))

    def rotate_tensor(self, J):
        """^pR_j J ^pR_j^T of a symmetric tensor: about z by theta, then about x by alpha, then R_F."""
        J = _rotate_plane(self.b, _rotate_plane(self.b, J, self.ct, self.st, (0, 1, 2)), self.ca, self.sa, (1, 2, 0))
        if self.fixed is None:
            return J
        b, R = self.b, self.fixed[0]
        RJ = [matvec(b, [list(row) for row in zip(*J)], list(R[i])) for i in range(3)]  # rows of R J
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


def _rates(b, frames, qd):
    return {f.index: b.let(sum(r * v for r, v in zip(f.rates, qd))) for f in frames}


# ----------------------------------------------------------------------------
# the recursions


def rnea(b, frames: Sequence[JointFrame], gravity, qd, qdd) -> list:
    """Joint-space forces tau_j (in link order) by the customized Newton-Euler recursion above."""
    order = parents_first(frames)
    joints = {f.index: JointRotation(b, f) for f in order}
    rate, accel = _rates(b, frames, qd), _rates(b, frames, qdd)
    zero = [0, 0, 0]
    w, dw, dv = {0: zero}, {0: zero}, {0: [b.let(-g) for g in gravity]}
    force, moment = {}, {}
    for f in order:
        j, p, joint = f.index, f.parent, joints[f.index]
        w_in = joint.to_child(w[p])
        dw_in = joint.to_child(dw[p])
        dv[j] = joint.to_child(add(b, dv[p], _u_times(b, w[p], dw[p], joint.origin())))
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
        moment[j] = add(b, matvec(b, J, dw[j]), cross(b, w[j], matvec(b, J, w[j])), cross(b, ms, dv[j]))
    tau = {}
    for f in reversed(order):
        j, p = f.index, f.parent
        tau[j] = force[j][2] if f.prismatic else moment[j][2]
        tau[j] = b.let(tau[j] + f.motor * accel[j] + f.damping * rate[j] + friction_force(b, f, rate[j]))
        if p:
            joint = joints[j]
            f_p = joint.to_parent(force[j])
            n_p = add(b, joint.to_parent(moment[j]), cross(b, joint.origin(), f_p))
            force[p] = add(b, force[p], f_p)
            moment[p] = add(b, moment[p], n_p)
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
    return matvec(b, u, r)


def crba(b, frames: Sequence[JointFrame]) -> list[list]:
    """Joint-space inertia matrix by the composite rigid body algorithm (module docstring)."""
    order = parents_first(frames)
    joints = {f.index: JointRotation(b, f) for f in order}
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
            moment = add(b, joint.to_parent(moment), cross(b, joint.origin(), force))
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
    return _transfer(b, body, JointRotation(b, frame))


def carry_body(b, body, carry) -> list:
    """A body's ten parameters about a link's own frame, carried into its joint frame through
    JointFrame.carry (R, P): the parallel-axis transfer of :func:`_transfer` (the identity for None)."""
    if carry is None:
        return list(body)
    zero = sympy.Integer(0)
    frame = JointFrame(0, 0, False, zero, zero, zero, zero, (), (), (), zero, zero, None, fixed=carry)
    return _transfer(b, body, JointRotation(b, frame))


def _transfer(b, body, joint: JointRotation):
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
    for f in reversed(parents_first(frames)):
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
            carried = _transfer(b, moved, JointRotation(b, frame))
            bodies[f.parent] = [sympy.expand(x + y) for x, y in zip(bodies[f.parent], carried)]
    return tuple(replace(f, body=tuple(sympy.expand(e) for e in bodies[f.index])) for f in frames)


# ----------------------------------------------------------------------------
# plain Newton-Euler (Craig's centre-of-mass form, no customization): the baseline


def craig_rnea(b, frames: Sequence[JointFrame], gravity, qd, qdd) -> list:
    """Craig's eqs. 6.45-6.53 with full rotation matrices and centre-of-mass parameters.

    Outward: w, dw as above; dv_j = R^T (dw_p x P + w_p x (w_p x P) + dv_p);
    dv_c = dw x P_c + w x (w x P_c) + dv; F = m dv_c; N = I_c dw + w x I_c w.
    Inward: f_j = F_j + sum_c R_c f_c; n_j = N_j + sum_c R_c n_c + P_c x F_j + sum_c P_c x R_c f_c.
    """
    order = parents_first(frames)
    rate, accel = _rates(b, frames, qd), _rates(b, frames, qdd)
    rotation, origin = {}, {}
    for f in order:
        R = rx_rotation(f.alpha) * sympy.Matrix([[b.cos(f.theta), -b.sin(f.theta), 0], [b.sin(f.theta), b.cos(f.theta), 0],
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
        w_in, dw_in = matvec(b, Rt, w[p]), matvec(b, Rt, dw[p])
        dv[j] = matvec(b, Rt, add(b, cross(b, dw[p], P), cross(b, w[p], cross(b, w[p], P)), dv[p]))
        zq = [0, 0, rate[j]]
        if f.prismatic:
            w[j], dw[j] = w_in, dw_in
            dv[j] = add(b, dv[j], [0, 0, accel[j]], [2 * x for x in cross(b, w_in, zq)])
        else:
            w[j] = add(b, w_in, zq)
            dw[j] = add(b, dw_in, cross(b, w_in, zq), [0, 0, accel[j]])
        mass, com = f.centroid[0], f.centroid[1:4]
        inertia = _symmetric(f.centroid[4:])
        dv_c = add(b, cross(b, dw[j], com), cross(b, w[j], cross(b, w[j], com)), dv[j])
        force[j] = [mass * x for x in dv_c]
        moment[j] = add(b, matvec(b, inertia, dw[j]), cross(b, w[j], matvec(b, inertia, w[j])),
                         cross(b, com, force[j]))
    tau = {}
    for f in reversed(order):
        j, p = f.index, f.parent
        tau[j] = (force[j] if f.prismatic else moment[j])[2] + f.motor * accel[j] + f.damping * rate[j] \
            + friction_force(b, f, rate[j])
        if p:
            f_p = matvec(b, rotation[j], force[j])
            force[p] = add(b, force[p], f_p)
            moment[p] = add(b, moment[p], matvec(b, rotation[j], moment[j]), cross(b, origin[j], f_p))
    return [tau[f.index] for f in frames]


# ----------------------------------------------------------------------------
# springs and the coordinate map


def spring_potential(spec: RobotSpec, frames: Sequence[JointFrame], values: Mapping | None = None) -> sympy.Expr:
    """V_springs(q): the joint springs' k/2 (deflection - rest)^2 and the point springs' k/2 |p - p0|^2.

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
    return potential.subs(values) if values else potential


def spring_forces(spec: RobotSpec, frames: Sequence[JointFrame], values: Mapping | None = None) -> list:
    """dV_springs/dq (:func:`spring_potential`), one entry per coordinate."""
    potential = spring_potential(spec, frames, values)
    return [sympy.expand(sympy.diff(potential, q)) for q in spec.coordinates]


def gravity_potential(b, frames: Sequence[JointFrame], gravity):
    """V_gravity(q) = -g0 . sum_j (M_j p_j + R_j MS_j), frame 0 axes, through builder ``b``.

    p_j, R_j: joint frame j's origin and axes in frame 0 (R_j = R_p ^pR_j, p_j = p_p + R_p ^pP_j);
    M_j p_j + R_j MS_j is body j's mass times its centre of mass. Its gradient is the g(q)
    of :func:`rnea` with qd = qdd = 0 (the recursion's gravity forces).
    """
    origin, axes = {0: [0, 0, 0]}, {0: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}
    moment = [0, 0, 0]
    for f in parents_first(frames):
        joint, R = JointRotation(b, f), axes[f.parent]
        origin[f.index] = add(b, origin[f.parent], matvec(b, R, joint.origin()))
        columns = [joint.to_parent([int(i == k) for i in range(3)]) for k in range(3)]
        axes[f.index] = [list(row) for row in zip(*(matvec(b, R, column) for column in columns))]
        mass, ms = f.body[9], list(f.body[6:9])
        weighted = add(b, [mass * x for x in origin[f.index]], matvec(b, axes[f.index], ms))
        moment = add(b, moment, weighted)
    return b.let(-sum(g * m for g, m in zip(gravity, moment)))


def generalized_forces(b, frames, joint_forces):
    """B^T tau: joint-space forces to generalized forces (B_jk = d q_j / d coordinate k)."""
    n = len(frames[0].rates) if frames else 0
    return [b.let(sum(f.rates[k] * t for f, t in zip(frames, joint_forces))) for k in range(n)]


def generalized_matrix(b, frames, M):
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


