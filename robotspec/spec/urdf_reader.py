"""The kept URDF elements -> a validated :class:`~robotspec.spec.urdf_model.UrdfRobot`.

Every problem is a :class:`Diagnostic` at the line and column of the element
concerned, ``ur5.urdf:108:3: <joint name="elbow_joint">: axis is zero``; the
reader collects all it finds before raising them. Decimals within 1e-9 of 0
(xyz) or of a multiple of pi/2 (rpy, after an exact reduction) become exact
(:func:`~robotspec.spec.decimals.snap`), so that a UR5's frames print with c1,
s23 as in a textbook. An element robotspec reads once (``<origin>``,
``<axis>``, ``<limit>``, ``<mass>``, ...) is an error where it appears twice:
the second would otherwise be dropped unseen.
"""

from __future__ import annotations

import difflib
import math
import os
from dataclasses import replace

import numpy as np
import sympy

from robotspec.spec.decimals import exact, snap
from robotspec.spec.errors import Diagnostic, Location, SpecError
from robotspec.spec.expr import MAX_MAGNITUDE
from robotspec.spec.transforms import rpy_transform
from robotspec.spec.urdf_model import (KINDS, MOVING, REFUSED_KINDS, Inertial, Mimic, PointSpringData, UrdfJoint,
                                       UrdfLink, UrdfRobot)
from robotspec.spec.urdf_xml import Element, printable, read_xml


