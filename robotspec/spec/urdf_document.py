"""A validated URDF robot -> spec YAML text in the general-joint syntax, each line with its URDF source.

The robot becomes a spec in the general-joint syntax (docs/spec-format.md):
one spec link per moving joint (revolute, continuous, prismatic), named after
the joint's child link, its coordinate named after the joint (made a valid
identifier where it must be, :func:`identifier`). Fixed joints are merged: the
child link is welded to the body it hangs on, its transform folded into the
origins of the joints below it, and its inertial lumped exactly into that body
(:func:`~robotspec.spec.urdf_model.lump`). A mimic joint's displacement is
``multiplier * q_leader + offset`` of its leader's coordinate. The document's
``notes`` say what the conversion did (the tip chosen and why, names changed,
decimals snapped); ``robotspec info`` prints them.
"""

from __future__ import annotations

import keyword
import os
import re
import unicodedata
from dataclasses import dataclass

import numpy as np
import sympy

from robotspec.spec.decimals import SNAP_TOLERANCE, expression_text, number_text, vector_text
from robotspec.spec.errors import Diagnostic, Location, SpecError, printable
from robotspec.spec.expr import RESERVED
from robotspec.spec.transforms import rpy_from_rotation
from robotspec.spec.urdf_model import Inertial, UrdfJoint, UrdfRobot, lump
from robotspec.spec.urdf_reader import suggest

OUTPUT_LIKE = re.compile(r"[cs][1-9][0-9]*|.+_d?dot|t|tau_.+")  # the output's c1, q1_dot; the samples' t, tau_q1
"""Names that read like the output's abbreviations (c1 = cos q1) or rates (q1_dot, q1_ddot)."""


@dataclass(frozen=True)
class SpecDocument:
    """The spec YAML of a URDF, each line's URDF source line, and what the conversion did.

    ``notes`` are sentences for the user: the tip chosen, coordinates renamed,
    decimals snapped, mass welded to the base.
    """

    text: str
    source_lines: tuple[Location | int, ...]
    notes: tuple[str, ...]
    tip: str
    coordinates: tuple[str, ...]


def identifier(name: str, taken, index: int | None = None) -> str:
    """``name`` as a coordinate name, deterministically (docs/spec-format.md, "URDF input").

    Accents are folded (é -> e) and every other character that is not an ASCII
    letter, digit or _ becomes _; leading _ are dropped (kept for generated
    code); a leading digit gets ``q_``, and a name with nothing left is
    ``q<index>`` (``q`` without an index); a Python keyword, a function or
    constant of the expressions, ``g``, or a name that reads like the output's
    ``c1``/``s23`` or ``x_dot``/``x_ddot``, or like a column of the samples (``t``,
    ``tau_x``) gets ``_joint``; then ``_2``, ``_3``, ...
    until it is not in ``taken``.
    """
    folded = "".join(c for c in unicodedata.normalize("NFKD", name) if not unicodedata.combining(c))
    result = re.sub(r"[^0-9A-Za-z_]", "_", folded).lstrip("_")
    if not result:
        result = f"q{index}" if index is not None else "q"
    if result[0].isdigit():
        result = "q_" + result
    if result in RESERVED or result == "g" or keyword.iskeyword(result) or OUTPUT_LIKE.fullmatch(result):
        result += "_joint"
    base, k = result, 2
    while result in taken:
        result, k = f"{base}_{k}", k + 1
    return result


def coordinate_names(order) -> dict[str, str]:
    """{joint name: coordinate name} of the moving joints in ``order`` that mimic none (:func:`identifier`)."""
    names: dict[str, str] = {}
    for joint in order:
        if joint.mimic is None:
            names[joint.name] = identifier(joint.name, set(names.values()), len(names) + 1)
    return names


class YamlLines:
    """YAML lines, each with where in the URDF it comes from: an element's :class:`Location` or a line (1)."""

    def __init__(self):
        self.lines: list[str] = []
        self.sources: list[int] = []

    def add(self, text: str, source: Location | int = 1) -> None:
        self.lines.append(text)
        self.sources.append(source)


