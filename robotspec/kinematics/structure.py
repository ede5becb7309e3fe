"""What the kinematic structure of a spec is, independently of the question asked of it.

- the Jacobian's row names (vx vy vz wx wy wz) and the task rows a robot spans
  generically (:func:`task_rows`);
- reference points (the end effector, a link's origin, a wrist centre);
- :func:`exact_spec`: the spec ready for exact algebra (floats rational, constant
  angles with non-algebraic cosines named);
- :func:`spherical_wrist`: whether the last three joints form a spherical wrist,
  proved symbolically (Spong sec. 4.10): the first two axes are not parallel and
  are coplanar, the point c where they meet is a constant, and the third axis
  passes through c; each identity is checked exactly by
  :func:`robotspec.algebra.trig.is_zero`;
- generic (seeded) parameter values and configurations, and the numeric rank.

Singularity analysis, inverse kinematics and sweeps all ask these questions.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
import sympy

from robotspec.algebra.trig import exact, is_zero
from robotspec.kinematics.model import angle_coordinates, axis_label, joint_screw, link_transform
from robotspec.spec.errors import RobotspecError
from robotspec.spec.expr import as_sympy
from robotspec.spec.loader import Parameter, RobotSpec

ROWS = ("vx", "vy", "vz", "wx", "wy", "wz")
RANK_TOLERANCE = 1e-9      # singular values below this times the largest count as zero
SEED = 20240601            # generic configurations and parameter values: deterministic


@dataclass(frozen=True)
class ReferencePoint:
    """The point whose velocity the linear rows give, and the body whose angular velocity counts.

    The point is ``offset`` in frame ``anchor`` (0: frame 0 of the robot, i:
    link i's frame); ``body`` is the link whose chain gives the columns.
    """

    kind: str
    name: str
    body: int
    anchor: int
    offset: tuple[sympy.Expr, sympy.Expr, sympy.Expr]


def end_effector_point(spec: RobotSpec) -> ReferencePoint:
    tool = spec.tool[:3, 3]
    return ReferencePoint("end_effector", "end effector", spec.end_effector, spec.end_effector, tuple(tool))


def link_point(spec: RobotSpec, name: str) -> ReferencePoint:
    link = spec.link_named(name)
    if link is None:
        names = ", ".join(link.name for link in spec.links)
        raise RobotspecError(f"--point '{name}' is not wrist, end_effector or a link; the links are {names}")
    zero = sympy.Integer(0)
    return ReferencePoint("link", f"origin of {link.name}", link.index, link.index, (zero, zero, zero))


def exact_spec(spec: RobotSpec, values: Mapping | None = None) -> tuple[RobotSpec, bool, dict]:
    """``spec`` ready for exact algebra: ``values`` substituted into every DH row, base and
    tool, floats made rational (so that sums cancel exactly; a sine or cosine of a constant in a
    general joint's origin, base or tool is a number, made rational too), and each constant angle whose
    cosine is not algebraic (a twist of 0.5 rad, an offset theta = q + 1.2, the constant part of
    a moving origin's roll, pitch or yaw) replaced by a
    symbol, given as a parameter with that value. Returns the spec, whether there were
    floats, and {symbol: original value} to put the constants back."""
    floats = False
    constants: dict = {}
    parameters = list(spec.parameters)

    def fix(expr):
        nonlocal floats
        expr = as_sympy(expr).subs(values) if values else as_sympy(expr)
        expr = _numeric_trig(expr)
        exact_expr, had = exact(expr)
        floats |= had
        return exact_expr

    def angle(expr, name):
        original = as_sympy(expr).subs(values) if values else as_sympy(expr)
        constant, _ = original.as_independent(*spec.coordinates, as_Add=True)
        if constant.is_number and constant != 0 and not (constant / sympy.pi).is_Rational:
            symbol = sympy.Symbol(name, real=True)
            constants[symbol] = constant
            parameters.append(Parameter(name, symbol, fix(constant)))
            return fix(original - constant) + symbol
        return fix(original)

    def general(link):
        if link.origin is None:
            return {}
        value = angle(link.value, f"_value[{link.index}]") if link.joint == "revolute" else fix(link.value)
        moving = None
        if link.moving_origin is not None:
            xyz, rpy = link.moving_origin
            moving = (tuple(fix(x) for x in xyz), tuple(angle(x, f"_rpy[{link.index},{k}]") for k, x in enumerate(rpy)))
        return {"origin": sympy.ImmutableMatrix(link.origin.applyfunc(fix)), "axis": tuple(fix(x) for x in link.axis),
                "value": value, "moving_origin": moving}

    links = tuple(replace(link, a=fix(link.a), alpha=angle(link.alpha, f"_alpha[{link.index}]"), d=fix(link.d),
                          theta=angle(link.theta, f"_theta[{link.index}]"), **general(link)) for link in spec.links)
    base = sympy.ImmutableMatrix(spec.base.applyfunc(fix))
    tool = sympy.ImmutableMatrix(spec.tool.applyfunc(fix))
    return replace(spec, links=links, base=base, tool=tool, parameters=tuple(parameters)), floats, constants


def angle_parameters(spec: RobotSpec) -> tuple[sympy.Symbol, ...]:
    """The parameters that appear in a DH row's twist or joint angle (Corke's Stanford arm's
    theta3 = -pi/2 on its prismatic joint): a symbolic angle there makes the link's entries
    sines and cosines of a symbol that is no coordinate, outside the polynomial algebra of
    robotspec.algebra.trig, so a symbolic derivation (ik) gives them their values."""
    found = set()
    for link in spec.links:
        for entry in (link.alpha, link.theta):
            found |= as_sympy(entry).free_symbols - set(spec.coordinates)
    return tuple(p.symbol for p in spec.parameters if p.symbol in found)


def _numeric_trig(expr: sympy.Expr) -> sympy.Expr:
    """``expr`` with each sine, cosine or tangent of a constant that is not a rational multiple of
    pi (a URDF's rpy of 1 rad: cos(1)) replaced by its value as a 17-digit Float: a number, which
    :func:`robotspec.algebra.trig.exact` then makes rational like any other decimal."""
    numbers = {f: sympy.Float(f.evalf(17), 17) for f in expr.atoms(sympy.sin, sympy.cos, sympy.tan)
               if f.args[0].is_number and not (f.args[0] / sympy.pi).is_Rational}
    return expr.xreplace(numbers) if numbers else expr


@dataclass(frozen=True)
class SphericalWrist:
    """The last three joints of the end effector's chain and whether they form a spherical wrist.

    ``center`` is the wrist centre in frame ``anchor`` (the frame of the link
    before the wrist); ``reason`` says what was proved, or what fails.
    """

    spherical: bool
    links: tuple[int, ...]
    coordinates: tuple[sympy.Symbol, ...]
    axes: tuple[str, ...]
    anchor: int
    center: tuple[sympy.Expr, ...] | None
    reason: str

    def point(self, spec: RobotSpec) -> ReferencePoint:
        return ReferencePoint("wrist", "wrist centre", spec.end_effector, self.anchor, self.center)


def _vanishes(vector) -> bool:
    return all(is_zero(entry) for entry in vector)


def spherical_wrist(spec: RobotSpec) -> SphericalWrist:
    """Detect a spherical wrist, proved symbolically (module docstring, step 1)."""
    chain = spec.chain(spec.end_effector)
    wrist = chain[-3:]
    names = tuple(axis_label(spec, link) for link in wrist)
    indices = tuple(link.index for link in wrist)
    coordinates = tuple(q for q in spec.coordinates
                        if any(link.joint == "revolute" and link.joint_value.has(q) for link in wrist))
    anchor = wrist[0].parent if len(wrist) == 3 else 0

    def verdict(ok: bool, reason: str, center=None) -> SphericalWrist:
        return SphericalWrist(ok, indices, coordinates, names, anchor, center, reason)

    if len(chain) < 3:
        return verdict(False, f"the end effector's chain has {len(chain)} joints; a spherical wrist needs three")
    if any(link.joint != "revolute" for link in wrist):
        kinds = ", ".join(f"joint {link.index} {link.joint}" for link in wrist)
        return verdict(False, f"the last three joints are not all revolute ({kinds})")
    frames = {anchor: sympy.eye(4)}
    for link in wrist:
        frames[link.index] = (frames[link.parent] * link_transform(spec, link)).applyfunc(sympy.expand)
    lines = [tuple(v.applyfunc(sympy.expand) for v in joint_screw(spec, frames, link)) for link in wrist]
    (z1, o1), (z2, o2), (z3, o3) = lines
    for (za, _), (zb, _), a, b in ((lines[0], lines[1], 0, 1), (lines[1], lines[2], 1, 2)):
        if _vanishes(za.cross(zb)):
            return verdict(False, f"axes {names[a]} and {names[b]} are parallel, so the three axes cannot meet in one point")
    normal = z1.cross(z2)
    if not _vanishes([(o2 - o1).dot(normal)]):
        return verdict(False, f"axes {names[0]} and {names[1]} do not intersect (their common normal is not zero)")
    along = sympy.cancel(((o2 - o1).cross(z2)).dot(normal) / normal.dot(normal))
    at_zero = {q: 0 for q in coordinates}
    constant = sympy.cancel(along.subs(at_zero))
    if not _vanishes([along - constant]):
        return verdict(False, f"the point where {names[0]} and {names[1]} meet moves with the wrist joints")
    center = (o1 + z1 * constant).applyfunc(sympy.expand)
    if not _vanishes((center - o3).cross(z3)):
        return verdict(False, f"axis {names[2]} misses the point where {names[0]} and {names[1]} meet")
    if not _vanishes((center - o2).cross(z2)):
        return verdict(False, f"axis {names[1]} misses the point where {names[0]} and {names[2]} meet")
    where = ", ".join(sympy.sstr(c) for c in center)
    return verdict(True, f"axes {', '.join(names)} meet at [{where}] in frame {anchor} for every configuration "
                   f"(identities in {', '.join(q.name for q in coordinates)} proved exactly)",
                   tuple(center))


def generic_parameters(spec: RobotSpec, rng, fixed: Mapping | None = None) -> dict:
    """A value for every parameter: ``fixed``, else the spec's, else a generic one in [0.3, 1.3]."""
    values = {}
    for p in spec.parameters:
        if fixed and p.symbol in fixed:
            values[p.symbol] = fixed[p.symbol]
        elif p.value is not None:
            values[p.symbol] = p.value
        else:
            values[p.symbol] = sympy.Rational(int(rng.integers(30, 130)), 100)
    return values


def generic_configuration(spec: RobotSpec, rng) -> dict:
    """Generic coordinates, exact with two decimals: angles in (-3, 3), lengths in [0.3, 1.3]."""
    angles = angle_coordinates(spec)
    values = {}
    for q in spec.coordinates:
        if q in angles:
            values[q] = sympy.Rational(int(rng.integers(-300, 300)), 100)
        else:
            values[q] = sympy.Rational(int(rng.integers(30, 130)), 100)
    return values


def numeric_rank(matrix: np.ndarray, scale: float | None = None) -> int:
    """Rank by singular values: those above RANK_TOLERANCE times ``scale`` (default: the
    largest singular value; give the matrix's generic size when all of them may shrink,
    as a 1 x 1 Jacobian's does)."""
    values = np.linalg.svd(np.asarray(matrix, dtype=float), compute_uv=False)
    reference = scale if scale is not None else (values[0] if values.size else 0.0)
    if values.size == 0 or reference == 0:
        return 0
    return int(np.sum(values > RANK_TOLERANCE * reference))


def task_rows(matrices: Sequence[np.ndarray]) -> tuple[str, ...]:
    """The rows of J the task Jacobian keeps, chosen by the generic rank r at ``matrices``
    (J at generic configurations), the same rule as robotspec.compile.kinematics.task_rows: the
    linear rows alone if they reach r (x, y for a planar 2R), else the angular rows
    alone (a wrist), else rows of all six, linear first, each kept when it raises the
    rank (x, y, yaw for a planar 3R; x, y, z, yaw for a SCARA)."""
    rank = max(numeric_rank(m) for m in matrices)

    def greedy(candidates) -> list[int]:
        chosen: list[int] = []
        for i in candidates:
            if len(chosen) < rank and max(numeric_rank(m[chosen + [i], :]) for m in matrices) > len(chosen):
                chosen.append(i)
        return chosen

    for candidates in ((0, 1, 2), (3, 4, 5)):
        chosen = greedy(candidates)
        if len(chosen) == rank:
            return tuple(ROWS[i] for i in chosen)
    return tuple(ROWS[i] for i in greedy(range(6)))
