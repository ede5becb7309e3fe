"""Forward kinematics and the geometric Jacobian of a RobotSpec.

Link transforms are the products of robotspec.kinematics.model's factors: standard
DH A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i) (Spong eq. 3.10), modified DH
A_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i) (Craig eq. 3.6), a general
joint Origin Rot(u, value) or Origin Trans(value u). Frames compose along the link
tree from frame 0, which ``base`` places in the world frame: H_0^i = base
H_0^parent(i) A_i (world coordinates), and the end effector adds the tool transform.

Products are kept in a compact textbook form: each product is expanded and its
sums of products of sines and cosines recombined (c1 c2 - s1 s2 = cos(q1 + q2),
sympy's TR10i), but only after a joint whose axis is parallel to the previous
one, the one case where such sums arise. That keeps a 7-axis arm's fk fast.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import sympy
from sympy.simplify.fu import TR10i

from robotspec.kinematics.model import (axis_in_own_frame, axis_in_parent, joint_screw, jacobian, link_transform,
                                        screws)
from robotspec.spec.loader import Link, RobotSpec
from robotspec.spec.expr import as_sympy


@dataclass(frozen=True)
class ForwardKinematics:
    """Every link transform H_{parent}^i, every frame H_0^i and the end effector.

    ``transforms[i-1]`` is A_i = H_{parent(i)}^i; ``frames[i-1]`` is H_0^i
    (including the base transform); ``end_effector`` is H_0^n times the tool.
    """

    spec: RobotSpec
    transforms: tuple[sympy.ImmutableMatrix, ...]
    frames: tuple[sympy.ImmutableMatrix, ...]
    end_effector: sympy.ImmutableMatrix
    values: Mapping | None = None  # the symbols substituted (forward_kinematics' values)

    @property
    def position(self) -> sympy.ImmutableMatrix:
        """P_0: the end-effector origin in the world frame."""
        return self.end_effector[:3, 3]

    @property
    def rotation(self) -> sympy.ImmutableMatrix:
        """R_0^n: the end-effector orientation in the world frame."""
        return self.end_effector[:3, :3]

    def frame(self, index: int) -> sympy.ImmutableMatrix:
        """H_0^index in the world frame; index 0 is frame 0 (the base transform)."""
        return self.spec.base if index == 0 else self.frames[index - 1]

    def joint_axis(self, link: Link) -> tuple[sympy.ImmutableMatrix, sympy.ImmutableMatrix]:
        """(z, o): the unit axis and a point of link's joint, in the world frame
        (robotspec.kinematics.model.joint_screw: z_{i-1} standard DH, z_i modified, u_i general)."""
        return joint_screw(self.spec, {j: self.frame(j) for j in (link.parent, link.index)}, link, self.values)


def compact(expr: sympy.Expr) -> sympy.Expr:
    """Expand, then recombine c_a c_b -/+ s_a s_b into cos(a +/- b) and the like (TR10i)."""
    return TR10i(sympy.expand(expr))


def _shorter_of_expanded(expr: sympy.Expr) -> sympy.Expr:
    """``expr`` or its expansion, whichever has fewer operations (sympy count_ops)."""
    expanded = sympy.expand(expr)
    return expanded if sympy.count_ops(expanded) <= sympy.count_ops(expr) else expr


def parallel_to_previous(spec: RobotSpec, link: Link) -> bool:
    """True when link's joint axis is parallel to its parent's (for DH rows: sin alpha = 0 between them).

    Only then can sums of angle products recombine after the product.
    """
    if link.parent == 0:
        return False
    parent = spec.links[link.parent - 1]
    own = sympy.Matrix(axis_in_parent(spec, link))
    previous = sympy.Matrix(axis_in_own_frame(spec, parent))
    return all(as_sympy(x).equals(0) is not False for x in own.cross(previous))


def _rotates_about_z(transform: sympy.ImmutableMatrix) -> bool:
    """A transform whose rotation is a nontrivial Rz: the last joint's angle sums with it."""
    rotation = transform[:3, :3]
    return (rotation[2, 2] == 1 and rotation != sympy.eye(3))


