"""The elimination's equations as an exact function of the pose, derived once per robot.

The transfer law. Raghavan and Roth's fourteen quantities of a line's direction l and point p,
with a leading 1: Qt(l, p) = (1, l, p, p.p, p.l, p x l, (p.p) l - 2 (p.l) p), 15 entries. A rigid
motion h = [R t] maps them linearly: Qt(R l, R p + t) = K(h) Qt(l, p), with u = R^T t,
tau = t.t and [t]x the cross-product matrix,

    1'       = 1
    l'       = R l
    p'       = R p + t
    (p.p)'   = p.p + 2 u.p + tau
    (p.l)'   = p.l + u.l
    (p x l)' = R (p x l) + [t]x R l
    w'       = R w - 2 [t]x R (p x l) + (tau R - 2 t t^T R) l - 2 t (p.l)

(w = (p.p) l - 2 (p.l) p; the last line from a x (b x c) = b (a.c) - c (a.b) and
R (a x b) = R a x R b). A joint's motion about z, Rz(q) = [Rz 0], has K = K_0 + cos q K_c +
sin q K_s exactly (its entries are R's); a prismatic one, Tz(d) = [I d e_z], K = K_0 + d K_1
+ d^2 K_2 (tau = d^2). Each side of the loop of robotspec.ik.elimination (the ordering's
frames F'_1 .. F'_7, F'_1 = I)

    left:  Qt of F'_3 M_3 F'_4 M_4 F'_5 M_5 F'_6 [e_z e_w] = K(F'_3) K(M_3) ... K(F'_6) Qt_0
    right: Qt of (F'_1 M_1 F'_2 M_2)^-1 F'_7^-1 [e_z e_w] = K(M_2^-1) K(F'_2^-1) K(M_1^-1) K(F'_7^-1) Qt_0

(Qt_0 = Qt(e_z, 0)) is therefore a product of constant matrices and of one joint's three terms
per joint: multilinear in the joints' monomials (1, c, s) or (1, d, d^2), which is Raghavan and
Roth's linearity, here without interpolation or rounding beyond the products'. Exactly one
frame holds the pose, P (robotspec.ik.elimination.Elimination._frames: one of F'_2 .. F'_7); expanding
the product on either side of K(P) once per robot,

    coefficient of the monomial (alpha, beta) = Pre[alpha] K(P) Post[beta],

so per pose the side holding P costs K(P) and two small products, and the other side is a
constant computed once, with its null space (the six equations free of q_1, q_2) when the
right side is the constant one. :class:`Eliminant` holds these for one ordering.

On the matrix quadratic N(y) built from them: :func:`powers` (the tangent half-angle and
Moebius substitutions as one constant 27 x 27 map), :func:`spurious_basis` (the spurious roots'
invariant subspace where it is the same at every pose, split off by one constant basis) and
:func:`null_vectors` (each real root's null vector by inverse iteration).
"""

from __future__ import annotations

import numpy as np

SIZE = 15
"""The quantities with the leading 1."""
HALF = np.array([[1.0, 0.0, 1.0], [1.0, 0.0, -1.0], [0.0, 2.0, 0.0]])
"""(1, cos q, sin q) times (1 + x^2) as coefficients of (1, x, x^2), x = tan(q/2)."""
AXIS = np.eye(SIZE)[[0, 3]].sum(axis=0)
"""Qt_0: l = e_z, p = 0 (1 at the constant and at l_z)."""


def transfer(h: np.ndarray) -> np.ndarray:
    """K(h) (..., 15, 15) of rigid motions h (..., 4, 4): Qt(R l, R p + t) = K(h) Qt(l, p) (module docstring)."""
    h = np.asarray(h, dtype=float)
    r, t = h[..., :3, :3], h[..., :3, 3]
    out = np.zeros(h.shape[:-2] + (SIZE, SIZE))
    tau = np.sum(t * t, axis=-1)
    u = (t[..., None, :] @ r)[..., 0, :]                                 # R^T t
    cross_r = np.cross(t[..., None, :], np.swapaxes(r, -1, -2), axis=-1)   # rows of [t]x R: t x (R's columns)
    cross_r = np.swapaxes(cross_r, -1, -2)
    out[..., 0, 0] = out[..., 7, 7] = out[..., 8, 8] = 1.0
    for at in (1, 4, 9, 12):
        out[..., at:at + 3, at:at + 3] = r
    out[..., 4:7, 0] = t
    out[..., 7, 0] = tau
    out[..., 7, 4:7] = 2 * u
    out[..., 8, 1:4] = u
    out[..., 9:12, 1:4] = cross_r
    out[..., 12:15, 1:4] = tau[..., None, None] * r - 2 * t[..., :, None] * u[..., None, :]
    out[..., 12:15, 8] = -2 * t
    out[..., 12:15, 9:12] = -2 * cross_r
    return out


