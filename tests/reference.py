"""Independent numeric reference implementations (plain numpy) for robotspec tests.

This module deliberately does NOT import robotspec.  It provides a small,
straightforward implementation of serial-chain kinematics and dynamics that
the project's tests use to check the symbolic results numerically.

Conventions
-----------
* Standard (distal) DH, Spong, Hutchinson & Vidyasagar, "Robot Modeling and
  Control", Ch. 3 (Sec. 3.2, the A_i matrix)::

      A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)

  Frame i sits at the distal end of link i; joint i moves about/along z_{i-1}
  (frame 0 = ``robot.base``).

* Modified (proximal) DH, Craig, "Introduction to Robotics" (3rd ed.),
  Sec. 3.5, eq. (3.6)::

      A_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i)

  Frame i sits at joint i; joint i moves about/along z_i.  In a
  :class:`SerialLink` the fields ``a`` and ``alpha`` of link i hold
  a_{i-1} and alpha_{i-1} when the robot uses the modified convention.

* Joint variables: revolute -> theta_i = q_i + link.theta (offset);
  prismatic -> d_i = q_i + link.d (offset).

* ``link.com`` and ``link.inertia`` (inertia about the COM) are expressed in
  link i's own frame, frame i, in both conventions (frame i is rigidly
  attached to link i in both).  Only *which* frame is "frame i" differs.

* Everything "in the world frame" means expressed in the frame in which
  ``robot.base`` is given (the frame of ``fkine``).  With ``base = I`` this is
  frame 0.  ``robot.gravity`` is given in that frame too.

* Geometric Jacobians are 6 x n, rows [v; omega] in the world frame.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import List, Optional, Sequence

import numpy as np

__all__ = [
    "rotx", "rotz", "transl", "skew", "vex",
    "dh_standard", "dh_modified",
    "SerialLink", "SerialRobot",
    "link_transform", "fkine_all", "fkine", "joint_axes",
    "jacobian_geometric",
    "rnea", "mass_matrix", "gravity_vector", "coriolis_vector",
    "kinetic_energy", "potential_energy", "com_positions",
    "TreeLink", "PointSpring", "Robot",
]


# --------------------------------------------------------------------------
# Elementary homogeneous transforms
# --------------------------------------------------------------------------
def rotx(t: float) -> np.ndarray:
    """4x4 homogeneous rotation about x by angle t."""
    c, s = np.cos(t), np.sin(t)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def rotz(t: float) -> np.ndarray:
    """4x4 homogeneous rotation about z by angle t."""
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def transl(x: float = 0.0, y: float = 0.0, z: float = 0.0) -> np.ndarray:
    """4x4 homogeneous pure translation."""
    T = np.eye(4)
    T[:3, 3] = [x, y, z]
    return T


def skew(v) -> np.ndarray:
    """3x3 skew-symmetric matrix S(v) with S(v) u = v x u."""
    x, y, z = v
    return np.array([[0, -z, y], [z, 0, -x], [-y, x, 0.0]])


def vex(S: np.ndarray) -> np.ndarray:
    """Inverse of :func:`skew` (uses the skew-symmetric part of S)."""
    S = 0.5 * (S - S.T)
    return np.array([S[2, 1], S[0, 2], S[1, 0]])


def dh_standard(a: float, alpha: float, d: float, theta: float) -> np.ndarray:
    """Standard DH link transform A_i = Rz(theta) Tz(d) Tx(a) Rx(alpha).

    Spong et al., Ch. 3, Sec. 3.2 (A_i matrix).
    """
    return rotz(theta) @ transl(0, 0, d) @ transl(a, 0, 0) @ rotx(alpha)


def dh_modified(a_prev: float, alpha_prev: float, d: float, theta: float) -> np.ndarray:
    """Modified DH link transform A_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i).

    Craig, Sec. 3.5, eq. (3.6).
    """
    return rotx(alpha_prev) @ transl(a_prev, 0, 0) @ rotz(theta) @ transl(0, 0, d)


# --------------------------------------------------------------------------
# Robot description
# --------------------------------------------------------------------------
@dataclass
class SerialLink:
    """One link/joint of a serial chain.

    joint : 'R' (revolute, q adds to theta) or 'P' (prismatic, q adds to d).
    a, alpha : DH a_i, alpha_i (standard) or a_{i-1}, alpha_{i-1} (modified).
    d, theta : DH d_i, theta_i; the one driven by the joint is an offset.
    mass, com (3,), inertia (3x3 about the COM): expressed in frame i.
    """

    joint: str = "R"
    a: float = 0.0
    alpha: float = 0.0
    d: float = 0.0
    theta: float = 0.0
    mass: float = 0.0
    com: Sequence[float] = (0.0, 0.0, 0.0)
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))

    def __post_init__(self):
        j = str(self.joint).upper()
        if j not in ("R", "P"):
            raise ValueError(f"joint must be 'R' or 'P', got {self.joint!r}")
        self.joint = j
        self.com = np.asarray(self.com, dtype=float).reshape(3)
        self.inertia = np.asarray(self.inertia, dtype=float).reshape(3, 3)


@dataclass
class SerialRobot:
    """Serial chain: list of links, DH convention, gravity, base and tool transforms."""

    links: List[SerialLink]
    convention: str = "standard"
    gravity: Sequence[float] = (0.0, 0.0, -9.81)
    base: np.ndarray = field(default_factory=lambda: np.eye(4))
    tool: np.ndarray = field(default_factory=lambda: np.eye(4))

    def __post_init__(self):
        if self.convention not in ("standard", "modified"):
            raise ValueError("convention must be 'standard' or 'modified'")
        self.gravity = np.asarray(self.gravity, dtype=float).reshape(3)
        self.base = np.asarray(self.base, dtype=float).reshape(4, 4)
        self.tool = np.asarray(self.tool, dtype=float).reshape(4, 4)

    @property
    def n(self) -> int:
        return len(self.links)


# --------------------------------------------------------------------------
# Forward kinematics
# --------------------------------------------------------------------------
def link_transform(robot: SerialRobot, i: int, qi: float) -> np.ndarray:
    """A_i(q_i) for link index i (0-based), with offsets applied."""
    L = robot.links[i]
    theta = L.theta + (qi if L.joint == "R" else 0.0)
    d = L.d + (qi if L.joint == "P" else 0.0)
    if robot.convention == "standard":
        return dh_standard(L.a, L.alpha, d, theta)
    return dh_modified(L.a, L.alpha, d, theta)


def fkine_all(robot: SerialRobot, q) -> List[np.ndarray]:
    """[H_0^1, ..., H_0^n] in the world frame: H_0^i = base A_1 ... A_i (no tool)."""
    q = np.asarray(q, dtype=float).reshape(robot.n)
    H = robot.base.copy()
    out = []
    for i in range(robot.n):
        H = H @ link_transform(robot, i, q[i])
        out.append(H)
    return out


def fkine(robot: SerialRobot, q) -> np.ndarray:
    """End-effector pose base A_1 ... A_n tool."""
    Hs = fkine_all(robot, q)
    H = Hs[-1] if Hs else robot.base
    return H @ robot.tool


def joint_axes(robot: SerialRobot, q):
    """For each joint i: (z_i, p_i) unit axis direction and a point on it (world).

    Standard DH: joint i acts along z_{i-1} through o_{i-1} (frame 0 = base).
    Modified DH: joint i acts along z_i through o_i.
    """
    Hs = fkine_all(robot, q)
    axes = []
    for i in range(robot.n):
        if robot.convention == "standard":
            Hj = robot.base if i == 0 else Hs[i - 1]
        else:
            Hj = Hs[i]
        axes.append((Hj[:3, 2].copy(), Hj[:3, 3].copy()))
    return axes


def com_positions(robot: SerialRobot, q) -> List[np.ndarray]:
    """World positions of the link centres of mass r_ci = o_i + R_i com_i."""
    return [H[:3, 3] + H[:3, :3] @ L.com for H, L in zip(fkine_all(robot, q), robot.links)]


# --------------------------------------------------------------------------
# Jacobian
# --------------------------------------------------------------------------
def jacobian_geometric(robot: SerialRobot, q, point=None, link: Optional[int] = None) -> np.ndarray:
    """Geometric Jacobian (6 x n, rows [v; omega], world frame).

    Spong et al., Ch. 4 ("Derivation of the Jacobian"): column i is
        revolute : [ z_{i-1} x (p - o_{i-1}) ; z_{i-1} ]
        prismatic: [ z_{i-1} ; 0 ]
    with (z_{i-1}, o_{i-1}) replaced by (z_i, o_i) for modified DH
    (see :func:`joint_axes`).

    point : world-frame point whose velocity is the linear part; default is the
            end-effector origin (including tool).
    link  : 1-based index k of the link the point is attached to; only joints
            1..k contribute (other columns are zero).  Default n.
    """
    q = np.asarray(q, dtype=float).reshape(robot.n)
    n = robot.n
    k = n if link is None else int(link)
    if point is None:
        if k != n:
            raise ValueError("point must be given when link != n")
        point = fkine(robot, q)[:3, 3]
    point = np.asarray(point, dtype=float).reshape(3)
    J = np.zeros((6, n))
    for i, (z, p) in enumerate(joint_axes(robot, q)[:k]):
        if robot.links[i].joint == "R":
            J[:3, i] = np.cross(z, point - p)
            J[3:, i] = z
        else:
            J[:3, i] = z
    return J


# --------------------------------------------------------------------------
# Dynamics: recursive Newton-Euler
# --------------------------------------------------------------------------
def rnea(robot: SerialRobot, q, qd, qdd, gravity=None) -> np.ndarray:
    """Inverse dynamics tau = M(q) qdd + C(q,qd) qd + g(q) by recursive Newton-Euler.

    Formulated with all vectors in the world frame (so it is the same code for
    both DH conventions; only the joint axis (z_i, p_i) differs, see
    :func:`joint_axes`).  This is the Newton-Euler algorithm of Spong Ch. 7
    (Newton-Euler formulation) / Craig Sec. 6.5, eqs. (6.45)-(6.53), with
    gravity handled by giving the base an acceleration -g (Craig Sec. 6.5).

    Forward pass, for link i with frame origin o_i, rotation R_i, axis (z, p),
    r = o_i - o_{i-1} (o_0 = base origin, a_0 = -g, w_0 = dw_0 = 0):

      point o_i, seen as carried by link i-1 plus the joint motion relative to
      link i-1 (Coriolis theorem for a moving point):
        a_i = a_{i-1} + dw_{i-1} x r + w_{i-1} x (w_{i-1} x r)
              + a_rel + 2 w_{i-1} x v_rel
      revolute : v_rel = qd z x (o_i - p), a_rel = qdd z x (o_i - p) + qd z x (qd z x (o_i - p))
                 w_i = w_{i-1} + qd z,  dw_i = dw_{i-1} + qdd z + w_{i-1} x qd z
      prismatic: v_rel = qd z, a_rel = qdd z, w_i = w_{i-1}, dw_i = dw_{i-1}
      (standard DH: p = o_{i-1} gives Spong's a_i = a_{i-1} + dw_i x r + w_i x (w_i x r);
       modified DH: p = o_i gives Craig's eq. (6.47) and its prismatic form.)
      COM: a_ci = a_i + dw_i x s + w_i x (w_i x s), s = R_i com_i
      F_i = m_i a_ci,  N_i = I_i dw_i + w_i x I_i w_i,  I_i = R_i I R_i^T (Euler).

    Backward pass: f_i = sum_{j>=i} F_j, moment about world origin
      n_i = sum_{j>=i} (N_j + r_cj x F_j);  moment about p_i is n_i - p_i x f_i,
      tau_i = z_i . (n_i - p_i x f_i) (revolute) or z_i . f_i (prismatic).

    gravity : world-frame gravity vector; None -> robot.gravity.
    """
    n = robot.n
    q = np.asarray(q, dtype=float).reshape(n)
    qd = np.asarray(qd, dtype=float).reshape(n)
    qdd = np.asarray(qdd, dtype=float).reshape(n)
    g = robot.gravity if gravity is None else np.asarray(gravity, dtype=float).reshape(3)

    Hs = fkine_all(robot, q)
    axes = joint_axes(robot, q)

    w = np.zeros(3)
    dw = np.zeros(3)
    a = -g.copy()
    o_prev = robot.base[:3, 3].copy()

    F = []
    N = []
    rc = []
    for i in range(n):
        L = robot.links[i]
        z, p = axes[i]
        H = Hs[i]
        o = H[:3, 3]
        R = H[:3, :3]
        r = o - o_prev
        a_drag = a + np.cross(dw, r) + np.cross(w, np.cross(w, r))
        if L.joint == "R":
            s = o - p
            wz = qd[i] * z
            v_rel = np.cross(wz, s)
            a_rel = np.cross(qdd[i] * z, s) + np.cross(wz, np.cross(wz, s))
            a_new = a_drag + a_rel + 2.0 * np.cross(w, v_rel)
            dw_new = dw + qdd[i] * z + np.cross(w, wz)
            w_new = w + wz
        else:
            v_rel = qd[i] * z
            a_rel = qdd[i] * z
            a_new = a_drag + a_rel + 2.0 * np.cross(w, v_rel)
            dw_new = dw.copy()
            w_new = w.copy()
        w, dw, a, o_prev = w_new, dw_new, a_new, o

        s_c = R @ L.com
        a_c = a + np.cross(dw, s_c) + np.cross(w, np.cross(w, s_c))
        Iw = R @ L.inertia @ R.T
        F.append(L.mass * a_c)
        N.append(Iw @ dw + np.cross(w, Iw @ w))
        rc.append(o + s_c)

    tau = np.zeros(n)
    f = np.zeros(3)
    m_o = np.zeros(3)
    for i in reversed(range(n)):
        f = f + F[i]
        m_o = m_o + N[i] + np.cross(rc[i], F[i])
        z, p = axes[i]
        if robot.links[i].joint == "R":
            tau[i] = z @ (m_o - np.cross(p, f))
        else:
            tau[i] = z @ f
    return tau


def mass_matrix(robot: SerialRobot, q) -> np.ndarray:
    """Joint-space inertia matrix M(q); column j = rnea(q, 0, e_j) with g = 0."""
    n = robot.n
    M = np.zeros((n, n))
    zero = np.zeros(n)
    for j in range(n):
        e = np.zeros(n)
        e[j] = 1.0
        M[:, j] = rnea(robot, q, zero, e, gravity=np.zeros(3))
    return M


def gravity_vector(robot: SerialRobot, q) -> np.ndarray:
    """g(q) = rnea(q, 0, 0) with the robot's gravity (= dP/dq)."""
    z = np.zeros(robot.n)
    return rnea(robot, q, z, z)


def coriolis_vector(robot: SerialRobot, q, qd) -> np.ndarray:
    """C(q, qd) qd = rnea(q, qd, 0) with g = 0."""
    return rnea(robot, q, qd, np.zeros(robot.n), gravity=np.zeros(3))


# --------------------------------------------------------------------------
# Energies (computed independently of rnea, from Jacobians)
# --------------------------------------------------------------------------
def kinetic_energy(robot: SerialRobot, q, qd) -> float:
    """K = sum_i 1/2 m_i v_ci.v_ci + 1/2 w_i . (R_i I_i R_i^T) w_i.

    Link velocities are obtained from the link Jacobians (Spong Ch. 7,
    "general expressions for kinetic and potential energy") v_ci = J_v(link i, r_ci) qd, w_i = J_w(link i) qd, i.e. not
    from the Newton-Euler recursion.
    """
    q = np.asarray(q, dtype=float).reshape(robot.n)
    qd = np.asarray(qd, dtype=float).reshape(robot.n)
    Hs = fkine_all(robot, q)
    K = 0.0
    for i, (H, L) in enumerate(zip(Hs, robot.links)):
        R = H[:3, :3]
        c = H[:3, 3] + R @ L.com
        J = jacobian_geometric(robot, q, point=c, link=i + 1)
        v = J[:3] @ qd
        w = J[3:] @ qd
        K += 0.5 * L.mass * v @ v + 0.5 * w @ (R @ L.inertia @ R.T) @ w
    return float(K)


def potential_energy(robot: SerialRobot, q) -> float:
    """P = -sum_i m_i g . r_ci (Spong Ch. 7; g the gravity vector), world frame."""
    return float(-sum(L.mass * robot.gravity @ c for L, c in zip(robot.links, com_positions(robot, q))))


# --------------------------------------------------------------------------
# A robot as a spec describes it: a tree of links driven by coordinates
# --------------------------------------------------------------------------
@dataclass
class TreeLink:
    """One link of a :class:`Robot`: a :class:`SerialLink` (the joint's own
    theta or d is the constant offset) with its parent (1-based, 0 = base),
    the coordinates that drive it, and the joint's extra terms.

    drive : row of the coordinate map, joint displacement = drive . q (so the
            joint value is offset + drive . q).
    motor : reflected rotor inertia r^2 Jm (on the joint's own acceleration).
    damping : b, force b * joint rate.  spring : (k, rest), force
            k (deflection - rest), deflection = joint value - its value at q = 0.
    """

    body: SerialLink
    parent: int
    drive: Sequence[float]
    name: str = ""
    motor: float = 0.0
    damping: float = 0.0
    spring: Optional[tuple] = None

    def __post_init__(self):
        self.drive = np.asarray(self.drive, dtype=float).reshape(-1)


@dataclass
class PointSpring:
    """k/2 |p - anchor|^2 between ``point`` (in link ``link``'s frame) and ``anchor`` (world)."""

    link: int
    point: Sequence[float]
    anchor: Sequence[float]
    k: float
    name: str = ""


@dataclass
class Robot:
    """A tree of :class:`TreeLink` driven by n coordinates through the constant map B
    (rows ``link.drive``): joint displacements theta = B q, so generalized forces are
    B^T times joint forces (virtual work) and M_q = B^T M_joint B.

    The dynamics of a tree is the sum over its links k of the dynamics of the chain
    from the base to k with link k alone massive (each link's energy depends on its
    own chain only), so :func:`rnea` on serial chains is all that is needed.
    """

    name: str
    coordinates: Sequence[str]
    links: List[TreeLink]
    convention: str = "standard"
    gravity: Sequence[float] = (0.0, 0.0, -9.81)
    base: np.ndarray = field(default_factory=lambda: np.eye(4))
    tool: np.ndarray = field(default_factory=lambda: np.eye(4))
    end_effector: Optional[int] = None
    springs: List[PointSpring] = field(default_factory=list)

    def __post_init__(self):
        self.gravity = np.asarray(self.gravity, dtype=float).reshape(3)
        self.base = np.asarray(self.base, dtype=float).reshape(4, 4)
        self.tool = np.asarray(self.tool, dtype=float).reshape(4, 4)
        if self.end_effector is None:
            self.end_effector = len(self.links)
        for link in self.links:
            if link.drive.shape != (self.n,):
                raise ValueError(f"{self.name}: drive {link.drive} is not {self.n} long")
        self._chains = {}

    @property
    def n(self) -> int:
        return len(self.coordinates)

    @property
    def B(self) -> np.ndarray:
        return np.array([link.drive for link in self.links])

    def path(self, index: int) -> List[int]:
        """0-based indices of the links from the base to link ``index`` (1-based)."""
        rows = []
        while index:
            rows.append(index - 1)
            index = self.links[index - 1].parent
        return rows[::-1]

    def chain(self, index: int, massive: Optional[int] = None):
        """(SerialRobot from the base to link ``index``, its link rows); only link
        ``massive`` (1-based) keeps its mass and inertia (None: all do)."""
        key = (index, massive)
        if key not in self._chains:
            rows = self.path(index)
            links = []
            for r in rows:
                body = self.links[r].body
                if massive is not None and r != massive - 1:
                    body = SerialLink(body.joint, body.a, body.alpha, body.d, body.theta)
                links.append(body)
            robot = SerialRobot(links, convention=self.convention, gravity=self.gravity, base=self.base,
                                tool=self.tool)
            self._chains[key] = robot, rows
        return self._chains[key]

    def serial(self) -> SerialRobot:
        """The plain :class:`SerialRobot` of a chain whose joint i is moved by coordinate i alone."""
        if any(link.parent != i for i, link in enumerate(self.links)) or not np.array_equal(self.B, np.eye(self.n)):
            raise ValueError(f"{self.name} is not a serial chain driven joint by joint by its coordinates")
        return SerialRobot([link.body for link in self.links], convention=self.convention, gravity=self.gravity,
                           base=self.base, tool=self.tool)

    def joints(self, q) -> np.ndarray:
        """Joint displacements B q (the joint values minus their offsets)."""
        return self.B @ np.asarray(q, dtype=float).reshape(self.n)

    # -- kinematics ---------------------------------------------------------
    def frames(self, q) -> List[np.ndarray]:
        """H_0^i of every link, base included, tool excluded."""
        theta = self.joints(q)
        out = []
        for i in range(1, len(self.links) + 1):
            robot, rows = self.chain(i)
            out.append(fkine_all(robot, theta[rows])[-1])
        return out

    def fk(self, q) -> np.ndarray:
        """End-effector pose: H_0^ee times the tool."""
        return self.frames(q)[self.end_effector - 1] @ self.tool

    def jacobian(self, q, link: Optional[int] = None, point=None) -> np.ndarray:
        """Geometric Jacobian 6 x n ([v; omega], world) of ``point`` (world; default the
        end-effector origin, tool included) carried by ``link`` (default the end effector)."""
        link = self.end_effector if link is None else link
        robot, rows = self.chain(link)
        theta = self.joints(q)[rows]
        if point is None:
            if link != self.end_effector:
                point = fkine_all(robot, theta)[-1][:3, 3]
            else:
                point = self.fk(q)[:3, 3]
        return jacobian_geometric(robot, theta, point=point, link=len(rows)) @ self.B[rows]

    # -- dynamics (generalized forces conjugate to q) -------------------------
    def _joint_sum(self, function, theta, *rates) -> np.ndarray:
        m = len(self.links)
        total = None
        for i in range(1, m + 1):
            robot, rows = self.chain(i, massive=i)
            value = np.asarray(function(robot, theta[rows], *(r[rows] for r in rates)))
            embedded = np.zeros((m,) * value.ndim)
            embedded[np.ix_(*[rows] * value.ndim)] = value
            total = embedded if total is None else total + embedded
        return total

    def motor_matrix(self) -> np.ndarray:
        """B^T diag(r^2 Jm) B: the rotors' inertia in coordinate space."""
        return self.B.T @ np.diag([link.motor for link in self.links]) @ self.B

    def M(self, q) -> np.ndarray:
        """M(q) = B^T (M_joint + diag(r^2 Jm)) B."""
        return self.B.T @ self._joint_sum(mass_matrix, self.joints(q)) @ self.B + self.motor_matrix()

    def g(self, q) -> np.ndarray:
        """g(q) = B^T g_joint: gravity alone."""
        return self.B.T @ self._joint_sum(gravity_vector, self.joints(q))

    def cqd(self, q, qd) -> np.ndarray:
        """C(q, qd) qd = B^T (C qd)_joint (B is constant: no extra velocity terms)."""
        return self.B.T @ self._joint_sum(coriolis_vector, self.joints(q), self.joints(qd))

    def extras(self, q, qd) -> np.ndarray:
        """Damping, joint springs and point springs, on the left-hand side."""
        theta, theta_d = self.joints(q), self.joints(qd)
        joint = np.zeros(len(self.links))
        for j, link in enumerate(self.links):
            joint[j] += link.damping * theta_d[j]
            if link.spring is not None:
                k, rest = link.spring
                joint[j] += k * (theta[j] - rest)
        out = self.B.T @ joint
        frames = self.frames(q)
        for spring in self.springs:
            H = frames[spring.link - 1]
            p = H[:3, :3] @ np.asarray(spring.point, dtype=float) + H[:3, 3]
            J = self.jacobian(q, link=spring.link, point=p)[:3]
            out += spring.k * J.T @ (p - np.asarray(spring.anchor, dtype=float))
        return out

    def tau(self, q, qd, qdd) -> np.ndarray:
        """tau = M qdd + C qd + g + damping and spring forces."""
        theta, theta_d, theta_dd = self.joints(q), self.joints(qd), self.joints(qdd)
        rigid = self.B.T @ self._joint_sum(rnea, theta, theta_d, theta_dd)
        return rigid + self.motor_matrix() @ np.asarray(qdd, dtype=float) + self.extras(q, qd)