def _signed_permutation(transform: sympy.ImmutableMatrix) -> bool:
    """A rotation whose entries are 0 and +-1 (a quarter turn, or none): multiplying by it only
    moves and negates columns, so the product keeps the frame's factored entries as they are."""
    return all(entry in (0, 1, -1) for entry in transform[:3, :3])


def forward_kinematics(spec: RobotSpec, values: Mapping | None = None) -> ForwardKinematics:
    """H_{parent}^i, H_0^i and the end effector, symbolic or with ``values`` substituted.

    ``values`` maps symbols (coordinates and/or parameters) to expressions or
    numbers; it is substituted into each DH row before the products.
    """
    base = spec.base.subs(values) if values else spec.base
    transforms = [sympy.ImmutableMatrix(link_transform(spec, link, values)) for link in spec.links]
    frames: dict[int, sympy.ImmutableMatrix] = {0: base}

    def frame(index: int) -> sympy.ImmutableMatrix:
        if index not in frames:
            link = spec.links[index - 1]
            product = frame(link.parent) * transforms[index - 1]
            simplify = compact if parallel_to_previous(spec, link) else _shorter_of_expanded
            frames[index] = sympy.ImmutableMatrix(product.applyfunc(simplify))
        return frames[index]

    ordered = tuple(frame(link.index) for link in spec.links)
    tool = spec.tool.subs(values) if values else spec.tool
    end = ordered[spec.end_effector - 1] * tool
    if tool != sympy.eye(4) and not _signed_permutation(tool):
        end = end.applyfunc(compact if _rotates_about_z(tool) else _shorter_of_expanded)
    return ForwardKinematics(spec, tuple(transforms), ordered, sympy.ImmutableMatrix(end), values or None)


def _simplifier(spec: RobotSpec):
    """compact where the spec has parallel joint axes (sums of angles arise), else the shorter of the
    entry and its expansion; the expansion with sin^2 = 1 - cos^2 (screw cross products leave such pairs)."""
    if any(parallel_to_previous(spec, link) for link in spec.links):
        return lambda expr: TR10i(pythagoras(expr))

    def shorter(expr):
        expanded = pythagoras(expr)
        return expanded if sympy.count_ops(expanded) <= sympy.count_ops(expr) else expr
    return shorter


def pythagoras(expr: sympy.Expr) -> sympy.Expr:
    """``expr`` expanded, every sin(x)**k (k >= 2) written through sin(x)**2 = 1 - cos(x)**2."""
    expanded = sympy.expand(expr)
    powers = {p for p in expanded.atoms(sympy.Pow) if isinstance(p.base, sympy.sin) and p.exp.is_Integer
              and p.exp >= 2}
    if not powers:
        return expanded
    rewritten = {p: p.base ** (p.exp % 2) * (1 - sympy.cos(p.base.args[0]) ** 2) ** (p.exp // 2) for p in powers}
    return sympy.expand(expanded.xreplace(rewritten))


def geometric_jacobian(fk: ForwardKinematics, index: int | None = None,
                       point: sympy.ImmutableMatrix | None = None, simplify: bool = True) -> sympy.ImmutableMatrix:
    """The geometric Jacobian [J_v; J_omega] (6 x n, world frame; Spong eq. 4.64 over the factors
    of robotspec.kinematics.model: every moving factor's world screw times d value/d q_k).

    ``index`` names the link the point moves with (default: the end effector's
    link); ``point`` the reference point in world coordinates (default: the
    end-effector origin, tool included). ``simplify=False`` leaves the entries as
    products of the frames' entries (for compiled code: they share the frames'
    subexpressions, where expanding would not).
    """
    spec = fk.spec
    index = spec.end_effector if index is None else index
    if point is None:
        point = fk.position if index == spec.end_effector else fk.frame(index)[:3, 3]
    frames = {j: fk.frame(j) for j in {0, *(link.index for link in spec.chain(index)),
                                       *(link.parent for link in spec.chain(index))}}
    matrix = jacobian(spec, screws(spec, frames, index, fk.values), point)
    return sympy.ImmutableMatrix(matrix.applyfunc(_simplifier(spec)) if simplify else matrix)
