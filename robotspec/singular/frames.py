"""The frames a singularity analysis works in: a chain's transforms from any frame, its joint
axes there, and a reference point that keeps the Jacobian's entries short.

Rank, determinant and minors of J do not depend on the frame (a rotation, det 1) nor on
the reference point (the change of point is unimodular), so the analysis chooses both
for short entries: the frame before the wrist or a middle link, and a point that many
joint axes pass through (:func:`meeting_point`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import sympy

from robotspec.kinematics.model import axis_label, joint_screw, link_transform
from robotspec.kinematics.structure import (SEED, ReferencePoint, end_effector_point, generic_configuration,
                                            generic_parameters)
from robotspec.spec.loader import Link, RobotSpec
from robotspec.spec.transforms import inverse_transform


def chain_frames(spec: RobotSpec, body: int, frame: int | None) -> dict[int, sympy.Matrix]:
    """H_frame^j for j = 0 and every link of body's chain; ``frame`` None is the world
    (the frame ``base`` is given in)."""
    chain = spec.chain(body)
    anchor = 0 if frame is None else frame
    frames = {anchor: sympy.eye(4)}
    transforms = {link.index: link_transform(spec, link) for link in chain}
    position = 0 if anchor == 0 else [link.index for link in chain].index(anchor) + 1
    for link in chain[position:]:
        frames[link.index] = (frames[link.parent] * transforms[link.index]).applyfunc(sympy.expand)
    for link in reversed(chain[:position]):
        frames[link.parent] = (frames[link.index] * inverse_transform(transforms[link.index])).applyfunc(sympy.expand)
    if frame is None:
        frames = {j: (spec.base * h).applyfunc(sympy.expand) for j, h in frames.items()}
    return frames


@dataclass(frozen=True)
class Axes:
    """Joint axes and the reference point in one frame: per chain link (z, o), and p."""

    links: tuple[Link, ...]
    z: tuple[sympy.Matrix, ...]
    o: tuple[sympy.Matrix, ...]
    point: sympy.Matrix


def chain_axes(spec: RobotSpec, point: ReferencePoint, frame: int | None) -> tuple[Axes, dict]:
    """The joint axes and the point in ``frame`` (robotspec.kinematics.model.joint_screw), and the frames."""
    frames = chain_frames(spec, point.body, frame)
    links = spec.chain(point.body)
    lines = [joint_screw(spec, frames, link) for link in links]
    anchor = frames[point.anchor]
    p = (anchor * sympy.Matrix([*point.offset, 1]))[:3, 0].applyfunc(sympy.expand)
    return Axes(links, tuple(z for z, _ in lines), tuple(o for _, o in lines), p), frames


def meeting_point(spec: RobotSpec) -> ReferencePoint:
    """Without a spherical wrist: the frame origin of the end effector's chain that the
    most joint axes (at least two) pass through, the later one on a tie; else the end effector.

    Any reference point gives the same rank (the change of point is unimodular);
    this one keeps the entries short and makes the geometry easy to name.
    """
    rng = np.random.default_rng(SEED)
    values = {**generic_parameters(spec, rng), **generic_configuration(spec, rng)}
    chain = spec.chain(spec.end_effector)
    exact_frames = chain_frames(spec, spec.end_effector, None)
    frames = {j: numbers_at(h, values) for j, h in exact_frames.items()}
    axes = [tuple(numbers_at(v, values).ravel() for v in joint_screw(spec, exact_frames, link)) for link in chain]
    best, best_count = end_effector_point(spec), 1
    zero = sympy.Integer(0)
    for link in chain:
        p = frames[link.index][:3, 3]
        scale = max(1.0, float(np.linalg.norm(p)))
        crossing = [axis_label(spec, other) for (z, o), other in zip(axes, chain)
                    if other.joint == "revolute" and np.linalg.norm(np.cross(z, p - o)) < 1e-9 * scale]
        if len(crossing) >= max(2, best_count):
            best = ReferencePoint("axes", f"point o{link.index} where axes {' and '.join(crossing)} meet",
                                  spec.end_effector, link.index, (zero, zero, zero))
            best_count = len(crossing)
    return best


def numbers_at(matrix: sympy.Matrix, values: Mapping) -> np.ndarray:
    return np.array(matrix.xreplace(values).evalf(), dtype=float)
