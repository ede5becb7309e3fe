"""Assembling a closed chain: solving h(q) = 0 for the coordinates that are free.

:func:`close_all` is Gauss-Newton on h (the least-squares step dq = -J_free^+ h, halved while
it does not reduce |h|) from a batch of starts at once, which copes with the redundant rows of
planar loops; it stops at |h|_inf <= CLOSURE (1e-12 in the spec's length unit) or after
MAX_ITERATIONS.
:func:`assembly_modes` solves the passive coordinates for given actuated ones from each
named configuration and a fixed set of seeded starts and keeps each distinct solution
(angles modulo 2 pi): the assembly modes found, not a proof that there are no others.
:func:`independent_rows` picks the rows of J that are independent at a generic assembled
configuration (the planar rows of a planar loop), so that J_p is square.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from robotspec.kinematics.model import angle_coordinates
from robotspec.kinematics.structure import numeric_rank
from robotspec.loops.constraints import LoopKernel

CLOSURE = 1e-12
"""A solution closes every loop to this (|h|_inf, in the spec's length unit and radians)."""
MAX_ITERATIONS = 60
SEEDED_STARTS = 256
"""Starts besides the named configurations, drawn from a fixed seed (the same answer every run)."""
DISTINCT = 1e-7
"""Two solutions whose coordinates differ by less than this (angles modulo 2 pi) are one mode."""


@dataclass(frozen=True)
class Closure:
    """A configuration q (every coordinate), its residual |h|_inf and the iterations it took."""

    q: np.ndarray
    residual: float
    iterations: int

    @property
    def closed(self) -> bool:
        return self.residual <= CLOSURE


def close_all(kernel: LoopKernel, starts: np.ndarray, free: Sequence[int], rows: Sequence[int] | None = None,
              extra=None) -> list[Closure]:
    """Gauss-Newton on h (and ``extra``: Q (N, n) -> (residuals (N, k), Jacobians (N, k, n)) of more
    equations) over the coordinates ``free``, from every row of ``starts`` at once (the kernel evaluates
    the batch in one pass). Each row takes the least-squares step -J_free^+ h, halved while it does not
    reduce |h|_inf; a row stops at |h|_inf <= CLOSURE / 4, after MAX_ITERATIONS, or when 20 halvings fail."""
    Q = np.array(starts, dtype=float).reshape(-1, kernel.equations.spec.n)
    free = list(free)
    count = Q.shape[0]

    def evaluate(Q):
        out = kernel.kernel(Q)
        h, J = out["h"][:, :, 0], out["J"]
        if rows is not None:
            h, J = h[:, list(rows)], J[:, list(rows)]
        if extra is not None:
            e, Je = extra(Q)
            h, J = np.concatenate([h, e], axis=1), np.concatenate([J, Je], axis=1)
        return h, J

    h, J = evaluate(Q)
    norms = np.max(np.abs(h), axis=1, initial=0.0)
    iterations = np.zeros(count, dtype=int)
    active = np.isfinite(norms) & (norms > CLOSURE / 4)
    for _ in range(MAX_ITERATIONS):
        if not active.any():
            break
        index = np.nonzero(active)[0]
        steps = -np.einsum("nij,nj->ni", np.linalg.pinv(J[index][:, :, free]), h[index])
        lengths = np.ones(index.size)
        pending = np.ones(index.size, dtype=bool)
        for _ in range(20):
            trial = Q[index[pending]].copy()
            trial[:, free] += lengths[pending, None] * steps[pending]
            h_trial, J_trial = evaluate(trial)
            trial_norms = np.max(np.abs(h_trial), axis=1, initial=0.0)
            better = (trial_norms < norms[index[pending]]) | (trial_norms <= CLOSURE / 4)
            chosen = index[pending][better]
            Q[chosen], h[chosen], J[chosen], norms[chosen] = trial[better], h_trial[better], J_trial[better], \
                trial_norms[better]
            iterations[chosen] += 1
            still = np.nonzero(pending)[0][~better]
            pending[:] = False
            pending[still] = True
            lengths[still] /= 2
            if not pending.any():
                break
        stalled = index[pending]
        active[stalled] = False
        active &= np.isfinite(norms) & (norms > CLOSURE / 4)
    return [Closure(Q[k], float(norms[k]), int(iterations[k])) for k in range(count)]


def close(kernel: LoopKernel, q0: Sequence[float], free: Sequence[int], rows: Sequence[int] | None = None,
          extra=None) -> Closure:
    """close_all from one start."""
    return close_all(kernel, np.asarray(q0, dtype=float)[None, :], free, rows, extra)[0]


_ANGLES: dict = {}


def _angle_mask(spec) -> np.ndarray:
    """Which coordinates are angles (robotspec.kinematics.model.angle_coordinates), found once per spec."""
    if id(spec) not in _ANGLES or _ANGLES[id(spec)][0] is not spec:
        if len(_ANGLES) >= 16:
            _ANGLES.clear()
        angles = angle_coordinates(spec)
        _ANGLES[id(spec)] = (spec, np.array([symbol in angles for symbol in spec.coordinates], dtype=bool))
    return _ANGLES[id(spec)][1]


def wrapped(kernel: LoopKernel, q: np.ndarray) -> np.ndarray:
    """q with every angle coordinate in (-pi, pi]."""
    mask = _angle_mask(kernel.equations.spec)
    q = q.copy()
    q[mask] = math.pi - (math.pi - q[mask]) % (2 * math.pi)
    return q


def _distance(kernel: LoopKernel, a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(wrapped(kernel, a - b)), initial=0.0))


