"""The validated robot: :class:`RobotSpec` and its links, parameters, springs, motors and friction.

Every value is a sympy expression; each dataclass is frozen. The loader
(robotspec.spec.loader) builds these from YAML, robotspec.spec.urdf from a URDF.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import sympy

from robotspec.spec.errors import Diagnostic, Location
from robotspec.spec.loops import Loops


@dataclass(frozen=True)
class LocatedExpression:
    """An expression of the spec that has names in it, with its place, for checks once values are known."""

    what: str
    text: str
    expr: sympy.Expr
    position: Location


@dataclass(frozen=True)
class Parameter:
    """A declared name; ``value`` is None for a symbol that stays symbolic."""

    name: str
    symbol: sympy.Symbol
    value: sympy.Expr | None


@dataclass(frozen=True)
class JointSpring:
    """Torsional/linear joint spring: V = k/2 (q_joint - rest)^2."""

    k: sympy.Expr
    rest: sympy.Expr


@dataclass(frozen=True)
class Motor:
    """A joint-mounted motor: rotor inertia reflected through the gear ratio r adds r^2 Jm."""

    inertia: sympy.Expr
    gear_ratio: sympy.Expr


@dataclass(frozen=True)
class Friction:
    """Joint friction, a generalized force on the joint's own rate v (left-hand side, like damping):
    fv v + fc sign(v) + f0, or fc tanh(v / smooth) when ``smooth`` is given. A missing
    coefficient is None (the term is absent, not a zero parameter)."""

    viscous: sympy.Expr | None
    coulomb: sympy.Expr | None
    offset: sympy.Expr | None
    smooth: sympy.Expr | None

    def basis(self, rate, sign, tanh, convert=lambda x: x) -> dict:
        """{'viscous': v, 'coulomb': sign(v) or tanh(v / smooth), 'offset': 1} for the coefficients present.

        The friction force is sum(coefficient * basis); ``sign``, ``tanh`` and
        ``convert`` (applied to ``smooth``) come from the caller's algebra.
        """
        result = {}
        if self.viscous is not None:
            result["viscous"] = rate
        if self.coulomb is not None:
            result["coulomb"] = sign(rate) if self.smooth is None else tanh(rate / convert(self.smooth))
        if self.offset is not None:
            result["offset"] = 1
        return result

    def force(self, rate, sign, tanh, convert=lambda x: x):
        """fv v + fc sign(v) + f0 (fc tanh(v / smooth) when smooth), coefficients through ``convert``."""
        return sum(convert(getattr(self, key)) * value
                   for key, value in self.basis(rate, sign, tanh, convert).items())


@dataclass(frozen=True)
class PointSpring:
    """A linear spring of stiffness k between a point of a link and a base point:
    V = k/2 |p - p0|^2 (zero rest length), generalized force -K J^T (p - p0)."""

    name: str
    link: int
    point: tuple[sympy.Expr, sympy.Expr, sympy.Expr]
    anchor: tuple[sympy.Expr, sympy.Expr, sympy.Expr]
    k: sympy.Expr


@dataclass(frozen=True)
class Link:
    """One joint, a DH row or a general joint, and the rigid body it moves.

    A DH row: ``a`` and ``alpha`` are a_i, alpha_i (standard) or a_{i-1}, alpha_{i-1}
    (modified, Craig); ``origin`` is None. A general joint (URDF's): ``origin`` is the
    4x4 transform from the parent's frame, ``axis`` the unit axis in the frame
    after it, ``value`` the joint's displacement; a, alpha, d, theta are 0. When a
    coordinate enters the origin's xyz or rpy, ``moving_origin`` keeps them ((x, y, z),
    (roll, pitch, yaw)): the origin is then Tx Ty Tz Rz(yaw) Ry(pitch) Rx(roll), each
    factor a screw motion of its own.
    ``joint_value`` is the joint's own displacement: theta for a revolute DH joint,
    d for a prismatic one, ``value`` for a general joint. ``com`` and ``inertia``
    (about the COM) are in link i's frame.
    """

    index: int
    name: str
    joint: str
    parent: int
    a: sympy.Expr
    alpha: sympy.Expr
    d: sympy.Expr
    theta: sympy.Expr
    mass: sympy.Expr
    com: tuple[sympy.Expr, sympy.Expr, sympy.Expr]
    inertia: sympy.ImmutableMatrix
    limits: tuple[sympy.Expr, sympy.Expr] | None
    spring: JointSpring | None
    damping: sympy.Expr | None
    motor: Motor | None
    position: Location
    friction: Friction | None = None
    origin: sympy.ImmutableMatrix | None = None
    axis: tuple[sympy.Expr, sympy.Expr, sympy.Expr] | None = None
    value: sympy.Expr | None = None
    velocity_limit: sympy.Expr | None = None
    effort_limit: sympy.Expr | None = None
    moving_origin: tuple[tuple, tuple] | None = None
    mass_bounds: tuple[sympy.Expr, sympy.Expr] | None = None  # identification: lo <= mass <= hi
    com_box: tuple[tuple, tuple] | None = None  # identification: the centre of mass within [lo xyz, hi xyz]

    @property
    def joint_value(self) -> sympy.Expr:
        if self.origin is not None:
            return self.value
        return self.theta if self.joint == "revolute" else self.d

    @property
    def is_dh(self) -> bool:
        """A DH row (not a general joint)."""
        return self.origin is None

    @property
    def has_inertia(self) -> bool:
        return self.mass != 0 or any(entry != 0 for entry in self.inertia)


@dataclass(frozen=True)
class RobotSpec:
    """A validated, immutable robot description (Pinocchio's "model")."""

    name: str
    path: str
    convention: str
    coordinates: tuple[sympy.Symbol, ...]
    parameters: tuple[Parameter, ...]
    links: tuple[Link, ...]
    gravity: tuple[sympy.Expr, sympy.Expr, sympy.Expr]
    base: sympy.ImmutableMatrix
    tool: sympy.ImmutableMatrix
    end_effector: int
    configurations: Mapping[str, tuple[sympy.Expr, ...]]
    springs: tuple[PointSpring, ...]
    description: str
    source: str
    content_hash: str
    warnings: tuple[Diagnostic, ...] = field(default=(), compare=False)
    expressions: tuple[LocatedExpression, ...] = field(default=(), compare=False, repr=False)
    conversion: tuple[str, ...] = field(default=(), compare=False)
    """What reading a URDF did: the tip chosen and why, names changed, decimals snapped (empty for YAML)."""
    base_frame: str = "base_link"
    """The name of the base's frame: the root link of the URDF it was read from, the root link
    ``convert`` writes."""
    loops: Loops | None = None
    """The loop joints closing the tree (robotspec.spec.loops), None for a tree."""

    @property
    def n(self) -> int:
        return len(self.coordinates)

    @property
    def coordinate_names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.coordinates)

    def symbol(self, name: str) -> sympy.Symbol | None:
        """The coordinate or parameter symbol called ``name``."""
        for c in self.coordinates:
            if c.name == name:
                return c
        for p in self.parameters:
            if p.name == name:
                return p.symbol
        return None

    def parameter_values(self, overrides: Mapping[str, sympy.Expr] | None = None) -> dict:
        """{symbol: value} of every parameter that has a value, after ``overrides``."""
        values = {p.symbol: p.value for p in self.parameters if p.value is not None}
        for name, value in (overrides or {}).items():
            values[self.symbol(name)] = value
        return values

    @property
    def coordinate_joints(self) -> tuple[tuple[Link, ...], ...]:
        """Per coordinate, the links whose joint variable it is (:func:`coordinate_joints`)."""
        return coordinate_joints(self.coordinates, self.links)

    def link_named(self, name: str) -> Link | None:
        return next((link for link in self.links if link.name == name), None)

    def chain(self, index: int) -> tuple[Link, ...]:
        """The links from the base to link ``index`` (1-based), base first."""
        links = []
        while index:
            link = self.links[index - 1]
            links.append(link)
            index = link.parent
        return tuple(reversed(links))


def limited_variable(link: Link, coordinates) -> sympy.Expr:
    """What a link's ``limits`` bound, its joint variable: the coordinate q when the joint value is q plus
    a term free of coordinates (``theta: q3 + pi/2`` is limited in q3, as Corke's ``qlim`` and URDF's
    ``<limit>`` are), else the joint value itself (a mimic's ``2*q1``, a coupled ``q1 - q2``)."""
    value = link.joint_value
    moving = value.free_symbols & set(coordinates)
    if len(moving) == 1:
        (q,) = moving
        if not (value - q).free_symbols & moving:
            return q
    return value


def coordinate_joints(coordinates, links) -> tuple[tuple[Link, ...], ...]:
    """Per coordinate q, in coordinate order, the links whose joint variable (:func:`limited_variable`)
    is q, in link order: the links whose ``limits`` and ``velocity_limit`` bound q. The one pairing of
    coordinates with links, whatever order the ``coordinates`` are declared in; empty for a coordinate
    that only moves joints through expressions (a twist, a mimic multiplier, a moving origin)."""
    variables = [limited_variable(link, coordinates) for link in links]
    return tuple(tuple(link for link, variable in zip(links, variables) if variable == q) for q in coordinates)
