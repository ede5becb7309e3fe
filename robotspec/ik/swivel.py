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
  (Q rot(F_4 Rz(q_4) F_5))^T rot(T) rot(F_8)^T = Rz(q_5) rot(F_6) Rz(q_6) rot(F_7) Rz(q_7) (one per
  elbow: both shoulder solutions make Q), each by :func:`euler` (two solutions each), its turns
  as cosines and sines (the dot and cross products of the vectors turned) and atan2 once per angle.

So at each psi up to 2 (elbow) x 2 (shoulder) x 2 (wrist) = 8 solutions, computed for a batch of
poses at once (:meth:`SRS.solve_many`; robotspec.ik.swivel_code generates this module's source as
``codegen --what ik --swivel``'s NumPy); ``ik --swivel`` checks each by the spec's fk
(robotspec.ik.redundant). Where the shoulder's or wrist's
middle axis lines up with its outer ones (a singularity: the Euler angles form a family) or W is
on the base axis (no reference plane) or the elbow on SW (a stretched arm), the candidate is not
produced.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from robotspec.ik.elimination import Chain

TOLERANCE = 1e-9
"""Axes meet to this (m) for the structure."""
DEGENERATE = 1e-10


def _unturn(v: np.ndarray, c: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Rz^T v of the angle with cosine ``c`` and sine ``s`` (v (..., 3), c and s (...))."""
    return np.stack([c * v[..., 0] + s * v[..., 1], c * v[..., 1] - s * v[..., 0], v[..., 2]], -1)


def _product(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a @ b of stacks of 3 x 3 matrices, written out (NumPy's matmul loops slowly over small matrices)."""
    return np.stack([np.stack([a[..., i, 0] * b[..., 0, j] + a[..., i, 1] * b[..., 1, j] + a[..., i, 2] * b[..., 2, j]
                               for j in range(3)], -1) for i in range(3)], -2)


def _left(m: np.ndarray, stack: np.ndarray) -> np.ndarray:
    """m @ stack[n] for a constant 3 x 3 m: one matrix product of the stacked columns."""
    return np.swapaxes(np.swapaxes(stack, -1, -2) @ m.T, -1, -2)


def _turn(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(cos, sin) of the turn about e_z taking the xy part of a onto b's ((..., 3) with equal z parts and norms:
    the dot and cross products of the xy parts over their lengths); (1, 0) where a part is 0 (any turn does)."""
    dot = a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1]
    cross = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    length = np.sqrt((a[..., 0] ** 2 + a[..., 1] ** 2) * (b[..., 0] ** 2 + b[..., 1] ** 2))
    zero = length < DEGENERATE * DEGENERATE
    length = np.where(zero, 1.0, length)
    return np.where(zero, 1.0, dot / length), np.where(zero, 0.0, cross / length)


def _two_turns(a: np.ndarray, u: np.ndarray, m: np.ndarray):
    """Every (x, y) with Rz(x) A Rz(y) u = m (unit vectors, m (N, 3); Paden and Kahan's second subproblem):
    w = A Rz(y) u has w . e_z = m . e_z and w . (A e_z) = u . e_z, |w| = 1: two planes and the unit
    sphere, two points; y turns u onto A^T w about e_z, x turns w onto m (:func:`_turn`). (cos x, sin x,
    cos y, sin y) each (2, N), and ok (N,): not ok where A e_z is parallel to e_z or u is (a family) or the
    planes miss the sphere."""
    k = a[:, 2]
    cos = k[2]
    size = 1 - cos * cos
    count = len(m)
    if size < DEGENERATE or u[0] ** 2 + u[1] ** 2 < DEGENERATE:
        return (np.ones((2, count)), np.zeros((2, count))) * 2 + (np.zeros(count, dtype=bool),)
    alpha, beta = (m[:, 2] - cos * u[2]) / size, (u[2] - cos * m[:, 2]) / size
    base = alpha[:, None] * np.array([0.0, 0.0, 1.0]) + beta[:, None] * k
    rest = 1 - np.sum(base * base, axis=-1)
    side = np.sqrt(np.maximum(rest, 0.0) / size)[:, None] * np.array([-k[1], k[0], 0.0])    # along e_z x k
    w = np.stack([base + side, base - side])                                                # (2, N, 3)
    cx, sx = _turn(w, m)
    cy, sy = _turn(u, w @ a)                                                                # A^T w
    return cx, sx, cy, sy, rest >= -1e-12


def euler(a: np.ndarray, b: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Every (x, y, z) with Rz(x) A Rz(y) B Rz(z) = M (rotations, M (N, 3, 3)): (x, y) turn B e_z onto M e_z
    (:func:`_two_turns`), z from Rz(z) = (Rz(x) A Rz(y) B)^T M. (angles (2, N, 3) in (-pi, pi], ok (N,))."""
    cx, sx, cy, sy, ok = _two_turns(a, b[:, 2], target[:, :, 2])
    r = _unturn(_unturn(np.broadcast_to(target[:, :, 0], cx.shape + (3,)), cx, sx) @ a, cy, sy) @ b   # R^T M e_x
    return np.stack([np.arctan2(sx, cx), np.arctan2(sy, cy), np.arctan2(r[..., 1], r[..., 0])], -1), ok


def _triad(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """[x y z] from the directions a, b (N, 3): x = a, y the part of b orthogonal to a, z = x x y; (N, 3, 3)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        x = a / np.linalg.norm(a, axis=-1, keepdims=True)
        y = b - np.sum(b * x, axis=-1, keepdims=True) * x
        y = y / np.linalg.norm(y, axis=-1, keepdims=True)
    return np.stack([x, y, np.cross(x, y)], -1)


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

    def _forearm(self, c: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(rot(F_4 Rz(q_4) F_5) (N, 3, 3), v(q_4) = F_4 Rz(q_4) F_5 w_5 - s_3 (N, 3)) at cos q_4 = c, sin q_4 = s (N,)."""
        f = self.chain.frames
        point = f[4] @ np.append(self.w5, 1.0)
        turned = np.stack([c * point[0] - s * point[1], s * point[0] + c * point[1], np.full_like(c, point[2])], -1)
        r5 = f[4][:3, :3]
        rows = np.stack([c[:, None] * r5[0] - s[:, None] * r5[1], s[:, None] * r5[0] + c[:, None] * r5[1],
                         np.broadcast_to(r5[2], (len(c), 3))], -2)                      # Rz(q_4) rot(F_5)
        return _left(f[3][:3, :3], rows), turned @ f[3][:3, :3].T + f[3][:3, 3] - self.s3

    def _v(self, q4: float) -> np.ndarray:
        return self._forearm(np.array([np.cos(q4)]), np.array([np.sin(q4)]))[1][0]

    @cached_property
    def elbow_coefficients(self) -> tuple[float, float, float]:
        """a, b, c of |v(q_4)|^2 = a + b cos q_4 + c sin q_4, interpolated exactly at three angles (once)."""
        grid = np.array([0.0, 2 * np.pi / 3, 4 * np.pi / 3])
        values = np.array([self._v(g) @ self._v(g) for g in grid])
        a, b, c = np.linalg.solve(np.stack([np.ones(3), np.cos(grid), np.sin(grid)], 1), values)
        return float(a), float(b), float(c)

    def elbows(self, reach: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q_4 with |v(q_4)| = ``reach`` (|W - S|, (N,)): a + b cos + c sin = reach^2, interpolated exactly, so
        q_4 = atan2(c, b) +/- acos((reach^2 - a) / hypot(b, c)), by the angle-sum formulas: (cos q_4, sin q_4)
        of the two elbows (2, N) each, ok (N,)."""
        a, b, c = self.elbow_coefficients
        size = np.hypot(b, c)
        count = len(reach)
        if size < DEGENERATE:
            return np.ones((2, count)), np.zeros((2, count)), np.zeros(count, dtype=bool)
        cos = (reach * reach - a) / size
        ok = np.abs(cos) <= 1 + 1e-12
        cos = np.clip(cos, -1, 1)
        sin = np.sqrt(1 - cos * cos)
        sign = np.array([[1.0], [-1.0]])
        return (b * cos - sign * c * sin) / size, (c * cos + sign * b * sin) / size, ok

    def solve_many(self, poses: np.ndarray, psi) -> tuple[np.ndarray, np.ndarray]:
        """Every solution of each pose (N, 4, 4) at its arm angle (``psi`` a number or (N,)), module docstring:
        (q (N, 8, 7), ok (N, 8)); solution 4 e + 2 s + w is branch :data:`BRANCHES`[4 e + 2 s + w] (elbow e,
        shoulder s, wrist w), ok False where the module docstring says it is not produced."""
        poses = np.asarray(poses, dtype=float).reshape(-1, 4, 4)
        count = len(poses)
        psi = np.broadcast_to(np.asarray(psi, dtype=float), (count,))
        f = [x[:3, :3] for x in self.chain.frames]
        d = poses[:, :3, :3] @ self.wrist_tool + poses[:, :3, 3] - self.shoulder
        reach = np.linalg.norm(d, axis=-1)
        with np.errstate(invalid="ignore", divide="ignore"):
            direction = d / reach[:, None]
            vertical = self.up - (direction @ self.up)[:, None] * direction
            height = np.linalg.norm(vertical, axis=-1)
            vertical = vertical / height[:, None]
        ok_pose = (reach >= DEGENERATE) & (height >= DEGENERATE)     # W on the base axis: no reference plane
        side = np.cos(psi)[:, None] * vertical + np.sin(psi)[:, None] * np.cross(direction, vertical)
        upper_arm = self.e3 - self.s3
        upper = np.linalg.norm(upper_arm)
        q = np.zeros((count, 2, 2, 2, 7))
        ok = np.zeros((count, 2, 2, 2), dtype=bool)
        c4, s4, ok_elbows = self.elbows(reach)
        for e in range(2):
            forearm, v = self._forearm(c4[e], s4[e])
            with np.errstate(invalid="ignore", divide="ignore"):
                cos = v @ upper_arm / (upper * reach)
            sin = np.sqrt(np.maximum(0.0, 1 - cos * cos))
            ok_elbow = ok_pose & ok_elbows & (sin >= DEGENERATE)      # the elbow on SW: stretched, a family in psi
            elbow = upper * (cos[:, None] * direction + sin[:, None] * side)
            shoulder = _product(_triad(d, elbow), np.swapaxes(_triad(v, np.broadcast_to(upper_arm, v.shape)), -1, -2))
            arm_angles, ok_shoulder = euler(f[1], f[2], _left(f[0].T, shoulder))   # Q: v -> d, SE -> elbow
            # rot(F_1 .. Rz(q_3)) = Q for both shoulder solutions, so the wrist's rotation is one per elbow
            wrist = _product(np.swapaxes(_product(shoulder, forearm), -1, -2), poses[:, :3, :3]) @ f[7].T
            wrist_angles, ok_wrist = euler(f[5], f[6], wrist)
            q[:, e, :, :, 3] = np.arctan2(s4[e], c4[e])[:, None, None]
            q[:, e, :, :, :3] = np.swapaxes(arm_angles, 0, 1)[:, :, None]
            q[:, e, :, :, 4:] = np.swapaxes(wrist_angles, 0, 1)[:, None]
            ok[:, e] = (ok_elbow & ok_shoulder & ok_wrist)[:, None, None]
        ok &= np.all(np.isfinite(q), axis=-1)
        q = np.where(np.isfinite(q), q, 0.0)
        q = np.where(q == -np.pi, np.pi, q)                                  # atan2's [-pi, pi] into (-pi, pi]
        return q.reshape(count, 8, 7), ok.reshape(count, 8)

    def solve(self, pose: np.ndarray, psi: float) -> list[tuple[np.ndarray, str]]:
        """Every (q, branch) at arm angle ``psi`` reaching ``pose`` (module docstring; :meth:`solve_many`)."""
        q, ok = self.solve_many(pose[None], psi)
        return [(q[0, k], BRANCHES[k]) for k in np.flatnonzero(ok[0])]


BRANCHES = tuple(f"elbow {e}, shoulder {s}, wrist {w}" for e in "+-" for s in "+-" for w in "+-")
"""The branch of each of :meth:`SRS.solve_many`'s eight solutions."""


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