def quote(text: str) -> str:
    """``text`` as a YAML double-quoted scalar that reads back as the same text: every character YAML
    prints as itself (any script, emoji) written as itself, the others (controls, line separators,
    U+FEFF, U+FFFE, ...) and the quote and backslash as escapes."""
    return '"' + "".join(_yaml_character(c) for c in str(text)) + '"'


def _yaml_character(char: str) -> str:
    code = ord(char)
    if char in '"\\':
        return "\\" + char
    if 0x20 <= code <= 0x7E or (0xA0 <= code <= 0xD7FF and code not in (0x2028, 0x2029)) \
            or 0xE000 <= code <= 0xFFFD and code != 0xFEFF or code >= 0x10000:
        return char
    return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}"


def joint_lines(joint: UrdfJoint) -> list[str]:
    """The spec lines a moving joint adds to its link beyond geometry and inertia (4-space indent):
    limits, damping, ``<dynamics friction>`` as the Coulomb friction (with robotspec_friction's
    viscous, offset, smooth), the robotspec extensions, and the velocity and effort limits."""
    lines = []
    if joint.limits is not None:
        lines.append(f"    limits: [{number_text(joint.limits[0])}, {number_text(joint.limits[1])}]")
    if joint.damping:
        lines.append(f"    damping: {number_text(joint.damping)}")
    if joint.motor is not None:
        lines.append(f"    motor: {{inertia: {number_text(joint.motor[0])}, gear_ratio: {number_text(joint.motor[1])}}}")
    if joint.spring is not None:
        lines.append(f"    spring: {{k: {number_text(joint.spring[0])}, rest: {number_text(joint.spring[1])}}}")
    terms = (([("coulomb", joint.friction)] if joint.friction else []) + list(joint.friction_terms))
    if any(key != "smooth" for key, _ in terms):
        lines.append("    friction: {" + ", ".join(f"{key}: {number_text(value)}" for key, value in terms) + "}")
    for key, value in (("velocity_limit", joint.velocity), ("effort_limit", joint.effort)):
        if value is not None:
            lines.append(f"    {key}: {number_text(value)}")
    return lines


def inertial_lines(inertial: Inertial) -> list[str]:
    """mass, com and inertia of a body as spec lines (4-space indent)."""
    i, c = inertial.inertia, inertial.com
    return [f"    mass: {number_text(inertial.mass)}",
            f"    com: [{', '.join(number_text(_zero_noise(v)) for v in c)}]",
            f"    inertia: {{ixx: {number_text(_zero_noise(i[0, 0]))}, iyy: {number_text(_zero_noise(i[1, 1]))}, "
            f"izz: {number_text(_zero_noise(i[2, 2]))}, ixy: {number_text(_zero_noise(i[0, 1]))}, "
            f"ixz: {number_text(_zero_noise(i[0, 2]))}, iyz: {number_text(_zero_noise(i[1, 2]))}}}"]


def _zero_noise(value: float) -> float:
    """Rotation noise below 1e-15 (products with cos(pi/2) = 6e-17) is zero."""
    return 0.0 if abs(value) < 1e-15 else float(value)


def point_spring_lines(robot: UrdfRobot, body: dict, to_body) -> list[str]:
    """The spec's ``springs`` section: each point carried into its body's frame by ``to_body(link)`` (4x4)."""
    if not robot.point_springs:
        return []
    lines = ["springs:"]
    for spring in robot.point_springs:
        point = to_body(spring.link) @ np.array([*spring.point, 1.0])
        lines += [f"  - name: {quote(spring.name)}", f"    link: {quote(body[spring.link])}",
                  f"    point: [{', '.join(number_text(_zero_noise(v)) for v in point[:3])}]",
                  f"    anchor: [{', '.join(number_text(v) for v in spring.anchor)}]",
                  f"    k: {number_text(spring.k)}"]
    return lines


def gravity_line(robot: UrdfRobot) -> list[str]:
    return [f"gravity: [{', '.join(number_text(g) for g in robot.gravity)}]"] if robot.gravity is not None else []


