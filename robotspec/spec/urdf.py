"""URDF (XML) -> the same :class:`RobotSpec` the YAML loader builds.

A URDF is untrusted input. It is parsed by defusedxml's expat parser with
document type declarations, entity declarations and external references all
refused, so nothing is fetched, no file is opened and no entity can expand;
xacro sources (``<xacro:...>`` elements, ``${...}`` substitutions) are refused
with "run xacro first". Every problem is a :class:`Diagnostic` at the line and
column of the element concerned, ``ur5.urdf:118:3: <joint name="elbow_joint">:
axis is zero``.

The robot becomes a spec in the general-joint syntax (GENERAL_JOINT.md,
docs/spec-format.md): one spec link per moving joint (revolute, continuous,
prismatic), named after the joint's child link, its coordinate named after the
joint (made a valid identifier where it must be). URDF semantics are kept:
the joint's frame relative to its parent link is ``Origin(xyz, rpy) Motion``
with ``Origin = Trans(xyz) Rz(yaw) Ry(pitch) Rx(roll)``. Fixed joints are
merged: the child link is welded to the body it hangs on, its transform folded
into the origins of the joints below it, and its inertial lumped exactly into
that body (mass, centre of mass, inertia by the parallel-axis theorem,
:func:`lump`). A mimic joint's displacement is ``multiplier * q_leader +
offset`` of its leader's coordinate. Floating and planar joints are refused.

Decimals within 1e-9 of 0 (xyz) or of a multiple of pi/2 (rpy) become exact
(:func:`snap`), so that a UR5's frames print with c1, s23 as in a textbook.

:func:`read_urdf` parses and validates; :func:`spec_document` turns the robot
into spec YAML text (the text ``robotspec convert`` writes, with each line's
URDF source line); :func:`loads_urdf` loads that text with the YAML loader, and
reports any problem it finds at the URDF's line.
"""

from __future__ import annotations

import json
import math
import os
import re
from dataclasses import dataclass, field, replace

import numpy as np
import sympy

from robotspec.spec.errors import Diagnostic, SpecError
from robotspec.spec.expr import RESERVED, as_sympy
from robotspec.spec.transforms import rpy_transform

MAX_BYTES = 50_000_000
SNAP_TOLERANCE = 1e-9
MOVING = ("revolute", "continuous", "prismatic")
KINDS = (*MOVING, "fixed")
REFUSED_KINDS = ("floating", "planar")
XACRO_NAMESPACE = "http://www.ros.org/wiki/xacro"
_COMMENT = re.compile(rb"<!--.*?-->", re.S)
_XACRO_TAG = re.compile(rb"<\s*xacro:|\$\{|\$\(")


# ----------------------------------------------------------------------------
# the parsed robot


@dataclass(frozen=True)
class Located:
    """Where an element starts: 1-based line and column, and how it prints (``<joint name="x">``)."""

    line: int
    col: int
    element: str


@dataclass(frozen=True)
class Inertial:
    """A URDF <inertial>: mass, COM and the inertia about the COM, all in the link's frame.

    The URDF gives the inertia in the frame ``origin`` (xyz, rpy) at the COM;
    here it is already rotated into the link frame: I_link = R I R^T.
    """

    mass: float
    com: np.ndarray
    inertia: np.ndarray


@dataclass(frozen=True)
class UrdfLink:
    name: str
    inertial: Inertial | None
    where: Located


@dataclass(frozen=True)
class Mimic:
    leader: str
    multiplier: sympy.Expr
    offset: sympy.Expr


@dataclass(frozen=True)
class PointSpringData:
    """A robotspec point spring: ``point`` in link ``link``'s frame, ``anchor`` in the world frame."""

    name: str
    link: str
    point: tuple
    anchor: tuple
    k: float


