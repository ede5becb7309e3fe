"""A URDF chain rewritten as DH rows plus base and tool transforms, checked on the spot.

The joint axes at the URDF's zero configuration are lines L_1..L_n in the world
frame (through H_0^parent Origin [0 0 0 1], along R_0^parent R_origin axis).
DH frames are placed on them by the common normals of consecutive axes
(Spong, Hutchinson & Vidyasagar sec. 3.4 for standard DH; Craig sec. 3.4 for
modified DH):

- skew axes: x along the unique common normal, the origin at its foot;
- intersecting axes: x = +-(z_prev x z_next), the origin at the intersection;
- parallel axes: the normal through the previous origin (d = 0);
- collinear axes: x kept from the previous frame.

Frame 0 lies on L_1 at the foot of the world origin (its x the world x made
perpendicular to L_1), the last frame on L_n at the foot of the tip's origin;
``base`` places frame 0 in the world frame and ``tool`` carries the last frame
to the tip link. Each row is read back from the frames at q = 0
(standard: Rz(theta) Tz(d) Tx(a) Rx(alpha); modified: Rx(alpha) Tx(a) Rz(theta)
Tz(d)); joint i's displacement adds to theta_i (revolute) or d_i (prismatic),
since z is laid along +axis. Inertials move into the DH frames by the constant
transform between each DH frame and its URDF link frame. The result's frames
are compared with the URDF's own at random configurations
(:func:`check_frames`) before anything is written.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np
import sympy

from robotspec.kinematics.forward import link_transform
from robotspec.spec.errors import Diagnostic, RobotspecError, SpecError, printable
from robotspec.spec.expr import ExpressionError, parse_expression
from robotspec.spec.decimals import expression_text, snap
from robotspec.spec.loader import RobotSpec
from robotspec.spec.transforms import rpy_from_rotation
from robotspec.spec.urdf import load_document
from robotspec.spec.urdf_document import (SpecDocument, YamlLines, base_frame_line, coordinate_names,
                                          general_link_lines, gravity_line, inertial_lines, joint_lines as extra_lines,
                                          mimic_value, point_spring_lines, quote, spec_document, welded)
from robotspec.spec.urdf_model import UrdfRobot, lump

TOLERANCE = 1e-9
CHECKS = 3


def numeric(matrix) -> np.ndarray:
    """An exact or Float sympy matrix as a float array."""
    return np.array(sympy.Matrix(matrix).evalf(17).tolist(), dtype=float)


def _unit(v):
    return v / np.linalg.norm(v)


def _perpendicular(v, z):
    """v made perpendicular to the unit z, normalized; None when v is (nearly) along z."""
    w = v - (v @ z) * z
    norm = np.linalg.norm(w)
    return w / norm if norm > 1e-9 else None


def _frame(x, z, origin):
    h = np.eye(4)
    h[:3, 0], h[:3, 1], h[:3, 2], h[:3, 3] = x, np.cross(z, x), z, origin
    return h


def _common_normal(p1, z1, p2, z2):
    """(foot on line 1, foot on line 2, kind) of the lines p1 + t z1 and p2 + s z2 (not parallel)."""
    n = np.cross(z1, z2)
    w = p2 - p1
    # p1 + t z1 + u n = p2 + s z2
    t, s, _ = np.linalg.solve(np.column_stack([z1, -z2, n]), w)
    return p1 + t * z1, p2 + s * z2


@dataclass(frozen=True)
class Axis:
    """A moving joint's line at q = 0 (world frame) and its body's URDF frame at q = 0."""

    point: np.ndarray
    direction: np.ndarray
    body_frame: np.ndarray


def joint_lines(robot: UrdfRobot, chain) -> list[Axis]:
    """The joint lines of ``chain`` (moving joints, base first) at the zero configuration."""
    frames = urdf_frames(robot, chain, [0.0] * len(chain))
    return [Axis(frame[:3, 3], frame[:3, :3] @ np.array([float(a) for a in joint.axis]), frame)
            for joint, frame in zip(chain, frames)]


def dh_frames(lines: list[Axis], tip: np.ndarray, convention: str) -> list[np.ndarray]:
    """DH frames 0..n (world, q = 0) on the joint lines: standard z_i along L_{i+1}, modified z_i along L_i."""
    n = len(lines)
    z = [_unit(line.direction) for line in lines]
    p = [line.point for line in lines]
    origin0 = p[0] + (-p[0] @ z[0]) * z[0]
    x0 = _perpendicular(np.array([1.0, 0, 0]), z[0])
    if x0 is None:
        x0 = _perpendicular(np.array([0, 1.0, 0]), z[0])
    frames = [_frame(x0, z[0], origin0)]
    if convention == "standard":
        for i in range(1, n):          # frame i: z along L_{i+1}, x the normal from L_i to L_{i+1}
            o_prev, x_prev = frames[-1][:3, 3], frames[-1][:3, 0]
            frames.append(_next_frame(o_prev, x_prev, z[i - 1], p[i], z[i]))
        o_prev, x_prev = frames[-1][:3, 3], frames[-1][:3, 0]
        origin = p[-1] + ((tip[:3, 3] - p[-1]) @ z[-1]) * z[-1]
        x = _perpendicular(tip[:3, 0], z[-1])
        frames.append(_frame(x if x is not None else x_prev, z[-1], origin))
        return frames
    # modified: frame i on L_i, x_i the normal from L_i to L_{i+1}; foot = where x_{i-1} meets L_i
    foot = origin0
    for i in range(n):
        x_prev = frames[-1][:3, 0]
        if i + 1 < n:
            frame = _next_frame(foot, x_prev, z[i], p[i + 1], z[i + 1], on_first=True)
        else:
            x = _perpendicular(tip[:3, 0], z[i])
            frame = _frame(x if x is not None else _perpendicular(x_prev, z[i]), z[i], foot)
        frames.append(frame)
        if i + 1 < n:      # where x_i meets L_{i+1}
            start = frame[:3, 3]
            foot = p[i + 1] + ((start - p[i + 1]) @ z[i + 1]) * z[i + 1] \
                if np.linalg.norm(np.cross(z[i], z[i + 1])) <= 1e-9 else _common_normal(start, z[i], p[i + 1], z[i + 1])[1]
    return frames


def _small_offsets(frames, convention):
    """Turn frame i by pi about its z where that brings theta_i's offset within [-pi/2, pi/2]
    (a negative a instead of theta + pi, as textbooks write the UR5); frame 0 stays."""
    frames = [frame.copy() for frame in frames]
    for i in range(1, len(frames)):
        try:
            theta = dh_row(frames[i - 1], frames[i], convention)[3]
        except ValueError:
            continue
        if abs(theta) > math.pi / 2 + 1e-9:
            frames[i][:3, :2] *= -1
    return frames


def _next_frame(o_prev, x_prev, z_prev, p_next, z_next, on_first=False):
    """The frame on the common normal of the line (o_prev, z_prev) and (p_next, z_next).

    Standard DH (``on_first`` False): origin on the second line; modified DH: on the first.
    """
    if np.linalg.norm(np.cross(z_prev, z_next)) <= 1e-9:       # parallel or collinear: the normal through o_prev
        foot_first, foot_second = o_prev, p_next + ((o_prev - p_next) @ z_next) * z_next
        gap = foot_second - foot_first
        x = _unit(gap) if np.linalg.norm(gap) > 1e-9 else _perpendicular(x_prev, z_prev)
        return _frame(x, z_prev if on_first else z_next, foot_first if on_first else foot_second)
    foot_first, foot_second = _common_normal(o_prev, z_prev, p_next, z_next)
    gap = foot_second - foot_first
    x = _unit(gap) if np.linalg.norm(gap) > 1e-9 else _unit(np.cross(z_prev, z_next))
    return _frame(x, z_prev if on_first else z_next, foot_first if on_first else foot_second)


def dh_row(before: np.ndarray, after: np.ndarray, convention: str) -> tuple[float, float, float, float]:
    """(a, alpha, d, theta) with before^-1 after = the convention's DH transform, or ValueError."""
    t = np.linalg.solve(before, after)
    if convention == "standard":
        theta = math.atan2(t[1, 0], t[0, 0])
        alpha = math.atan2(t[2, 1], t[2, 2])
        d = t[2, 3]
        a = t[0, 3] * math.cos(theta) + t[1, 3] * math.sin(theta)
    else:
        theta = math.atan2(-t[0, 1], t[0, 0])
        alpha = math.atan2(-t[1, 2], t[2, 2])
        a = t[0, 3]
        d = -math.sin(alpha) * t[1, 3] + math.cos(alpha) * t[2, 3]
    rebuilt = _dh_numeric(a, alpha, d, theta, convention)
    if not np.allclose(rebuilt, t, atol=1e-9):
        raise ValueError("not a DH transform")
    return a, alpha, d, theta


