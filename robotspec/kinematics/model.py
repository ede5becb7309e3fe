"""The kinematic model: every joint a product of elementary factors, and everything derived from them.

A link's transform from its parent's frame, A_i = H_parent^i, is a product of
factors, each either a fixed transform or a *screw motion*: a rotation about, or
a translation along, a fixed unit axis u of the local frame by an expression
``value`` (of the coordinates and parameters):

- standard DH (Spong eq. 3.10): A_i = Rz(theta) Tz(d) Tx(a) Rx(alpha);
- modified DH (Craig eq. 3.6): A_i = Rx(alpha) Tx(a) Rz(theta) Tz(d);
- general joint (URDF's joint): A_i = Origin(xyz, rpy | rotation) Rot(u, value)
  (revolute) or Origin Trans(value u) (prismatic); an origin a coordinate enters is
  itself the screw motions Tx(x) Ty(y) Tz(z) Rz(yaw) Ry(pitch) Rx(roll).

Frames compose along the link tree, H_0^i = H_0^parent(i) A_i, with frame 0
placed in the *world frame* by the spec's ``base``: fk, J and gravity are in the
world frame.

Velocities come from the same factors. A factor whose value moves with the
coordinates is a screw in the world: axis w = R u (R the rotation of the frame
just before the factor, which is also the frame just after it, since the motion
keeps its own axis) through the point o of that frame. The twist it gives a
point p moving with any later link is [w x (p - o); w] d value/dt (rotation)
or [w; 0] d value/dt (translation), so column k of the geometric Jacobian of p
(Spong eq. 4.64 generalized) is the sum over every moving factor of the chain of
that screw times d value/d q_k: coordinates that enter a, alpha, d, theta or a
general joint's value all count. The same factors give each link's body twists
in its own frame (:func:`pose_and_twists`, for the dynamics).

Everything here is exact (sympy). Where each screw sits (:class:`ScrewSite`) and the
twist it gives (:func:`twist_column`) are written once, on any arithmetic:
robotspec.compile.pointwise evaluates the same sites and columns with numbers.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import sympy

from robotspec.spec.expr import as_sympy
from robotspec.spec.loader import Link, RobotSpec
from robotspec.spec.transforms import axis_rotation, dh_modified, dh_standard, translation

ROTATION, TRANSLATION, FIXED = "rotation", "translation", "fixed"
E = ((1, 0, 0), (0, 1, 0), (0, 0, 1))


@dataclass(frozen=True)
class Factor:
    """One elementary factor of a link transform.

    ``kind`` is ``rotation`` (about ``axis`` by ``value``), ``translation`` (along
    ``axis`` by ``value``) or ``fixed`` (the constant 4x4 ``matrix``); ``axis`` is
    a unit vector of the local frame; ``name`` says where it comes from (``theta``,
    ``d``, ``a``, ``alpha``, ``origin``, ``motion``).
    """

    kind: str
    name: str
    axis: tuple = ()
    value: sympy.Expr = sympy.Integer(0)
    matrix: sympy.ImmutableMatrix | None = None

    @property
    def coordinate_axis(self) -> int | None:
        """j when ``axis`` is the unit vector e_j exactly, else None."""
        return next((j for j, e in enumerate(E) if tuple(self.axis) == e), None)

    def transform(self, value=None) -> sympy.ImmutableMatrix:
        """The factor as a 4x4 homogeneous transform (``value`` instead of its own, if given)."""
        if self.kind == FIXED:
            return self.matrix
        value = self.value if value is None else value
        if self.kind == TRANSLATION:
            return translation(*(value * x for x in self.axis))
        return axis_rotation(self.axis, value)


def _rotation(name, axis, value) -> Factor:
    return Factor(ROTATION, name, axis, value)


def _translation(name, axis, value) -> Factor:
    return Factor(TRANSLATION, name, axis, value)


def joint_factors(spec: RobotSpec, link: Link) -> tuple[Factor, ...]:
    """The factors of A_i for ``link`` (module docstring), in product order."""
    if link.origin is not None:
        motion = _rotation if link.joint == "revolute" else _translation
        if link.moving_origin is not None:      # Tx Ty Tz Rz(yaw) Ry(pitch) Rx(roll), a coordinate in some
            (x, y, z), (roll, pitch, yaw) = link.moving_origin
            steps = [_translation("origin x", E[0], x), _translation("origin y", E[1], y),
                     _translation("origin z", E[2], z), _rotation("origin yaw", E[2], yaw),
                     _rotation("origin pitch", E[1], pitch), _rotation("origin roll", E[0], roll)]
            factors = [f for f in steps if f.value != 0]
        else:
            factors = [] if link.origin == sympy.eye(4) else [Factor(FIXED, "origin", matrix=link.origin)]
        return (*factors, motion("motion", link.axis, link.value))
    x, z = E[0], E[2]
    theta, d = _rotation("theta", z, link.theta), _translation("d", z, link.d)
    a, alpha = _translation("a", x, link.a), _rotation("alpha", x, link.alpha)
    if spec.convention == "modified":
        return (alpha, a, theta, d)
    return (theta, d, a, alpha)


def link_transform(spec: RobotSpec, link: Link, values: Mapping | None = None) -> sympy.ImmutableMatrix:
    """A_i = H_parent^i of one link, ``values`` substituted: the product of its factors
    (written out for DH rows: robotspec.spec.transforms.dh_standard, dh_modified)."""
    def sub(expr):
        return expr.subs(values) if values else expr
    if link.origin is None:
        row = [sub(link.a), sub(link.alpha), sub(link.d), sub(link.theta)]
        return dh_standard(*row) if spec.convention == "standard" else dh_modified(*row)
    product = sympy.eye(4)
    for factor in joint_factors(spec, link):
        product = product * (factor.transform(sub(factor.value)) if factor.kind != FIXED
                             else sympy.ImmutableMatrix(factor.matrix).subs(values or {}))
    return sympy.ImmutableMatrix(product)


def moves(factor: Factor, coordinates) -> bool:
    """The factor's value depends on a coordinate."""
    return factor.kind != FIXED and bool(factor.value.free_symbols & set(coordinates))


