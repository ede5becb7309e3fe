"""A RobotSpec written as URDF (what Pinocchio, yourdfpy and URDF viewers load).

URDF moves a link by ``Origin * Motion``, the motion last; a DH row is
refactored to that form with the transform functions of robotspec.spec.transforms:

- standard DH (Spong eq. 3.10): A = Rz(theta) Tz(d) Tx(a) Rx(alpha) = Motion * Post with
  Motion = Rz(q) (revolute) or Tz(q) (prismatic) and Post = A at the joint offset, so the
  URDF link frame is the DH frame i-1 turned by the joint, and Post moves into the
  origins of the joints below (and the inertial, tool and visuals of the link);
- modified DH (Craig eq. 3.6): A = Rx(alpha) Tx(a) Rz(theta) Tz(d) = Origin * Motion with
  Origin = A at the joint offset (rpy from its rotation matrix), so the URDF link frame is
  the DH frame;
- a general joint is URDF's form already: Origin * Motion(offset) as the origin, its axis.

A joint value affine in the coordinates, ``c_1 q_1 + ... + offset``, becomes one coaxial
URDF joint per term: the first link with coefficient +-1 on q_k owns q_k (a joint named q_k,
its axis -z for -1),
every other term is a ``<mimic joint="q_k" multiplier="c_k"/>`` joint through a massless
link; the offset goes into the origin. Inertials: ``<origin>`` at Post * com with Post's
rotation as rpy, the spec's inertia entries unchanged (they are in those axes). The end
effector is a link ``tool0`` welded on by a fixed joint carrying Post * tool. Visuals: a
cylinder along each link segment and one along each joint axis.
What URDF cannot say goes into robotspec extension elements, which other URDF readers
ignore: ``<robotspec_gravity xyz/>`` (a gravity other than 9.81 down z),
``<robotspec_motor inertia gear_ratio/>``, ``<robotspec_spring k rest/>`` and
``<robotspec_friction viscous offset smooth/>`` (the Coulomb coefficient is URDF's
``<dynamics friction>``) in a joint,
``<robotspec_point_spring name link point anchor k/>`` (point in the link's URDF frame).
"""

from __future__ import annotations

import math
import re

from xml.sax.saxutils import quoteattr

import numpy as np
import sympy

from robotspec.spec.errors import Diagnostic, RobotspecError, SpecError
from robotspec.spec.expr import as_sympy
from robotspec.spec.loader import RobotSpec
from robotspec.spec.transforms import axis_rotation, dh_modified, dh_standard, translation
from robotspec.spec.urdf import number_text, printable, rpy_from_rotation

SEGMENT_RADIUS = 0.02
AXIS_RADIUS = 0.03
AXIS_LENGTH = 0.1
UNLIMITED_PRISMATIC = 1000.0


def _numeric(matrix) -> np.ndarray:
    return np.array(sympy.Matrix(matrix).evalf(17).tolist(), dtype=float)


def _origin(h: np.ndarray) -> str:
    rpy = rpy_from_rotation(sympy.Matrix(h[:3, :3]))
    xyz = " ".join(number_text(_tidy(v)) for v in h[:3, 3])
    return f'<origin xyz="{xyz}" rpy="{" ".join(_angle(a) for a in rpy)}"/>'


def _angle(value) -> str:
    return repr(float(value)) if float(value) != 0 else "0"


def _tidy(value: float) -> float:
    return 0.0 if abs(value) < 1e-15 else float(value)


