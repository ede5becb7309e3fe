"""Euler-Lagrange equations of motion D(q) qdd + C(q, qd) qd + g(q) = tau.

Conventions (Spong, Hutchinson & Vidyasagar, Robot Modeling and Control, ch. 7):

- D(q) = sum_i m_i Jv_ci^T Jv_ci + Jw_i^T R_i I_i R_i^T Jw_i (eq. 7.50), the
  inertia I_i about link i's centre of mass in link i's frame axes;
- Christoffel symbols c_ijk = 1/2 (dD_kj/dq_i + dD_ki/dq_j - dD_ij/dq_k)
  (eq. 7.61), c_ijk = c_jik; C_kj = sum_i c_ijk qd_i (eq. 7.64), so that
  Ddot - 2C is skew-symmetric (property 7.5.1);
- V = -sum_i m_i g . r_ci (gravity in the world frame) and g_k = dV_gravity/dq_k;
- tau is the generalized force conjugate to the coordinates q: the joint torques
  or forces when the coordinates are the joint variables, otherwise the forces
  whose virtual work is tau . delta q.

D is computed by the composite-rigid-body recursion (Featherstone, Rigid Body
Dynamics Algorithms, sec. 6.2) in each link's own frame, which gives the same
D as eq. 7.50 with far smaller intermediate expressions: composite inertias are
carried from the leaves to the base, and each joint's momentum from its link
down the chain. Joint motions are the rates of the link's factors
(robotspec.kinematics.model): every a, alpha, d, theta or general joint's value
that depends on the coordinates contributes its body twist times its derivative
by each coordinate, so any expressions of the coordinates (absolute angles,
parallelograms, trees) and general joints work.

Beyond the rigid links, each named in ``terms`` (left-hand side, so that
D qdd + C qd + g + sum(terms) = tau):

- joint springs: V = k/2 (deflection - rest)^2, the deflection being the joint value
  minus its value at q = 0; force k (deflection - rest) d(deflection)/dq;
- viscous damping: b (d value/dt) dvalue/dq (Rayleigh dissipation b/2 value_dot^2);
- joint friction (``friction``): f(v) dvalue/dq with v = d value/dt and
  f(v) = fv v + fc sign(v) + f0 (fc tanh(v / smooth) when smoothed), the spec's
  Friction.force; its viscous part adds to damping's b (both are kept as named terms);
- point springs: V = k/2 |p - p0|^2 between a link point and a base point,
  force k J^T (p - p0), J = dp/dq;
- motor rotor inertia: a joint-mounted motor with gear ratio r turns at r times
  the joint rate, adding r^2 Jm (dvalue/dq)(dvalue/dq)^T to D (r^2 Jm on the
  diagonal for a joint variable), recorded in ``motor_inertia``.

All algebra is exact and runs on symengine (robotspec.algebra.trig): results are
reduced trigonometric polynomials, unique, so "vanishes identically" is "== 0".
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from functools import cached_property

import symengine as se
import sympy

from robotspec.spec.expr import as_sympy
from robotspec.spec.loader import Link, RobotSpec
from robotspec.kinematics.model import joint_factors, pose_and_twists
from robotspec.algebra.trig import TrigAlgebra

ZERO = se.Integer(0)


# ----------------------------------------------------------------------------
# small vector helpers on lists of symengine expressions


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _rotate(R, x):
    return [R[r][0] * x[0] + R[r][1] * x[1] + R[r][2] * x[2] for r in range(3)]


def _expanded(vector):
    return [se.expand(x) for x in vector]


# ----------------------------------------------------------------------------
# the link model in symengine


@dataclass(frozen=True)
class _Motion:
    """One DH entry that moves with the coordinates: its body twist in the link's frame and its rates."""

    omega: list
    velocity: list
    rates: list  # d entry / d q_k


@dataclass
class _Body:
    """A link's pose in its parent's frame, its motions and its inertia at its frame origin.

    ``first_moment`` is m c, ``inertia`` the 3x3 inertia about the frame origin
    (I_c + m (|c|^2 1 - c c^T)), both in the link's frame.
    """

    rotation: list
    position: list
    motions: list
    mass: se.Basic
    first_moment: list
    inertia: list
    parent: int