class _Reader:
    """Validates the element tree, collecting every located error."""

    def __init__(self, path: str, ignore_mimic: bool = False):
        self.path, self.ignore_mimic = path, ignore_mimic
        self.errors: list[Diagnostic] = []
        self.warnings: list[Diagnostic] = []
        self.snapped = 0

    def error(self, where: Element | Location, message: str) -> None:
        """A located error about an element (or a parsed link or joint, by its Location)."""
        where = where.location if isinstance(where, Element) else where
        self.errors.append(Diagnostic(self.path, where.line, where.col, f"{where.element}: {message}"))

    def one(self, parent: Element, tag: str) -> Element | None:
        """The <tag> child of ``parent``, None when absent; a second one is an error (it would be ignored)."""
        found = parent.find_all(tag)
        if len(found) > 1:
            self.error(found[1], f"appears twice in {parent.describe()}; expected one <{tag}>")
        return found[0] if found else None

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
        if abs(value) > MAX_MAGNITUDE:
            self.error(element, f"{key}=\"{_clip(text)}\" is larger than {MAX_MAGNITUDE:g} in magnitude (the bound "
                       "of every number robotspec reads)")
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
        if any(abs(v) > MAX_MAGNITUDE for v in values):
            self.error(element, f"{key}=\"{_clip(text)}\" has a number larger than {MAX_MAGNITUDE:g} in magnitude "
                       "(the bound of every number robotspec reads)")
            return None
        return values

    def origin(self, parent: Element) -> tuple[tuple, tuple]:
        """(xyz, rpy) of the parent element's <origin>, snapped (:func:`snap`)."""
        found = self.one(parent, "origin")
        zero = (sympy.Integer(0),) * 3
        if found is None:
            return zero, zero
        xyz = self.triple(found, "xyz")
        rpy = self.triple(found, "rpy")
        return (self.snap_all(xyz, 0.0) if xyz else zero), (self.snap_all(rpy, math.pi / 2) if rpy else zero)

    def snap_all(self, values, step) -> tuple:
        result = []
        for value in values:
            exact, changed = snap(value, step)
            self.snapped += changed
            result.append(exact)
        return tuple(result)

    # -- elements -------------------------------------------------------------
    def robot(self, root: Element) -> UrdfRobot:
        if root.tag != "robot":
            self.error(root, "the root element is not <robot>; expected a URDF")
            self.fail()
        name = root.attrib.get("name") or _stem(self.path)
        links, joints = {}, {}
        readers = {"link": (self.link, links), "joint": (self.joint, joints)}
        for element in root.children:
            if element.tag not in readers:
                continue
            read, table = readers[element.tag]
            item = read(element)
            if item is None:
                continue
            if item.name in table:
                self.error(element, f"{element.tag} name '{item.name}' is used twice (first at line "
                           f"{table[item.name].where.line})")
            else:
                table[item.name] = item
        self.fail()
        if not links:
            self.error(root, "has no <link>; expected at least one")
            self.fail()
        parent_joint, children = {}, {}
        for joint in joints.values():
            for role, link in (("parent", joint.parent), ("child", joint.child)):
                if link not in links:
                    self.error(joint.where, f"{role} link '{link}' is not a link{suggest(link, links)}")
            if joint.child in parent_joint:
                first = joints[parent_joint[joint.child]]
                self.error(joint.where, f"link '{joint.child}' already has a parent joint ('{first.name}', line "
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
            self.error(joint.where, f"the joints through link '{cyclic[0]}' make a cycle; expected a tree")
        joints = self.free_mimics(joints)
        self.fail()
        for joint in joints.values():
            if joint.mimic is not None:
                self.check_mimic(joint, joints)
        self.fail()
        gravity_element = self.one(root, "robotspec_gravity")
        gravity = self.triple(gravity_element, "xyz") if gravity_element is not None else None
        springs = []
        for element in root.find_all("robotspec_point_spring"):
            link = element.attrib.get("link", "")
            if link not in links:
                self.error(element, f"link '{link}' is not a link{suggest(link, links)}")
            point, anchor = self.triple(element, "point"), self.triple(element, "anchor")
            k = self.number(element, "k", required=True)
            springs.append(PointSpringData(element.attrib.get("name") or f"spring{len(springs) + 1}", link,
                                           point, anchor, k))
        self.fail()
        return UrdfRobot(name=name, path=self.path, links=links, joints=joints, root=roots[0], snapped=self.snapped,
                         parent_joint=parent_joint, children=children, gravity=gravity,
                         point_springs=tuple(springs), warnings=tuple(self.warnings))

    def free_mimics(self, joints: dict) -> dict:
        """``joints`` with each mimic of a joint that is not a joint, or does not move, refused; with
        ignore_mimic dropped instead (the joint read as an independent one) with a warning."""
        result = dict(joints)
        for joint in joints.values():
            if joint.mimic is None:
                continue
            leader = joints.get(joint.mimic.leader)
            if leader is not None and leader.moving:
                continue
            problem = (f"mimics '{joint.mimic.leader}', which is not a joint{suggest(joint.mimic.leader, joints)}"
                       if leader is None else f"mimics '{leader.name}', a {leader.kind} joint, which does not move")
            if self.ignore_mimic:
                result[joint.name] = replace(joint, mimic=None)
                self.warnings.append(Diagnostic(self.path, joint.where.line, joint.where.col,
                                                f"{joint.where.element}: {problem}; read as an independent joint "
                                                "(--ignore-mimic)", "warning"))
            else:
                self.error(joint.where, f"{problem}; expected a moving joint (fix the URDF, or pass --ignore-mimic "
                           "to read this joint as an independent one)")
        return result

    def check_mimic(self, joint: UrdfJoint, joints) -> None:
        """A mimic chain ends at a joint that is not a mimic: no cycle."""
        seen, current = [joint.name], joint
        while current.mimic is not None:
            leader = joints[current.mimic.leader]
            if leader.name in seen:
                self.error(joint.where, f"mimic joints make a cycle ({' -> '.join([*seen, leader.name])})")
                return
            seen.append(leader.name)
            current = leader

    def link(self, element: Element) -> UrdfLink | None:
        name = element.attrib.get("name")
        if not name:
            self.error(element, "missing attribute name")
            return None
        found = self.one(element, "inertial")
        inertial = self.inertial(found, element) if found is not None else None
        return UrdfLink(name, inertial, element.location)

    def inertial(self, element: Element, link: Element) -> Inertial | None:
        xyz, rpy = self.origin(element)
        masses = self.one(element, "mass")
        mass = self.number(masses, "value", required=True) if masses is not None else None
        if masses is None:
            self.error(element, f"in {link.describe()}: missing <mass>")
        elif mass is not None and mass < 0:
            self.error(masses, f"in {link.describe()}: mass {mass:g} is negative; expected a mass >= 0")
        tensor = self.one(element, "inertia")
        entries = {key: 0.0 for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
        if tensor is not None:
            for key in entries:
                entries[key] = self.number(tensor, key, default=0.0)
        if mass is None:
            return None
        rotation = np.array(rpy_transform((0, 0, 0), rpy)[:3, :3].tolist(), dtype=float)
        e = entries
        local = np.array([[e["ixx"], e["ixy"], e["ixz"]], [e["ixy"], e["iyy"], e["iyz"]],
                          [e["ixz"], e["iyz"], e["izz"]]])
        return Inertial(mass, np.array([float(v) for v in xyz]), rotation @ local @ rotation.T)

    def joint(self, element: Element) -> UrdfJoint | None:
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
            found = self.one(element, role)
            link = found.attrib.get("link") if found is not None else None
            if not link:
                self.error(element, f"missing <{role} link=\"...\">")
            ends[role] = link
        xyz, rpy = self.origin(element)
        axis = (sympy.Integer(1), sympy.Integer(0), sympy.Integer(0))
        axes = self.one(element, "axis")
        if axes is not None and kind in MOVING:
            raw = self.triple(axes, "xyz", default=(1.0, 0.0, 0.0))
            if raw is not None:
                norm = math.hypot(*raw)   # no overflow: 1e200 1e200 0 is a direction
                if norm <= 1e-12:
                    self.error(element, "axis is zero; expected a direction")
                else:
                    axis = tuple(snap(v / norm, 0.0)[0] for v in raw)
                    if sum(1 for a in axis if a != 0) == 1:
                        axis = tuple(sympy.Integer(int(math.copysign(1, float(a)))) if a != 0 else a for a in axis)
        limits = velocity = effort = None
        found = self.one(element, "limit")
        if found is not None and kind in ("revolute", "prismatic", "continuous"):
            velocity, effort = (self.rate_bound(found, key, element) for key in ("velocity", "effort"))
        if found is not None and kind in ("revolute", "prismatic"):
            lower = self.number(found, "lower", 0.0)
            upper = self.number(found, "upper", 0.0)
            if lower is not None and upper is not None:
                if lower > upper:
                    self.error(found, f"in {element.describe()}: lower {lower:g} > upper {upper:g}; "
                               "expected lower <= upper")
                elif lower != upper:
                    limits = (lower, upper)
        damping = friction = None
        found = self.one(element, "dynamics")
        if found is not None and kind in MOVING:
            damping = self.number(found, "damping")
            friction = self.number(found, "friction")
            for key, value in (("damping", damping), ("friction", friction)):
                if value is not None and value < 0:
                    self.error(found, f"in {element.describe()}: {key} {value:g} is negative; expected >= 0")
        mimic = None
        found = self.one(element, "mimic")
        if found is not None and kind in MOVING:
            leader = found.attrib.get("joint")
            if not leader:
                self.error(found, f"in {element.describe()}: missing attribute joint")
            else:
                multiplier = exact(self.number(found, "multiplier", 1.0))
                offset = exact(self.number(found, "offset", 0.0))
                mimic = Mimic(leader, multiplier, offset)
        motor = spring = None
        found = self.one(element, "robotspec_motor")
        if found is not None:
            motor = (self.number(found, "inertia", required=True), self.number(found, "gear_ratio", 1.0))
        friction_terms = []
        found = self.one(element, "robotspec_friction")
        for key in ("viscous", "offset", "smooth"):
            if found is not None and key in found.attrib:
                friction_terms.append((key, self.number(found, key)))
        found = self.one(element, "robotspec_spring")
        if found is not None:
            spring = (self.number(found, "k", required=True), self.number(found, "rest", 0.0))
        if None in ends.values() or None in (motor or ()) or None in (spring or ()):
            return None
        if any(value is None for _, value in friction_terms):
            return None
        return UrdfJoint(motor=motor, spring=spring, friction_terms=tuple(friction_terms), name=name, kind=kind, parent=ends["parent"], child=ends["child"], xyz=xyz, rpy=rpy,
                         axis=axis, limits=limits, velocity=velocity, effort=effort, damping=damping,
                         friction=friction, mimic=mimic, where=element.location)


def read_urdf(data, path: str = "<urdf>", ignore_mimic: bool = False) -> UrdfRobot:
    """Parse and validate URDF text ``data`` (bytes, text, or a binary file object read as a stream),
    reported as coming from ``path``. With ``ignore_mimic`` a mimic of a joint that does not exist
    (or does not move) is dropped with a warning, the joint read as an independent one."""
    data = data.encode() if isinstance(data, str) else data
    if path.endswith(".xacro"):
        raise SpecError([Diagnostic(path, 1, 1, "this is a xacro file; run xacro first (xacro robot.urdf.xacro > "
                                    "robot.urdf) and give robotspec the URDF it writes")])
    document = read_xml(data, path)
    robot = _Reader(path, ignore_mimic).robot(document.root)
    return replace(robot, warnings=document.warnings + robot.warnings)


def read_urdf_file(path: str | os.PathLike, ignore_mimic: bool = False) -> UrdfRobot:
    """Read and validate the URDF file at ``path``, streamed (:func:`read_urdf`)."""
    path = os.fspath(path)
    try:
        with open(path, "rb") as handle:
            return read_urdf(handle, path, ignore_mimic)
    except OSError as exc:
        raise SpecError([Diagnostic(path, 1, 1, f"cannot read URDF: {exc.strerror or exc}")]) from None


def _clip(text: str, width: int = 40) -> str:
    text = printable(text)
    return text if len(text) <= width else text[:width] + "..."


def _stem(path: str) -> str:
    base = path.replace("\\", "/").rsplit("/", 1)[-1]
    return base.rsplit(".", 1)[0] if "." in base else base


def suggest(word: str, choices) -> str:
    """' (did you mean 'a' or 'b'?)' for the names in ``choices`` close to ``word``, or ''."""
    close = difflib.get_close_matches(word, list(choices), n=3)
    return " (did you mean " + " or ".join(f"'{c}'" for c in close) + "?)" if close else ""