def unresolved(spec: RobotSpec, overrides=None) -> list[str]:
    """The parameters a URDF needs values for (every symbol but the coordinates), by name."""
    values = spec.parameter_values(overrides)
    coordinates = set(spec.coordinates)
    used = set()
    for link in spec.links:
        if not link.is_dh:
            used |= link.origin.free_symbols | set().union(*(as_sympy(a).free_symbols for a in link.axis))
            used |= as_sympy(link.value).free_symbols
        for expr in (link.a, link.alpha, link.d, link.theta, link.mass, *link.com, *link.inertia,
                     *(link.limits or ()), link.damping or 0, link.velocity_limit or 0, link.effort_limit or 0,
                     *((link.motor.inertia, link.motor.gear_ratio) if link.motor else ()),
                     *((link.spring.k, link.spring.rest) if link.spring else ()),
                     *((v for v in (link.friction.viscous, link.friction.coulomb, link.friction.offset,
                                      link.friction.smooth) if v is not None) if link.friction else ())):
            used |= as_sympy(expr).free_symbols
    for matrix in (spec.base, spec.tool):
        used |= matrix.free_symbols
    for g in spec.gravity:
        used |= as_sympy(g).free_symbols
    for spring in spec.springs:
        for expr in (*spring.point, *spring.anchor, spring.k):
            used |= as_sympy(expr).free_symbols
    return sorted(s.name for s in used - coordinates if s not in values or values[s] is None)


def _split(spec: RobotSpec, link, values):
    """(Origin, Post, terms [(coordinate, coefficient)], axis) of one link, numerically:
    A_i = Origin * Motion(sum of coefficient * coordinate about/along axis) * Post."""
    value = link.joint_value.subs(values)
    terms = []
    for q in spec.coordinates:
        c = sympy.diff(value, q)
        if c != 0:
            if c.free_symbols:
                raise RobotspecError(f"{spec.path}:{link.position.line}: link '{link.name}': its joint value "
                                     f"{value} is not affine in the coordinates; URDF joints move by "
                                     "multiplier * q + offset only")
            terms.append((q, float(c)))
    offset = value.subs({q: 0 for q in spec.coordinates})
    if link.moving_origin is not None:
        moving = sorted(q.name for q in link.origin.free_symbols & set(spec.coordinates))
        raise RobotspecError(f"{spec.path}:{link.position.line}: link '{link.name}': its origin moves with "
                             f"{', '.join(moving)}; a URDF joint's origin is fixed")
    if not link.is_dh:        # URDF's own form: Origin * Motion(offset) * Motion(c . q)
        axis = [as_sympy(a).subs(values) for a in link.axis]
        motion = axis_rotation(axis, offset) if link.joint == "revolute" else \
            translation(*(offset * a for a in axis))
        return _numeric(link.origin.subs(values) * motion), np.eye(4), terms, np.array(axis, dtype=float)
    row = {key: getattr(link, key).subs(values) for key in ("a", "alpha", "d", "theta")}
    own = "theta" if link.joint == "revolute" else "d"
    for key in ("a", "alpha", "d", "theta"):
        moving = sorted(q.name for q in row[key].free_symbols & set(spec.coordinates)) if key != own else []
        if moving:
            raise RobotspecError(f"{spec.path}:{link.position.line}: link '{link.name}': its {key} moves with "
                                 f"{', '.join(moving)}; a URDF joint moves about or along its one axis only "
                                 f"(expected the coordinates in {own} alone)")
    row[own] = offset
    transform = dh_standard if spec.convention == "standard" else dh_modified
    fixed = _numeric(transform(row["a"], row["alpha"], row["d"], row["theta"]))
    z = np.array([0.0, 0.0, 1.0])
    if spec.convention == "standard":
        return np.eye(4), fixed, terms, z
    return fixed, np.eye(4), terms, z


def owns_earlier(q, k, terms) -> bool:
    """True when q already had its owning joint among the terms before k (q twice in one value)."""
    return any(other == q for other, _ in terms[:k])