@dataclass(frozen=True)
class UrdfJoint:
    """One <joint>; ``origin`` is the exact 4x4 Origin(xyz, rpy), ``axis`` a unit vector."""

    name: str
    kind: str
    parent: str
    child: str
    xyz: tuple
    rpy: tuple
    axis: tuple
    limits: tuple | None
    velocity: float | None
    effort: float | None
    damping: float | None
    friction: float | None
    mimic: Mimic | None
    where: Located
    motor: tuple | None = None     # robotspec extension <robotspec_motor inertia gear_ratio/>
    friction_terms: tuple = ()     # robotspec extension <robotspec_friction viscous offset smooth/>: ((key, value),)
    spring: tuple | None = None    # robotspec extension <robotspec_spring k rest/>

    @property
    def origin(self) -> sympy.ImmutableMatrix:
        return rpy_transform(self.xyz, self.rpy)

    @property
    def moving(self) -> bool:
        return self.kind in MOVING


@dataclass(frozen=True)
class UrdfRobot:
    """A validated URDF: links and joints by name, the root link, and how many decimals were snapped."""

    name: str
    path: str
    links: dict
    joints: dict
    root: str
    snapped: int
    parent_joint: dict = field(repr=False)
    children: dict = field(repr=False)
    gravity: tuple | None = None   # robotspec extension <robotspec_gravity xyz/>
    point_springs: tuple = ()      # robotspec extension <robotspec_point_spring name link point anchor k/>

    def chain(self, link: str) -> list[UrdfJoint]:
        """The joints from the root down to ``link``, root first."""
        joints = []
        while link in self.parent_joint:
            joint = self.joints[self.parent_joint[link]]
            joints.append(joint)
            link = joint.parent
        return joints[::-1]

    def leaves(self) -> list[str]:
        return [name for name in self.links if not self.children.get(name)]

    def default_tip(self) -> str:
        """The leaf with the most moving joints above it (then the most joints, then document order)."""
        def depth(leaf):
            chain = self.chain(leaf)
            return (sum(j.moving for j in chain), len(chain))
        leaves = self.leaves()
        best = max(depth(leaf) for leaf in leaves)
        return next(leaf for leaf in leaves if depth(leaf) == best)


# ----------------------------------------------------------------------------
# parsing


class _Element:
    """A minimal element tree node with its position (defusedxml's ElementTree keeps none)."""

    __slots__ = ("tag", "attrib", "children", "line", "col")

    def __init__(self, tag, attrib, line, col):
        self.tag, self.attrib, self.children, self.line, self.col = tag, attrib, [], line, col

    def find_all(self, tag):
        return [child for child in self.children if child.tag == tag]

    def describe(self) -> str:
        name = self.attrib.get("name")
        tag = printable(self.tag)
        return f'<{tag} name="{printable(name)}">' if name is not None else f"<{tag}>"


def _parse_xml(data: bytes, path: str) -> _Element:
    """XML bytes -> an _Element tree, through defusedxml (no DTD, no entities, no external references)."""
    from defusedxml import DefusedXmlException
    from defusedxml.ElementTree import DefusedXMLParser
    from xml.etree.ElementTree import ParseError

    stack: list[_Element] = []
    roots: list[_Element] = []

    class Target:
        def start(self, tag, attrib):
            line, col = parser.parser.CurrentLineNumber, parser.parser.CurrentColumnNumber + 1
            element = _Element(tag, dict(attrib), line, col)
            (stack[-1].children if stack else roots).append(element)
            stack.append(element)

        def end(self, tag):
            stack.pop()

        def data(self, text):
            pass

        def close(self):
            return None

    parser = DefusedXMLParser(target=Target(), forbid_dtd=True, forbid_entities=True, forbid_external=True)
    try:
        parser.feed(data)
        parser.close()
    except ParseError as exc:
        line, col = exc.position
        raise SpecError([Diagnostic(path, line, col + 1, f"not well-formed XML: {_expat_message(exc)}")]) from None
    except DefusedXmlException as exc:
        line = parser.parser.CurrentLineNumber
        col = parser.parser.CurrentColumnNumber + 1
        raise SpecError([Diagnostic(path, line, col, f"{_defused_message(exc)}; a URDF needs none")]) from None
    except RecursionError:
        raise SpecError([Diagnostic(path, 1, 1, "XML nested too deeply")]) from None
    if not roots:
        raise SpecError([Diagnostic(path, 1, 1, "no XML element; expected <robot>")])
    return roots[0]