def joint_factor(spec: RobotSpec, link: Link) -> int:
    """The position, among joint_factors, of the factor carrying the joint's own value
    (theta of a revolute DH row, d of a prismatic one, a general joint's motion)."""
    names = [f.name for f in joint_factors(spec, link)]
    if link.origin is not None:
        return names.index("motion")
    return names.index("theta" if link.joint == "revolute" else "d")


def axis_in_own_frame(spec: RobotSpec, link: Link) -> tuple:
    """The joint's axis in the link's own frame i: u (general), e_z (modified DH),
    R_x(alpha)^T e_z = (0, sin alpha, cos alpha) (standard DH, whose axis is z_{i-1})."""
    if link.origin is not None:
        return tuple(link.axis)
    if spec.convention == "modified":
        return E[2]
    return (0, sympy.sin(link.alpha), sympy.cos(link.alpha))


def axis_in_parent(spec: RobotSpec, link: Link) -> tuple:
    """The joint's axis in the parent's frame: R_origin u (general), e_z (standard DH),
    R_x(alpha) e_z = (0, -sin alpha, cos alpha) (modified DH)."""
    if link.origin is not None:
        return tuple(link.origin[:3, :3] * sympy.Matrix(link.axis))
    if spec.convention == "standard":
        return E[2]
    return (0, -sympy.sin(link.alpha), sympy.cos(link.alpha))


def angle_coordinates(spec: RobotSpec) -> set:
    """The coordinates that enter some rotation factor (they are angles)."""
    found = set()
    for link in spec.links:
        for factor in joint_factors(spec, link):
            if factor.kind == ROTATION:
                found |= factor.value.free_symbols & set(spec.coordinates)
    return found