def write_urdf(spec: RobotSpec, overrides=None) -> str:
    """The URDF text of ``spec`` (parameters from ``overrides`` first); RobotspecError naming any unknown."""
    missing = unresolved(spec, overrides)
    if missing:
        raise RobotspecError(f"{spec.path}: no value for {', '.join(missing)}; a URDF holds numbers only "
                             f"(give {'it' if len(missing) == 1 else 'each'} one with --set NAME=VALUE)")
    values = spec.parameter_values(overrides)
    check_xml_names(spec)
    split = [_split(spec, link, values) for link in spec.links]
    owner = {}
    for link, (_, _, terms, _) in zip(spec.links, split):
        for q, c in terms:
            if abs(c) == 1 and q not in owner:
                owner[q] = link.index
    for q in spec.coordinates:
        if q not in owner:
            raise RobotspecError(f"{spec.path}: coordinate {q} enters no joint with coefficient +-1; URDF needs one "
                                 "joint whose displacement is the coordinate itself")
    link_names = _Names(link.name for link in spec.links)          # URDF's two name spaces: links, joints
    joint_names = _Names(q.name for q in spec.coordinates)
    root, tool_name = link_names.fresh(spec.base_frame), link_names.fresh("tool0")
    post = spec_frames_in_urdf(spec, values, split)
    lines = ['<?xml version="1.0"?>',
             f"<!-- {printable(spec.name)}: written by robotspec convert from {printable(spec.path)}. -->"]
    lines += [f"<robot name={quoteattr(spec.name)}>",
              '  <material name="robotspec_link"><color rgba="0.6 0.6 0.7 1"/></material>',
              '  <material name="robotspec_axis"><color rgba="0.9 0.5 0.1 1"/></material>',
              f"  <link name={quoteattr(root)}/>"]
    gravity = [float(as_sympy(g).subs(values)) for g in spec.gravity]
    if not np.allclose(gravity, [0, 0, -9.81], atol=1e-12):
        lines.append("  <!-- robotspec extension: other URDF readers assume 9.81 down z -->")
        lines.append(f'  <robotspec_gravity xyz="{" ".join(number_text(g) for g in gravity)}"/>')
    children: dict[int, list] = {}
    for link, (origin, _, _, _) in zip(spec.links, split):
        children.setdefault(link.parent, []).append(post[link.parent] @ origin)
    ee_tool = post[spec.end_effector] @ _numeric(spec.tool.subs(values))
    children.setdefault(spec.end_effector, []).append(ee_tool)
    for link, (origin, p, terms, axis) in zip(spec.links, split):
        parent = root if link.parent == 0 else spec.links[link.parent - 1].name
        kind = link.joint
        for k, (q, c) in enumerate(terms):
            last = k == len(terms) - 1
            child = link.name if last else link_names.fresh(f"{link.name}__{q.name}")
            joint_origin = post[link.parent] @ origin if k == 0 else np.eye(4)
            mimic = not (owner[q] == link.index and abs(c) == 1 and not owns_earlier(q, k, terms))
            joint_name = joint_names.fresh(f"{link.name}__{q.name}") if mimic else q.name
            lines += _joint(joint_name, kind, parent, child, joint_origin, link, values, mimic, q, c, last, axis)
            if not last:
                lines.append(f"  <link name={quoteattr(child)}/>")
            parent = child
        lines += _link(link, p, values, children.get(link.index, []))
    for spring in spec.springs:
        point = post[spring.link] @ np.array([*(float(as_sympy(v).subs(values)) for v in spring.point), 1.0])
        anchor = [float(as_sympy(v).subs(values)) for v in spring.anchor]
        lines.append(f"  <robotspec_point_spring name={quoteattr(spring.name)} "
                     f"link={quoteattr(spec.links[spring.link - 1].name)} "
                     f'point="{" ".join(number_text(_tidy(v)) for v in point[:3])}" '
                     f'anchor="{" ".join(number_text(v) for v in anchor)}" '
                     f'k="{number_text(float(as_sympy(spring.k).subs(values)))}"/>')
    lines.append(f'  <joint name={quoteattr(joint_names.fresh(tool_name + "_joint"))} type="fixed">')
    lines.append(f"    <parent link={quoteattr(spec.links[spec.end_effector - 1].name)}/>")
    lines.append(f"    <child link={quoteattr(tool_name)}/>")
    lines.append(f"    {_origin(ee_tool)}")
    lines.append("  </joint>")
    lines.append(f"  <link name={quoteattr(tool_name)}/>")
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


