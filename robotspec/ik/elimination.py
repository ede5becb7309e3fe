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
found by interpolation, exactly up to rounding: each side sampled on the grid of angles
{0, 2 pi/3, 4 pi/3} (orthogonal for these monomials), 27 and 9 points per pose, the
coefficients a fixed linear map of the sampled values. This is where robotspec's symbolic
algebra is not used: the eliminant's entries are evaluated, not derived as expressions
(issue 21 asks for them derived once per robot; not done). Moving B's constant column
left, the 6 x 14 left null space N of the other eight columns eliminates q_1, q_2:
N A'(q_3) m_45 = 0, six equations. The tangent half-angle substitution x = tan(q/2) in
q_4, q_5 and q_3 (q_3 shifted by a seeded angle, so that no solution sits at x_3 = infinity)
gives six equations in the nine monomials x_4^i x_5^j (i, j <= 2), quadratic in x_3; with
the six multiplied by x_4, twelve in twelve monomials: M(x_3) v = 0, det M(x_3) = 0 of
degree 24 (Manocha and Canny: at most 16 real roots, the rest spurious x_3 = +/- i). A seeded
Moebius substitution x_3 = (a y + b)/(c y + d) keeps the leading coefficient regular, and
the quadratic eigenvalue problem is linearised to a 24 x 24 standard one (numpy's eig,
batched over poses). Each real eigenvalue gives q_3; its eigenvector's first twelve
entries are the monomials, q_4 = 2 atan2(v[i+1, j], v[i, j]) and q_5 likewise at the
best-scaled entries; q_1, q_2 from B's eight columns by least squares; q_6 from
Rz(q_6) = (F_1 Rz(q_1) .. F_6)^-1 M. Every candidate is polished by Newton steps on the
actual kinematics (robotspec.ik.descent.pose_error) and kept when it reproduces the pose.

Prismatic joints. A prismatic joint moves by Tz(d) instead of Rz(q): l, p x l and the
rest change by polynomials of degree at most 2 in d (p linear in d, p.p and the last vector
quadratic), so the monomials (1, d, d^2) take the place of (1, c, s) for that joint: the
interpolation points are d in {-1, 0, 1} m, the tangent half-angle is replaced by d itself
((1, d, d^2) already a quadratic in x = d), and back-substitution reads d as a ratio
(v[i+1, j] / v[i, j]; d_1, d_2 from their own entries of m_12, the constant being 1; the
eliminated last joint d_6 is not possible: Tz moves e_w, so orderings with a prismatic joint
last are skipped). Roots with a value beyond FAR are dropped.

Which joints play q_1 .. q_6. The equations above hold for any way round the closed loop
G_0 Rz(q_1) G_1 ... Rz(q_6) G_6 = I (G_0..G_5 = F_1..F_6, G_6 = F_7 T^-1): started at any
joint, either direction (:class:`Ordering`; the pose then sits in whichever frame follows
joint 6, so both sides are interpolated per pose). Special geometry (intersecting or
parallel axes: a UR arm, a PUMA, a Panda with a joint locked) makes B's eight columns or
M(x_3) singular in some orderings; at setup each of the twelve is tried on seeded
configurations, and the first whose roots contain every one of those configurations is
kept; ``reason`` "rank" when none does.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

GRID = np.array([0.0, 2 * np.pi / 3, 4 * np.pi / 3])
LENGTHS = np.array([-1.0, 0.0, 1.0])
"""A prismatic joint's interpolation points (m): any three distinct values fix a quadratic."""
HALF = np.array([[1.0, 0.0, 1.0], [1.0, 0.0, -1.0], [0.0, 2.0, 0.0]])
"""(1, cos q, sin q) times (1 + x^2) as coefficients of (1, x, x^2), x = tan(q/2)."""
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