def axis_label(spec: RobotSpec, link: Link) -> str:
    """The name of joint ``link``'s axis: z_{i-1} (standard DH), z_i (modified DH), u_i (general)."""
    if link.origin is not None:
        return f"u{link.index}"
    return f"z{link.parent}" if spec.convention == "standard" else f"z{link.index}"


# ----------------------------------------------------------------------------
# screws: where each moving factor sits, in any common frame


@dataclass(frozen=True)
class ScrewSite:
    """Where a moving factor of ``link`` sits, read off the link's frames with no new products.

    With ``column`` set, the axis is ``sign`` times that column of frame ``frame``'s rotation,
    through its origin; otherwise (``column`` None) the axis is R u for the ``local_axis`` u and
    the point is o + R ``local_point`` (R, o: frame ``frame``'s rotation and origin).
    ``rates[k]`` is d value/d q_k. Exact expressions of the parameters (and, for rates, of
    the coordinates); :func:`screws` and robotspec.compile.pointwise evaluate them.
    """

    link: int
    name: str
    kind: str
    frame: int
    column: int | None
    sign: int
    local_axis: tuple
    local_point: tuple
    rates: tuple

    def line(self, entry: Callable, local_axis=None, local_point=None) -> tuple[list, list]:
        """(w, o), each three components: ``entry(r, c)`` is entry (r, c) of frame ``frame`` in the
        common frame, on any arithmetic (sympy, numpy arrays over a batch); ``local_axis`` and
        ``local_point`` replace the exact ones (numbers for numbers)."""
        if self.column is not None:
            return [self.sign * entry(r, self.column) for r in range(3)], [entry(r, 3) for r in range(3)]
        u = self.local_axis if local_axis is None else local_axis
        t = self.local_point if local_point is None else local_point
        axis = [sum(entry(r, c) * u[c] for c in range(3)) for r in range(3)]
        point = [entry(r, 3) + sum(entry(r, c) * t[c] for c in range(3)) for r in range(3)]
        return axis, point


def twist_column(kind: str, axis: Sequence, point: Sequence, p: Sequence) -> list:
    """[w x (p - o); w] (rotation) or [w; 0] (translation), six components: the twist of a point p
    moving with the screw (w through o) per unit rate (Spong eq. 4.64's columns), on any arithmetic."""
    if kind == TRANSLATION:
        return [*axis, 0, 0, 0]
    r = [p[i] - point[i] for i in range(3)]
    return [axis[1] * r[2] - axis[2] * r[1], axis[2] * r[0] - axis[0] * r[2], axis[0] * r[1] - axis[1] * r[0], *axis]


def factor_sites(spec: RobotSpec, link: Link) -> tuple[ScrewSite, ...]:
    """The :class:`ScrewSite` of every moving factor of ``link``, in product order."""
    factors = joint_factors(spec, link)
    return tuple(_site(spec, link, factors, k) for k, factor in enumerate(factors) if moves(factor, spec.coordinates))


def _site(spec: RobotSpec, link: Link, factors: Sequence[Factor], k: int) -> ScrewSite:
    """Where factor k of ``link`` sits (:func:`_locate`), with its rates d value/d q."""
    factor = factors[k]
    where, j, local_point = _locate(factors, k)
    rates = tuple(sympy.diff(factor.value, q) for q in spec.coordinates)
    if where is not None:
        frame = link.index if where == "after" else link.parent
        return ScrewSite(link.index, factor.name, factor.kind, frame, abs(j) - 1, 1 if j > 0 else -1, (), (), rates)
    return ScrewSite(link.index, factor.name, factor.kind, link.parent, None, 1, tuple(j), tuple(local_point), rates)


@dataclass(frozen=True)
class Screw:
    """A moving factor of ``link`` located in a frame: unit ``axis`` w through ``point`` o.

    ``rates[k]`` is d value/d q_k.
    """

    link: int
    name: str
    kind: str
    axis: sympy.Matrix
    point: sympy.Matrix
    rates: tuple[sympy.Expr, ...]

    def column(self, p) -> sympy.Matrix:
        """The twist of point p per unit rate (:func:`twist_column`)."""
        return sympy.Matrix(twist_column(self.kind, self.axis, self.point, p))