class _Model:
    """The spec's links, springs and motors as symengine polynomials (robotspec.algebra.trig)."""

    def __init__(self, spec: RobotSpec, values: Mapping | None):
        self.spec = spec
        self.values = dict(values or {})
        self.algebra = TrigAlgebra(spec.coordinates)
        self.taken = {p.name for p in spec.parameters} | set(spec.coordinate_names)
        self.barycentric: dict = {}
        self.bodies = [self._body(link) for link in spec.links]

    def sub(self, expr):
        expr = as_sympy(expr)
        return expr.xreplace(self.values) if self.values else expr

    def convert(self, expr):
        return self.algebra.convert(self.sub(expr))

    def rates(self, expr) -> list:
        expr = self.sub(expr)
        return [self.algebra.convert(sympy.diff(expr, q)) for q in self.spec.coordinates]

    def _body(self, link: Link) -> _Body:
        """Pose and body twists from the link's factors (robotspec.kinematics.model.pose_and_twists)."""
        factors = [replace(f, value=self.sub(f.value)) for f in joint_factors(self.spec, link)]
        (rotation, position), twists = pose_and_twists(factors, self.algebra.cos_sin, self.convert)
        motions = []
        for factor, twist in zip(factors, twists):
            if twist is None:
                continue
            rates = self.rates(factor.value)
            if any(rate != 0 for rate in rates):
                omega, velocity = twist
                motions.append(_Motion(_expanded(omega), _expanded(velocity), rates))
        mass = self.convert(link.mass)
        com = [self.convert(x) for x in link.com]
        inertia_c = [[self.convert(link.inertia[r, s]) for s in range(3)] for r in range(3)]
        square = _dot(com, com)
        inertia = [[se.expand(inertia_c[r][s] + mass * ((square if r == s else 0) - com[r] * com[s]))
                    for s in range(3)] for r in range(3)]
        moment = _expanded([mass * x for x in com])
        if sum(1 for x in com if x != 0 and x.free_symbols) >= 2:
            moment, inertia = self._barycentric(link.index, moment, inertia)
        return _Body([_expanded(row) for row in rotation], _expanded(position), motions, mass, moment, inertia,
                     link.parent)

    def _barycentric(self, index: int, moment, inertia):
        """Symbols MX, MY, MZ (m c) and XX .. YZ (inertia at the frame origin) for link ``index``.

        Used when the centre of mass has two or more symbolic components: then
        the products m c c^T would multiply the terms of D, which stays linear in
        these (Khalil & Dombre, Modeling, Identification and Control of Robots,
        sec. 9.3.3). Their definitions are kept in ``barycentric``.
        """
        def symbol(name, value):
            if value == 0 or not value.free_symbols:
                return value
            while name in self.taken:
                name += "o"
            self.taken.add(name)
            result = se.Symbol(name)
            self.barycentric[result] = value
            return result

        moment = [symbol(f"M{axis}{index}", value) for axis, value in zip("XYZ", moment)]
        names = [["XX", "XY", "XZ"], ["XY", "YY", "YZ"], ["XZ", "YZ", "ZZ"]]
        result = [[None] * 3 for _ in range(3)]
        for r in range(3):
            for c in range(r, 3):
                result[r][c] = result[c][r] = symbol(f"{names[r][c]}{index}", inertia[r][c])
        return moment, result


# ----------------------------------------------------------------------------
# the mass matrix by the composite-rigid-body recursion


def _composites(model: _Model) -> list[tuple]:
    """(mass, first moment, inertia at the origin) of each link's subtree, in its own frame.

    A child's (m, h, I) with pose (R, p) in the parent's frame adds
    m, R h + m p and R I R^T - [h'][p] - [p][h'] - m [p][p] (h' = R h), the
    parallel-axis theorem for a body with first moment h.
    """
    algebra = model.algebra
    bodies = model.bodies
    result = [[body.mass, list(body.first_moment), [list(row) for row in body.inertia]] for body in bodies]
    depth = [len(model.spec.chain(i + 1)) for i in range(len(bodies))]
    for i in sorted(range(len(bodies)), key=lambda j: (-depth[j], -j)):
        parent = bodies[i].parent
        if parent == 0:
            continue
        R, p = bodies[i].rotation, bodies[i].position
        mass, moment, inertia = result[i]
        target = result[parent - 1]
        h = _expanded(_rotate(R, moment))
        columns = [_rotate(R, [inertia[0][s], inertia[1][s], inertia[2][s]]) for s in range(3)]
        RI = [[se.expand(columns[t][r]) for t in range(3)] for r in range(3)]  # R I
        Sh, Sp = _skew(h), _skew(p)
        for r in range(3):
            for s in range(r, 3):
                value = sum(RI[r][t] * R[s][t] for t in range(3))
                value -= sum(Sh[r][t] * Sp[t][s] + Sp[r][t] * Sh[t][s] + mass * Sp[r][t] * Sp[t][s] for t in range(3))
                target[2][r][s] = algebra.reduce(target[2][r][s] + value)
                target[2][s][r] = target[2][r][s]
        target[0] = target[0] + mass
        target[1] = [algebra.reduce(target[1][r] + h[r] + mass * p[r]) for r in range(3)]
    return result


