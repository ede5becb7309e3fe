"""Every solution of an SRS arm (iiwa-like) at a given arm angle: the swivel parametrisation.

The structure (checked on the chain, robotspec.ik.elimination.Chain, at q = 0 and seeded
configurations): seven revolute joints; axes 1, 2, 3 meet in the shoulder S, axes 5, 6, 7 in
the wrist W, axis 4 meets axis 3 in the elbow E. With T = F_1 Rz(q_1) F_2 ... Rz(q_7) F_8:

- W is fixed in the tool frame (joints 5-7 turn about it): W = T w_t, w_t = (F_6 F_7 F_8)^-1 w_5;
- |W - S| depends on q_4 alone: |F_4 Rz(q_4) F_5 w_5 - s_3|^2 = a + b cos q_4 + c sin q_4 (frame-3
  coordinates, a, b, c interpolated at three angles), two elbow values;
- the arm angle psi (Kreutz-Delgado, Long and Seraji 1992; Shimizu et al. 2008 measure it from
  the plane with q_3 = 0 instead) is the angle of the elbow E about the line SW, right-handed
  about d = (W - S)/|W - S|, from the reference plane through SW and the base axis z_1 (psi = 0:
  E on the side z_1 points to): E - S = L (cos phi d + sin phi (cos psi r + sin psi d x r)),
  r the unit part of z_1 orthogonal to d, L = |SE|, cos phi from the triangle at q_4;
- the shoulder rotation Q = rot(F_1) Rz(q_1) rot(F_2) Rz(q_2) rot(F_3) Rz(q_3) maps v(q_4) =
  F_4 Rz(q_4) F_5 w_5 - s_3 onto W - S and e_3 - s_3 onto E - S: one rotation (two directions,
  a triad each); q_1, q_2, q_3 from it and q_5, q_6, q_7 from the wrist's rotation
  rot(F_1 .. Rz(q_4) F_5)^T rot(T) rot(F_8)^T = Rz(q_5) rot(F_6) Rz(q_6) rot(F_7) Rz(q_7), each by
  :func:`euler` (two solutions each).

So at each psi up to 2 (elbow) x 2 (shoulder) x 2 (wrist) = 8 solutions; each is checked by the
chain's fk and kept when it reproduces the pose to ACCEPT. Where the shoulder's or wrist's
middle axis lines up with its outer ones (a singularity: the Euler angles form a family) or W is
on the base axis (no reference plane) or the elbow on SW (a stretched arm), the candidate is not
produced.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robotspec.ik.elimination import Chain, motion

TOLERANCE = 1e-9
"""Axes meet to this (m) for the structure."""
ACCEPT = 1e-9
DEGENERATE = 1e-10


def _rz3(q: float) -> np.ndarray:
    c, s = np.cos(q), np.sin(q)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _two_turns(a: np.ndarray, u: np.ndarray, m: np.ndarray) -> list[tuple[float, float]]:
    """Every (x, y) with Rz(x) A Rz(y) u = m (unit vectors; Paden and Kahan's second subproblem):
    w = A Rz(y) u has w . e_z = m . e_z and w . (A e_z) = u . e_z, |w| = 1: two planes and the unit
    sphere, two points; y turns u onto A^T w about e_z, x turns w onto m. Empty where A e_z is
    parallel to e_z or u is (a family) or the planes miss the sphere."""
    k = a[:, 2]
    cos = k[2]
    size = 1 - cos * cos
    if size < DEGENERATE or u[0] ** 2 + u[1] ** 2 < DEGENERATE:
        return []
    alpha, beta = (m[2] - cos * u[2]) / size, (u[2] - cos * m[2]) / size
    base = alpha * np.array([0.0, 0.0, 1.0]) + beta * k
    rest = 1 - base @ base
    if rest < -1e-12:
        return []
    out = []
    for sign in (1.0, -1.0):
        w = base + sign * np.sqrt(max(rest, 0.0) / size) * np.array([-k[1], k[0], 0.0])   # e_z x k
        local = a.T @ w
        out.append((float(np.arctan2(m[1], m[0]) - np.arctan2(w[1], w[0])),
                    float(np.arctan2(local[1], local[0]) - np.arctan2(u[1], u[0]))))
    return out


def euler(a: np.ndarray, b: np.ndarray, target: np.ndarray) -> list[tuple[float, float, float]]:
    """Every (x, y, z) with Rz(x) A Rz(y) B Rz(z) = M (rotations): (x, y) turn B e_z onto M e_z
    (:func:`_two_turns`), z from Rz(z) = (Rz(x) A Rz(y) B)^T M."""
    out = []
    for x, y in _two_turns(a, b[:, 2], target[:, 2]):
        r = (_rz3(x) @ a @ _rz3(y) @ b).T @ target
        out.append((x, y, float(np.arctan2(r[1, 0], r[0, 0]))))
    return out


def _triad(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """[x y z] from the directions a, b: x = a, y the part of b orthogonal to a, z = x x y."""
    x = a / np.linalg.norm(a)
    y = b - (b @ x) * x
    y /= np.linalg.norm(y)
    return np.stack([x, y, np.cross(x, y)], 1)


def _meeting(lines) -> tuple[np.ndarray, float]:
    """The point nearest all the lines (point, unit direction) and its largest distance from one."""
    matrix, rhs = np.zeros((3, 3)), np.zeros(3)
    for p, u in lines:
        projector = np.eye(3) - np.outer(u, u)
        matrix += projector
        rhs += projector @ p
    point = np.linalg.lstsq(matrix, rhs, rcond=None)[0]
    return point, max(float(np.linalg.norm((np.eye(3) - np.outer(u, u)) @ (point - p))) for p, u in lines)


def _local(h: np.ndarray, point: np.ndarray) -> np.ndarray:
    return h[:3, :3].T @ (point - h[:3, 3])


@dataclass(frozen=True)
class SRS:
    """An SRS arm's constants (module docstring): ``shoulder`` S (world), ``s3`` and ``e3`` S and E in
    frame 3 (after Rz(q_3)), ``w5`` W in frame 5 (before Rz(q_5)), ``wrist_tool`` W in the tool frame,
    ``up`` the base axis z_1 (the reference plane's)."""

    chain: Chain
    shoulder: np.ndarray
    s3: np.ndarray
    e3: np.ndarray
    w5: np.ndarray
    wrist_tool: np.ndarray
    up: np.ndarray

    def _v(self, q4: float) -> np.ndarray:
        f = self.chain.frames
        return (f[3] @ motion(np.array(q4), False) @ f[4] @ np.append(self.w5, 1.0))[:3] - self.s3

    def elbows(self, reach: float) -> list[float]:
        """q_4 with |v(q_4)| = ``reach`` (|W - S|): a + b cos + c sin = reach^2, interpolated exactly."""
        grid = np.array([0.0, 2 * np.pi / 3, 4 * np.pi / 3])
        values = np.array([self._v(g) @ self._v(g) for g in grid])
        a, b, c = np.linalg.solve(np.stack([np.ones(3), np.cos(grid), np.sin(grid)], 1), values)
        size = np.hypot(b, c)
        if size < DEGENERATE:
            return []
        cos = (reach * reach - a) / size
        if abs(cos) > 1 + 1e-12:
            return []
        offset = np.arccos(np.clip(cos, -1, 1))
        return [float(np.arctan2(c, b) + offset), float(np.arctan2(c, b) - offset)]

    def solve(self, pose: np.ndarray, psi: float) -> list[tuple[np.ndarray, str]]:
        """Every (q, branch) at arm angle ``psi`` reaching ``pose`` (module docstring)."""
        f = [x[:3, :3] for x in self.chain.frames]
        d = (pose @ np.append(self.wrist_tool, 1.0))[:3] - self.shoulder
        reach = float(np.linalg.norm(d))
        if reach < DEGENERATE:
            return []
        direction = d / reach
        vertical = self.up - (self.up @ direction) * direction
        if np.linalg.norm(vertical) < DEGENERATE:
            return []                                  # W on the base axis: no reference plane
        vertical /= np.linalg.norm(vertical)
        upper = np.linalg.norm(self.e3 - self.s3)
        out = []
        for e, q4 in enumerate(self.elbows(reach)):
            v = self._v(q4)
            cos = (self.e3 - self.s3) @ v / (upper * reach)
            sin = np.sqrt(max(0.0, 1 - cos * cos))
            if sin < DEGENERATE:
                continue                               # the elbow on SW: stretched, a family in psi
            elbow = upper * (cos * direction + sin * (np.cos(psi) * vertical + np.sin(psi) * np.cross(direction, vertical)))
            shoulder = _triad(d, elbow) @ _triad(v, self.e3 - self.s3).T      # Q: v -> d, SE -> elbow
            for s, (q1, q2, q3) in enumerate(euler(f[1], f[2], f[0].T @ shoulder)):
                q = np.array([q1, q2, q3, q4, 0.0, 0.0, 0.0])
                arm = self.chain.frames[0]
                for i in range(4):
                    arm = arm @ motion(np.array(q[i]), False) @ self.chain.frames[i + 1]
                for w, (q5, q6, q7) in enumerate(euler(f[5], f[6], arm[:3, :3].T @ pose[:3, :3] @ f[7].T)):
                    q[4:] = q5, q6, q7
                    out.append((q.copy(), f"elbow {'+-'[e]}, shoulder {'+-'[s]}, wrist {'+-'[w]}"))
        return out


def srs_of(chain: Chain | None) -> SRS | None:
    """The arm's :class:`SRS` when its chain has that structure (module docstring), else None."""
    if chain is None or len(chain.frames) != 8 or any(chain.prismatic):
        return None
    for q in [np.zeros(7)] + list(np.random.default_rng(7).uniform(-3, 3, (3, 7))):
        lines = chain.axes(q)
        if _meeting(lines[0:3])[1] > TOLERANCE or _meeting(lines[4:7])[1] > TOLERANCE:
            return None
        if _meeting(lines[2:4])[1] > TOLERANCE:
            return None
    lines = chain.axes(np.zeros(7))
    shoulder, _ = _meeting(lines[0:3])
    wrist, _ = _meeting(lines[4:7])
    elbow, _ = _meeting(lines[2:4])
    h = chain.frames[0]
    frames = []
    for i in range(7):
        frames.append(h)                              # H_(i+1): before joint i + 1's rotation
        h = h @ chain.frames[i + 1]
    tail = chain.frames[5] @ chain.frames[6] @ chain.frames[7]
    w5 = _local(frames[4], wrist)
    return SRS(chain, shoulder, _local(frames[2], shoulder), _local(frames[2], elbow), w5,
               (np.linalg.inv(tail) @ np.append(w5, 1.0))[:3], lines[0][1])