def _is_constant_axis(vector) -> int | None:
    """j (as +j+1 or -(j+1)) when ``vector`` is exactly +/- e_j, else None."""
    entries = [sympy.expand(x) for x in vector]
    nonzero = [j for j, x in enumerate(entries) if x != 0]
    if len(nonzero) == 1 and entries[nonzero[0]] in (1, -1):
        j = nonzero[0]
        return (j + 1) * int(entries[j])
    return None


def _locate(factors: Sequence[Factor], k: int):
    """How to find factor k's world axis and point from the link's frames without new products.

    Returns (where, column sign/index, on_line): ``where`` is ``after`` when the
    factors after k turn u into a constant axis +/- e_j of the link's own frame,
    ``before`` when the factors before k turn it into one of the parent's frame,
    else None with the local axis in the parent frame and the local point.
    """
    u = sympy.Matrix(factors[k].axis)
    rest = sympy.eye(4)
    for factor in factors[k + 1:]:
        rest = rest * factor.transform()
    rest_axis = rest[:3, :3].T * u
    # the factor's point, the origin before ``rest``, is -R_r^T p_r in frame i: on the line through o_i?
    along = rest[:3, :3].T * rest[:3, 3]
    on_line = all(sympy.expand(x) == 0 for x in rest_axis.cross(along))
    j = _is_constant_axis(rest_axis)
    if j is not None and (on_line or factors[k].kind == TRANSLATION):
        return "after", j, None
    before = sympy.eye(4)
    for factor in factors[:k]:
        before = before * factor.transform()
    j = _is_constant_axis(before[:3, :3] * u)
    if j is not None and (all(sympy.expand(x) == 0 for x in before[:3, 3]) or factors[k].kind == TRANSLATION):
        return "before", j, None
    return None, before[:3, :3] * u, before[:3, 3]


def screws(spec: RobotSpec, frames: Mapping[int, sympy.Matrix], body: int,
           values: Mapping | None = None) -> tuple[Screw, ...]:
    """The screws of every moving factor on the chain of link ``body``, in the frame of ``frames``.

    ``frames[j]`` is H_F^j for frame 0 (or the chain's first parent) and every link of
    the chain, in one common frame F (the world for fk's frames); ``values`` (symbol:
    value) are those substituted into ``frames``, substituted into the sites' local axes
    and points as well (a general joint's origin may hold a parameter).
    """
    result = []
    for link in spec.chain(body):
        for site in factor_sites(spec, link):
            h = frames[site.frame]
            axis, point = site.line(lambda r, c, h=h: h[r, c], *_local(site, values))
            result.append(Screw(link.index, site.name, site.kind, sympy.Matrix(axis), sympy.Matrix(point), site.rates))
    return tuple(result)


def joint_screw(spec: RobotSpec, frames: Mapping[int, sympy.Matrix], link: Link,
                values: Mapping | None = None) -> tuple[sympy.Matrix, sympy.Matrix]:
    """(w, o): the axis and a point of ``link``'s own joint (its joint factor), in the frame of ``frames``
    (``values`` as for :func:`screws`).

    Standard DH: z_{i-1} through o_{i-1}; modified DH: z_i through o_i; general: u_i through o_i.
    """
    site = _site(spec, link, joint_factors(spec, link), joint_factor(spec, link))
    h = frames[site.frame]
    axis, point = site.line(lambda r, c: h[r, c], *_local(site, values))
    return sympy.Matrix(axis), sympy.Matrix(point)


def _local(site: ScrewSite, values: Mapping | None) -> tuple:
    """(local axis, local point) of ``site`` with ``values`` substituted; (None, None), the exact
    ones, without values or where the site is a frame's column."""
    if not values or site.column is not None:
        return None, None
    return (tuple(as_sympy(x).subs(values) for x in site.local_axis),
            tuple(as_sympy(x).subs(values) for x in site.local_point))