def _dh_numeric(a, alpha, d, theta, convention):
    from robotspec.spec.transforms import dh_modified, dh_standard
    return numeric((dh_standard if convention == "standard" else dh_modified)(a, alpha, d, theta))


def dh_document(robot: UrdfRobot, convention: str, tip: str | None = None) -> SpecDocument:
    """The chain from the root to ``tip`` as a DH spec (YAML), its fk checked against the URDF's."""
    general = spec_document(robot, tip)          # notes, tip choice, coordinate names, validation
    tip = general.tip
    bodies = welded(robot)
    chain = [joint for joint in robot.chain(tip) if joint.moving]
    on_chain = {joint.child for joint in chain}
    branches = [joint for joint in bodies.order if joint.child not in on_chain]   # written as general joints
    lines = joint_lines(robot, chain)
    tip_frame = lines[-1].body_frame @ numeric(bodies.weld[tip])
    frames = _small_offsets(dh_frames(lines, tip_frame, convention), convention)
    n = len(chain)
    # coordinates: as in the general document (names kept), restricted to the chain
    names = coordinate_names(bodies.order)
    written = chain + branches
    coupled = any(joint.mimic is not None for joint in written) or bool(branches)   # coordinates declared
    snapped = 0

    def exact(value, step):
        nonlocal snapped
        result, changed = snap(value, step)
        snapped += changed
        return result

    out = YamlLines()
    notes = list(general.notes)
    if branches:
        notes.append(f"--dh writes the chain to '{printable(tip)}' as DH rows, the links off it as general joints: "
                     + ", ".join(printable(joint.child) for joint in branches))
    out.add(f"# {printable(robot.name)}: converted from {printable(os.path.basename(robot.path))} by robotspec "
            f"convert --dh {convention}.")
    body_notes_at = len(out.lines)
    out.add("robotspec: 1")
    out.add(f"name: {quote(robot.name)}")
    out.add(f"source: {quote('URDF ' + os.path.basename(robot.path))}")
    for text in base_frame_line(robot):
        out.add(text, robot.links[robot.root].where.line)
    out.add(f"convention: {convention}")
    coordinates = [names[j.name] for j in chain + branches if j.mimic is None]
    if coupled:
        out.add("coordinates: [" + ", ".join(coordinates) + "]")
    base = frames[0]
    out.add(f"base: {{xyz: [{', '.join(expression_text(exact(v, 0.0)) for v in base[:3, 3])}], "
            f"rpy: {_rpy_text(base[:3, :3])}}}")
    for text in gravity_line(robot):
        out.add(text)
    out.add("links:")
    # DH frame i is fixed to body i; the URDF's root frame is the world, frame 0 is DH's
    to_dh_of = {joint.child: np.linalg.solve(frames[i], lines[i - 1].body_frame) for i, joint in enumerate(chain, 1)}
    to_dh_of[""] = np.linalg.inv(frames[0])
    for i, joint in enumerate(chain, 1):
        line = joint.where.line
        before, after = frames[i - 1], frames[i]
        try:
            a, alpha, d, theta = dh_row(before, after, convention)
        except ValueError:
            previous = chain[i - 2].name if i > 1 else "the base"
            raise RobotspecError(f"{robot.path}:{line}: {joint.where.element}: the axes of {previous} and "
                                 f"{joint.name} admit no {convention} DH row") from None
        row = {"a": exact(a, 0.0), "alpha": exact(alpha, math.pi / 2), "d": exact(d, 0.0),
               "theta": exact(theta, math.pi / 2)}
        try:
            value = sympy.Symbol(names[joint.name]) if joint.mimic is None else \
                parse_expression(mimic_value(robot, joint, names), {n_: sympy.Symbol(n_) for n_ in names.values()})
        except ExpressionError as exc:   # a mimic chain's multipliers multiply past the bound
            raise SpecError([Diagnostic(robot.path, line, joint.where.col,
                                        f"{joint.where.element}: its mimic value: {exc}")]) from None
        own = "d" if joint.kind == "prismatic" else "theta"
        row[own] = value + row[own]
        out.add(f"  - name: {quote(joint.child)}", line)
        out.add(f"    joint: {'prismatic' if joint.kind == 'prismatic' else 'revolute'}", line)
        if not coupled:
            out.add(f"    variable: {names[joint.name]}", line)
        for key in ("a", "alpha", "d", "theta"):
            if row[key] != 0 or key == own:
                out.add(f"    {key}: {quote(expression_text(row[key]))}", line)
        inertial = lump([(part, sympy.Matrix(to_dh_of[joint.child]) * sympy.Matrix(weld))
                         for part, weld in bodies.parts.get(joint.child, [])])
        if inertial is not None:
            for text in inertial_lines(inertial):
                out.add(text, robot.links[joint.child].where.line)
        for text in extra_lines(joint):
            out.add(text, line)
    for joint in branches:    # a branch's origin from its parent's frame as written (DH or the URDF's own)
        parent = bodies.body[joint.parent]
        before = sympy.Matrix(to_dh_of[parent]) if parent in to_dh_of else None
        general_link_lines(out, robot, bodies, joint, True, True, names, before)
    tool = np.linalg.solve(frames[n], tip_frame)
    out.add(f"tool: {{xyz: [{', '.join(expression_text(exact(v, 0.0)) for v in tool[:3, 3])}], "
            f"rpy: {_rpy_text(tool[:3, :3])}}}", robot.links[tip].where.line)
    if branches:
        out.add(f"end_effector: {quote(chain[-1].child)}", robot.links[tip].where.line)
    for text in point_spring_lines(robot, bodies.body, lambda link: to_dh_of.get(bodies.body[link], np.eye(4))
                                   @ numeric(bodies.weld[link])):
        out.add(text)
    if snapped:
        notes.append(f"--dh: {snapped} DH entr{'ies' if snapped != 1 else 'y'} within 1e-09 of 0 or a multiple of "
                     "pi/2 made exact")
    for k, note in enumerate(notes):
        out.lines.insert(body_notes_at + k, f"# {note}")
        out.sources.insert(body_notes_at + k, 1)
    text = "\n".join(out.lines) + "\n"
    document = SpecDocument(text, tuple(out.sources), tuple(notes), tip, tuple(coordinates))
    spec = load_document(document, robot.path)
    check_frames(robot, written, spec, [to_dh_of[joint.child] for joint in chain] + [np.eye(4)] * len(branches),
                 tip_frame, names)
    return document