def _skew(x):
    zero = ZERO
    return [[zero, -x[2], x[1]], [x[2], zero, -x[0]], [-x[1], x[0], zero]]


def mass_matrix_rigid(model: _Model) -> list[list]:
    """D of the rigid links (Spong eq. 7.50) by the composite-rigid-body recursion.

    For motion u' of link l', the subtree's momentum (L, A) = (m v + w x h,
    h x v + I w) is carried down the chain (L -> R L, A -> R A + p x R L); each
    motion u met on the way gives H(u, u') = v_u . L + w_u . A, and
    D += rates_u^T H rates_u' (both orders for distinct links).
    """
    n = model.spec.n
    algebra = model.algebra
    bodies = model.bodies
    composites = _composites(model)
    D = [[ZERO] * n for _ in range(n)]
    for index, body in enumerate(bodies):
        mass, moment, inertia = composites[index]
        for motion in body.motions:
            w, v = motion.omega, motion.velocity
            momentum = _expanded([mass * v[r] + x for r, x in enumerate(_cross(w, moment))])
            angular = _expanded([x + _dot(inertia[r], w) for r, x in enumerate(_cross(moment, v))])
            current, own = index, True
            while True:
                for other in bodies[current].motions:
                    coupling = se.expand(_dot(other.velocity, momentum) + _dot(other.omega, angular))
                    if coupling == 0:
                        continue
                    for k, rate_k in enumerate(other.rates):
                        if rate_k == 0:
                            continue
                        for j, rate_j in enumerate(motion.rates):
                            if rate_j == 0:
                                continue
                            term = rate_k * rate_j * coupling
                            D[k][j] += term
                            if not own:
                                D[j][k] += term
                parent = bodies[current].parent
                if parent == 0:
                    break
                R, p = bodies[current].rotation, bodies[current].position
                rotated = _rotate(R, momentum)
                angular = _expanded([x + y for x, y in zip(_rotate(R, angular), _cross(p, rotated))])
                momentum = _expanded(rotated)
                current, own = parent - 1, False
    return [[algebra.reduce(D[k][j]) for j in range(n)] for k in range(n)]


# ----------------------------------------------------------------------------
# potential energy and the extra terms


def _world_frames(model: _Model) -> list[tuple[list, list]]:
    """(R_0^i, o_i) of every link frame in the base (world) frame, base transform included."""
    algebra = model.algebra
    base = [[model.convert(model.spec.base[r, s]) for s in range(4)] for r in range(3)]
    root = ([row[:3] for row in base], [row[3] for row in base])
    frames: list = [None] * len(model.bodies)
    for i, body in enumerate(model.bodies):
        R0, p0 = root if body.parent == 0 else frames[body.parent - 1]
        R = [[algebra.reduce(sum(R0[r][t] * body.rotation[t][s] for t in range(3))) for s in range(3)]
             for r in range(3)]
        p = [algebra.reduce(x + y) for x, y in zip(_rotate(R0, body.position), p0)]
        frames[i] = (R, p)
    return frames


def _gravity_potential(model: _Model, frames) -> se.Basic:
    """V = -sum_i m_i g . r_ci = -g . sum_i (m_i o_i + R_0^i m_i c_i) (Spong eq. 7.54)."""
    gravity = [model.convert(x) for x in model.spec.gravity]
    total = ZERO
    for body, (R, p) in zip(model.bodies, frames):
        if body.mass == 0 and all(x == 0 for x in body.first_moment):
            continue
        weighted = [body.mass * p[r] + y for r, y in enumerate(_rotate(R, body.first_moment))]
        total -= _dot(gravity, weighted)
    return model.algebra.reduce(total)


@dataclass(frozen=True)
class _Joint:
    """A link's own joint value (theta or d) as a polynomial, its rest value at q = 0, and its rates."""

    value: se.Basic
    zero: se.Basic
    rates: list


def _joint(model: _Model, link: Link) -> _Joint:
    value = model.sub(link.joint_value)
    at_zero = value.xreplace({q: 0 for q in model.spec.coordinates})
    return _Joint(model.convert(value), model.convert(at_zero), model.rates(value))


