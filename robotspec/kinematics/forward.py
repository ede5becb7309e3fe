"""Forward kinematics and the geometric Jacobian of a RobotSpec.

Link transforms follow the spec's convention (robotspec.spec.transforms): standard
DH A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i) (Spong eq. 3.10), modified DH
A_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i) (Craig eq. 3.6). Frames
compose along the link tree: H_0^i = base * H_0^parent(i) * A_i, and the end
effector adds the tool transform.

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

from robotspec.spec.loader import Link, RobotSpec
from robotspec.spec.transforms import dh_modified, dh_standard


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

    @property
    def position(self) -> sympy.ImmutableMatrix:
        """P_0: the end-effector origin in the base frame."""
        return self.end_effector[:3, 3]

    @property
    def rotation(self) -> sympy.ImmutableMatrix:
        """R_0^n: the end-effector orientation in the base frame."""
        return self.end_effector[:3, :3]

    def frame(self, index: int) -> sympy.ImmutableMatrix:
        """H_0^index; index 0 is the base frame."""
        return self.spec.base if index == 0 else self.frames[index - 1]

    def joint_axis(self, link: Link) -> tuple[sympy.ImmutableMatrix, sympy.ImmutableMatrix]:
        """(z, o): the unit axis and a point of link's joint, in the base frame.

        Standard DH: joint i moves about/along z_{i-1} of the parent frame.
        Modified DH: joint i acts along z_i of frame i itself.
        """
        frame = self.frame(link.parent) if self.spec.convention == "standard" else self.frame(link.index)
        return frame[:3, 2], frame[:3, 3]


def link_transform(spec: RobotSpec, link: Link, values: Mapping | None = None) -> sympy.ImmutableMatrix:
    """A_i of one link in the spec's convention, with ``values`` substituted."""
    row = [link.a, link.alpha, link.d, link.theta]
    if values:
        row = [entry.subs(values) for entry in row]
    a, alpha, d, theta = row
    if spec.convention == "standard":
        return dh_standard(a, alpha, d, theta)
    return dh_modified(a, alpha, d, theta)


def compact(expr: sympy.Expr) -> sympy.Expr:
    """Expand, then recombine c_a c_b -/+ s_a s_b into cos(a +/- b) and the like (TR10i)."""
    return TR10i(sympy.expand(expr))


def _shorter_of_expanded(expr: sympy.Expr) -> sympy.Expr:
    """``expr`` or its expansion, whichever has fewer operations (sympy count_ops)."""
    expanded = sympy.expand(expr)
    return expanded if sympy.count_ops(expanded) <= sympy.count_ops(expr) else expr


def parallel_to_previous(spec: RobotSpec, link: Link) -> bool:
    """True when link's joint axis is parallel to its parent's (sin alpha = 0 between them).

    Only then can sums of angle products recombine after the product.
    """
    if link.parent == 0:
        return False
    if spec.convention == "standard":
        alpha = spec.links[link.parent - 1].alpha
    else:
        alpha = link.alpha
    return sympy.sin(alpha).equals(0) is not False


def _rotates_about_z(transform: sympy.ImmutableMatrix) -> bool:
    """A transform whose rotation is a nontrivial Rz: the last joint's angle sums with it."""
    rotation = transform[:3, :3]
    return (rotation[2, 2] == 1 and rotation != sympy.eye(3))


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
    if tool != sympy.eye(4):
        end = end.applyfunc(compact if _rotates_about_z(tool) else _shorter_of_expanded)
    return ForwardKinematics(spec, tuple(transforms), ordered, sympy.ImmutableMatrix(end))


def angular_jacobian(fk: ForwardKinematics, index: int) -> sympy.ImmutableMatrix:
    """J_omega (3 x n) of frame ``index``: omega = sum_j (z_j dtheta_j/dt + x_j dalpha_j/dt) over its chain.

    theta_j turns about the joint axis z_j (joint_axis); alpha_j about the x axis
    its Rx factor turns about: x of frame j (standard DH, Rx is last) or of the
    parent frame (modified DH, Rx is first). With generalized coordinates theta_j
    and alpha_j are any expressions of q, so column k collects each axis times
    d theta_j/d q_k and d alpha_j/d q_k, whatever the joint's type.
    """
    spec = fk.spec
    columns = sympy.zeros(3, spec.n)
    for link in spec.chain(index):
        axis, _ = fk.joint_axis(link)
        twist = fk.frame(link.index if spec.convention == "standard" else link.parent)[:3, 0]
        for k, q in enumerate(spec.coordinates):
            rate = sympy.diff(link.theta, q)
            if rate != 0:
                columns[:, k] += axis * rate
            rate = sympy.diff(link.alpha, q)
            if rate != 0:
                columns[:, k] += twist * rate
    return sympy.ImmutableMatrix(columns.applyfunc(_simplifier(spec)))


def linear_jacobian(fk: ForwardKinematics, point: sympy.ImmutableMatrix) -> sympy.ImmutableMatrix:
    """J_v (3 x n) of a point given in base coordinates: dp/dq."""
    spec = fk.spec
    return sympy.ImmutableMatrix(point.jacobian(sympy.Matrix(spec.coordinates)).applyfunc(_simplifier(spec)))


def _simplifier(spec: RobotSpec):
    """compact where the spec has parallel joint axes (sums of angles arise), else the shorter form."""
    if any(parallel_to_previous(spec, link) for link in spec.links):
        return compact
    return _shorter_of_expanded


def geometric_jacobian(fk: ForwardKinematics, index: int | None = None,
                       point: sympy.ImmutableMatrix | None = None) -> sympy.ImmutableMatrix:
    """The geometric Jacobian [J_v; J_omega] (6 x n, base frame; Spong eq. 4.64).

    ``index`` names the frame whose angular velocity counts (default: the end
    effector's link); ``point`` the reference point (default: the end-effector
    origin, tool included).
    """
    spec = fk.spec
    index = spec.end_effector if index is None else index
    if point is None:
        point = fk.position if index == spec.end_effector else fk.frame(index)[:3, 3]
    return sympy.ImmutableMatrix.vstack(linear_jacobian(fk, point), angular_jacobian(fk, index))