def _rpy_text(rotation: np.ndarray) -> str:
    return "[" + ", ".join(expression_text(v) for v in rpy_from_rotation(sympy.Matrix(rotation))) + "]"


def _leader(robot, joint):
    while joint.mimic is not None:
        joint = robot.joints[joint.mimic.leader]
    return joint


def chain_origins(robot: UrdfRobot, chain) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """Per joint of the chain: (parent body, weld(parent link) * Origin as floats, unit axis)."""
    bodies = welded(robot)
    return [(bodies.body[joint.parent], numeric(bodies.weld[joint.parent] * joint.origin),
             np.array([float(a) for a in joint.axis])) for joint in chain]


def urdf_frames(robot: UrdfRobot, chain, displacements, origins=None) -> list[np.ndarray]:
    """The URDF's own frames of the chain's bodies (world) at the joint ``displacements``: Origin * Motion."""
    origins = origins or chain_origins(robot, chain)
    frames = {"": np.eye(4)}
    result = []
    for joint, value, (body, origin, axis) in zip(chain, displacements, origins):
        motion = np.eye(4)
        if joint.kind == "prismatic":
            motion[:3, 3] = value * axis
        else:
            k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
            motion[:3, :3] = np.eye(3) + math.sin(value) * k + (1 - math.cos(value)) * k @ k   # Rodrigues
        frames[joint.child] = frames[body] @ origin @ motion
        result.append(frames[joint.child])
    return result


