"""Assembling a closed chain: solving h(q) = 0 for the coordinates that are free.

:func:`close` is Gauss-Newton on h (the least-squares step dq = -J_free^+ h, halved while
it does not reduce |h|), which copes with the redundant rows of planar loops; it stops at
|h|_inf <= CLOSURE (1e-12 in the spec's length unit) or after MAX_ITERATIONS.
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
SEEDED_STARTS = 48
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


def close(kernel: LoopKernel, q0: Sequence[float], free: Sequence[int], rows: Sequence[int] | None = None,
          extra=None) -> Closure:
    """Gauss-Newton on h (and ``extra``, a function q -> (residual, Jacobian) of more equations) over
    the coordinates ``free``, from q0."""
    q = np.array(q0, dtype=float)
    free = list(free)

    def evaluate(q):
        out = kernel.kernel(q[None, :])
        h, J = out["h"][0, :, 0], out["J"][0]
        if rows is not None:
            h, J = h[list(rows)], J[list(rows)]
        if extra is not None:
            e, Je = extra(q)
            h, J = np.concatenate([h, e]), np.vstack([J, Je])
        return h, J

    h, J = evaluate(q)
    norm = float(np.max(np.abs(h), initial=0.0))
    for iteration in range(1, MAX_ITERATIONS + 1):
        if norm <= CLOSURE / 4 or not math.isfinite(norm):
            return Closure(q, norm, iteration - 1)
        step = np.linalg.lstsq(J[:, free], -h, rcond=None)[0]
        length = 1.0
        while length > 1e-6:
            trial = q.copy()
            trial[free] += length * step
            h_trial, J_trial = evaluate(trial)
            trial_norm = float(np.max(np.abs(h_trial), initial=0.0))
            if trial_norm < norm or trial_norm <= CLOSURE / 4:
                q, h, J, norm = trial, h_trial, J_trial, trial_norm
                break
            length /= 2
        else:
            return Closure(q, norm, iteration)
    return Closure(q, norm, MAX_ITERATIONS)


def wrapped(kernel: LoopKernel, q: np.ndarray) -> np.ndarray:
    """q with every angle coordinate in (-pi, pi]."""
    spec = kernel.equations.spec
    angles = angle_coordinates(spec)
    q = q.copy()
    for i, symbol in enumerate(spec.coordinates):
        if symbol in angles:
            q[i] = math.pi - (math.pi - q[i]) % (2 * math.pi)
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
    starts = [np.array(q, dtype=float) for q in named] + seeded_starts(kernel, named, seeded)
    closures = []
    for start in starts:
        start = start.copy()
        start[list(actuated)] = actuated_values
        closures.append(close(kernel, start, passive))
    return distinct(kernel, closures)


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
