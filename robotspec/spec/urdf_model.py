"""A validated URDF robot: links, joints, the tree they make, its default tip and its lumped bodies.

URDF semantics: the joint's frame relative to its parent link is
``Origin(xyz, rpy) Motion`` with ``Origin = Trans(xyz) Rz(yaw) Ry(pitch) Rx(roll)``;
an inertial's inertia is given about its COM in the frame ``origin`` there.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import sympy

from robotspec.spec.errors import Location
from robotspec.spec.transforms import rpy_transform

MOVING = ("revolute", "continuous", "prismatic")
KINDS = (*MOVING, "fixed")
REFUSED_KINDS = ("floating", "planar")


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
    where: Location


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
    where: Location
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
class TipChoice:
    """The default end effector and why: ``moving`` joints above it, ``coupled`` the mimic-coupled
    joints (a gripper's fingers) the choice kept off the chain."""

    link: str
    moving: int
    coupled: tuple[str, ...]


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
    warnings: tuple = ()           # Diagnostics of the reading (xacro markup skipped, mimics ignored)

    def chain(self, link: str) -> list[UrdfJoint]:
        """The joints from the root down to ``link``, root first."""
        joints = []
        while link in self.parent_joint:
            joint = self.joints[self.parent_joint[link]]
            joints.append(joint)
            link = joint.parent
        return joints[::-1]

    def coupled_joints(self) -> set[str]:
        """The moving joints in a mimic relation: each mimic joint and the joint it mimics."""
        coupled = set()
        for joint in self.joints.values():
            if joint.mimic is not None and joint.moving:
                coupled.update((joint.name, joint.mimic.leader))
        return coupled

    def tip_choice(self) -> TipChoice:
        """The default end effector: the link with the most moving joints above it that are in no
        mimic relation, then the fewest that are (a gripper's coupled fingers are not the tip), then
        the most joints (fixed ones too: the Panda's hand TCP, not its last arm link), then the first
        in document order. Where every moving joint is in a mimic relation, the most moving joints."""
        coupled = self.coupled_joints()
        if not any(j.moving and j.name not in coupled for j in self.joints.values()):
            coupled = set()    # every moving joint is coupled: the longest chain of them

        def rank(link):
            chain = self.chain(link)
            free = sum(j.moving and j.name not in coupled for j in chain)
            tied = sum(j.moving and j.name in coupled for j in chain)
            return free, -tied, len(chain)
        best = max(self.links, key=rank)   # max keeps the first of equals: document order
        moving = sum(j.moving for j in self.chain(best))
        kept_off = tuple(sorted(name for name in coupled if name not in {j.name for j in self.chain(best)}))
        return TipChoice(best, moving, kept_off)

    def default_tip(self) -> str:
        """The link :meth:`tip_choice` chooses."""
        return self.tip_choice().link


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
