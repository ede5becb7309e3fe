"""The ``loops:`` section: loop joints that close the link tree into closed chains.

A closed chain is written as its spanning tree (the ``links``, every joint a coordinate)
plus loop joints. Each loop joint joins a frame A fixed on one link to a frame B fixed on
another link or on the base; its type says which relative motions of B against A it allows:

    revolute   rotation about the axis u (given in A)           5 constrained directions
    prismatic  translation along u (given in A)                  5
    universal  rotations about u (fixed in A) and v (fixed in B) 4
    spherical  every rotation about the common point             3
    fixed      none                                              6

``actuated`` names the motorised coordinates; every other coordinate is passive and is
fixed by the loop equations. This module reads and checks the section's structure (names,
types, axes, counts that need no kinematics); the mobility and closure checks that need the
kinematics are robotspec.loops.check's, with the places kept here.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass

import sympy
import yaml

from robotspec.spec.errors import Diagnostic

LOOP_JOINT_KEYS = ("name", "joint", "link", "origin", "to", "to_origin", "axis", "axis2")
LOOPS_KEYS = ("actuated", "joints")
CONSTRAINED = {"revolute": 5, "prismatic": 5, "universal": 4, "spherical": 3, "fixed": 6}
"""Constrained directions of each loop joint type in space (6 minus its freedoms)."""
PLANAR_CONSTRAINED = {"revolute": 2, "prismatic": 2, "fixed": 3}
"""Constrained directions in the plane (3 minus its freedoms), for the planar Grubler-Kutzbach count."""
AXES = {"revolute": 1, "prismatic": 1, "universal": 2, "spherical": 0, "fixed": 0}
MAX_LOOP_JOINTS = 64
"""More loop joints than this are refused (each adds up to 6 equations to every question)."""


@dataclass(frozen=True)
class Place:
    """1-based line and column of a node of the loops section; ``path`` its file when it is not the spec's own
    (a URDF's loops sidecar, robotspec.spec.urdf_loops), else empty."""

    line: int
    col: int
    path: str = ""


@dataclass(frozen=True)
class LoopJoint:
    """A loop joint between frame A = H_0^link origin and frame B = H_0^to to_origin.

    ``link`` and ``to`` are 1-based link indices, 0 for the base. ``axis`` is the unit
    axis u in frame A (revolute, prismatic, universal's first axis), ``axis2`` the unit
    axis v in frame B (universal's second axis, perpendicular to u when assembled).
    """

    name: str
    joint: str
    link: int
    origin: sympy.ImmutableMatrix
    to: int
    to_origin: sympy.ImmutableMatrix
    axis: tuple | None
    axis2: tuple | None
    place: Place

    @property
    def constrained(self) -> int:
        return CONSTRAINED[self.joint]


@dataclass(frozen=True)
class Loops:
    """The loop joints and the actuated coordinates of a closed-chain spec."""

    joints: tuple[LoopJoint, ...]
    actuated: tuple[sympy.Symbol, ...]
    place: Place
    actuated_place: Place

    @property
    def constrained(self) -> int:
        """Sum of the loop joints' constrained directions (the spatial Grubler-Kutzbach deficit)."""
        return sum(joint.constrained for joint in self.joints)


def grubler_kutzbach(tree_freedoms: int, loops: Loops) -> tuple[int, int | None]:
    """(spatial, planar or None) mobility by Grubler-Kutzbach, M = lambda (N - 1 - j) + sum f_i.

    With the tree's N - 1 bodies on N - 1 one-freedom joints (``tree_freedoms`` coordinates)
    and each loop joint adding a joint with f = lambda - c freedoms, this is
    M = tree_freedoms - sum c (lambda = 6), or with the planar c when every loop joint is planar
    (revolute, prismatic, fixed; lambda = 3).
    """
    spatial = tree_freedoms - loops.constrained
    planar = None
    if all(joint.joint in PLANAR_CONSTRAINED for joint in loops.joints):
        planar = tree_freedoms - sum(PLANAR_CONSTRAINED[joint.joint] for joint in loops.joints)
    return spatial, planar


def located(path: str, place: Place, message: str) -> Diagnostic:
    return Diagnostic(place.path or path, place.line, place.col, message)


def _place(node) -> Place:
    if node is None or not hasattr(node, "start_mark"):
        return Place(1, 1)
    return Place(node.start_mark.line + 1, node.start_mark.column + 1)


def read_loops(loader, node, links, coordinates) -> Loops | None:
    """The ``loops`` section read through ``loader`` (robotspec.spec.loader's reader, whose
    ``mapping``, ``vector``, ``origin``, ``word`` and ``error`` record located errors); None without one."""
    if node is None:
        return None
    fields = loader.mapping(node, LOOPS_KEYS, "loops")
    if not fields:
        return None
    names = [link.name for link in links]
    joints = []
    items = loader.sequence(fields["joints"], "loops joints") if "joints" in fields else []
    if "joints" not in fields:
        loader.error(node, "loops: missing 'joints'; expected a list of loop joints {name, joint, link, to, ...}")
    elif not items:
        loader.error(fields["joints"], "loops: 'joints' is empty; expected at least one loop joint")
    if len(items) > MAX_LOOP_JOINTS:
        loader.error(fields["joints"], f"loops: {len(items)} loop joints; expected at most {MAX_LOOP_JOINTS}")
        items = []
    seen = set()
    for k, item in enumerate(items, 1):
        joint = _loop_joint(loader, item, k, names, seen)
        if joint is not None:
            joints.append(joint)
    actuated = _actuated(loader, fields.get("actuated"), node, coordinates)
    if actuated is None or len(joints) != len(items):
        return None
    return Loops(tuple(joints), actuated, _place(node), _place(fields["actuated"]))


def _link_index(loader, node, what, names, base_allowed) -> int | None:
    word = loader.word(node, what, "a link's name" + (" or base" if base_allowed else ""))
    if word is None:
        return None
    if word == "base" and base_allowed:
        return 0
    if word in names:
        return names.index(word) + 1
    close = difflib.get_close_matches(word, names, n=1)
    hint = f" (did you mean '{close[0]}'?)" if close else ""
    loader.error(node, f"{what} '{word}' is not a link{hint}; expected one of "
                 + ", ".join(names) + (", base" if base_allowed else ""))
    return None


def _loop_joint(loader, node, k, names, seen) -> LoopJoint | None:
    what = f"loop joint {k}"
    fields = loader.mapping(node, LOOP_JOINT_KEYS, what)
    if not fields:
        return None
    name = loader.word(fields["name"], f"{what} name", "a name") if "name" in fields else f"loop{k}"
    if name is not None and name in seen:
        loader.error(fields["name"], f"{what}: the name '{name}' is used twice; expected each loop joint named once")
    seen.add(name)
    what = f"loop joint '{name}'" if name else what
    ok = True
    for required in ("joint", "link", "to"):
        if required not in fields:
            loader.error(node, f"{what}: missing '{required}'")
            ok = False
    if not ok:
        return None
    kind = loader.word(fields["joint"], f"{what} joint", "a loop joint type")
    if kind is not None and kind not in CONSTRAINED:
        close = difflib.get_close_matches(kind, CONSTRAINED, n=1)
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        loader.error(fields["joint"], f"{what}: unknown loop joint type '{kind}'{hint}; expected one of "
                     + ", ".join(CONSTRAINED))
        kind = None
    link = _link_index(loader, fields["link"], f"{what} link", names, base_allowed=False)
    to = _link_index(loader, fields["to"], f"{what} to", names, base_allowed=True)
    if link is not None and link == to:
        loader.error(fields["to"], f"{what}: joins link '{names[link - 1]}' to itself; expected two different bodies")
        return None
    origin = _fixed_origin(loader, fields.get("origin"), f"{what}")
    to_origin = _fixed_origin(loader, fields.get("to_origin"), f"{what} to_origin")
    if kind is None:
        return None
    axes = [None, None]
    for slot, key in enumerate(("axis", "axis2")):
        if slot < AXES[kind]:
            if key not in fields:
                loader.error(node, f"{what}: missing '{key}'; a {kind} loop joint needs "
                             + ("its axis [x, y, z] in frame A" if key == "axis" else "its second axis [x, y, z] in frame B"))
                continue
            axes[slot] = _unit(loader, fields[key], f"{what} {key}")
        elif key in fields:
            loader.error(fields[key], f"{what}: a {kind} loop joint has no '{key}'")
    if None in (link, to, origin, to_origin) or any(axes[s] is None for s in range(AXES[kind])):
        return None
    return LoopJoint(name, kind, link, origin, to, to_origin, axes[0], axes[1], _place(node))


def _fixed_origin(loader, node, what):
    """A frame's constant origin {xyz, rpy | rotation}; identity when absent."""
    if node is None:
        return sympy.ImmutableMatrix.eye(4)
    matrix, moving = loader.origin(node, what)
    if moving is not None:
        loader.error(node, f"{what}: a loop joint's frame moves with the coordinates; expected a frame fixed on its link")
        return None
    return matrix


def _unit(loader, node, what) -> tuple | None:
    vector = loader.vector(node, what)
    if vector is None:
        return None
    square = sympy.expand(sum(x * x for x in vector))
    if square == 0 or (square.is_number and float(square) < 1e-24):
        loader.error(node, f"{what} is the zero vector; expected a direction")
        return None
    return vector if square == 1 else tuple(x / sympy.sqrt(square) for x in vector)


def _actuated(loader, node, loops_node, coordinates) -> tuple | None:
    if node is None:
        loader.error(loops_node, "loops: missing 'actuated'; expected the motorised coordinates [q1, ...]")
        return None
    by_name = {c.name: c for c in coordinates}
    result = []
    for item in loader.sequence(node, "loops actuated"):
        word = loader.word(item, "loops actuated entry", "a coordinate's name")
        if word is None:
            continue
        if word not in by_name:
            close = difflib.get_close_matches(word, by_name, n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            loader.error(item, f"loops actuated: '{word}' is not a coordinate{hint}; expected some of "
                         + ", ".join(by_name))
        elif by_name[word] in result:
            loader.error(item, f"loops actuated: '{word}' is named twice")
        else:
            result.append(by_name[word])
    if isinstance(node, yaml.SequenceNode) and not node.value:
        loader.error(node, "loops actuated is empty; expected at least one motorised coordinate")
        return None
    return tuple(result)