class _Names:
    """One URDF name space (links, or joints): the spec's own names first, then each generated
    name made unique by a suffix ``_2``, ``_3``, ... (``base_link`` beside a user's
    ``base_link``, ``b__q1`` beside a link the user called ``b__q1``)."""

    def __init__(self, taken):
        self.taken = set(taken)

    def fresh(self, wanted: str) -> str:
        name, k = wanted, 1
        while name in self.taken:
            k += 1
            name = f"{wanted}_{k}"
        self.taken.add(name)
        return name


# XML 1.0's characters (production [2] Char): the others cannot be written in an XML document at all
_NOT_XML = re.compile("[^\t\n\r\u0020-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")


def spec_frames_in_urdf(spec: RobotSpec, values, split=None) -> dict[int, np.ndarray]:
    """{link index: P_i}: the spec's frame H_0^i is the written URDF link's frame times P_i (the standard DH
    row's fixed part, the identity otherwise); P_0 the spec's base transform, in the URDF's root link."""
    split = split if split is not None else [_split(spec, link, values) for link in spec.links]
    post = {0: _numeric(spec.base.subs(values))}
    for link, (_, p, _, _) in zip(spec.links, split):
        post[link.index] = p
    return post


def root_link_name(spec: RobotSpec) -> str:
    """The written URDF's root link: the spec's base_frame, suffixed when a link has that name (as write_urdf)."""
    return _Names(link.name for link in spec.links).fresh(spec.base_frame)


def check_xml_names(spec: RobotSpec) -> None:
    """Refuse a name the URDF would have to hold that has a character XML 1.0 forbids (NUL, other
    C0 controls but tab and newline, U+FFFE, U+FFFF, a lone surrogate): located at its spec line."""
    named = [("the robot's name", spec.name, (_line_of_key(spec, "name"), 1))]
    named += [(f"link {link.index}'s name", link.name, (link.position.line, link.position.col)) for link in spec.links]
    named += [("a spring's name", spring.name, (_line_of_key(spec, "springs"), 1)) for spring in spec.springs]
    for what, name, (line, col) in named:
        bad = _NOT_XML.search(name)
        if bad:
            raise SpecError([Diagnostic(spec.path, line, col, f"{what} '{printable(name)}' has the character "
                                        f"U+{ord(bad[0]):04X}, which XML 1.0 cannot hold; a URDF cannot name it "
                                        "(rename it in the spec)")])


def _line_of_key(spec: RobotSpec, key: str) -> int:
    """The line of the spec's top-level ``key:`` (1 when it is not written out)."""
    try:
        with open(spec.path, encoding="utf-8", errors="replace") as handle:
            for number, line in enumerate(handle, 1):
                if re.match(rf"{key}\s*:", line):
                    return number
    except OSError:
        pass
    return 1


def _bound(link, key: str, bound, values) -> str:
    """A velocity or effort limit as URDF text: finite and >= 0 once --set has given its parameters."""
    number = float(bound.subs(values))
    if not 0 <= number < math.inf:
        raise RobotspecError(f"link '{link.name}': its {key}_limit is {number:g} with the values given; expected "
                             "a finite bound >= 0")
    return number_text(number)