def motion_terms(prismatic: bool, inverse: bool = False) -> np.ndarray:
    """(3, 15, 15): K(M(q)) = sum_k m_k(q) terms[k], m = (1, cos q, sin q) or (1, d, d^2) for a prismatic
    joint; of M(q)^-1 = M(-q) where ``inverse``. From K at exact motions: q in {0, pi, pi/2} (c, s typed,
    not rounded), d in {0, 1, -1}."""
    sign = -1.0 if inverse else 1.0
    if prismatic:
        at = []
        for d in (0.0, 1.0, -1.0):
            h = np.eye(4)
            h[2, 3] = sign * d
            at.append(transfer(h))
        k0, k1, k2 = at[0], 0.5 * (at[1] - at[2]), 0.5 * (at[1] + at[2]) - at[0]
        return np.array([k0, k1, k2])
    at = []
    for c, s in ((1.0, 0.0), (-1.0, 0.0), (0.0, 1.0)):
        h = np.eye(4)
        h[0, 0], h[0, 1], h[1, 0], h[1, 1] = c, -sign * s, sign * s, c
        at.append(transfer(h))
    k0, kc = 0.5 * (at[0] + at[1]), 0.5 * (at[0] - at[1])
    return np.array([k0, kc, at[2] - k0])


def _expand(factors: list) -> np.ndarray:
    """The product of ``factors`` (each a constant (15, 15) or a joint's terms (3, 15, 15)) as a tensor
    (3, .., 3, 15, 15): one leading axis per joint, in the factors' order."""
    out = np.eye(SIZE)
    for factor in factors:
        if factor.ndim == 2:
            out = out @ factor
        else:
            out = np.einsum("...ij,kjl->...kil", out, factor)
    return out


