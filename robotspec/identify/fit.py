"""Least-squares fits of the base parameters, tau = Yb(q, qd, qdd) beta_b + noise, accumulated in chunks.

Gautier, "Dynamic identification of robots with power model", ICRA 1997; Khalil &
Dombre sec. 12.4. W is Yb stacked over the samples (N n x b). The data are never
held whole: for each joint j the R factor of the augmented matrix [W_j | tau_j / s]
(Householder QR, (b + 1) x (b + 1)) is updated chunk by chunk by the QR of R
stacked on the chunk's rows, so memory is independent of N. With R = [[R_1, z],
[0, rho]], the least-squares solution is R_1 x = z and |tau - W x|^2 = |R [x; -1]|^2;
s is a power of two near the torques' magnitude (exact scaling: torques of 1e300
fit without overflow). The files' stacking (robotspec.identify.identification.
accumulate_files) sums the Gram matrices A_j^T A_j instead, about ten times cheaper,
and forms R once (:class:`Accumulator`, route "gram"); when that route is not precise
on the data (:meth:`Accumulator.precise`: noise-free torques, a condition number of W
above 1e4) the data are stacked again by QR.

- ordinary least squares: the joints' factors stacked and reduced by one more QR,
  residual variance sigma^2 = |r|^2 / (N n - b), covariance sigma^2 (R_1^T R_1)^-1 = G G^T
  with G = sigma R_1^-1, so std_i = |row i of G| (no square of sigma is formed);
- weighted least squares (the default): each joint's equations alone first give
  sigma_j^2 = |r_j|^2 / (N - rank W_j); its factor is divided by sigma_j and the
  weighted problem solved as above (when some sigma_j is 0, noise-free data, the
  ordinary solution is kept).

The relative deviation is 100 std / |estimate| %, the condition number that of
W (the weighted W for the weighted fit, = that of R_1), each joint's residual RMS
sqrt(|r_j|^2 / N) of the unweighted residual.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from robotspec.identify.blas import single_thread
from robotspec.spec.errors import RobotspecError



class Declined(RobotspecError):
    """A method that cannot answer on these data (the reason says why); --compare lists it as declined."""


def condition_number(W: np.ndarray) -> float:
    """The 2-norm condition number of W, sqrt(lambda_max / lambda_min) of W^T W (inf when rank deficient).

    The small b x b eigenvalue problem instead of an SVD of the tall W: the same
    number (to about 1e-8 relative for condition numbers below 1e4), far cheaper.
    """
    eigenvalues = np.linalg.eigvalsh(np.einsum("ij,ik->jk", W, W))  # no threaded BLAS: the machine may be shared
    if eigenvalues[-1] <= 0 or eigenvalues[0] <= 1e-24 * eigenvalues[-1]:
        return math.inf
    return float(math.sqrt(eigenvalues[-1] / eigenvalues[0]))


GRAM_CONDITION = 1e4
GRAM_RESIDUAL = 1e-8
GRAM_FLOOR = 1e-13
"""Eigenvalues of a (column-equilibrated) Gram matrix below this times its largest are rounding (about
b * 1e-16 of it) and taken as 0: a column of W_j that vanishes (a joint that does not see a parameter) stays
exactly rank deficient."""


def _gram_factor(G: np.ndarray) -> np.ndarray:
    """An upper triangular R with R^T R = G (symmetric PSD up to rounding; Accumulator's Gram route).

    G is equilibrated first, S = D^-1 G D^-1 with D = diag(G)^(1/2) (columns of very different sizes, a
    rotor's r^2 beside a first moment, do not hide each other's rounding), S = V L V^T with the
    eigenvalues below GRAM_FLOOR of the largest taken as 0, and R the R of the QR of L^(1/2) V^T D.
    """
    d = np.sqrt(np.maximum(np.diag(G), 0.0))
    d = np.where(d > 0, d, 1.0)
    values, vectors = np.linalg.eigh(G / np.outer(d, d))
    values = np.where(values > GRAM_FLOOR * max(float(values[-1]), 0.0), values, 0.0)
    return np.linalg.qr(np.sqrt(values)[:, None] * vectors.T * d[None, :], mode="r")


def _triangle_condition(R: np.ndarray) -> float:
    """The condition number of a square R factor (inf when singular)."""
    singular = np.linalg.svd(R, compute_uv=False)
    if singular.size == 0 or singular[-1] <= 1e-12 * singular[0]:
        return math.inf
    return float(singular[0] / singular[-1])


class Accumulator:
    """Per joint the augmented R factor of [W_j | tau_j / s], updated a chunk at a time (module docstring).

    ``route`` "qr" updates R by Householder QR per chunk; "gram" sums the Gram matrices
    A_j^T A_j of A_j = [W_j | tau_j / s] (one BLAS product per chunk, about ten times
    cheaper) and forms R once, from the eigendecomposition G_j = V L V^T as the R of the QR
    of L^(1/2) V^T (negative rounding eigenvalues taken as 0). That squares the condition
    number, so :meth:`precise` says whether the Gram route can be trusted on these data
    (module docstring); when not, the caller stacks the data again by QR.
    """

    def __init__(self, joints: int, parameters: int, route: str = "qr"):
        self.n, self.b, self.route = joints, parameters, route
        self._R = [np.zeros((parameters + 1, parameters + 1)) for _ in range(joints)]
        self._gram = np.zeros((joints, parameters + 1, parameters + 1)) if route == "gram" else None
        self._stale = False
        self.count = 0
        self.scale: float | None = None
        self.largest = 0.0

    @property
    def R(self) -> list[np.ndarray]:
        if self._stale:
            self._R = [_gram_factor(G) for G in self._gram]
            self._stale = False
        return self._R

    def add(self, Yb: np.ndarray, tau: np.ndarray, path: str = "", first_row: int = 2) -> None:
        """Add the samples of one chunk: Yb (N, n, b), tau (N, n)."""
        if not np.all(np.isfinite(Yb)):
            bad = int(np.argmax(~np.all(np.isfinite(Yb), axis=(1, 2))))
            raise RobotspecError(f"{path}: row {first_row + bad}: the regressor is not finite there (q, qd or "
                                 "qdd too large for floating point)")
        if self.scale is None:
            top = float(np.max(np.abs(tau), initial=0.0))
            self.scale = 2.0 ** math.frexp(top)[1] if top > 0 else 1.0
        self.largest = max(self.largest, float(np.max(np.abs(tau), initial=0.0)))
        with single_thread():
            for j in range(self.n):
                rows = np.column_stack([Yb[:, j, :], tau[:, j] / self.scale])
                if self._gram is not None:
                    with np.errstate(over="ignore", invalid="ignore"):
                        self._gram[j] += rows.T @ rows
                    self._stale = True
                    continue
                R = np.linalg.qr(np.vstack([self._R[j], rows]), mode="r")
                self._R[j][:len(R)] = R
                self._R[j][len(R):] = 0.0
        self.count += len(tau)

    def precise(self) -> bool:
        """Whether the Gram route's factors hold the fit far within its deviations (always, for the QR route;
        the estimates agree with QR's to about 1e-4 of their std, the weights' sigma_j, from each joint's
        nearly rank-deficient W_j alone, to about 1e-5): the Gram matrices are finite, the stacked W's condition number is at most ``GRAM_CONDITION`` (rounding of the
        normal equations ~ cond^2 1e-16) and every joint's own residual |r_j|^2 is at least ``GRAM_RESIDUAL``
        of |tau_j / s|^2 (the residual is a difference of the two, so a smaller one is lost to cancellation:
        noise-free data)."""
        if self._gram is None:
            return True
        if not np.all(np.isfinite(self._gram)):
            return False
        for G, (residual, _) in zip(self._gram, own_residuals(self)):  # noise-free: rounding's residual
            if residual < GRAM_RESIDUAL * G[-1, -1]:
                return False
        return _triangle_condition(stacked_factor(self).R1) <= GRAM_CONDITION

    def merged(self, other: "Accumulator") -> "Accumulator":
        """This accumulator and another (of other files) as one; both keep their scales exactly (powers of two)."""
        if self.scale is None:
            return other
        if other.scale is None:
            return self
        out = Accumulator(self.n, self.b)
        out.scale = max(self.scale, other.scale)
        out.count = self.count + other.count
        out.largest = max(self.largest, other.largest)
        for j in range(self.n):
            parts = []
            for acc in (self, other):
                R = acc.R[j].copy()
                R[:, -1] *= acc.scale / out.scale
                parts.append(R)
            out._R[j] = np.linalg.qr(np.vstack(parts), mode="r")
        return out


@dataclass(frozen=True)
class Solution:
    """One weighted least-squares problem in R-factor form: R_1 x = z, rho^2 = the residual left."""

    R1: np.ndarray
    z: np.ndarray
    weights: np.ndarray | None


def stacked_factor(acc: Accumulator, weights: np.ndarray | None = None) -> Solution:
    """The joints' factors (each times its weight) reduced to one (b + 1) x (b + 1) factor."""
    parts = [R * (1.0 if weights is None else weights[j]) for j, R in enumerate(acc.R)]
    R = np.linalg.qr(np.vstack(parts), mode="r")
    b = acc.b
    return Solution(R[:b, :b], R[:b, b], weights)