def _expat_message(exc) -> str:
    return re.sub(r":\s*line \d+, column \d+$", "", str(exc))


def _defused_message(exc) -> str:
    kind = type(exc).__name__
    return {"DTDForbidden": "a document type declaration (<!DOCTYPE>) is not allowed",
            "EntitiesForbidden": "an entity declaration (<!ENTITY>) is not allowed",
            "ExternalReferenceForbidden": "an external reference is not allowed"}.get(kind, f"refused XML ({kind})")


class _Reader:
    """Validates the element tree, collecting every located error."""

    def __init__(self, path: str):
        self.path = path
        self.errors: list[Diagnostic] = []
        self.snapped = 0

    def error(self, element: _Element, message: str) -> None:
        self.errors.append(Diagnostic(self.path, element.line, element.col, f"{element.describe()}: {message}"))

    def fail(self) -> None:
        if self.errors:
            raise SpecError(sorted(set(self.errors), key=lambda d: (d.line, d.col, d.message)))

    # -- numbers --------------------------------------------------------------
    def number(self, element, key, default=None, required=False) -> float | None:
        text = element.attrib.get(key)
        if text is None:
            if required:
                self.error(element, f"missing attribute {key}; expected a number")
            return default
        try:
            value = float(text)
        except ValueError:
            self.error(element, f"{key}=\"{_clip(text)}\" is not a number")
            return default
        if not math.isfinite(value):
            self.error(element, f"{key}=\"{_clip(text)}\" is not finite; expected a finite number")
            return default
        return value

    def rate_bound(self, limit, key, joint) -> float | None:
        """``<limit velocity|effort>`` as a bound >= 0, or None when absent or 0 (the value URDF
        writers put where they have none: read as "not given", not as "cannot move")."""
        value = self.number(limit, key)
        if value is not None and value < 0:
            self.error(limit, f"in {joint.describe()}: {key} {value:g} is negative; expected a bound >= 0")
            return None
        return value or None

    def triple(self, element, key, default=(0.0, 0.0, 0.0)) -> tuple | None:
        text = element.attrib.get(key)
        if text is None:
            return default
        parts = text.split()
        if len(parts) != 3:
            self.error(element, f"{key}=\"{_clip(text)}\" has {len(parts)} numbers; expected 3")
            return None
        try:
            values = tuple(float(p) for p in parts)
        except ValueError:
            self.error(element, f"{key}=\"{_clip(text)}\" is not three numbers")
            return None
        if not all(math.isfinite(v) for v in values):
            self.error(element, f"{key}=\"{_clip(text)}\" is not finite; expected finite numbers")
            return None
        return values

    def origin(self, parent: _Element) -> tuple[tuple, tuple]:
        """(xyz, rpy) of the parent element's <origin>, snapped (:func:`snap`)."""
        found = parent.find_all("origin")
        zero = (sympy.Integer(0),) * 3
        if not found:
            return zero, zero
        if len(found) > 1:
            self.error(found[1], f"appears twice in {parent.describe()}; expected one <origin>")
        xyz = self.triple(found[0], "xyz")
        rpy = self.triple(found[0], "rpy")
        return (self.snap_all(xyz, 0.0) if xyz else zero), (self.snap_all(rpy, math.pi / 2) if rpy else zero)

    def snap_all(self, values, step) -> tuple:
        result = []
        for value in values:
            exact, changed = snap(value, step)
            self.snapped += changed
            result.append(exact)
        return tuple(result)

    # -- elements -------------------------------------------------------------
    def robot(self, root: _Element) -> UrdfRobot:
        if root.tag != "robot":
            self.error(root, "the root element is not <robot>; expected a URDF")
            self.fail()
        name = root.attrib.get("name") or _stem(self.path)
        links, joints = {}, {}
        for element in root.children:
            if element.tag == "link":
                link = self.link(element)
                if link is None:
                    continue
                if link.name in links:
                    self.error(element, f"link name '{link.name}' is used twice (first at line {links[link.name].where.line})")
                else:
                    links[link.name] = link
            elif element.tag == "joint":
                joint = self.joint(element)
                if joint is None:
                    continue
                if joint.name in joints:
                    self.error(element, f"joint name '{joint.name}' is used twice (first at line {joints[joint.name].where.line})")
                else:
                    joints[joint.name] = joint
        self.fail()
        if not links:
            self.error(root, "has no <link>; expected at least one")
            self.fail()
        parent_joint, children = {}, {}
        for joint in joints.values():
            for role, link in (("parent", joint.parent), ("child", joint.child)):
                if link not in links:
                    self.error(_at(joint), f"{role} link '{link}' is not a link{_suggest(link, links)}")
            if joint.child in parent_joint:
                first = joints[parent_joint[joint.child]]
                self.error(_at(joint), f"link '{joint.child}' already has a parent joint ('{first.name}', line "
                           f"{first.where.line}); expected a tree")
            elif joint.child in links and joint.parent in links:
                parent_joint[joint.child] = joint.name
                children.setdefault(joint.parent, []).append(joint.name)
        self.fail()
        roots = [name for name in links if name not in parent_joint]
        if len(roots) != 1:
            if not roots:
                self.error(root, "every link has a parent joint: the joints make a cycle; expected a tree")
            else:
                self.error(root, f"{len(roots)} links have no parent joint ({', '.join(roots[:5])}); "
                           "expected one root link (a URDF is one tree)")
            self.fail()
        reached, stack = {roots[0]}, [roots[0]]
        while stack:
            for joint_name in children.get(stack.pop(), ()):
                child = joints[joint_name].child
                if child not in reached:
                    reached.add(child)
                    stack.append(child)
        cyclic = [name for name in links if name not in reached]
        if cyclic:
            joint = joints[parent_joint[cyclic[0]]]
            self.error(_at(joint), f"the joints through link '{cyclic[0]}' make a cycle; expected a tree")
        for joint in joints.values():
            if joint.mimic is not None:
                self.check_mimic(joint, joints)
        self.fail()
        gravity = None
        for element in root.find_all("robotspec_gravity"):
            gravity = self.triple(element, "xyz")
        springs = []
        for element in root.find_all("robotspec_point_spring"):
            link = element.attrib.get("link", "")
            if link not in links:
                self.error(element, f"link '{link}' is not a link{_suggest(link, links)}")
            point, anchor = self.triple(element, "point"), self.triple(element, "anchor")
            k = self.number(element, "k", required=True)
            springs.append(PointSpringData(element.attrib.get("name") or f"spring{len(springs) + 1}", link,
                                           point, anchor, k))
        self.fail()
        return UrdfRobot(name=name, path=self.path, links=links, joints=joints, root=roots[0], snapped=self.snapped,
                         parent_joint=parent_joint, children=children, gravity=gravity,
                         point_springs=tuple(springs))

    def check_mimic(self, joint: UrdfJoint, joints) -> None:
        seen, current = [joint.name], joint
        while current.mimic is not None:
            leader = joints.get(current.mimic.leader)
            if leader is None:
                self.error(_at(current), f"mimics '{current.mimic.leader}', which is not a joint"
                           f"{_suggest(current.mimic.leader, joints)}")
                return
            if not leader.moving:
                self.error(_at(current), f"mimics '{leader.name}', a {leader.kind} joint; expected a moving joint")
                return
            if leader.name in seen:
                self.error(_at(joint), f"mimic joints make a cycle ({' -> '.join([*seen, leader.name])})")
                return
            seen.append(leader.name)
            current = leader

    def link(self, element: _Element) -> UrdfLink | None:
        name = element.attrib.get("name")
        if not name:
            self.error(element, "missing attribute name")
            return None
        inertials = element.find_all("inertial")
        if len(inertials) > 1:
            self.error(inertials[1], f"appears twice in {element.describe()}; expected one <inertial>")
        inertial = self.inertial(inertials[0], element) if inertials else None
        return UrdfLink(name, inertial, Located(element.line, element.col, element.describe()))

    def inertial(self, element: _Element, link: _Element) -> Inertial | None:
        xyz, rpy = self.origin(element)
        masses = element.find_all("mass")
        mass = self.number(masses[0], "value", required=True) if masses else None
        if not masses:
            self.error(element, f"in {link.describe()}: missing <mass>")
        elif mass is not None and mass < 0:
            self.error(masses[0], f"in {link.describe()}: mass {mass:g} is negative; expected a mass >= 0")
        tensors = element.find_all("inertia")
        entries = {key: 0.0 for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
        if tensors:
            for key in entries:
                entries[key] = self.number(tensors[0], key, default=0.0)
        if mass is None:
            return None
        rotation = np.array(rpy_transform((0, 0, 0), rpy)[:3, :3].tolist(), dtype=float)
        e = entries
        local = np.array([[e["ixx"], e["ixy"], e["ixz"]], [e["ixy"], e["iyy"], e["iyz"]],
                          [e["ixz"], e["iyz"], e["izz"]]])
        return Inertial(mass, np.array([float(v) for v in xyz]), rotation @ local @ rotation.T)

    def joint(self, element: _Element) -> UrdfJoint | None:
        name = element.attrib.get("name")
        kind = element.attrib.get("type")
        if not name:
            self.error(element, "missing attribute name")
            return None
        if kind in REFUSED_KINDS:
            self.error(element, f"{kind} joints are not supported; robotspec models a fixed base and revolute, "
                       "continuous, prismatic and fixed joints")
            return None
        if kind not in KINDS:
            self.error(element, f"type=\"{_clip(kind or '')}\" is not a joint type; expected one of {', '.join(KINDS)}")
            return None
        ends = {}
        for role in ("parent", "child"):
            found = element.find_all(role)
            link = found[0].attrib.get("link") if found else None
            if not link:
                self.error(element, f"missing <{role} link=\"...\">")
            ends[role] = link
        xyz, rpy = self.origin(element)
        axis = (sympy.Integer(1), sympy.Integer(0), sympy.Integer(0))
        axes = element.find_all("axis")
        if axes and kind in MOVING:
            raw = self.triple(axes[0], "xyz", default=(1.0, 0.0, 0.0))
            if raw is not None:
                norm = math.sqrt(sum(v * v for v in raw))
                if norm <= 1e-12:
                    self.error(element, "axis is zero; expected a direction")
                else:
                    axis = tuple(snap(v / norm, 0.0)[0] for v in raw)
                    if sum(1 for a in axis if a != 0) == 1:
                        axis = tuple(sympy.Integer(int(math.copysign(1, float(a)))) if a != 0 else a for a in axis)
        limits = velocity = effort = None
        found = element.find_all("limit")
        if found and kind in ("revolute", "prismatic", "continuous"):
            velocity, effort = (self.rate_bound(found[0], key, element) for key in ("velocity", "effort"))
        if found and kind in ("revolute", "prismatic"):
            lower = self.number(found[0], "lower", 0.0)
            upper = self.number(found[0], "upper", 0.0)
            if lower is not None and upper is not None:
                if lower > upper:
                    self.error(found[0], f"in {element.describe()}: lower {lower:g} > upper {upper:g}; "
                               "expected lower <= upper")
                elif lower != upper:
                    limits = (lower, upper)
        damping = friction = None
        found = element.find_all("dynamics")
        if found and kind in MOVING:
            damping = self.number(found[0], "damping")
            friction = self.number(found[0], "friction")
            for key, value in (("damping", damping), ("friction", friction)):
                if value is not None and value < 0:
                    self.error(found[0], f"in {element.describe()}: {key} {value:g} is negative; expected >= 0")
        mimic = None
        found = element.find_all("mimic")
        if found and kind in MOVING:
            leader = found[0].attrib.get("joint")
            if not leader:
                self.error(found[0], f"in {element.describe()}: missing attribute joint")
            else:
                multiplier = _exact(self.number(found[0], "multiplier", 1.0))
                offset = _exact(self.number(found[0], "offset", 0.0))
                mimic = Mimic(leader, multiplier, offset)
        motor = spring = None
        for element_ in element.find_all("robotspec_motor"):
            motor = (self.number(element_, "inertia", required=True), self.number(element_, "gear_ratio", 1.0))
        friction_terms = []
        for element_ in element.find_all("robotspec_friction"):
            for key in ("viscous", "offset", "smooth"):
                if key in element_.attrib:
                    friction_terms.append((key, self.number(element_, key)))
        for element_ in element.find_all("robotspec_spring"):
            spring = (self.number(element_, "k", required=True), self.number(element_, "rest", 0.0))
        if None in ends.values() or None in (motor or ()) or None in (spring or ()):
            return None
        if any(value is None for _, value in friction_terms):
            return None
        return UrdfJoint(motor=motor, spring=spring, friction_terms=tuple(friction_terms), name=name, kind=kind, parent=ends["parent"], child=ends["child"], xyz=xyz, rpy=rpy,
                         axis=axis, limits=limits, velocity=velocity, effort=effort, damping=damping,
                         friction=friction, mimic=mimic, where=Located(element.line, element.col, element.describe()))


def _at(joint: UrdfJoint) -> _Element:
    """A stand-in element for an error about a parsed joint."""
    element = _Element("joint", {"name": joint.name}, joint.where.line, joint.where.col)
    return element


def read_urdf(data: bytes | str, path: str = "<urdf>") -> UrdfRobot:
    """Parse and validate URDF text ``data`` (reported as coming from ``path``)."""
    data = data if isinstance(data, bytes) else data.encode()
    if path.endswith(".xacro"):
        raise SpecError([Diagnostic(path, 1, 1, "this is a xacro file; run xacro first (xacro robot.urdf.xacro > "
                                    "robot.urdf) and give robotspec the URDF it writes")])
    if len(data) > MAX_BYTES:
        raise SpecError([Diagnostic(path, 1, 1, f"file is {len(data)} bytes; a URDF this large "
                                    f"(over {MAX_BYTES} bytes) is refused")])
    xacro = _XACRO_TAG.search(_COMMENT.sub(lambda m: re.sub(rb"[^\n]", b" ", m.group()), data))  # not in comments
    if xacro is not None:
        line = data.count(b"\n", 0, xacro.start()) + 1
        col = xacro.start() - (data.rfind(b"\n", 0, xacro.start()) + 1) + 1
        raise SpecError([Diagnostic(path, line, col, "xacro markup (<xacro:...> or ${...}); run xacro first and "
                                    "give robotspec the URDF it writes")])
    root = _parse_xml(data, path)
    for element in _walk(root):
        if element.tag.startswith("{" + XACRO_NAMESPACE) or element.tag.startswith("{http://wiki.ros.org/xacro"):
            raise SpecError([Diagnostic(path, element.line, element.col, "xacro markup; run xacro first and give "
                                        "robotspec the URDF it writes")])
    return _Reader(path).robot(root)


def _walk(root: _Element):
    stack = [root]
    while stack:
        element = stack.pop()
        yield element
        stack.extend(element.children)


# ----------------------------------------------------------------------------
# numbers


def snap(value: float, step: float) -> tuple[sympy.Expr, bool]:
    """(exact value, changed): ``value`` within 1e-9 of 0 (step 0) or of k*step (step pi/2) becomes exact.

    Anything else stays a Float. ``changed`` says the exact value differs from the decimal written.
    """
    if abs(value) <= SNAP_TOLERANCE:
        return sympy.Integer(0), value != 0
    if step:
        k = round(value / step)
        if k and abs(value - k * step) <= SNAP_TOLERANCE:
            return sympy.Rational(k, 2) * sympy.pi, True
    return _exact(value), False


def _exact(value: float) -> sympy.Expr:
    """An integral decimal as an Integer (1.0 -> 1), any other as a Float."""
    if float(value).is_integer() and abs(value) < 1e15:
        return sympy.Integer(int(value))
    return sympy.Float(value)


def rpy_from_rotation(rotation) -> tuple[sympy.Expr, sympy.Expr, sympy.Expr]:
    """(roll, pitch, yaw) with R = Rz(yaw) Ry(pitch) Rx(roll) (URDF's convention), snapped like URDF input.

    pitch = atan2(-r31, sqrt(r11^2 + r21^2)), yaw = atan2(r21, r11), roll = atan2(r32, r33);
    at pitch = +-pi/2 (gimbal lock) roll = 0 and yaw = atan2(-r12, r22).
    """
    r = np.array(sympy.Matrix(rotation).evalf(17).tolist(), dtype=float)
    cos_pitch = math.hypot(r[0, 0], r[1, 0])
    pitch = math.atan2(-r[2, 0], cos_pitch)
    if cos_pitch > 1e-12:
        yaw, roll = math.atan2(r[1, 0], r[0, 0]), math.atan2(r[2, 1], r[2, 2])
    else:
        yaw, roll = math.atan2(-r[0, 1], r[1, 1]), 0.0
    return tuple(snap(angle, math.pi / 2)[0] for angle in (roll, pitch, yaw))


def lump(parts) -> Inertial | None:
    """One rigid body from welded ``parts`` [(Inertial, 4x4 transform into the body frame)], exactly.

    m = sum m_k, c = sum m_k c_k / m, I = sum R_k I_k R_k^T + m_k (|d_k|^2 1 - d_k d_k^T), d_k = c_k - c
    (the parallel-axis theorem; every inertia about its own COM).
    """
    moved = []
    for inertial, transform in parts:
        h = np.array(sympy.Matrix(transform).evalf(17).tolist(), dtype=float)
        rotation, offset = h[:3, :3], h[:3, 3]
        moved.append((inertial.mass, rotation @ inertial.com + offset, rotation @ inertial.inertia @ rotation.T))
    if not moved:
        return None
    mass = sum(m for m, _, _ in moved)
    if len(moved) == 1:
        return Inertial(*moved[0])
    com = sum(m * c for m, c, _ in moved) / mass if mass > 0 else moved[0][1]
    inertia = np.zeros((3, 3))
    for m, c, tensor in moved:
        d = c - com
        inertia += tensor + m * (d @ d * np.eye(3) - np.outer(d, d))
    return Inertial(mass, com, inertia)


# ----------------------------------------------------------------------------
# the spec document


@dataclass(frozen=True)
class SpecDocument:
    """The spec YAML of a URDF, each line's URDF source line, and what the conversion did.

    ``notes`` are sentences for the user: the tip chosen, coordinates renamed,
    decimals snapped, mass welded to the base.
    """

    text: str
    source_lines: tuple[int, ...]
    notes: tuple[str, ...]
    tip: str
    coordinates: tuple[str, ...]


def identifier(name: str, taken) -> str:
    """``name`` as a coordinate name: ASCII letters, digits and _; not a number, a function or 'g'; unique."""
    result = re.sub(r"[^0-9A-Za-z_]", "_", name) or "q"
    if result[0].isdigit():
        result = "q_" + result
    if result in RESERVED or result == "g":
        result += "_joint"
    base, k = result, 2
    while result in taken:
        result, k = f"{base}_{k}", k + 1
    return result


class YamlLines:
    """YAML lines, each with where in the URDF it comes from: a :class:`Located` element or a line (1)."""

    def __init__(self):
        self.lines: list[str] = []
        self.sources: list[int] = []

    def add(self, text: str, source: int = 1) -> None:
        self.lines.append(text)
        self.sources.append(source)


def quote(text: str) -> str:
    """A YAML double-quoted scalar (JSON strings are valid YAML)."""
    return json.dumps(text)


def tidy(value: float) -> float:
    """The shortest decimal within 4 ulp of ``value`` (0.39225000000000004 -> 0.39225): noise of the
    arithmetic that composed it, far below any tolerance, dropped so the file reads as written."""
    value = float(value)
    if value == 0 or not math.isfinite(value):
        return value
    for digits in range(1, 18):
        shorter = float(f"{value:.{digits}g}")
        if abs(shorter - value) <= 4 * math.ulp(value):
            return shorter
    return value


def expression_text(value) -> str:
    """An exact value as spec expression text: pi/2, q1 - pi, 0.13585 (each Float as its :func:`tidy` repr)."""
    value = as_sympy(value)
    if value.is_Integer:
        return str(int(value))
    if value.is_number and value.has(sympy.Float):
        return repr(tidy(float(value)))
    floats = sorted(value.atoms(sympy.Float), key=float)
    if not floats:
        return sympy.sstr(value)
    marks = {f: sympy.Symbol(f"_float{k}_") for k, f in enumerate(floats)}
    text = sympy.sstr(value.xreplace(marks))
    for f, mark in marks.items():
        text = text.replace(mark.name, repr(tidy(float(f))))
    return text


def vector_text(values) -> str:
    return "[" + ", ".join(expression_text(v) for v in values) + "]"


def number_text(value: float) -> str:
    """A number as YAML: an integral value below 1e15 as an integer, any other as its :func:`tidy` repr."""
    value = tidy(value)
    return str(int(value)) if value.is_integer() and abs(value) < 1e15 else repr(value)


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
        tip = robot.default_tip()
        moving = sum(j.moving for j in robot.chain(tip))
        notes.append(f"end effector: link '{printable(tip)}', the leaf of the longest chain ({moving} moving joints); "
                     "choose another with --tip LINK")
    elif tip not in robot.links:
        raise SpecError([Diagnostic(path, 1, 1, f"--tip '{printable(tip)}' is not a link of {printable(robot.name)}"
                                    f"{_suggest(tip, robot.links)}")])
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
    names, taken = {}, set()
    for joint in order:
        if joint.mimic is None:
            names[joint.name] = identifier(joint.name, taken)
            taken.add(names[joint.name])
            if names[joint.name] != joint.name:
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


def loads_urdf(data: bytes | str, path: str = "<urdf>", tip: str | None = None):
    """The RobotSpec of URDF text ``data``: :func:`spec_document` loaded by the YAML loader.

    Problems the YAML loader finds are reported at the URDF's line. The
    document's notes become warnings on the spec (robotspec prints them on stderr).
    """
    from robotspec.spec.loader import loads_spec
    robot = read_urdf(data, path)
    document = spec_document(robot, tip)

    def relocate(diagnostic: Diagnostic) -> Diagnostic:
        source = document.source_lines[min(max(diagnostic.line, 1), len(document.source_lines)) - 1]
        if isinstance(source, Located):
            return replace(diagnostic, path=path, line=source.line, col=source.col,
                           message=f"{source.element}: {diagnostic.message}")
        return replace(diagnostic, path=path, line=source, col=1)

    try:
        spec = loads_spec(document.text, path)
    except SpecError as exc:
        raise SpecError([relocate(d) for d in exc.diagnostics]) from None
    notes = tuple(Diagnostic(path, 1, 1, note, "warning") for note in document.notes)
    return replace(spec, warnings=notes + tuple(relocate(w) for w in spec.warnings))


def _read_file(path: str) -> bytes:
    try:
        with open(path, "rb") as handle:
            return handle.read(MAX_BYTES + 1)
    except OSError as exc:
        raise SpecError([Diagnostic(path, 1, 1, f"cannot read URDF: {exc.strerror or exc}")]) from None


def load_urdf_file(path: str | os.PathLike) -> UrdfRobot:
    """Read and validate the URDF file at ``path`` (:func:`read_urdf`)."""
    path = os.fspath(path)
    return read_urdf(_read_file(path), path)


def load_urdf(path: str | os.PathLike, tip: str | None = None):
    """Read the URDF file at ``path`` as a RobotSpec (:func:`loads_urdf`)."""
    path = os.fspath(path)
    return loads_urdf(_read_file(path), path, tip)


# ----------------------------------------------------------------------------
# helpers


def _clip(text: str, width: int = 40) -> str:
    text = printable(text)
    return text if len(text) <= width else text[:width] + "..."


def printable(text: str) -> str:
    """``text`` with every control, non-ASCII and quote character escaped as in JSON (a name from an
    untrusted file reaches a terminal, a YAML comment or an XML comment as one inert line)."""
    return json.dumps(str(text), ensure_ascii=True)[1:-1].replace("--", "-\\u002d")


def _stem(path: str) -> str:
    base = path.replace("\\", "/").rsplit("/", 1)[-1]
    return base.rsplit(".", 1)[0] if "." in base else base


def _suggest(word: str, choices) -> str:
    import difflib
    close = difflib.get_close_matches(word, list(choices), n=3)
    return " (did you mean " + " or ".join(f"'{c}'" for c in close) + "?)" if close else ""