class Eliminant:
    """One ordering's sides (module docstring) with the pose's frame at ``pose_index`` of F'_1 .. F'_7 (0-based,
    1 .. 6) and the constant frames ``frames`` (7, 4, 4; the entry at ``pose_index`` unused), positions'
    joint types ``types``, q_3's monomials those of q_3 - ``offset3`` (robotspec.ik.elimination's seeded shift).

    ``left(P)`` (N, 27, 14) the coefficients of (m_3 x m_4 x m_5) in the left side's fourteen, ``right(P)``
    (N, 9, 14) those of (m_1 x m_2) on the right (robotspec.ik.elimination's a and b), P (N, 4, 4) the
    pose's frame; where the right side is constant (``pose_left``), ``null`` the 6 x 14 left null space of its
    eight non-constant columns and ``solve`` (8, 14) their pseudo-inverse, else None."""

    def __init__(self, frames: np.ndarray, pose_index: int, types: tuple[bool, ...], offset3: float = 0.0):
        self.pose_index = pose_index
        self.pose_left = 2 <= pose_index <= 5
        k = [transfer(f) for f in frames]
        k_inverse = [transfer(np.linalg.inv(f)) for f in frames]
        m = [motion_terms(p) for p in types]
        m_inverse = [motion_terms(p, inverse=True) for p in types]
        # left: K(F'_3) K(Rz(offset3)) K(M_3) K(F'_4) K(M_4) K(F'_5) K(M_5) K(F'_6) Qt_0, q_3's monomials those
        # of q_3 - offset3
        shift = np.eye(4)
        shift[:2, :2] = [[np.cos(offset3), -np.sin(offset3)], [np.sin(offset3), np.cos(offset3)]]
        left = [k[2], transfer(shift), m[2], k[3], m[3], k[4], m[4], k[5]]
        # right: K(M_2^-1) K(F'_2^-1) K(M_1^-1) K(F'_7^-1) Qt_0 (F'_1 = I)
        right = [m_inverse[1], k_inverse[1], m_inverse[0], k_inverse[6]]
        self.left_pre, self.left_post, self.left_constant = self._split(left, {2: 0, 3: 3, 4: 5, 5: 7})
        self.right_pre, self.right_post, self.right_constant = self._split(right, {1: 1, 6: 3})
        self.null = self.solve = None
        if self.pose_left:
            b = self.right(np.eye(4)[None])[0]
            self.null = _left_null(b)
            self.solve = np.linalg.pinv(b[1:].T)                           # m_12's eight from B's columns (8, 14)

    def _split(self, factors: list, place: dict[int, int]):
        """(Pre (n_alpha, 15, 15), Post (15, n_beta), None) of a side holding the pose's frame (the factor at
        ``place[pose_index]``), else (None, None, the side's coefficients (1, n, 14))."""
        if self.pose_index not in place:
            whole = _expand(factors)
            return None, None, (whole.reshape(-1, SIZE, SIZE) @ AXIS)[None, :, 1:]
        at = place[self.pose_index]
        pre = _expand(factors[:at]).reshape(-1, SIZE, SIZE)
        post = (_expand(factors[at + 1:]).reshape(-1, SIZE, SIZE) @ AXIS).T
        return pre, post, None

    def _side(self, pre, post, constant, k) -> np.ndarray:
        if constant is not None:
            return np.broadcast_to(constant, (len(k),) + constant.shape[1:])
        inner = k @ post                                                  # (N, 15, n_beta)
        out = np.einsum("aij,njb->nabi", pre[:, 1:, :], inner)
        return out.reshape(len(k), -1, SIZE - 1)

    def left(self, p: np.ndarray) -> np.ndarray:
        return self.left_of(transfer(p))

    def left_of(self, k: np.ndarray) -> np.ndarray:
        """:meth:`left` with K(P) replaced by any matrices k (N, 15, 15) (the side is linear in K(P))."""
        return self._side(self.left_pre, self.left_post, self.left_constant, k)

    def right(self, p: np.ndarray) -> np.ndarray:
        """(N, 9, 14), monomials (m_1 x m_2) (the product's order is M_2 then M_1: transposed here)."""
        out = self._side(self.right_pre, self.right_post, self.right_constant, transfer(_rigid_inverse(p)))
        return out.reshape(len(out), 3, 3, SIZE - 1).swapaxes(1, 2).reshape(len(out), 9, SIZE - 1)


def powers(types: tuple[bool, ...], moebius: np.ndarray) -> np.ndarray:
    """(27, 27): the six equations' coefficients of the monomials m_3 x m_4 x m_5 to those of y^k x_4^i x_5^j
    (row (k3, k4, k5), column (k, i, j)): the tangent half-angle x = tan(q/2) in (1, cos q, sin q) (1 + x^2)
    = HALF (1, x, x^2) for q_4, q_5 (a prismatic joint's (1, d, d^2) already a quadratic) and for q_3, whose
    x_3 = (a y + b) / (c y + d) (``moebius`` (a, b, c, d)), times (c y + d)^2: x_3^t (c y + d)^2 =
    (a y + b)^t (c y + d)^(2 - t)."""
    h3, h4, h5 = (np.eye(3) if prismatic else HALF for prismatic in types[2:5])
    a_, b_, c_, d_ = moebius
    weights = np.zeros((3, 3))
    for t in range(3):
        poly_t = np.array([1.0])
        for factor in [[b_, a_]] * t + [[d_, c_]] * (2 - t):
            poly_t = np.convolve(poly_t, factor)
        weights[t] = poly_t
    return np.kron(np.kron(h3 @ weights, h4), h5)