def check_frames(robot: UrdfRobot, chain, spec: RobotSpec, to_body, tip_frame, names, seed: int = 0) -> None:
    """The DH spec's frames times their constant offsets equal the URDF's frames at random configurations.

    ``chain`` is the spec's moving joints in its link order: the chain to the tip (DH rows), then
    any branches off it (general joints, ``to_body`` the identity)."""
    rng = np.random.default_rng(seed)
    symbols = {c.name: c for c in spec.coordinates}
    origins = chain_origins(robot, chain)
    last = spec.end_effector - 1
    tool_offset = np.linalg.solve(urdf_frames(robot, chain, [0.0] * len(chain), origins)[last], tip_frame)
    locals_ = {k: sympy.Symbol(k) for k in names.values()}
    values_of = [parse_expression(mimic_value(robot, j, names), locals_) for j in chain]
    for _ in range(CHECKS):
        q = {name: float(rng.uniform(-math.pi, math.pi)) for name in symbols}
        values = {symbols[name]: sympy.Float(v) for name, v in q.items()}
        displacements = [float(v.subs({locals_[k]: x for k, x in q.items() if k in locals_})) for v in values_of]
        expected = urdf_frames(robot, chain, displacements, origins)
        frame = {0: numeric(spec.base)}
        for i, link in enumerate(spec.links):
            frame[link.index] = frame[link.parent] @ numeric(link_transform(spec, link, values))
            got = frame[link.index] @ to_body[i]
            if not np.allclose(got, expected[i], atol=TOLERANCE):
                previous = chain[i - 1].name if i else "the base"
                raise RobotspecError(f"{robot.path}:{chain[i].where.line}: {chain[i].where.element}: the DH frames "
                                     f"of {previous} and {chain[i].name} do not reproduce the URDF (off by "
                                     f"{np.max(np.abs(got - expected[i])):.3g}); please report this robot")
        end = frame[spec.end_effector] @ numeric(spec.tool)
        if not np.allclose(end, expected[last] @ tool_offset, atol=TOLERANCE):
            raise RobotspecError(f"{robot.path}: the DH tool transform does not reproduce the URDF's tip")