def _extra_terms(model: _Model, frames, velocities) -> tuple[dict, se.Basic, list | None]:
    """Named generalized forces (left-hand side), the springs' potential, and the motors' part of D."""
    spec, algebra, n = model.spec, model.algebra, model.spec.n
    terms: dict[str, list] = {}
    potential = ZERO
    motor = None

    def add(name, vector):
        current = terms.get(name, [ZERO] * n)
        terms[name] = [algebra.reduce(a + b) for a, b in zip(current, vector)]

    for link in spec.links:
        if link.spring is None and link.damping is None and link.motor is None and link.friction is None:
            continue
        joint = _joint(model, link)
        if link.spring is not None:
            k, rest = model.convert(link.spring.k), model.convert(link.spring.rest)
            deflection = joint.value - joint.zero - rest
            energy = k * deflection ** 2 / 2
            potential += energy
            add("joint_springs", [algebra.diff(algebra.reduce(energy), j) for j in range(n)])
        if link.damping is not None:
            b = model.convert(link.damping)
            rate = sum(r * v for r, v in zip(joint.rates, velocities))
            add("damping", [b * rate * r for r in joint.rates])
        if link.friction is not None:
            rate = sum(r * v for r, v in zip(joint.rates, velocities))
            force = link.friction.force(rate, se.sign, se.tanh, model.convert)
            add("friction", [force * r for r in joint.rates])
        if link.motor is not None:
            reflected = model.convert(link.motor.gear_ratio) ** 2 * model.convert(link.motor.inertia)
            motor = motor or [[ZERO] * n for _ in range(n)]
            for k in range(n):
                for j in range(n):
                    motor[k][j] = algebra.reduce(motor[k][j] + reflected * joint.rates[k] * joint.rates[j])
    for spring in spec.springs:
        R, p = frames[spring.link - 1]
        point = [model.convert(x) for x in spring.point]
        anchor = [model.convert(x) for x in spring.anchor]
        offset = [a + b - c for a, b, c in zip(_rotate(R, point), p, anchor)]
        energy = algebra.reduce(model.convert(spring.k) * _dot(offset, offset) / 2)
        potential += energy
        add(f"spring:{spring.name}", [algebra.diff(energy, j) for j in range(n)])
    return terms, algebra.reduce(potential), motor


def _christoffel(algebra: TrigAlgebra, D) -> dict:
    """{(i, j, k): c_ijk} for i <= j, nonzero ones only (Spong eq. 7.61), 0-based."""
    n = len(D)
    derivative = {}
    for i in range(n):
        for j in range(n):
            for k in range(j, n):
                derivative[i, j, k] = algebra.diff(D[j][k], i) if D[j][k] != 0 else ZERO

    def dD(i, j, k):
        return derivative[i, min(j, k), max(j, k)]

    symbols = {}
    for k in range(n):
        for i in range(n):
            for j in range(i, n):
                value = se.expand((dD(i, k, j) + dD(j, k, i) - dD(k, i, j)) / 2)
                if value != 0:
                    symbols[i, j, k] = value
    return symbols


# ----------------------------------------------------------------------------
# the result