def _joint(name, kind, parent, child, origin, link, values, mimic, q, c, last, axis) -> list[str]:
    limits = link.limits if not mimic else None
    if kind == "revolute":
        urdf_type = "revolute" if limits is not None else "continuous"
    else:
        urdf_type = "prismatic"
    out = [f"  <joint name={quoteattr(name)} type=\"{urdf_type}\">",
           f"    <parent link={quoteattr(parent)}/>",
           f"    <child link={quoteattr(child)}/>",
           f"    {_origin(origin)}",
           f'    <axis xyz="{" ".join(number_text(_tidy(v)) for v in (-axis if (c == -1 and not mimic) else axis))}"/>']
    rates = " ".join(f'{key}="{_bound(link, key, bound, values) if bound is not None and not mimic else 0}"'
                     for key, bound in (("effort", link.effort_limit), ("velocity", link.velocity_limit)))
    if limits is not None:
        lo, hi = (float(v.subs(values)) for v in limits)
        out.append(f'    <limit lower="{number_text(lo)}" upper="{number_text(hi)}" {rates}/>')
    elif urdf_type == "prismatic":
        out.append("    <!-- no limits in the spec; URDF requires some -->")
        out.append(f'    <limit lower="{-UNLIMITED_PRISMATIC:g}" upper="{UNLIMITED_PRISMATIC:g}" {rates}/>')
    elif not mimic and (link.effort_limit is not None or link.velocity_limit is not None):
        out.append(f"    <limit {rates}/>")
    if mimic:
        out.append(f"    <mimic joint={quoteattr(q.name)} multiplier=\"{number_text(c)}\" offset=\"0\"/>")
    friction = link.friction if last else None
    dynamics = []
    if last and link.damping is not None:
        dynamics.append(f'damping="{number_text(float(link.damping.subs(values)))}"')
    if friction is not None and friction.coulomb is not None:
        dynamics.append(f'friction="{number_text(float(friction.coulomb.subs(values)))}"')
    if dynamics:
        out.append(f"    <dynamics {' '.join(dynamics)}/>")
    others = [(key, getattr(friction, key)) for key in ("viscous", "offset", "smooth")
              if friction is not None and getattr(friction, key) is not None]
    if others:
        out.append("    <robotspec_friction " + " ".join(f'{key}="{number_text(float(v.subs(values)))}"'
                                                        for key, v in others) + "/>")
    if last and link.motor is not None:
        out.append(f'    <robotspec_motor inertia="{number_text(float(link.motor.inertia.subs(values)))}" '
                   f'gear_ratio="{number_text(float(link.motor.gear_ratio.subs(values)))}"/>')
    if last and link.spring is not None:
        out.append(f'    <robotspec_spring k="{number_text(float(link.spring.k.subs(values)))}" '
                   f'rest="{number_text(float(link.spring.rest.subs(values)))}"/>')
    out.append("  </joint>")
    return out


def _link(link, post: np.ndarray, values, segments) -> list[str]:
    out = [f"  <link name={quoteattr(link.name)}>"]
    mass = float(link.mass.subs(values))
    if link.has_inertia:
        com = post @ np.array([*(float(as_sympy(c).subs(values)) for c in link.com), 1.0])
        h = post.copy()
        h[:3, 3] = com[:3]
        i = np.array(sympy.Matrix(link.inertia).subs(values).evalf(17).tolist(), dtype=float)
        out += ["    <inertial>", f"      {_origin(h)}", f'      <mass value="{number_text(mass)}"/>',
                f'      <inertia ixx="{number_text(i[0, 0])}" ixy="{number_text(i[0, 1])}" ixz="{number_text(i[0, 2])}" '
                f'iyy="{number_text(i[1, 1])}" iyz="{number_text(i[1, 2])}" izz="{number_text(i[2, 2])}"/>',
                "    </inertial>"]
    out += _cylinder(np.zeros(3), np.array([0, 0, AXIS_LENGTH / 2]), AXIS_RADIUS, "robotspec_axis", centred=True)
    for target in segments:
        out += _cylinder(np.zeros(3), target[:3, 3], SEGMENT_RADIUS, "robotspec_link")
    out.append("  </link>")
    return out


def _cylinder(start, end, radius, material, centred=False) -> list[str]:
    """A visual cylinder from ``start`` to ``end`` (centred: about ``start``, twice as long)."""
    direction = end - start
    length = float(np.linalg.norm(direction)) * (2 if centred else 1)
    if length < 1e-9:
        return []
    z = direction / np.linalg.norm(direction)
    h = np.eye(4)
    h[:3, 3] = start if centred else (start + end) / 2
    h[:3, :3] = _rotation_onto(z)
    return ["    <visual>", f"      {_origin(h)}",
            f'      <geometry><cylinder radius="{radius:g}" length="{number_text(length)}"/></geometry>',
            f'      <material name="{material}"/>', "    </visual>"]


def _rotation_onto(z: np.ndarray) -> np.ndarray:
    """A rotation taking the z axis onto the unit vector ``z``."""
    helper = np.array([1.0, 0, 0]) if abs(z[0]) < 0.9 else np.array([0, 1.0, 0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])
