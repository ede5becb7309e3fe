"""What a five-axis arm (the so100's kind) can reach, and the nearest pose it reaches.

The structure (checked on the chain, robotspec.ik.elimination.Chain, at q = 0 and at seeded
configurations): a base axis z_1; three parallel axes 2, 3, 4 with direction n perpendicular
to z_1; the plane Pi through z_1 with normal n (the arm's plane: rotations about axes 2-4
map it onto itself, the base joint turns it about z_1); a roll axis 5 lying in Pi. A pose
T = [R p] fixes the roll axis line (q_5 turns about it): direction a = R u_t through
c = p + R c_t, (u_t, c_t) its line in the tool frame (the chain's last frame inverted). The
arm reaches T only when that line lies in some plane through z_1, i.e. when the roll
axis and the base axis are coplanar (meet or are parallel):

    m(T) = ((a x z_1) . (c - o_1)) = 0        (o_1 a point of z_1)

one scalar condition: the reachable poses form a five-dimensional set (position and two
of the three orientation angles, where the planar three-axis chain reaches). The distance
between the two lines, |m| / |a x z_1| (0 when parallel), says how far a target is off it.

The nearest pose reached at the target's position: T' = [Q R p], Q = exp(w) the rotation about
the target point of least angle |w| with m(Q) = 0 (the angle between R and Q R is |w|). The
Lagrange condition w || grad m(w) is solved by minimum-norm Newton steps from w = 0,
w <- ((grad m . w - m) / |grad m|^2) grad m, with grad m = J_l(w)^T g, g the gradient of m
for a rotation applied on the left (g = A x (z_1 x B) + Q r x (A x z_1), A = Q a, r = R c_t,
B = p - o_1 + Q r) and J_l the left Jacobian of exp: the least rotation near the target's
orientation (a local minimum: the first reached from w = 0), the position kept. Every
solution of T' is then the closed form's (robotspec.ik.solve).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

TOLERANCE = 1e-9
"""Axes parallel, perpendicular or in the plane to this (rad, m) for the structure."""
REACHED = 1e-12
"""A target whose roll axis is within this (m) of the arm's plane through the base axis is reached as given."""
NEWTON_STEPS = 30


@dataclass(frozen=True)
class FiveAxis:
    """A five-axis arm's base axis (point ``origin``, direction ``base``, world) and roll axis in the
    tool frame (point ``roll_point``, direction ``roll``), joint names for the wording."""

    origin: np.ndarray
    base: np.ndarray
    roll_point: np.ndarray
    roll: np.ndarray
    names: tuple[str, ...]

    def roll_line(self, pose: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The roll axis of ``pose`` (4, 4) in the world: (point c, direction a)."""
        r = pose[:3, :3]
        return pose[:3, 3] + r @ self.roll_point, r @ self.roll

    def moment(self, pose: np.ndarray) -> float:
        """m(T) = (a x z_1) . (c - o_1) (module docstring): 0 when the arm reaches the pose's orientation."""
        c, a = self.roll_line(pose)
        return float(np.cross(a, self.base) @ (c - self.origin))

    def offset(self, pose: np.ndarray) -> float:
        """The distance (m) between the pose's roll axis and the base axis; 0 when they are parallel."""
        c, a = self.roll_line(pose)
        cross = np.cross(a, self.base)
        size = np.linalg.norm(cross)
        return 0.0 if size < TOLERANCE else float(abs(cross @ (c - self.origin)) / size)

    def nearest(self, pose: np.ndarray) -> tuple[np.ndarray, float]:
        """(T', angle of Q): the pose reached at the target's position (module docstring)."""
        pose = np.asarray(pose, dtype=float)
        p, rotation = pose[:3, 3], pose[:3, :3]
        a, r = rotation @ self.roll, rotation @ self.roll_point
        w = np.zeros(3)
        for _ in range(NEWTON_STEPS):
            q = _exp(w)
            big_a, qr = q @ a, q @ r
            b = p - self.origin + qr
            m = float(np.cross(big_a, self.base) @ b)
            g = _left_jacobian(w).T @ (np.cross(big_a, np.cross(self.base, b)) + np.cross(qr, np.cross(big_a, self.base)))
            step = (g @ w - m) / (g @ g) * g - w
            w = w + step
            if np.linalg.norm(step) < 1e-15 and abs(m) < REACHED * 1e-3:
                break
        q = _exp(w)
        out = pose.copy()
        out[:3, :3] = q @ rotation
        return out, float(np.linalg.norm(w))


def _hat(w: np.ndarray) -> np.ndarray:
    return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def _left_jacobian(w: np.ndarray) -> np.ndarray:
    """J_l(w): d exp(w) = [J_l(w) dw]x exp(w) (Chirikjian; I + (1 - cos t)/t^2 W + (t - sin t)/t^3 W^2)."""
    t = np.linalg.norm(w)
    hat = _hat(w)
    if t < 1e-8:
        return np.eye(3) + 0.5 * hat
    return np.eye(3) + (1 - np.cos(t)) / t ** 2 * hat + (t - np.sin(t)) / t ** 3 * hat @ hat


def _exp(w: np.ndarray) -> np.ndarray:
    """Rodrigues: exp([w]x)."""
    angle = np.linalg.norm(w)
    if angle < 1e-300:
        return np.eye(3)
    k = w / angle
    hat = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * hat + (1 - np.cos(angle)) * hat @ hat


def five_axis(chain, names) -> FiveAxis | None:
    """The arm's :class:`FiveAxis` when its five revolute joints have the structure of the module
    docstring (at q = 0 and at three seeded configurations), else None."""
    if chain is None or len(chain.frames) != 6 or any(chain.prismatic):
        return None
    rng = np.random.default_rng(5)
    for q in [np.zeros(5)] + list(rng.uniform(-3, 3, (3, 5))):
        lines = chain.axes(q)
        (o1, z1), (_, n) = lines[0], lines[1]
        if abs(n @ z1) > TOLERANCE:
            return None
        if any(np.linalg.norm(np.cross(n, lines[i][1])) > TOLERANCE for i in (2, 3)):
            return None
        o5, a5 = lines[4]
        if abs(a5 @ n) > TOLERANCE or abs((o5 - o1) @ n) > TOLERANCE:
            return None
    last = chain.frames[5]
    inverse_rotation = last[:3, :3].T
    roll_point = -inverse_rotation @ last[:3, 3]
    return FiveAxis(chain.frames[0][:3, 3].copy(), chain.frames[0][:3, 2].copy(), roll_point,
                    inverse_rotation[:, 2].copy(), tuple(names))