def quantities(l: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Raghavan and Roth's fourteen: l, p, p.p, p.l, p x l, (p.p) l - 2 (p.l) p; (..., 14)."""
    pp = np.sum(p * p, axis=-1, keepdims=True)
    pl = np.sum(p * l, axis=-1, keepdims=True)
    return np.concatenate([l, p, pp, pl, np.cross(p, l), pp * l - 2 * pl * p], axis=-1)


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
        self._tables: dict[tuple[bool, ...], tuple] = {}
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
        self.reason = None if self.orderings else "rank"

    def _offset3(self, types: tuple[bool, ...]) -> float:
        """The seeded shift of a revolute third joint's angle (0 for a prismatic one)."""
        return 0.0 if types[2] else self.shift

    def tables(self, types: tuple[bool, ...]):
        """(grid3 (27, 3), its interpolation (27, 27), grid2 (9, 2), its interpolation (9, 9)) for the
        joint types of an ordering: angles on GRID, prismatic values on LENGTHS."""
        if types not in self._tables:
            values = [LENGTHS if prismatic else GRID for prismatic in types]
            grid3 = np.array(list(itertools.product(values[2] + self._offset3(types), values[3], values[4])))
            t3 = _trig(grid3[:, 0] - self._offset3(types), types[2])
            basis3 = (t3[:, :, None] * _m12(grid3[:, 1], grid3[:, 2], types[3], types[4])[:, None, :]).reshape(27, 27)
            grid2 = np.array(list(itertools.product(values[0], values[1])))
            self._tables[types] = (grid3, np.linalg.inv(basis3), grid2,
                                   np.linalg.inv(_m12(grid2[:, 0], grid2[:, 1], types[0], types[1])))
        return self._tables[types]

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

    def _candidates(self, frames: np.ndarray, types: tuple[bool, ...]):
        """(q (N, 24, 6) in the ordering's joints, real (N, 24)) from the eigenvalue problem of
        F'_1 M_1 F'_2 ... M_6 F'_7 = I (module docstring), ``types`` the positions' prismatic flags."""
        count = len(frames)
        g3, left_solve, g2, right_solve = self.tables(types)
        shift = self._offset3(types)
        m = _inverse(frames[:, 6])                               # M' = F'_7^-1
        # the left side's coefficients: quantities(q3, q4, q5) on the 27-point grid, interpolated
        h = frames[:, None, 2] @ motion(g3[:, 0], types[2])[None] @ frames[:, None, 3] @ \
            motion(g3[:, 1], types[3])[None] @ frames[:, None, 4] @ motion(g3[:, 2], types[4])[None] @ frames[:, None, 5]
        left = quantities(h[..., :3, 2], h[..., :3, 3])            # (N, 27, 14)
        a = np.einsum("kg,ngq->nkq", left_solve, left).reshape(count, 3, 9, 14)
        # the right side's: (F'_1 M_1(q1) F'_2 M_2(q2))^-1 M' on the 9-point grid
        h = _inverse(frames[:, None, 0] @ motion(g2[:, 0], types[0])[None] @ frames[:, None, 1] @
                     motion(g2[:, 1], types[1])[None]) @ m[:, None]
        right = quantities(h[..., :3, 2], h[..., :3, 3])           # (N, 9, 14)
        b = np.einsum("mg,ngq->nmq", right_solve, right)           # (N, 9 monomials of q1, q2, 14)
        u, _, _ = np.linalg.svd(np.swapaxes(b[:, 1:, :], -1, -2))  # the eight non-constant columns
        null = np.swapaxes(u[:, :, 8:], -1, -2)                    # (N, 6, 14)
        a[:, 0, 0, :] -= b[:, 0, :]                                # B's constant column moved left
        e = np.einsum("nrq,nkmq->nkrm", null, a).reshape(count, 3, 6, 3, 3)   # [k3, r, k4, k5]
        h3, h4, h5 = (np.eye(3) if prismatic else HALF for prismatic in types[2:5])
        poly = np.einsum("nkrab,ai,bj,kt->ntrij", e, h4, h5, h3)
        big = np.zeros((count, 3, 12, 4, 3))
        big[:, :, :6, :3, :] = poly
        big[:, :, 6:, 1:, :] = poly                                # the six times x4
        big = big.reshape(count, 3, 12, 12)
        a_, b_, c_, d_ = self.moebius                              # x3 = (a y + b) / (c y + d)
        weights = np.zeros((3, 3))
        for t in range(3):
            poly_t = np.array([1.0])
            for factor in [[b_, a_]] * t + [[d_, c_]] * (2 - t):
                poly_t = np.convolve(poly_t, factor)
            weights[t] = poly_t
        n0, n1, n2 = (np.einsum("t,ntij->nij", weights[:, k], big) for k in range(3))
        companion = np.zeros((count, 24, 24))
        with np.errstate(all="ignore"):
            regular = np.abs(np.linalg.det(n2)) > 1e-300
            inv2 = np.linalg.inv(np.where(regular[:, None, None], n2, np.eye(12)))
            companion[:, :12, 12:] = np.eye(12)
            companion[:, 12:, :12] = -inv2 @ n0
            companion[:, 12:, 12:] = -inv2 @ n1
            ok = regular & np.all(np.isfinite(companion), axis=(1, 2))
            companion[~ok] = 0.0
            y, vectors = np.linalg.eig(companion)
        real = (np.abs(y.imag) <= REAL * (1 + np.abs(y.real))) & ok[:, None]
        gap = np.abs(y[:, :, None] - y[:, None, :]) <= REPEATED * (1 + np.abs(y[:, :, None]))
        repeated = np.any(gap & ~np.eye(24, dtype=bool) & real[:, :, None] & real[:, None, :], axis=(1, 2))
        y, v = y.real, vectors[:, :12, :].real
        with np.errstate(all="ignore"):
            x3 = (a_ * y + b_) / (c_ * y + d_)
        q3 = x3 if types[2] else 2 * np.arctan2(a_ * y + b_, c_ * y + d_) + shift
        v = np.swapaxes(v, -1, -2).reshape(count, 24, 4, 3)        # [root, x4 power, x5 power]
        q4, q5 = _half_angle(v, 2, types[3]), _half_angle(v, 3, types[4])
        # q1, q2 from B's eight columns by least squares: B8 m12' = A'(q3) m45
        t3 = _trig(_bounded(q3 - shift), types[2])
        m45 = _m12(_bounded(q4.ravel()), _bounded(q5.ravel()), types[3], types[4]).reshape(count, 24, 9)
        rhs = np.einsum("nrk,nkmq,nrm->nrq", t3, a, m45)
        m12 = np.einsum("nmq,nrq->nrm", np.linalg.pinv(np.swapaxes(b[:, 1:, :], -1, -2)), rhs)
        # m12' order: (1 c2), (1 s2), (c1 1), (c1 c2), (c1 s2), (s1 1), (s1 c2), (s1 s2); d for c, d^2 for s
        # where a joint is prismatic (the constant normalised to 1: d1 = m12'[2], d2 = m12'[0])
        q1 = m12[..., 2] if types[0] else np.arctan2(m12[..., 5], m12[..., 2])
        q2 = m12[..., 0] if types[1] else np.arctan2(m12[..., 1], m12[..., 0])
        q = np.stack([q1, q2, q3, q4, q5, np.zeros_like(q1)], -1)
        h = np.broadcast_to(frames[:, None, 0], q.shape[:-1] + (4, 4))
        for i in range(5):
            h = h @ motion(_bounded(q[..., i]), types[i]) @ frames[:, None, i + 1]
        r = _inverse(h) @ m[:, None]                               # Rz(q6) = (F'_1 Rz1 .. F'_6)^-1 M'
        q[..., 5] = np.arctan2(r[..., 1, 0], r[..., 0, 0])
        return q, real & np.all(np.abs(q) < FAR, axis=-1), repeated

    def _ordered(self, ordering: Ordering, poses: np.ndarray):
        """(q (N, 24, 6) in the chain's joint order, real, repeated (N,)) by one ordering."""
        q, real, repeated = self._candidates(self._frames(ordering, poses), ordering.types(self.chain))
        out = np.empty_like(q)
        out[..., list(ordering.joints)] = ordering.sign * q
        return out, real, repeated

    def candidates(self, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(q (N, 24 k, 6) in the chain's joint order, real (N, 24 k)), before polishing. Where the first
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
            extra = np.full_like(q, np.nan)
            extra_real = np.zeros_like(real)
            extra[rows], extra_real[rows], again = self._ordered(ordering, poses[rows])
            parts.append(extra)
            masks.append(extra_real)
            repeated = np.zeros_like(repeated)
            repeated[rows] = again
        return np.concatenate(parts, axis=1), np.concatenate(masks, axis=1)


    def solve(self, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Every solution of each pose: (q (N, 24 k, 6), valid (N, 24 k)), the roots of :meth:`candidates`
        polished by :func:`polish`, kept where they reproduce the pose to ACCEPT, repeated ones once,
        angles in (-pi, pi]."""
        poses = np.asarray(poses, dtype=float).reshape(-1, 4, 4)
        roots, real = self.candidates(poses)
        q, valid = polish(self.chain, poses, roots, real)
        revolute = ~np.array(self.chain.prismatic)
        q = np.where(revolute, np.remainder(q + np.pi, 2 * np.pi) - np.pi, q)
        q = np.where(revolute & (q == -np.pi), np.pi, q)
        for k in range(1, q.shape[1]):
            d = np.abs(np.where(revolute, np.remainder(q[:, :k] - q[:, k:k + 1] + np.pi, 2 * np.pi) - np.pi,
                                q[:, :k] - q[:, k:k + 1])).max(axis=-1)
            valid[:, k] &= ~np.any(valid[:, :k] & (d < SAME), axis=1)
        return q, valid


ACCEPT = 1e-10
"""A polished root is a solution when its pose error (position m, rotation angle rad) is at most this."""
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
    """``steps`` Gauss-Newton steps J dq = e (e = :func:`pose_error`, J = :func:`jacobian`; least squares where a J
    is singular) from each real root (N, K, n) of ``poses`` (N, 4, 4): (q, valid) with valid where the error is at
    most ACCEPT."""
    q = np.where(real[..., None] & np.isfinite(roots), roots, 0.0)
    rows = np.nonzero(real)                                     # only the real roots are stepped
    x, targets = q[rows], poses[rows[0]]
    for _ in range(steps):
        h, j = jacobian(chain, x)
        e = pose_error(targets, h)[..., None]
        with np.errstate(all="ignore"):
            try:
                step = np.linalg.solve(j, e)[..., 0]
            except np.linalg.LinAlgError:                       # a singular J among them: least squares
                step = (np.linalg.pinv(j) @ e)[..., 0]
        x = x + np.where(np.isfinite(step), step, 0.0)
    q[rows] = x
    valid = np.zeros_like(real)
    valid[rows] = np.abs(pose_error(targets, chain.pose(x))).max(axis=-1) <= ACCEPT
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