def seeded_starts(kernel: LoopKernel, named: Sequence[np.ndarray], count: int = SEEDED_STARTS,
                  seed: int = 0) -> list[np.ndarray]:
    """``count`` starts: angles uniform in (-pi, pi], other coordinates uniform over [-2 s, 2 s] with s the
    largest value any named configuration gives them (1 when none does)."""
    spec = kernel.equations.spec
    angles = angle_coordinates(spec)
    rng = np.random.default_rng(seed)
    scale = max([1.0] + [float(np.max(np.abs(q))) for q in named])
    starts = []
    for _ in range(count):
        starts.append(np.array([rng.uniform(-math.pi, math.pi) if symbol in angles else rng.uniform(-2, 2) * scale
                                for symbol in spec.coordinates]))
    return starts


def distinct(kernel: LoopKernel, closures: Sequence[Closure]) -> list[Closure]:
    """The closed, truly assembled closures, one per mode (angles wrapped), in the order found."""
    kept: list[Closure] = []
    for closure in closures:
        if not closure.closed or not kernel.assembled(closure.q):
            continue
        q = wrapped(kernel, closure.q)
        if all(_distance(kernel, q, other.q) > DISTINCT for other in kept):
            kept.append(Closure(q, closure.residual, closure.iterations))
    return kept


def assembly_modes(kernel: LoopKernel, actuated_values: Sequence[float], named: Sequence[np.ndarray],
                   seeded: int = SEEDED_STARTS) -> list[Closure]:
    """Every assembly mode found for the actuated coordinates at ``actuated_values``: Gauss-Newton over
    the passive coordinates from each of ``named`` (full configurations) and ``seeded`` starts."""
    equations = kernel.equations
    actuated, passive = equations.actuated, equations.passive
    starts = np.array([np.array(q, dtype=float) for q in named] + seeded_starts(kernel, named, seeded))
    starts[:, list(actuated)] = actuated_values
    return distinct(kernel, close_all(kernel, starts, passive))


def independent_rows(J: np.ndarray) -> tuple[int, ...]:
    """Rows of J taken in order, each kept when it raises the rank (robotspec.kinematics.structure.numeric_rank
    relative to J's largest singular value)."""
    scale = float(np.linalg.svd(J, compute_uv=False)[0]) if J.size and np.any(J) else 0.0
    chosen: list[int] = []
    for i in range(J.shape[0]):
        if scale and numeric_rank(J[chosen + [i], :], scale) > len(chosen):
            chosen.append(i)
    return tuple(chosen)


def generic_point(kernel: LoopKernel, closed: np.ndarray, seed: int = 1, steps: int = 3) -> np.ndarray:
    """An assembled configuration near ``closed`` in general position: ``steps`` random moves along
    the null space of J (the chain's own motions), each closed again over every coordinate."""
    rng = np.random.default_rng(seed)
    q = closed.copy()
    n = q.size
    for _ in range(steps):
        J = kernel.jacobian(q)
        _, values, Vt = np.linalg.svd(J)
        rank = numeric_rank(J) if J.size else 0
        null = Vt[rank:].T if rank < n else np.zeros((n, 0))
        if null.shape[1] == 0:
            break
        trial = close(kernel, q + null @ rng.normal(0, 0.3, null.shape[1]), range(n))
        if trial.closed and kernel.assembled(trial.q):
            q = trial.q
    return q