@dataclass(frozen=True)
class EquationsOfMotion:
    """D(q) qdd + C(q, qd) qd + g(q) + sum(terms) = tau, exact and reduced (robotspec.algebra.trig).

    Entries are symengine polynomials in the parameters, the coordinates and the
    symbols cos_v, sin_v of the angle variables in ``algebra`` (:meth:`to_sympy`
    turns one into an ordinary sympy expression). ``D`` includes
    ``motor_inertia`` when the spec has motors; ``christoffel`` holds the nonzero
    c_ijk with i <= j, 0-based keys (i, j, k); ``potential`` is the total V
    (gravity and springs), ``gravity`` g = dV_gravity/dq. ``barycentric`` maps
    the symbols MX2, XX2, ... that stand for a link's m c and inertia at its frame
    origin (used for links whose centre of mass is symbolic in two or more
    components) to their definitions.
    """

    spec: RobotSpec
    algebra: TrigAlgebra
    values: Mapping
    D: tuple
    motor_inertia: tuple | None
    christoffel: Mapping
    potential: se.Basic
    gravity: tuple
    terms: Mapping
    velocities: tuple
    accelerations: tuple
    barycentric: Mapping

    @property
    def n(self) -> int:
        return self.spec.n

    def c(self, i: int, j: int, k: int) -> se.Basic:
        """c_ijk (0-based), using c_ijk = c_jik."""
        return self.christoffel.get((min(i, j), max(i, j), k), ZERO)

    @cached_property
    def C(self) -> tuple:
        """C_kj = sum_i c_ijk qd_i (Spong eq. 7.64)."""
        n, qd = self.n, self.velocities
        return tuple(tuple(se.expand(sum((self.c(i, j, k) * qd[i] for i in range(n)), ZERO)) for j in range(n))
                     for k in range(n))

    @cached_property
    def tau(self) -> tuple:
        """tau_k = sum_j D_kj qdd_j + sum_ij c_ijk qd_i qd_j + g_k + sum of the extra terms."""
        n, qd, qdd = self.n, self.velocities, self.accelerations
        result = []
        for k in range(n):
            total = sum((self.D[k][j] * qdd[j] + self.C[k][j] * qd[j] for j in range(n)), self.gravity[k])
            total += sum((vector[k] for vector in self.terms.values()), ZERO)
            result.append(se.expand(total))
        return tuple(result)

    @cached_property
    def _sympy_names(self) -> dict:
        names = {sympy.Symbol(p.name): p.symbol for p in self.spec.parameters}
        names.update({sympy.Symbol(q.name): q for q in self.spec.coordinates})
        for symbol in self.velocities + self.accelerations:
            names[sympy.Symbol(symbol.name)] = sympy.Symbol(symbol.name, real=True)
        functions = self.algebra.to_sympy_functions()
        names.update(functions)
        return names

    def expanded(self, expr) -> se.Basic:
        """``expr`` with the barycentric symbols replaced by their definitions, reduced."""
        if not self.barycentric:
            return se.sympify(expr)
        return self.algebra.reduce(se.sympify(expr).xreplace(dict(self.barycentric)))

    def to_sympy(self, expr) -> sympy.Expr:
        """A result entry as a sympy expression in the spec's symbols (real), cos_v/sin_v as cos(v)/sin(v).

        Barycentric symbols are replaced by their definitions; velocities and
        accelerations are the real symbols q1_dot, q1_ddot, ...
        """
        return as_sympy(self.expanded(expr)).xreplace(self._sympy_names)


def equations_of_motion(spec: RobotSpec, values: Mapping | None = None) -> EquationsOfMotion:
    """Derive the equations of motion of ``spec``, with ``values`` ({symbol: value}) substituted.

    ``values`` may give parameters (``--set``, or every valued parameter for
    numbers); the coordinates stay symbolic, so that the Christoffel symbols can
    be taken; evaluate a configuration with :func:`evaluate`.
    """
    coordinates = set(spec.coordinates)
    values = {key: value for key, value in (values or {}).items() if key not in coordinates}
    model = _Model(spec, values)
    algebra = model.algebra
    n = spec.n
    velocities = tuple(se.Symbol(f"{q.name}_dot") for q in spec.coordinates)
    accelerations = tuple(se.Symbol(f"{q.name}_ddot") for q in spec.coordinates)
    D = mass_matrix_rigid(model)
    frames = _world_frames(model)
    gravity_energy = _gravity_potential(model, frames)
    terms, spring_energy, motor = _extra_terms(model, frames, velocities)
    if motor is not None:
        D = [[algebra.reduce(D[k][j] + motor[k][j]) for j in range(n)] for k in range(n)]
    return EquationsOfMotion(
        spec=spec, algebra=algebra, values=values,
        D=tuple(tuple(row) for row in D),
        motor_inertia=tuple(tuple(row) for row in motor) if motor is not None else None,
        christoffel=_christoffel(algebra, D),
        potential=algebra.reduce(gravity_energy + spring_energy),
        gravity=tuple(algebra.diff(gravity_energy, k) for k in range(n)),
        terms=dict(sorted(terms.items(), key=lambda item: _term_order(item[0]))),
        velocities=velocities, accelerations=accelerations, barycentric=_used(model.barycentric, D, gravity_energy))


def _used(barycentric: dict, D, potential) -> dict:
    """The barycentric symbols that D or the potential contain (C and g derive from them)."""
    present = set().union(se.sympify(potential).free_symbols, *(se.sympify(x).free_symbols for row in D for x in row))
    return {symbol: value for symbol, value in barycentric.items() if symbol in present}


def _term_order(name: str) -> tuple:
    kinds = ("joint_springs", "damping", "friction")
    return (kinds.index(name), name) if name in kinds else (len(kinds), name)