def jacobian(spec: RobotSpec, located: Sequence[Screw], point) -> sympy.Matrix:
    """J (6 x n) of ``point``: column k = sum over the screws of column(point) * d value/d q_k."""
    columns = [sympy.zeros(6, 1) for _ in spec.coordinates]
    p = sympy.Matrix(point)
    for screw in located:
        column = None
        for k, rate in enumerate(screw.rates):
            if rate != 0:
                column = screw.column(p) if column is None else column
                columns[k] += column * rate
    return sympy.Matrix.hstack(*columns) if columns else sympy.zeros(6, 0)


# ----------------------------------------------------------------------------
# body twists in the link's own frame (for the dynamics), on any arithmetic


def pose_and_twists(factors: Sequence[Factor], cos_sin: Callable, convert: Callable):
    """A_i as (R, p) (nested lists) and, for each factor, its body twist (omega, v) in frame i.

    ``cos_sin(value)`` gives (cos, sin) of a rotation's value and ``convert`` turns a
    sympy constant (axis entries, translations, fixed entries) into the arithmetic's
    objects. For factor k with the factors after it making (R_r, p_r): a rotation
    about u gives omega = R_r^T u, v = omega x (R_r^T p_r); a translation omega = 0,
    v = R_r^T u (the twist of a point of frame i at its origin, v + omega x r at r).
    """
    zero, one = convert(sympy.Integer(0)), convert(sympy.Integer(1))

    def matrix(factor):
        if factor.kind == FIXED:
            return ([[convert(factor.matrix[r, s]) for s in range(3)] for r in range(3)],
                    [convert(factor.matrix[r, 3]) for r in range(3)])
        u = [convert(x) for x in factor.axis]
        if factor.kind == TRANSLATION:
            t = convert(factor.value)
            return [[one if r == s else zero for s in range(3)] for r in range(3)], [x * t for x in u]
        c, s = cos_sin(factor.value)
        j = factor.coordinate_axis
        if j is not None:  # Rx, Ry, Rz
            k, l = (j + 1) % 3, (j + 2) % 3
            R = [[zero] * 3 for _ in range(3)]
            R[j][j] = one
            R[k][k], R[l][l], R[k][l], R[l][k] = c, c, -s, s
            return R, [zero] * 3
        # Rodrigues: R = c I + s [u]x + (1 - c) u u^T
        skew = [[zero, -u[2], u[1]], [u[2], zero, -u[0]], [-u[1], u[0], zero]]
        R = [[(c if r == q else zero) + s * skew[r][q] + (one - c) * u[r] * u[q] for q in range(3)] for r in range(3)]
        return R, [zero] * 3

    def compose(first, second):
        (R1, p1), (R2, p2) = first, second
        R = [[sum((R1[r][t] * R2[t][q] for t in range(3)), zero) for q in range(3)] for r in range(3)]
        p = [sum((R1[r][t] * p2[t] for t in range(3)), zero) + p1[r] for r in range(3)]
        return R, p

    matrices = [matrix(f) for f in factors]
    identity = ([[one if r == q else zero for q in range(3)] for r in range(3)], [zero] * 3)
    twists: list = [None] * len(factors)
    rest = identity
    for k in range(len(factors) - 1, -1, -1):
        factor = factors[k]
        if factor.kind != FIXED:
            R, p = rest
            u = [convert(x) for x in factor.axis]
            axis = [sum((R[t][r] * u[t] for t in range(3)), zero) for r in range(3)]  # R^T u
            if factor.kind == ROTATION:
                local = [sum((R[t][r] * p[t] for t in range(3)), zero) for r in range(3)]  # R^T p
                velocity = [axis[1] * local[2] - axis[2] * local[1], axis[2] * local[0] - axis[0] * local[2],
                            axis[0] * local[1] - axis[1] * local[0]]
                twists[k] = (axis, velocity)
            else:
                twists[k] = ([zero] * 3, axis)
        rest = compose(matrices[k], rest)
    return rest, twists