def joint_residuals(acc: Accumulator, x: np.ndarray) -> np.ndarray:
    """|tau_j - W_j x|^2 per joint (in the scaled units of the accumulator)."""
    extended = np.append(x, -1.0)
    return np.array([float(np.sum((R @ extended) ** 2)) for R in acc.R])


@dataclass(frozen=True)
class Fit:
    """Estimated base parameters with their deviations, and the fit's quality."""

    method: str
    names: tuple[str, ...]
    estimate: np.ndarray
    std: np.ndarray
    relative_std: np.ndarray  # %, inf where the estimate is 0
    condition_number: float
    residual_rms: np.ndarray  # per joint
    samples: int
    weights: np.ndarray | None  # 1 / sigma_j of the weighted fit
    covariance_factor: np.ndarray  # G with covariance G G^T (b x b): sigma R_1^-1, in the data's units


def solve_factor(solution: Solution) -> np.ndarray:
    return np.linalg.solve(solution.R1, solution.z) if solution.R1.size else np.zeros(0)


OWN_RCOND = 1e-6
"""Directions of W_j weaker than this times its strongest are left out of joint j's own fit: a joint alone
sees some parameters barely (W_j is nearly rank deficient), the Gram route resolves such directions only to
about 1e-8 of the strongest, and a direction left out changes |r_j|^2 by about 1 / N of it."""