@dataclass(frozen=True)
class Bodies:
    """The rigid bodies of a URDF once fixed joints are merged.

    ``order``: the moving joints, depth first from the root (children in
    document order); ``body[link]``: the child link of the moving joint the
    link is welded to ('' for the base); ``weld[link]``: the link's frame in
    its body's frame (exact 4x4); ``parts[body]``: [(Inertial, weld)] of every
    link welded into that body.
    """

    order: tuple
    body: dict
    weld: dict
    parts: dict


def welded(robot: UrdfRobot) -> Bodies:
    """Merge the fixed joints of ``robot`` (:class:`Bodies`)."""
    body, weld = {robot.root: ""}, {robot.root: sympy.ImmutableMatrix.eye(4)}
    order, stack = [], [robot.root]
    while stack:
        link = stack.pop()
        for joint_name in reversed(robot.children.get(link, ())):
            joint = robot.joints[joint_name]
            if joint.moving:
                body[joint.child], weld[joint.child] = joint.child, sympy.ImmutableMatrix.eye(4)
            else:
                body[joint.child] = body[link]
                weld[joint.child] = _clean(weld[link] * joint.origin)
            stack.append(joint.child)
        if link in robot.parent_joint and robot.joints[robot.parent_joint[link]].moving:
            order.append(robot.joints[robot.parent_joint[link]])
    parts: dict[str, list] = {}
    for name, link in robot.links.items():
        if link.inertial is not None:
            parts.setdefault(body[name], []).append((link.inertial, weld[name]))
    return Bodies(tuple(order), body, weld, parts)


def spec_document(robot: UrdfRobot, tip: str | None = None) -> SpecDocument:
    """The spec YAML (general joints) equivalent to ``robot``, with ``tip`` as the end effector.

    ``tip`` defaults to :meth:`UrdfRobot.default_tip`. Spec links follow the
    tree depth first; each moving joint is a link named after its child link.
    """
    path = robot.path
    notes = []
    if tip is None:
        choice = robot.tip_choice()
        tip = choice.link
        coupled = (f" that leaves out the mimic-coupled joints {', '.join(printable(j) for j in choice.coupled)} "
                   "(a gripper's, not the tip)") if choice.coupled else ""
        notes.append(f"end effector: link '{printable(tip)}', the leaf of the longest chain ({choice.moving} moving "
                     f"joints){coupled}; choose another with --tip LINK")
    elif tip not in robot.links:
        raise SpecError([Diagnostic(path, 1, 1, f"--tip '{printable(tip)}' is not a link of {printable(robot.name)}"
                                    f"{suggest(tip, robot.links)}")])
    bodies = welded(robot)
    order, body, weld = bodies.order, bodies.body, bodies.weld
    if not order:
        raise SpecError([Diagnostic(path, 1, 1, f"{printable(robot.name)} has no moving joint (revolute, continuous or "
                                    "prismatic); nothing to analyse")])
    if body[tip] == "":
        raise SpecError([Diagnostic(path, robot.links[tip].where.line, robot.links[tip].where.col,
                                    f"{robot.links[tip].where.element}: the end effector is welded to the base "
                                    "(no moving joint above it); choose another with --tip LINK")])
    # coordinates
    names = coordinate_names(order)
    for joint in order:
        if joint.mimic is None and names[joint.name] != joint.name:
            notes.append(f"joint '{printable(joint.name)}': coordinate named {names[joint.name]} (a valid identifier)")
    mimics = any(joint.mimic is not None for joint in order)
    parts = bodies.parts
    base_mass = sum(inertial.mass for inertial, _ in parts.get("", []))
    if base_mass:
        notes.append(f"mass welded to the base ({base_mass:g} kg) does not move and is left out")
    if robot.snapped:
        notes.append(f"snapped {robot.snapped} xyz/rpy decimal{'s' if robot.snapped != 1 else ''} within "
                     f"{SNAP_TOLERANCE:g} of 0 or a multiple of pi/2 to exact values")

    out = YamlLines()
    out.add(f"# {printable(robot.name)}: converted from {printable(os.path.basename(path))} by robotspec convert.")
    for note in notes:
        out.add(f"# {note}")
    out.add("robotspec: 1")
    out.add(f"name: {quote(robot.name)}")
    out.add(f"source: {quote('URDF ' + os.path.basename(path))}")
    if mimics:
        out.add("coordinates: [" + ", ".join(names[j.name] for j in order if j.mimic is None) + "]")
    for text in gravity_line(robot):
        out.add(text)
    out.add("links:")
    previous = ""
    for joint in order:
        general_link_lines(out, robot, bodies, joint, body[joint.parent] != previous, mimics, names)
        previous = joint.child
    tip_body = body[tip]
    if tip_body != order[-1].child:
        out.add(f"end_effector: {quote(tip_body)}", robot.links[tip].where)
    if weld[tip] != sympy.eye(4):
        tool = weld[tip]
        out.add(f"tool: {{xyz: {vector_text(tool[:3, 3])}, rpy: {vector_text(rpy_from_rotation(tool[:3, :3]))}}}",
                robot.links[tip].where)
    for text in point_spring_lines(robot, body, lambda link: np.array(sympy.Matrix(weld[link]).evalf(17).tolist(),
                                                                        dtype=float)):
        out.add(text)
    return SpecDocument("\n".join(out.lines) + "\n", tuple(out.sources), tuple(notes), tip,
                        tuple(names[j.name] for j in order if j.mimic is None))