def spurious_basis(sides: Eliminant, types: tuple[bool, ...], moebius: np.ndarray, pattern: np.ndarray):
    """Q_2 (24, m): an orthonormal basis completing the spurious roots' invariant subspace of the companion
    matrix C of N(y) (robotspec.ik.elimination), where that subspace is the same at every pose, else None. At
    x_3 = +/- i the half-angle weights of (1, cos, sin) are (0, 2, 2 i), so N(y*) v = 0 (y* the Moebius image of
    i) wherever (a_c + i a_s) v = 0 in both blocks of rows (v's x_4 powers 0..2 and 1..3), a_c, a_s the left
    side's coefficients of cos q_3 and sin q_3 (a revolute q_3). Those are constant where the pose's frame is on
    the right side; elsewhere linear in K(P), and the v that annul them for every entry of K(P) on its own
    (``pattern`` (15, 15) K's nonzero entries, each set to 1 in turn) annul them at every pose. Those v give C's
    eigenvectors [v; y* v]; their real and imaginary parts W span a real invariant subspace, [Q_1 Q_2] = Q of
    W's QR, and Q_2^T C Q_2 has C's other eigenvalues (Q^T C Q is block upper triangular: a similarity, no root
    lost)."""
    if sides.left_constant is not None:
        units = np.eye(SIZE)[None]
    else:
        where = np.argwhere(pattern)
        units = np.zeros((len(where), SIZE, SIZE))
        units[np.arange(len(where)), where[:, 0], where[:, 1]] = 1.0
    a = sides.left_of(units).reshape(len(units), 3, 3, 3, SIZE - 1)
    h4, h5 = (np.eye(3) if prismatic else HALF for prismatic in types[3:5])
    poly = np.einsum("nabq,ai,bj->nqij", a[:, 1] + 1j * a[:, 2], h4, h5)   # [unit, quantity, x4, x5 power]
    rows = np.zeros((len(units), 2, SIZE - 1, 4, 3), dtype=complex)
    rows[:, 0, :, :3], rows[:, 1, :, 1:] = poly, poly
    _, values, vh = np.linalg.svd(rows.reshape(-1, 12), full_matrices=False)
    null = vh[values <= 1e-10 * values[0]].conj().T                         # (12, k)
    if not null.shape[1]:
        return None
    a_, b_, c_, d_ = moebius
    y = (d_ * 1j - b_) / (a_ - c_ * 1j)
    w = np.concatenate([null, y * null])
    q, _ = np.linalg.qr(np.concatenate([w.real, w.imag], axis=1), mode="complete")
    return q[:, 2 * null.shape[1]:]


def null_vectors(matrices: np.ndarray) -> np.ndarray:
    """Unit null vectors of nearly singular matrices (R, 12, 12): two steps of inverse iteration (shifted by
    1e-14 of each matrix's size), or the last right singular vector where a shifted matrix is still singular
    in floating point (its determinant 0); NaN where not finite."""
    size = np.sqrt(np.sum(matrices * matrices, axis=(1, 2)))
    good = np.isfinite(size)
    matrices = np.where(good[:, None, None], matrices, np.eye(12))
    shifted = matrices + (1e-14 * np.where(good, size, 1.0))[:, None, None] * np.eye(12)
    singular = np.zeros(len(matrices), dtype=bool)
    start = np.broadcast_to(1.0 + 0.1 * np.arange(12), (len(matrices), 12))
    with np.errstate(all="ignore"):
        try:
            inverse_iteration = _inverse_iteration(shifted, start)
        except np.linalg.LinAlgError:
            singular = ~(np.abs(np.linalg.det(shifted)) > 0)
            shifted[singular] = np.eye(12)
            inverse_iteration = _inverse_iteration(shifted, start)
    if np.any(singular):
        inverse_iteration[singular] = np.linalg.svd(matrices[singular])[2][:, -1, :]
    return np.where(good[:, None], inverse_iteration, np.nan)


def _inverse_iteration(matrices: np.ndarray, v: np.ndarray, steps: int = 2) -> np.ndarray:
    for _ in range(steps):
        v = np.linalg.solve(matrices, v[..., None])[..., 0]
        v = v / np.linalg.norm(v, axis=-1, keepdims=True)
    return v


def _rigid_inverse(h: np.ndarray) -> np.ndarray:
    """[R^T, -R^T t] of rigid motions h (N, 4, 4)."""
    out = np.zeros(h.shape)
    out[..., :3, :3] = np.swapaxes(h[..., :3, :3], -1, -2)
    out[..., :3, 3] = -(h[..., None, :3, 3] @ h[..., :3, :3])[..., 0, :]
    out[..., 3, 3] = 1.0
    return out


def _left_null(b: np.ndarray) -> np.ndarray:
    """The 6 x 14 left null space of b's eight non-constant columns (b (9, 14): monomials by quantities)."""
    u, _, _ = np.linalg.svd(b[1:].T)
    return u[:, 8:].T
