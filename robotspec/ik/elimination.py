"""Every solution of a general 6-joint arm (revolute and prismatic joints) by elimination: Raghavan
and Roth (1993), solved as an eigenvalue problem (Manocha and Canny 1994), for arms whose equations
do not decouple.

The chain. Each revolute joint's link transform is A_i(q) = A_i(0) S_i(q), S_i a rotation
about the joint's axis line (u_i through c_i, in link i's frame), so with P_i = [Rot(e_z -> u_i), c_i]
the world pose is T = F_1 Rz(q_1) F_2 Rz(q_2) ... F_6 Rz(q_6) F_7 with F_1 = base A_1(0) P_1,
F_i = P_(i-1)^-1 A_i(0) P_i, F_7 = P_6^-1 tool: any convention (standard or modified DH,
general joints) in one form. The constants are read from the compiled kinematics
(robotspec.compile.kinematics) at q = 0 and q_i = pi/2, and the form is checked against that
kinematics at seeded configurations before it is used.

The equations (written for the ordering q_1 .. q_6, see below). Rz(q_6) fixes e_z and the
origin, so with M = T F_7^-1 the axis of joint 6,
l = M e_z and the point p = M e_w, are free of q_6, and
    F_3 Rz(q_3) F_4 Rz(q_4) F_5 Rz(q_5) F_6 [e_z e_w] = (F_1 Rz(q_1) F_2 Rz(q_2))^-1 [l p].
Raghavan and Roth's fourteen quantities of each side's (l, p): l, p, p.p, p.l, p x l and
(p.p) l - 2 (p.l) p, are linear in the nine products of (1, c_4, s_4) and (1, c_5, s_5)
with coefficients linear in (1, c_3, s_3) on the left, A(q_3) m_45, and linear in the
products of (1, c_1, s_1) and (1, c_2, s_2) on the right, B(T) m_12. The coefficients are
derived once per robot as exact functions of the pose (robotspec.ik.eliminant: the fourteen
transform linearly under a rigid motion, K(h), so each side is a product of constant matrices,
of each joint's three terms and of K(P), P the one frame that holds the pose): per pose the
side holding P costs K(P) and two small products, the other side is constant, and where that
is the right side so is its left null space. Moving B's constant column left, the 6 x 14
left null space N of the other eight columns eliminates q_1, q_2:
N A'(q_3) m_45 = 0, six equations. The tangent half-angle substitution x = tan(q/2) in
q_4, q_5 and q_3 (q_3 shifted by a seeded angle, so that no solution sits at x_3 = infinity)
gives six equations in the nine monomials x_4^i x_5^j (i, j <= 2), quadratic in x_3; with
the six multiplied by x_4, twelve in twelve monomials: M(x_3) v = 0, det M(x_3) = 0 of
degree 24 (Manocha and Canny: at most 16 real roots, the rest spurious x_3 = +/- i). A seeded
Moebius substitution x_3 = (a y + b)/(c y + d) keeps the leading coefficient regular, and
the quadratic eigenvalue problem is linearised to a 24 x 24 companion matrix C (batched over
poses). Where the spurious roots' null vectors are the same at every pose
(:meth:`Elimination.deflation`: the seed's arm, the Panda with joint 7 locked, the calibrated
UR5), their invariant subspace is split off by one constant change of basis and only the 12 x
12 or 16 x 16 rest has its eigenvalues computed (numpy's eigvals), each real one's vector by
inverse iteration on N(y); elsewhere numpy's eig of C, its eigenvectors' first twelve entries.
Each real eigenvalue gives q_3; the vector's entries are the monomials,
q_4 = 2 atan2(v[i+1, j], v[i, j]) and q_5 likewise at the
best-scaled entries; q_1, q_2 from B's eight columns by least squares; q_6 from
Rz(q_6) = (F_1 Rz(q_1) .. F_6)^-1 M. Every candidate is polished by Newton steps on the
actual kinematics (robotspec.ik.descent.pose_error) and kept when it reproduces the pose.

Prismatic joints. A prismatic joint moves by Tz(d) instead of Rz(q): l, p x l and the
rest change by polynomials of degree at most 2 in d (p linear in d, p.p and the last vector
quadratic), so the monomials (1, d, d^2) take the place of (1, c, s) for that joint: the
terms of K(Tz(d)) those of (1, d, d^2), the tangent half-angle is replaced by d itself
((1, d, d^2) already a quadratic in x = d), and back-substitution reads d as a ratio
(v[i+1, j] / v[i, j]; d_1, d_2 from their own entries of m_12, the constant being 1; the
eliminated last joint d_6 is not possible: Tz moves e_w, so orderings with a prismatic joint
last are skipped). Roots with a value beyond FAR are dropped.

Which joints play q_1 .. q_6. The equations above hold for any way round the closed loop
G_0 Rz(q_1) G_1 ... Rz(q_6) G_6 = I (G_0..G_5 = F_1..F_6, G_6 = F_7 T^-1): started at any
joint, either direction (:class:`Ordering`; the pose then sits in whichever frame follows
joint 6). Special geometry (intersecting or
parallel axes: a UR arm, a PUMA, a Panda with a joint locked) makes B's eight columns or
M(x_3) singular in some orderings; at setup each of the twelve is tried on seeded
configurations, those whose roots contain every one of those configurations are kept,
cheapest first (a revolute q_3, the fewest eigenvalues left after the spurious roots, a
constant deflation, the pose on the left side); ``reason`` "rank" when none works.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robotspec.ik.eliminant import Eliminant, null_vectors, powers, spurious_basis, transfer

SEED = 20261218
REAL = 1e-6
"""An eigenvalue counts as real when |Im y| <= REAL (1 + |y|)."""
FAR = 1e6
"""A root with a joint value this large (a prismatic joint's, m) or not finite is no solution."""
NEWTON_STEPS = 4
REPEATED = 1e-6
"""Two real eigenvalues this close (relative) count as one repeated root."""
ALTERNATIVES = 3
"""Further orderings solved where a root repeats."""


def _rz(q: np.ndarray) -> np.ndarray:
    """Rz(q) as (..., 4, 4)."""
    q = np.asarray(q, dtype=float)
    out = np.zeros(q.shape + (4, 4))
    c, s = np.cos(q), np.sin(q)
    out[..., 0, 0], out[..., 0, 1], out[..., 1, 0], out[..., 1, 1] = c, -s, s, c
    out[..., 2, 2] = out[..., 3, 3] = 1.0
    return out


def _tz(d: np.ndarray) -> np.ndarray:
    """Tz(d) as (..., 4, 4)."""
    d = np.asarray(d, dtype=float)
    out = np.zeros(d.shape + (4, 4))
    out[..., 0, 0] = out[..., 1, 1] = out[..., 2, 2] = out[..., 3, 3] = 1.0
    out[..., 2, 3] = d
    return out


def motion(q: np.ndarray, prismatic: bool) -> np.ndarray:
    """A joint's motion about (along) its axis z: Rz(q), or Tz(q) for a prismatic joint; (..., 4, 4)."""
    return _tz(q) if prismatic else _rz(q)


def _inverse(h: np.ndarray) -> np.ndarray:
    r = np.swapaxes(h[..., :3, :3], -1, -2)
    out = np.zeros(h.shape)
    out[..., :3, :3] = r
    out[..., :3, 3] = -(r @ h[..., :3, 3, None])[..., 0]
    out[..., 3, 3] = 1.0
    return out


def _axis_frame(u: np.ndarray, c: np.ndarray) -> np.ndarray:
    """[R c; 0 1] with R e_z = u (a right-handed frame on the axis line)."""
    u = u / np.linalg.norm(u)
    helper = np.eye(3)[int(np.argmin(np.abs(u)))]
    x = np.cross(helper, u)
    x /= np.linalg.norm(x)
    out = np.eye(4)
    out[:3, 0], out[:3, 1], out[:3, 2], out[:3, 3] = x, np.cross(u, x), u, c
    return out


def _trig(q: np.ndarray, prismatic: bool = False) -> np.ndarray:
    """(1, cos q, sin q), or (1, d, d^2) for a prismatic joint: the monomials Raghavan and Roth's
    quantities are linear in, per joint (module docstring); (..., 3)."""
    q = np.asarray(q, dtype=float)
    if prismatic:
        return np.stack([np.ones_like(q), q, q * q], -1)
    return np.stack([np.ones_like(q), np.cos(q), np.sin(q)], -1)


@dataclass(frozen=True)
class Chain:
    """T = F_1 M_1(q_1) F_2 ... F_n M_n(q_n) F_(n+1), M_i = Rz or, where ``prismatic[i]``, Tz
    (module docstring; the elimination takes n = 6)."""

    frames: tuple[np.ndarray, ...]
    prismatic: tuple[bool, ...]

    def pose(self, q: np.ndarray) -> np.ndarray:
        out = np.broadcast_to(self.frames[0], q.shape[:-1] + (4, 4))
        for i in range(len(self.frames) - 1):
            out = out @ motion(q[..., i], self.prismatic[i]) @ self.frames[i + 1]
        return out

    def axes(self, q: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        """Each joint's axis line (a point, the unit direction) in the world at ``q``."""
        h = self.frames[0]
        out = []
        for i in range(len(self.frames) - 1):
            out.append((h[:3, 3].copy(), h[:3, 2].copy()))
            h = h @ motion(np.array(q[i]), self.prismatic[i]) @ self.frames[i + 1]
        return out

    def locked(self, values: dict[int, float]) -> "Chain":
        """The chain with joint i (0-based) held at ``values[i]``: F_i M_i(v) F_(i+1) folded into one frame."""
        frames = [self.frames[0]]
        prismatic = []
        for i in range(len(self.frames) - 1):
            if i in values:
                frames[-1] = frames[-1] @ motion(np.array(values[i]), self.prismatic[i]) @ self.frames[i + 1]
            else:
                frames.append(self.frames[i + 1])
                prismatic.append(self.prismatic[i])
        return Chain(tuple(frames), tuple(prismatic))


def chain_of(kinematics, n: int) -> Chain | None:
    """The chain's constant frames read from the compiled kinematics (module docstring), or None
    when the product does not reproduce it (a joint not driven by its own coordinate alone)."""
    kernel = kinematics.kernel
    zero = np.zeros((1, n))
    at_zero = kernel(zero)
    worlds = [kinematics.base] + [at_zero[f"frame{i}"][0] for i in range(1, n + 1)]
    if len(at_zero) - 2 != n:
        return None
    lefts, rights, prismatic = [], [], []
    for i in range(n):
        a0 = _inverse(worlds[i]) @ worlds[i + 1]
        moved = np.zeros((1, n))
        moved[0, i] = np.pi / 2
        out = kernel(moved)
        before = kinematics.base if i == 0 else out[f"frame{i}"][0]
        screw = _inverse(a0) @ _inverse(before) @ out[f"frame{i + 1}"][0]
        r, t = screw[:3, :3], screw[:3, 3]
        u = 0.5 * np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
        if np.abs(r - np.eye(3)).max() < 1e-12 and abs(np.linalg.norm(t) - np.pi / 2) < 1e-9:
            p = _axis_frame(t, np.zeros(3))      # prismatic: moved pi/2 along one axis
            prismatic.append(True)
        elif abs(np.linalg.norm(u) - 1) > 1e-9:
            return None        # neither a quarter turn about one axis nor a translation: coupled
        else:
            c = np.linalg.lstsq(np.eye(3) - r, t, rcond=None)[0]
            p = _axis_frame(u, c)
            prismatic.append(False)
        lefts.append(a0 @ p)
        rights.append(_inverse(p))
    tool = _inverse(worlds[n]) @ at_zero["end_effector"][0]
    frames = [kinematics.base @ lefts[0]] + [rights[i - 1] @ lefts[i] for i in range(1, n)] + [rights[n - 1] @ tool]
    chain = Chain(tuple(frames), tuple(prismatic))
    q = np.random.default_rng(SEED).uniform(-3, 3, (8, n))
    if np.abs(chain.pose(q) - kernel(q)["end_effector"]).max() > 1e-9:
        return None
    return chain


@dataclass(frozen=True)
class Ordering:
    """One way round the loop G_0 R_1 G_1 ... R_6 G_6 = I (G_0..G_5 = F_1..F_6, G_6 = F_7 T^-1):
    ``reverse`` (the inverted loop, joints -q_6 .. -q_1) and ``shift`` k (start at the (k+1)-th joint:
    R_(k+1) G_(k+1) ... R_6 (G_6 G_0) R_1 ... R_k G_k = I). ``joints`` the original joint of each
    position, ``sign`` +1 or -1."""

    reverse: bool
    shift: int

    @property
    def joints(self) -> tuple[int, ...]:
        order = list(range(6))[::-1] if self.reverse else list(range(6))
        return tuple(order[self.shift:] + order[:self.shift])

    @property
    def sign(self) -> float:
        return -1.0 if self.reverse else 1.0

    @property
    def pose_index(self) -> int:
        """Which of F'_1 .. F'_7 (0-based, 1 .. 6) holds the pose: the loop's G_6 G_0, after the sixth position
        of the loop's order (Elimination._frames)."""
        return (5 - self.shift) % 6 + 1

    def types(self, chain: Chain) -> tuple[bool, ...]:
        """Whether the joint at each position is prismatic."""
        return tuple(chain.prismatic[j] for j in self.joints)


class Elimination:
    """The elimination for one chain (module docstring); ``reason`` None when some ordering applies."""

    def __init__(self, chain: Chain, orderings: list[Ordering] | None = None):
        """``orderings`` the working ones where already known (a generated module's, robotspec.ik.elimination_numpy),
        else found by trying each on seeded configurations."""
        self.chain = chain
        rng = np.random.default_rng(SEED)
        self.shift = rng.uniform(0.3, 2.8)
        self.moebius = rng.uniform(0.5, 1.5, 4) * np.array([1, -1, 1, 1])
        self._eliminants: dict[Ordering, Eliminant] = {}
        self._deflations: dict[Ordering, np.ndarray | None] = {}
        if orderings is not None:
            self.orderings = list(orderings)
            self.reason = None if self.orderings else "rank"
            return
        q = rng.uniform(-3, 3, (4, 6))
        poses = chain.pose(q)
        self.orderings: list[Ordering] = []
        for reverse in (False, True):
            for shift in range(6):
                ordering = Ordering(reverse, shift)
                if ordering.types(chain)[5]:
                    continue       # the eliminated last joint must fix e_z and e_w: a revolute one
                try:
                    found, real, _ = self._ordered(ordering, poses)
                except np.linalg.LinAlgError:
                    continue
                found = np.where(real[..., None], found, 0.0)
                distance = np.abs(np.remainder(found - q[:, None] + np.pi, 2 * np.pi) - np.pi).max(axis=-1)
                if np.all(np.where(real, distance, np.inf).min(axis=1) < 1e-6):
                    self.orderings.append(ordering)
        # cheapest first: a revolute q_3 (a prismatic one puts the polynomial's roots at infinity into a defective
        # cluster of eigenvalues at y = -d/c, which the QR iteration of the generated C resolves only slowly), the
        # fewest eigenvalues left after the spurious roots (:meth:`spurious_rank`), those deflated by a constant
        # basis (:meth:`deflation`), the pose's frame on the left side (the right side and its null space
        # constant: robotspec.ik.eliminant), at F'_6 (the left side linear in the pose's fifteen quantities)
        ranks = {o: self.spurious_rank(o, poses) for o in self.orderings}
        self.orderings.sort(key=lambda o: (o.types(chain)[2], ranks[o], self.deflation(o) is None,
                                           not 2 <= o.pose_index <= 5, o.pose_index != 5))
        self.reason = None if self.orderings else "rank"

    def _offset3(self, types: tuple[bool, ...]) -> float:
        """The seeded shift of a revolute third joint's angle (0 for a prismatic one)."""
        return 0.0 if types[2] else self.shift

    def eliminant(self, ordering: Ordering) -> Eliminant:
        """The ordering's sides as functions of the pose's frame (robotspec.ik.eliminant), built once."""
        if ordering not in self._eliminants:
            types = ordering.types(self.chain)
            self._eliminants[ordering] = Eliminant(self._frames(ordering, np.eye(4)[None])[0], ordering.pose_index,
                                                   types, self._offset3(types))
        return self._eliminants[ordering]

    def _frames(self, ordering: Ordering, poses: np.ndarray) -> np.ndarray:
        """F'_1 .. F'_7 of the ordering's chain (N, 7, 4, 4): F'_1 = I, F'_(i+2) the loop's frame after
        its i-th joint (G_6 G_0 after joint 6)."""
        f = self.chain.frames
        count = len(poses)
        g = np.empty((count, 7, 4, 4))
        g[:, :6] = np.array(f[:6])
        g[:, 6] = f[6] @ _inverse(poses)
        if ordering.reverse:
            g = _inverse(g[:, ::-1])
        after = [g[:, i + 1] if i < 5 else g[:, 6] @ g[:, 0] for i in range(6)]
        k = ordering.shift
        out = np.empty((count, 7, 4, 4))
        out[:, 0] = np.eye(4)
        for position, i in enumerate(list(range(k, 6)) + list(range(k))):
            out[:, position + 1] = after[i]
        return out

    def _pencil(self, ordering: Ordering, frames: np.ndarray):
        """(n0, n1, n2 (N, 12, 12): the matrix polynomial N(y) = n0 + y n1 + y^2 n2 in the Moebius variable y,
        a (N, 3, 9, 14) the left side's coefficients with B's constant column moved left, solve (N, 8, 14) the
        pseudo-inverse of B's eight non-constant columns) of F'_1 M_1 F'_2 ... M_6 F'_7 = I (module docstring)."""
        count = len(frames)
        types = ordering.types(self.chain)
        sides = self.eliminant(ordering)
        pose = frames[:, ordering.pose_index]
        a = sides.left(pose).reshape(count, 3, 9, 14).copy()     # A'(q3) m45's coefficients [k3, k4 k5, quantity]
        b = sides.right(pose)                                    # B's (N, 9 monomials of q1, q2, 14)
        if sides.null is not None:
            null, solve = np.broadcast_to(sides.null, (count, 6, 14)), np.broadcast_to(sides.solve, (count, 8, 14))
        else:
            q, r = np.linalg.qr(np.swapaxes(b[:, 1:, :], -1, -2), mode="complete")   # the eight non-constant columns
            null = np.swapaxes(q[:, :, 8:], -1, -2)                    # (N, 6, 14)
            with np.errstate(all="ignore"):
                solve = np.linalg.solve(r[:, :8], np.swapaxes(q[:, :, :8], -1, -2))   # R^-1 Q_1^T
        a[:, 0, 0, :] -= b[:, 0, :]                                # B's constant column moved left
        e = null @ np.swapaxes(a.reshape(count, 27, 14), -1, -2)   # (N, 6 equations, 27 monomials of q3, q4, q5)
        blocks = (e @ powers(types, self.moebius)).reshape(count, 6, 3, 3, 3)   # [r, power of y, x4 power, x5 power]
        n = np.zeros((count, 3, 12, 4, 3))
        n[:, :, :6, :3, :] = np.moveaxis(blocks, 2, 1)
        n[:, :, 6:, 1:, :] = n[:, :, :6, :3, :]                    # the six times x4
        n = n.reshape(count, 3, 12, 12)
        n0, n1, n2 = n[:, 0], n[:, 1], n[:, 2]
        return n0, n1, n2, a, solve

    def spurious_rank(self, ordering: Ordering, poses: np.ndarray) -> int:
        """The largest rank of N(y) at the spurious roots x_3 = +/- i over ``poses``: 2 x it eigenvalues are left
        once their null vectors are deflated (robotspec.ik.elimination_c), 24 where there is no such root
        (a prismatic q_3)."""
        if ordering.types(self.chain)[2]:
            return 12
        n0, n1, n2, _, _ = self._pencil(ordering, self._frames(ordering, poses))
        a_, b_, c_, d_ = self.moebius
        y = (d_ * 1j - b_) / (a_ - c_ * 1j)
        values = np.linalg.svd(n0 + y * n1 + y * y * n2, compute_uv=False)
        return int(np.max(np.sum(values > 1e-8 * values[:, :1], axis=1)))

    def deflation(self, ordering: Ordering) -> np.ndarray | None:
        """Q_2 (24, m) of robotspec.ik.eliminant.spurious_basis for the ordering, where its spurious roots' invariant
        subspace is the same at every pose, else None; built once."""
        if ordering not in self._deflations:
            types = ordering.types(self.chain)
            sample = transfer(self.chain.pose(np.full((1, 6), 0.7)))[0]     # K(P)'s pattern of nonzero entries
            self._deflations[ordering] = None if types[2] else \
                spurious_basis(self.eliminant(ordering), types, self.moebius, np.abs(sample) > 0)
        return self._deflations[ordering]

    def _candidates(self, ordering: Ordering, frames: np.ndarray):
        """(q (N, K, 6) in the ordering's joints, real (N, K), repeated (N,)) from the eigenvalue problem of
        :meth:`_pencil`: K = 24, or m where the spurious roots deflate at every pose (:meth:`deflation`: then the
        eigenvalues of Q_2^T C Q_2 and each real one's vector by inverse iteration on N(y))."""
        count = len(frames)
        types = ordering.types(self.chain)
        shift = self._offset3(types)
        n0, n1, n2, a, solve = self._pencil(ordering, frames)
        a_, b_, c_, d_ = self.moebius
        basis = self.deflation(ordering)
        with np.errstate(all="ignore"):
            regular = np.abs(np.linalg.det(n2)) > 1e-300
            n2 = np.where(regular[:, None, None], n2, np.eye(12))
            if basis is None:                                  # C = [0 I; X0 X1], [X0 X1] = -n2^-1 [n0 n1]
                companion = np.zeros((count, 24, 24))
                companion[:, :12, 12:] = np.eye(12)
                companion[:, 12:] = -np.linalg.solve(n2, np.concatenate([n0, n1], axis=2))
            else:                                              # Q2^T C Q2 = Q2a^T Q2b + Q2b^T X Q2
                top, bottom = basis[:12], basis[12:]
                companion = top.T @ bottom - bottom.T @ np.linalg.solve(n2, n0 @ top + n1 @ bottom)
            ok = regular & np.all(np.isfinite(companion), axis=(1, 2))
            companion[~ok] = 0.0
            if basis is None:
                y, vectors = np.linalg.eig(companion)
            else:
                y = np.linalg.eigvals(companion)
        size = y.shape[1]
        real = (np.abs(y.imag) <= REAL * (1 + np.abs(y.real))) & ok[:, None]
        gap = np.abs(y[:, :, None] - y[:, None, :]) <= REPEATED * (1 + np.abs(y[:, :, None]))
        repeated = np.any(gap & ~np.eye(size, dtype=bool) & real[:, :, None] & real[:, None, :], axis=(1, 2))
        pose, root = np.nonzero(real)                              # only the real roots are back-substituted
        q = np.full((count, size, 6), np.nan)
        if not len(pose):
            return q, real, repeated
        y = y.real[pose, root]
        if basis is None:
            v = vectors[pose, :12, root].real
        else:
            v = null_vectors(n0[pose] + y[:, None, None] * n1[pose] + (y * y)[:, None, None] * n2[pose])
        with np.errstate(all="ignore"):
            x3 = (a_ * y + b_) / (c_ * y + d_)
        q3 = x3 if types[2] else 2 * np.arctan2(a_ * y + b_, c_ * y + d_) + shift
        v = v.reshape(1, -1, 4, 3)                                 # [root, x4 power, x5 power]
        q4, q5 = _half_angle(v, 2, types[3])[0], _half_angle(v, 3, types[4])[0]
        # q1, q2 from B's eight columns by least squares: B8 m12' = A'(q3) m45
        t3 = _trig(_bounded(q3 - shift), types[2])
        m345 = np.zeros((count, size, 27))                         # per pose, so that A' is not copied per root
        m345[pose, root] = (t3[:, :, None] * _m12(_bounded(q4), _bounded(q5), types[3], types[4])[:, None, :]).reshape(-1, 27)
        rhs = m345 @ a.reshape(count, 27, 14)                      # (N, K, 14)
        m12 = (rhs @ np.swapaxes(solve, -1, -2))[pose, root]
        # m12' order: (1 c2), (1 s2), (c1 1), (c1 c2), (c1 s2), (s1 1), (s1 c2), (s1 s2); d for c, d^2 for s
        # where a joint is prismatic (the constant normalised to 1: d1 = m12'[2], d2 = m12'[0])
        q1 = m12[..., 2] if types[0] else np.arctan2(m12[..., 5], m12[..., 2])
        q2 = m12[..., 0] if types[1] else np.arctan2(m12[..., 1], m12[..., 0])
        found = np.stack([q1, q2, q3, q4, q5, np.zeros_like(q1)], -1)
        f = frames[pose]
        h = f[:, 0]
        for i in range(5):
            h = h @ motion(_bounded(found[:, i]), types[i]) @ f[:, i + 1]
        r = _inverse(h) @ _inverse(f[:, 6])                        # Rz(q6) = (F'_1 Rz1 .. F'_6)^-1 F'_7^-1
        found[:, 5] = np.arctan2(r[:, 1, 0], r[:, 0, 0])
        q[pose, root] = found
        real[pose, root] = np.all(np.abs(found) < FAR, axis=-1)
        return q, real, repeated

    def _ordered(self, ordering: Ordering, poses: np.ndarray):
        """(q (N, K, 6) in the chain's joint order, real, repeated (N,)) by one ordering (K of :meth:`_candidates`)."""
        q, real, repeated = self._candidates(ordering, self._frames(ordering, poses))
        out = np.empty_like(q)
        out[..., list(ordering.joints)] = ordering.sign * q
        return out, real, repeated

    def candidates(self, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(q (N, K, 6) in the chain's joint order, real (N, K)), before polishing, K the sum of the orderings' sizes. Where the first
        ordering has a repeated real root (two solutions sharing the eliminated joint's value: its
        eigenvectors then mix, and back-substitution may miss them), each further working ordering
        (up to ALTERNATIVES) is solved too for those poses and its roots added."""
        poses = np.asarray(poses, dtype=float).reshape(-1, 4, 4)
        q, real, repeated = self._ordered(self.orderings[0], poses)
        parts, masks = [q], [real]
        for ordering in self.orderings[1:1 + ALTERNATIVES]:
            rows = np.flatnonzero(repeated)
            if not len(rows):
                break
            found, found_real, again = self._ordered(ordering, poses[rows])
            extra = np.full((len(poses),) + found.shape[1:], np.nan)
            extra_real = np.zeros(extra.shape[:2], dtype=bool)
            extra[rows], extra_real[rows] = found, found_real
            parts.append(extra)
            masks.append(extra_real)
            repeated = np.zeros_like(repeated)
            repeated[rows] = again
        return np.concatenate(parts, axis=1), np.concatenate(masks, axis=1)


    def solve(self, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Every solution of each pose: (q (N, K, 6), valid (N, K)), the roots of :meth:`candidates`
        polished by :func:`polish`, kept where they reproduce the pose to ACCEPT, repeated ones once,
        angles in (-pi, pi]."""
        poses = np.asarray(poses, dtype=float).reshape(-1, 4, 4)
        roots, real = self.candidates(poses)
        q, valid = polish(self.chain, poses, roots, real)
        revolute = ~np.array(self.chain.prismatic)
        q = np.where(revolute, np.remainder(q + np.pi, 2 * np.pi) - np.pi, q)
        q = np.where(revolute & (q == -np.pi), np.pi, q)
        rows = np.flatnonzero(valid.sum(axis=1) > 1)               # repeated roots: kept once, the first
        found, kept = q[rows], valid[rows]
        for k in range(1, q.shape[1]):
            d = np.abs(np.where(revolute, np.remainder(found[:, :k] - found[:, k:k + 1] + np.pi, 2 * np.pi) - np.pi,
                                found[:, :k] - found[:, k:k + 1])).max(axis=-1)
            kept[:, k] &= ~np.any(kept[:, :k] & (d < SAME), axis=1)
        valid[rows] = kept
        return q, valid


ACCEPT = 1e-10
"""A polished root is a solution when its pose error (position m, rotation angle rad) is at most this."""
SETTLED = 1e-14
"""Gauss-Newton stops stepping a root whose pose error is at most this."""
SAME = 1e-7
"""Two solutions this close (every joint, angles mod 2 pi) are one."""


def pose_error(targets: np.ndarray, poses: np.ndarray) -> np.ndarray:
    """[p_t - p; the rotation vector of R_t R^T] (..., 6): the pose error Newton's steps drive to zero."""
    r = targets[..., :3, :3] @ np.swapaxes(poses[..., :3, :3], -1, -2)
    vee = 0.5 * np.stack([r[..., 2, 1] - r[..., 1, 2], r[..., 0, 2] - r[..., 2, 0], r[..., 1, 0] - r[..., 0, 1]], -1)
    sine = np.linalg.norm(vee, axis=-1)
    cosine = 0.5 * (np.trace(r, axis1=-2, axis2=-1) - 1)
    with np.errstate(all="ignore"):
        scale = np.where(sine > 1e-12, np.arctan2(sine, cosine) / np.where(sine > 1e-12, sine, 1.0), 1.0)
    return np.concatenate([targets[..., :3, 3] - poses[..., :3, 3], vee * scale[..., None]], -1)


def jacobian(chain: Chain, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(the pose (..., 4, 4), the geometric Jacobian (..., 6, n)): column i [u_i x (p - a_i); u_i] for a
    revolute joint (axis u_i through a_i, p the tool's origin), [u_i; 0] for a prismatic one."""
    h = np.broadcast_to(chain.frames[0], q.shape[:-1] + (4, 4))
    axes = []
    for i in range(len(chain.frames) - 1):
        axes.append((h[..., :3, 2], h[..., :3, 3]))
        h = h @ motion(q[..., i], chain.prismatic[i]) @ chain.frames[i + 1]
    columns = []
    for (u, a), prismatic in zip(axes, chain.prismatic):
        columns.append(np.concatenate([u, np.zeros_like(u)], -1) if prismatic else
                       np.concatenate([np.cross(u, h[..., :3, 3] - a), u], -1))
    return h, np.stack(columns, -1)


def polish(chain: Chain, poses: np.ndarray, roots: np.ndarray, real: np.ndarray,
           steps: int = NEWTON_STEPS) -> tuple[np.ndarray, np.ndarray]:
    """Up to ``steps`` Gauss-Newton steps J dq = e (e = :func:`pose_error`, J = :func:`jacobian`; least squares where
    a J is singular) from each real root (N, K, n) of ``poses`` (N, 4, 4), a root no longer stepped once its error
    is at most SETTLED: (q, valid) with valid where the error is at most ACCEPT."""
    q = np.where(real[..., None] & np.isfinite(roots), roots, 0.0)
    rows = np.nonzero(real)                                     # only the real roots are stepped
    x, targets = q[rows], poses[rows[0]]
    error = np.full(len(x), np.inf)
    active = np.arange(len(x))
    for _ in range(steps + 1):
        h, j = jacobian(chain, x[active])
        e = pose_error(targets[active], h)
        error[active] = np.abs(e).max(axis=-1)
        moving = ~(error[active] <= SETTLED)
        active, j, e = active[moving], j[moving], e[moving]
        if not len(active) or _ == steps:
            break
        with np.errstate(all="ignore"):
            try:
                step = np.linalg.solve(j, e[..., None])[..., 0]
            except np.linalg.LinAlgError:                       # a singular J among them: least squares
                step = (np.linalg.pinv(j) @ e[..., None])[..., 0]
        x[active] += np.where(np.isfinite(step), step, 0.0)
    q[rows] = x
    valid = np.zeros_like(real)
    valid[rows] = error <= ACCEPT
    return q, valid


def _bounded(x: np.ndarray) -> np.ndarray:
    """x where finite and below FAR, else 0 (a root that is no solution, kept from overflowing)."""
    return np.where(np.abs(x) < FAR, x, 0.0)


def _m12(a, b, prismatic_a: bool = False, prismatic_b: bool = False) -> np.ndarray:
    """The nine products of (1, cos a, sin a) and (1, cos b, sin b) ((1, d, d^2) for a prismatic joint), (N, 9)."""
    return (_trig(a, prismatic_a)[:, :, None] * _trig(b, prismatic_b)[:, None, :]).reshape(-1, 9)


def _half_angle(v: np.ndarray, axis: int, prismatic: bool = False) -> np.ndarray:
    """2 atan2(v[k+1], v[k]) along ``axis`` (x4's or x5's powers) at the best-scaled pair of entries; for
    a prismatic joint (x its value) the ratio v[k+1] / v[k]."""
    size = v.shape[axis]
    lower = np.take(v, range(size - 1), axis=axis)
    upper = np.take(v, range(1, size), axis=axis)
    flat = (lower ** 2 + upper ** 2).reshape(v.shape[:2] + (-1,))
    best = np.argmax(flat, axis=-1)[..., None]
    lo = np.take_along_axis(lower.reshape(flat.shape), best, -1)[..., 0]
    hi = np.take_along_axis(upper.reshape(flat.shape), best, -1)[..., 0]
    if prismatic:
        with np.errstate(all="ignore"):
            return hi / lo
    return 2 * np.arctan2(hi, lo)


NEAR_ANGLE = 0.02
"""Consecutive joint axes closer than this (rad) to parallel, but not within EXACT, are reported."""
NEAR_DISTANCE = 0.005
"""Non-parallel consecutive axes closer than this (m) to meeting, but not within EXACT, are reported."""
EXACT = 1e-9


def near_special(chain: Chain) -> tuple[tuple[int, int, str, float], ...]:
    """Consecutive joint axes (1-based i, i + 1) that are nearly but not exactly parallel (the angle
    between their lines, rad) or nearly but not exactly intersecting (the length of their common
    normal, m), at q = 0: the geometry a closed form for the nominal arm would assume, which
    the elimination does not (a calibrated UR5's joints 2, 3, 4)."""
    lines = [(u, a) for a, u in chain.axes(np.zeros(len(chain.frames) - 1))]   # (direction, point)
    out = []
    for i in range(len(lines) - 1):
        (u, a), (v, b) = lines[i], lines[i + 1]
        cross = np.cross(u, v)
        angle = float(np.arcsin(min(1.0, np.linalg.norm(cross))))
        if angle < NEAR_ANGLE:
            if angle > EXACT:
                out.append((i + 1, i + 2, "parallel", angle))
            continue
        distance = float(abs((b - a) @ cross) / np.linalg.norm(cross))
        if EXACT < distance < NEAR_DISTANCE:
            out.append((i + 1, i + 2, "intersecting", distance))
    return tuple(out)
