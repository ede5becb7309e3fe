"""The dynamic regressor: tau = Y(q, qd, qdd) beta, linear in the standard parameters beta.

beta, per link i in the spec's order (Khalil & Dombre, "Modeling, Identification
and Control of Robots", sec. 9.3.3 and 14.2):

- the ten standard inertial parameters of link i about the origin of its own
  frame i (the frame the spec gives ``com`` and ``inertia`` in), in frame-i axes,
  Khalil's order XX_i XY_i XZ_i YY_i YZ_i ZZ_i (the inertia tensor about the
  origin), MX_i MY_i MZ_i (the first moments m c), M_i. They relate to the spec's
  centre of mass c and inertia about it I_c by the parallel-axis theorem
  J = I_c + m (c.c 1 - c c^T), MS = m c (newton_euler.origin_parameters);
- then the joint's drive parameters where the spec has them: Ia_i (the motor's
  reflected rotor inertia r^2 Jm), fv_i (viscous: the link's ``damping`` b and its
  ``friction.viscous`` summed, both being a force proportional to the joint rate),
  fc_i (Coulomb, column sign(v) or tanh(v / smooth)) and f0_i (offset, column 1).

tau is the generalized force of robotspec.dynamics.lagrange (D qdd + C qd + g +
terms = tau) without the springs, whose forces are not linear in beta (a spring's
k is not identified here).

Derivation: the customized Newton-Euler recursion of robotspec.dynamics.newton_euler
(:func:`~robotspec.dynamics.newton_euler.rnea`) run once with every body entry a
:class:`LinearForm`, a linear combination of parameter symbols whose coefficients
are the builder's named intermediates; tau comes out as n linear forms and Y is
their coefficients. Link i's spec-frame parameters enter through the joint frame
(for standard DH, carried through Tx(a_i) Rx(alpha_i) by
newton_euler.carry_to_joint_frame), so Y is in the spec frames' parameters while
the recursion runs in Khalil's joint frames.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import sympy

from robotspec.spec.expr import as_sympy
from robotspec.spec.loader import RobotSpec
from robotspec.compile.straightline import Program
from robotspec.dynamics.joint_frames import INERTIAL_NAMES, acceleration_symbols, base_gravity, joint_frames, origin_parameters, velocity_symbols
from robotspec.dynamics.newton_euler import Symbolic, carry_body, carry_to_joint_frame, generalized_forces, rnea

DRIVE_NAMES = ("Ia", "fv", "fc", "f0")
PARALLEL_AXIS = ("XX = Ixx + M (cy^2 + cz^2), YY = Iyy + M (cx^2 + cz^2), ZZ = Izz + M (cx^2 + cy^2), "
                 "XY = Ixy - M cx cy, XZ = Ixz - M cx cz, YZ = Iyz - M cy cz, MX = M cx, MY = M cy, MZ = M cz "
                 "(about link i's frame origin; c and I_c the spec's com and inertia)")


@dataclass(frozen=True)
class StandardParameter:
    """One entry of beta: ``kind`` in INERTIAL_NAMES or DRIVE_NAMES of ``link`` (1-based).

    ``value`` is its value from the spec, an expression in the spec's parameters
    (a number when they all have values).
    """

    name: str
    symbol: sympy.Symbol
    link: int
    kind: str
    value: sympy.Expr


def parameter_name(kind: str, link: int) -> str:
    """XX2, M3, Ia1, fv1, fc1, f0_1 (the offset's index set apart from its 0)."""
    return f"{kind}_{link}" if kind == "f0" else f"{kind}{link}"


def _drive_values(link) -> dict:
    values = {}
    if link.motor is not None:
        values["Ia"] = link.motor.gear_ratio ** 2 * link.motor.inertia
    friction = link.friction
    viscous = [x for x in (link.damping, friction.viscous if friction else None) if x is not None]
    if viscous:
        values["fv"] = sum(viscous, sympy.Integer(0))
    if friction is not None and friction.coulomb is not None:
        values["fc"] = friction.coulomb
    if friction is not None and friction.offset is not None:
        values["f0"] = friction.offset
    return values


def standard_parameters(spec: RobotSpec, drives: bool = True) -> tuple[StandardParameter, ...]:
    """beta in order: per link its ten inertial parameters, then (``drives``) Ia, fv, fc, f0 where present.

    A name that the spec already uses (a parameter or coordinate) gets an 'o'
    appended until it is free, as the barycentric symbols of the equations of motion do.
    """
    taken = {p.name for p in spec.parameters} | set(spec.coordinate_names)
    result = []

    def add(kind, link, value):
        name = parameter_name(kind, link.index)
        while name in taken:
            name += "o"
        taken.add(name)
        result.append(StandardParameter(name, sympy.Symbol(name, real=True), link.index, kind,
                                        sympy.expand(as_sympy(value))))

    for link in spec.links:
        for kind, value in zip(INERTIAL_NAMES, origin_parameters(link.mass, link.com, link.inertia)):
            add(kind, link, value)
        if drives:
            values = _drive_values(link)
            for kind in DRIVE_NAMES:
                if kind in values:
                    add(kind, link, values[kind])
    return tuple(result)


# ----------------------------------------------------------------------------
# linear forms through the Newton-Euler builder


class LinearForm:
    """sum_k coefficient_k * symbol_k: a quantity linear in the parameters (no constant term).

    Supports what the recursions do with a body entry: sums with other forms (or
    0), products with scalars, negation. Zero coefficients are dropped, so a
    form equals 0 exactly when it has no terms.
    """

    __slots__ = ("terms",)

    def __init__(self, terms: Mapping):
        self.terms = {k: v for k, v in terms.items() if v != 0}

    @classmethod
    def of(cls, symbol) -> "LinearForm":
        return cls({symbol: sympy.Integer(1)})

    def __add__(self, other):
        if isinstance(other, LinearForm):
            terms = dict(self.terms)
            for k, v in other.terms.items():
                terms[k] = terms[k] + v if k in terms else v
            return LinearForm(terms)
        if other == 0:
            return self
        raise TypeError(f"a linear form plus the constant {other!r}: the dynamics are linear in the parameters")

    __radd__ = __add__

    def __neg__(self):
        return LinearForm({k: -v for k, v in self.terms.items()})

    def __sub__(self, other):
        return self + (-other)

    def __rsub__(self, other):
        return (-self) + other

    def __mul__(self, scalar):
        if isinstance(scalar, LinearForm):
            raise TypeError("a product of two linear forms is not linear in the parameters")
        if scalar == 0:
            return LinearForm({})
        return LinearForm({k: v * scalar for k, v in self.terms.items()})

    __rmul__ = __mul__

    def __eq__(self, other):
        if isinstance(other, LinearForm):
            return self.terms == other.terms
        return other == 0 and not self.terms

    __hash__ = None

    def coefficient(self, symbol):
        return self.terms.get(symbol, sympy.Integer(0))

    def expression(self) -> sympy.Expr:
        return sympy.Add(*(v * k for k, v in self.terms.items()))


class LinearBuilder(Symbolic):
    """The Newton-Euler builder on linear forms: each coefficient becomes a named intermediate."""

    def let(self, expr):
        if isinstance(expr, LinearForm):
            return LinearForm({k: Symbolic.let(self, v) for k, v in expr.terms.items()})
        return Symbolic.let(self, expr)


def spec_frame_bodies(spec: RobotSpec, parameters: Sequence[StandardParameter], values: Mapping | None = None,
                      frames: Sequence | None = None) -> dict:
    """{link index: its ten joint-frame body entries as linear forms in the spec-frame parameters}.

    Modified DH rows: the frames coincide. Standard DH rows with constant a_i, alpha_i: carried through
    Tx(a_i) Rx(alpha_i) (newton_euler.carry_to_joint_frame), coefficients in a_i and exact trig of alpha_i.
    General joints, moving origins, coupled coordinates: carried through the joint
    frame's JointFrame.carry, the constant transform from the link's frame to it
    (newton_euler.carry_body). ``frames``: joint_frames(spec, values) when the caller has them.
    """
    values = dict(values or {})
    carries = {f.index: f.carry for f in (frames if frames is not None else joint_frames(spec, values))}
    coordinates = set(spec.coordinates)
    builder = LinearBuilder(name_all=False)
    symbols = {(p.link, p.kind): p.symbol for p in parameters}
    bodies = {}
    for link in spec.links:
        body = [LinearForm.of(symbols[link.index, kind]) for kind in INERTIAL_NAMES]
        fixed_row = not (as_sympy(link.a).free_symbols | as_sympy(link.alpha).free_symbols) & coordinates
        if spec.convention == "standard" and link.origin is None and fixed_row:
            alpha, a = (as_sympy(x).subs(values) if values else as_sympy(x) for x in (link.alpha, link.a))
            body = [LinearForm({k: sympy.expand(v) for k, v in x.terms.items()})
                    for x in carry_to_joint_frame(builder, body, alpha, a)]
        elif carries.get(link.index) is not None:
            body = [LinearForm({k: sympy.expand(v) for k, v in x.terms.items()})
                    for x in carry_body(builder, body, carries[link.index])]
        bodies[link.index] = body
    return bodies


def linear_tau(b, spec: RobotSpec, frames, gravity, bodies: Mapping, drives: Mapping, qd, qdd) -> list:
    """The generalized forces as linear forms: rnea with ``bodies`` ({link: 10 forms or 0}) and ``drives``.

    ``drives`` maps (link, kind) for kind in DRIVE_NAMES to the form standing for
    that parameter: Ia enters as the motor inertia, fv as the damping coefficient,
    fc times sign(v) (or tanh(v / smooth)) and f0 are added to the joint's force.
    """
    zero = LinearForm({})
    prepared = [replace(f, body=tuple(bodies.get(f.index, [zero] * 10)), motor=drives.get((f.index, "Ia"), zero),
                        damping=drives.get((f.index, "fv"), zero), friction=None) for f in frames]
    joint_space = rnea(b, prepared, gravity, qd, qdd)
    for k, f in enumerate(frames):
        coulomb, offset = drives.get((f.index, "fc")), drives.get((f.index, "f0"))
        if coulomb is None and offset is None:
            continue
        rate = b.let(sum(r * v for r, v in zip(f.rates, qd)))
        basis = f.friction.basis(rate, b.sign, b.tanh)
        extra = zero + (coulomb * basis["coulomb"] if coulomb is not None else 0) + (offset if offset is not None else 0)
        joint_space[k] = b.let(joint_space[k] + extra)
    return generalized_forces(b, frames, joint_space)


def regressor_program(spec: RobotSpec, parameters: Sequence[StandardParameter], values: Mapping | None = None,
                      base=None, prefix: str = "r") -> Program:
    """A straight-line Program with output "Y" (n x p, columns ``parameters``) and, with ``base``, "Yb".

    One recursion with the joint-frame parameters (Khalil's) as the linear forms'
    symbols gives their columns; Y's column of a spec-frame parameter is the
    combination sum_k Y_joint[:, k] T[k, m] through the carry of
    :func:`spec_frame_bodies` (T the identity for modified DH). ``base``
    (robotspec.identify.base_parameters.BaseParameters) picks Yb's columns: each
    base parameter is the column of one joint-frame slot (link, kind) or drive
    parameter. ``values`` ({symbol: value}) is substituted first; the symbols left
    are the coordinates, joint_frames.velocity_symbols / acceleration_symbols and
    the spec's parameters.
    """
    frames = joint_frames(spec, values)
    gravity = base_gravity(spec, values)
    qd, qdd = velocity_symbols(spec), acceleration_symbols(spec)
    b = LinearBuilder(prefix)
    slots = {(f.index, kind): sympy.Dummy(f"{kind}{f.index}") for f in frames for kind in INERTIAL_NAMES}
    bodies = {f.index: [LinearForm.of(slots[f.index, kind]) for kind in INERTIAL_NAMES] for f in frames}
    drives = {(p.link, p.kind): LinearForm.of(p.symbol) for p in parameters if p.kind in DRIVE_NAMES}
    forces = linear_tau(b, spec, frames, gravity, bodies, drives, qd, qdd)
    carried = spec_frame_bodies(spec, parameters, values)

    def column(parameter):
        if parameter.kind in DRIVE_NAMES:
            return [f.coefficient(parameter.symbol) for f in forces]
        body = carried[parameter.link]
        return [sympy.Add(*(f.coefficient(slots[parameter.link, kind]) * body[k].coefficient(parameter.symbol)
                            for k, kind in enumerate(INERTIAL_NAMES))) for f in forces]

    def matrix(columns):
        return sympy.ImmutableMatrix(len(forces), len(columns), lambda r, c: columns[c][r])

    outputs = {"Y": matrix([column(p) for p in parameters])}
    if base is not None:
        symbols = {(p.link, p.kind): p.symbol for p in parameters if p.kind in DRIVE_NAMES}
        outputs["Yb"] = matrix([[f.coefficient(symbols[p.link, p.kind] if p.kind in DRIVE_NAMES
                                               else slots[p.link, p.kind]) for f in forces]
                                for p in base.parameters])
    return Program(tuple(b.assignments), outputs)