def general_link_lines(out: YamlLines, robot: UrdfRobot, bodies: Bodies, joint: UrdfJoint, with_parent: bool,
                       mimics: bool, names, before=None) -> None:
    """The spec link of a moving joint as a general joint: name, kind, ``parent`` (``with_parent``),
    the coordinate (``value:`` when the file has mimics), origin and axis, the child body's lumped
    inertial and :func:`joint_lines`. The origin is the joint's in its parent body's frame, or
    ``before`` (a 4x4 sympy matrix: the parent's frame as written, to the parent body's URDF frame)
    times it."""
    line, parent, weld = joint.where, bodies.body[joint.parent], bodies.weld
    out.add(f"  - name: {quote(joint.child)}", line)
    out.add(f"    joint: {'prismatic' if joint.kind == 'prismatic' else 'revolute'}", line)
    if with_parent:
        out.add(f"    parent: {quote(parent) if parent else 'base'}", line)
    if mimics:
        out.add(f"    value: {quote(mimic_value(robot, joint, names))}", line)
    elif joint.mimic is None:
        out.add(f"    variable: {names[joint.name]}", line)
    if weld[joint.parent] == sympy.eye(4) and before is None:
        xyz, rpy = joint.xyz, joint.rpy
    else:
        origin = _clean((before if before is not None else sympy.eye(4)) * weld[joint.parent] * joint.origin)
        xyz, rpy = origin[:3, 3], rpy_from_rotation(origin[:3, :3])
    out.add(f"    origin: {{xyz: {vector_text(xyz)}, rpy: {vector_text(rpy)}}}", line)
    out.add(f"    axis: {vector_text(joint.axis)}", line)
    inertial = lump(bodies.parts.get(joint.child, []))
    if inertial is not None:
        for text in inertial_lines(inertial):
            out.add(text, robot.links[joint.child].where)
    for text in joint_lines(joint):
        out.add(text, line)


def mimic_value(robot: UrdfRobot, joint: UrdfJoint, names) -> str:
    """A joint's displacement in its coordinates: its own, or multiplier * leader + offset down a mimic chain."""
    scale, shift, current = sympy.Integer(1), sympy.Integer(0), joint
    while current.mimic is not None:
        shift += scale * current.mimic.offset
        scale *= current.mimic.multiplier
        current = robot.joints[current.mimic.leader]
    value = scale * sympy.Symbol(names[current.name]) + shift
    return expression_text(value)


def _clean(matrix) -> sympy.ImmutableMatrix:
    """A product of origins with its Float noise below 1e-15 (1e-17 from cos(pi/4)^2 - 1/2) dropped."""
    def entry(e):
        if e.has(sympy.Float) and e.is_number and abs(float(e)) < 1e-15:
            return sympy.Integer(0)
        return e
    return sympy.ImmutableMatrix(matrix).applyfunc(entry)