def own_residuals(acc: Accumulator) -> list[tuple[float, int]]:
    """(|r_j|^2, rank W_j) of each joint's equations fitted alone (scaled units; W_j may be rank deficient,
    rank relative to OWN_RCOND)."""
    out = []
    for R in acc.R:
        R1, z = R[:acc.b, :acc.b], R[:acc.b, acc.b]
        x, _, rank, _ = np.linalg.lstsq(R1, z, rcond=OWN_RCOND)
        out.append((float(np.sum((R @ np.append(x, -1.0)) ** 2)), int(rank)))
    return out


def weights_of(acc: Accumulator) -> np.ndarray | None:
    """1 / sigma_j from each joint's own fit (module docstring), None when some sigma_j is 0."""
    sigmas = [math.sqrt(residual / max(acc.count - rank, 1)) for residual, rank in own_residuals(acc)]
    scale = max(acc.largest / acc.scale if acc.scale else 0.0, 1e-300)
    if min(sigmas) > 1e-12 * scale:
        return 1 / np.array(sigmas)
    return None


def check_excited(acc: Accumulator, path: str) -> None:
    b, n = acc.b, acc.n
    if acc.count < max(b, 2) or acc.count * n <= b:
        raise RobotspecError(f"{path}: {acc.count} data rows for {b} base parameters; expected at least "
                             f"{max(b, 2)} rows")
    if _triangle_condition(stacked_factor(acc).R1) == math.inf:
        raise RobotspecError(f"{path}: the samples do not excite every base parameter (the stacked "
                             "regressor is rank deficient); use a richer trajectory (robotspec excite)")


def covariance_factor(solution: Solution, acc: Accumulator, x: np.ndarray) -> np.ndarray:
    """G = sigma R_1^-1 (scaled units), covariance G G^T, with the weighted residual variance sigma^2."""
    weights = solution.weights if solution.weights is not None else np.ones(acc.n)
    residual = float(np.sum(joint_residuals(acc, x) * weights ** 2))
    sigma = math.sqrt(residual / max(acc.count * acc.n - acc.b, 1))
    return sigma * np.linalg.inv(solution.R1)


def finish(method: str, names, acc: Accumulator, solution: Solution, x: np.ndarray,
           covariance: np.ndarray | None = None) -> Fit:
    """The Fit of estimate ``x`` (scaled units) of the problem ``solution``: its condition number is that of
    ``solution.R1``, the residual RMS that of ``acc``, the covariance factor ``covariance`` (scaled units) when
    the method gives its own, else :func:`covariance_factor`'s."""
    scale = acc.scale or 1.0
    G = covariance_factor(solution, acc, x) if covariance is None else covariance
    std = np.linalg.norm(G, axis=1) * scale  # the norm before the scale: no squares of 1e300
    G = G * scale
    estimate = x * scale
    if not (np.all(np.isfinite(estimate)) and np.all(np.isfinite(std))):
        raise RobotspecError(f"the fit is not finite in floating point (largest |tau| {acc.largest:.3g}); "
                             "rescale the data")
    with np.errstate(divide="ignore", invalid="ignore"):
        relative = np.where(estimate != 0, 100 * std / np.abs(estimate), math.inf)
    rms = np.sqrt(joint_residuals(acc, x) / max(acc.count, 1)) * scale
    return Fit(method, tuple(names), estimate, std, relative, _triangle_condition(solution.R1), rms, acc.count,
               solution.weights, G)


def least_squares(names, acc: Accumulator, method: str = "wls", path: str = "") -> Fit:
    """The ordinary or weighted least-squares fit (module docstring)."""
    check_excited(acc, path)
    weights = weights_of(acc) if method == "wls" else None
    solution = stacked_factor(acc, weights)
    return finish(method, names, acc, solution, solve_factor(solution))


def accumulate(kernel, chunks: Iterable, b: int, n: int, acc: Accumulator | None = None) -> Accumulator:
    """Feed the chunks (robotspec.identify.data.Samples) through ``kernel``'s Yb into an accumulator."""
    acc = acc if acc is not None else Accumulator(n, b)
    for chunk in chunks:
        if chunk.count == 0:
            continue
        acc.add(kernel(chunk.rows())["Yb"], chunk.tau, chunk.path, chunk.first_row)
    return acc
