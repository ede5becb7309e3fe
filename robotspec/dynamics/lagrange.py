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
from robotspec.spec.errors import RobotspecError
from robotspec.spec.loader import Link, RobotSpec
from robotspec.kinematics.model import joint_factors, pose_and_twists
from robotspec.algebra.trig import PolynomialFunction, TrigAlgebra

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


# ----------------------------------------------------------------------------
# structure: decoupling, checks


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
    """Per coordinate: its link's limits when the link's joint value is that coordinate, else +-pi or [0, 1]."""
    import math

    lows, highs = [], []
    for index, q in enumerate(spec.coordinates):
        low, high = (-math.pi, math.pi)
        link = spec.links[index] if index < len(spec.links) else None
        if link is not None and link.joint == "prismatic":
            low, high = 0.0, 1.0
        if link is not None and link.limits is not None and link.joint_value.has(q):
            bounds = [se.expand(se.sympify(x).xreplace(values)) for x in link.limits]
            if all(b.is_Number for b in bounds):
                low, high = (float(b) for b in bounds)
        lows.append(low)
        highs.append(high)
    return lows, highs
