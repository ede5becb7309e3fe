"""IDIM-IV (``--method iv``): instrumental variables from simulating the identified model along the data.

Janot, Vandanjon and Gautier, "A generic instrumental variable approach for industrial
robot identification", IEEE Trans. Control Systems Technology 22(1), 2014. With W the
stacked measured base regressor Yb(q, qd, qdd) and Z the same regressor at the states
of a simulation of the current estimate x_k, the estimate is

    x_{k+1} = (Z^T Omega W)^-1 Z^T Omega tau      (Omega = diag(1 / sigma_j^2), the weighted fit's weights)

from x_0 = the weighted (or, for noise-free data, ordinary) least-squares fit, until x
stops changing (relative ``SETTLED``; at most ``MAX_ITERATIONS``, else declined). Z is
correlated with W but not with noise on the measured q, qd, qdd or tau at the same
sample, which biases least squares when qd and qdd are differentiated from noisy
positions.

The simulated model is the identified base-parameter model itself, tau = Yb(q, qd, qdd)
x: Yb is linear in qdd, so one evaluation of Yb at the rows [q, qd, 0], [q, qd, e_1],
..., [q, qd, e_n] gives h(q, qd) = Yb(q, qd, 0) x and the columns of the mass matrix
M(q) e_k = Yb(q, qd, e_k) x - h (:func:`mass_and_bias`), and qdd = M^-1 (tau - h) (the
equation robotspec.dynamics.forward solves for a spec; here the model is the regressor's,
because x is a base-parameter estimate, which no spec's standard parameters need to
match). M must be positive definite (Cholesky) at every simulated state.

The simulation is driven by the measured torques, held over each sample interval
[t_i, t_i+1] of the data's time column ``t`` (zero-order hold, as a drive's command is),
one classical Runge-Kutta step (RK4) per interval. The simulated state at t_i then
depends on torques before t_i only; its acceleration is the left limit at t_i (the
model under the held torque tau_i-1), so Z's row i is independent of the noise of
sample i. An open-loop simulation of a robot drifts away from any measured
trajectory, so the simulation restarts from the measured q, qd after ``HORIZON`` = 0.1 s (t in seconds)
(a round number of samples at the chunk's median sample interval, at least 1 and at most
``MAX_SEGMENT``; shorter than the ~0.3 s in which an arm's open-loop motion under gravity
leaves the data, sqrt(l / g) for a 1 m link). All segments are integrated together,
vectorized; a file's first sample has no instruments and is left out of the IV equations
(the residual RMS is over all samples).

Declined: data without a time column, a time that does not increase, a simulated state
that is not finite or whose M is not positive definite, or simulated positions whose
RMS deviation from the measured exceeds the measured positions' own RMS about their
mean (the simulated model diverges from the data).

The covariance is the IV estimator's, sigma^2 A^-1 (Z^T Omega Z) A^-T with A = Z^T Omega W
and sigma^2 = |Omega^(1/2) (tau - W x)|^2 / (N n - b); the condition number reported is
that of the (weighted) W, as for the other methods.
"""

from __future__ import annotations

import math

import numpy as np

from robotspec.identify.fit import Accumulator, Declined, Fit, finish, joint_residuals, least_squares, stacked_factor
from robotspec.identify.passes import Passes

HORIZON = 0.1
"""Seconds simulated from one measured state before the simulation restarts from the measured one."""
MAX_SEGMENT = 1000
SETTLED = 1e-9
MAX_ITERATIONS = 30


def mass_and_bias(kernel, x: np.ndarray, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(M (S, n, n), h (S, n)) of the model tau = Yb x at the states (q, qd) (S, n) (module docstring)."""
    count, n = q.shape
    rows = np.zeros((count, n + 1, 3 * n))
    rows[:, :, :n] = q[:, None, :]
    rows[:, :, n:2 * n] = qd[:, None, :]
    rows[:, 1:, 2 * n:] = np.eye(n)[None]
    with np.errstate(over="ignore", invalid="ignore"):
        tau = kernel(rows.reshape(-1, 3 * n))["Yb"] @ x
    tau = tau.reshape(count, n + 1, n)
    h = tau[:, 0]
    M = np.swapaxes(tau[:, 1:] - h[:, None, :], 1, 2)
    return 0.5 * (M + np.swapaxes(M, 1, 2)), h


def accelerations(M: np.ndarray, h: np.ndarray, tau: np.ndarray, where: str) -> np.ndarray:
    """qdd = M^-1 (tau - h), declined where M is not positive definite or anything is not finite."""
    if not (np.all(np.isfinite(M)) and np.all(np.isfinite(h))):
        raise Declined(f"--method iv: the simulated model diverges ({where}: a state that is not finite)")
    try:
        np.linalg.cholesky(M)
    except np.linalg.LinAlgError:
        raise Declined(f"--method iv: the simulated model diverges ({where}: its mass matrix is not positive "
                       "definite there, so no robot has these base parameters; try --method physical)") from None
    return np.linalg.solve(M, (tau - h)[:, :, None])[:, :, 0]


def segment_samples(t: np.ndarray) -> int:
    """Samples in HORIZON at the median sample interval of ``t`` (within [1, MAX_SEGMENT])."""
    step = float(np.median(np.diff(t))) if len(t) > 1 else HORIZON
    return int(min(max(round(HORIZON / step), 1), MAX_SEGMENT))


def simulate_segments(kernel, x: np.ndarray, t: np.ndarray, q: np.ndarray, qd: np.ndarray, tau: np.ndarray,
                      where: str, segment: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Simulated (q, qd, qdd) at samples 1 .. m-1 of one contiguous piece (module docstring: RK4, held torque,
    restarts every ``segment`` samples)."""
    m, n = q.shape
    starts = np.arange(0, m - 1, segment)
    Q, V = q[starts].copy(), qd[starts].copy()
    out = np.empty((3, m - 1, n))
    M, h = mass_and_bias(kernel, x, Q, V)
    for step in range(segment):
        index = starts + step
        active = index + 1 < np.minimum(starts + segment + 1, m)
        if not np.any(active):
            break
        index = np.minimum(index, m - 2)
        dt = np.where(active, t[index + 1] - t[index], 0.0)[:, None]
        u = tau[index]

        def derivative(Qs, Vs, known=None):
            Ms, hs = known if known is not None else mass_and_bias(kernel, x, Qs, Vs)
            return Vs, accelerations(Ms, hs, u, where)
        k1 = derivative(Q, V, (M, h))
        k2 = derivative(Q + dt / 2 * k1[0], V + dt / 2 * k1[1])
        k3 = derivative(Q + dt / 2 * k2[0], V + dt / 2 * k2[1])
        k4 = derivative(Q + dt * k3[0], V + dt * k3[1])
        Q = Q + dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        V = V + dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        M, h = mass_and_bias(kernel, x, Q, V)
        left = accelerations(M, h, u, where)  # the left limit at t_i+1: the torque held since t_i
        rows = index[active]
        out[0, rows], out[1, rows], out[2, rows] = Q[active], V[active], left[active]
    return out[0], out[1], out[2]


class _Sums:
    """A = Z^T Omega W, c = Z^T Omega tau, Z^T Omega Z and the drift of the simulated positions, summed."""

    def __init__(self, n: int, b: int):
        self.A, self.c, self.ZZ = np.zeros((b, b)), np.zeros(b), np.zeros((b, b))
        self.drift = np.zeros(n)
        self.q_sum, self.q_square, self.count = np.zeros(n), np.zeros(n), 0

    def add(self, Z, W, tau, weights, q_simulated, q_measured):
        w2 = weights ** 2
        self.A += np.einsum("ijk,ijl,j->kl", Z, W, w2)
        self.c += np.einsum("ijk,ij,j->k", Z, tau, w2)
        self.ZZ += np.einsum("ijk,ijl,j->kl", Z, Z, w2)
        self.drift += np.sum((q_simulated - q_measured) ** 2, axis=0)
        self.q_sum += q_measured.sum(axis=0)
        self.q_square += np.sum(q_measured ** 2, axis=0)
        self.count += len(q_measured)

    def diverged(self) -> bool:
        count = max(self.count, 1)
        spread = self.q_square / count - (self.q_sum / count) ** 2
        return bool(np.any(self.drift / count > np.maximum(spread, 0.0) + 1e-300))


def _pass(data: Passes, x: np.ndarray, weights: np.ndarray, scale: float, n: int, b: int) -> _Sums:
    """One pass: simulate x (the accumulator's scaled units, as the sums) along every file's samples, sum the IV
    equations."""
    sums = _Sums(n, b)
    carry = None  # the previous chunk's last sample of the same file: the next chunk's first state
    for chunk, Yb in data:
        if chunk.time is None:
            raise Declined(f"--method iv: {chunk.path} has no time column t; IDIM-IV simulates the model along "
                           "the data's time")
        t, q, qd, tau = chunk.time, chunk.q, chunk.qd, chunk.tau
        W, measured_tau, measured_q = Yb, tau, q
        if carry is not None and carry[0] == chunk.path:
            t, q, qd, tau = (np.concatenate([c, a]) for c, a in zip(carry[1:], (t, q, qd, tau)))
        else:
            W, measured_tau, measured_q = Yb[1:], tau[1:], q[1:]
        steps = np.diff(t)
        if not np.all(steps > 0) or not np.all(np.isfinite(steps)):
            bad = int(np.argmax(~(steps > 0) | ~np.isfinite(steps)))
            row = chunk.first_row + bad + (0 if len(t) > chunk.count else 1)
            raise Declined(f"--method iv: {chunk.path}: row {row}: the time t does not increase; IDIM-IV "
                           "simulates along the data's time")
        carry = (chunk.path, t[-1:], q[-1:], qd[-1:], tau[-1:])
        if len(t) < 2:
            continue
        where = f"{chunk.path} rows {chunk.first_row}-{chunk.first_row + chunk.count - 1}"
        qs, qds, qdds = simulate_segments(data.kernel, x * scale, t, q, qd, tau, where, segment_samples(t))
        with np.errstate(over="ignore", invalid="ignore"):
            Z = data.kernel(np.hstack([qs, qds, qdds]))["Yb"]
        if not np.all(np.isfinite(Z)):
            raise Declined(f"--method iv: the simulated model diverges ({where}: instruments not finite)")
        sums.add(Z, W, measured_tau / scale, weights, qs, measured_q)
    return sums


def instrumental(names, acc: Accumulator, data: Passes, path: str = "") -> tuple[Fit, int]:
    """(the IDIM-IV fit, iterations made) on the samples of ``data``, whose stacking is ``acc`` (module docstring)."""
    start = least_squares(names, acc, "wls", path)
    scale = acc.scale or 1.0
    weights = start.weights if start.weights is not None else np.ones(acc.n)
    x = start.estimate / scale
    for iteration in range(1, MAX_ITERATIONS + 1):
        try:
            sums = _pass(data, x, weights, scale, acc.n, acc.b)
        except Declined as reason:
            which = "the least-squares start" if iteration == 1 else f"the estimate of iteration {iteration - 1}"
            raise Declined(f"{reason}; simulating {which}") from None
        if sums.diverged():
            raise Declined("--method iv: the simulated model diverges: its positions left the measured ones by "
                           "more than their own spread")
        try:
            new_x = np.linalg.solve(sums.A, sums.c)
        except np.linalg.LinAlgError:
            raise Declined("--method iv: the instruments do not determine the base parameters (Z^T W is "
                           "singular)") from None
        if not np.all(np.isfinite(new_x)):
            raise Declined("--method iv: the estimate is not finite in floating point")
        settled = np.max(np.abs(new_x - x)) <= SETTLED * max(float(np.max(np.abs(new_x))), 1e-300)
        x = new_x
        if settled:
            return finish("iv", names, acc, stacked_factor(acc, weights), x, _covariance(acc, sums, x, weights)), \
                iteration
    raise Declined(f"--method iv: the estimate still changed after {MAX_ITERATIONS} iterations")


def _covariance(acc: Accumulator, sums: _Sums, x: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """G with G G^T = sigma^2 A^-1 (Z^T Omega Z) A^-T (scaled units; module docstring)."""
    residual = float(np.sum(joint_residuals(acc, x) * weights ** 2))
    sigma = math.sqrt(residual / max(acc.count * acc.n - acc.b, 1))
    values, vectors = np.linalg.eigh(sums.ZZ)
    root = vectors * np.sqrt(np.maximum(values, 0.0))
    return sigma * np.linalg.solve(sums.A, root)
