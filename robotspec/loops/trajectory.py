"""A closed chain along a trajectory of its actuated coordinates: the passive ones tracked in one assembly mode.

Identification data (and excitation trajectories) give the actuated coordinates q_a(t) with their rates;
the passive ones follow from the loops, h(q) = 0, in the assembly mode the chain is in. :func:`track`
continues that mode from a start to each sample: each step of q_a (split into sub-steps of at most
TRACK_STEP, an angle's change taken the shorter way round) predicts the passive coordinates to first order, q + S dq_a (S = [I; -J_p^{-1} J_a],
robotspec.loops.dynamics), and Gauss-Newton over them closes the loops (robotspec.loops.assembly.close_all)
to |h|_inf <= 1e-12. A step is refused (:class:`Lost`, naming the sample) when it does not close, lands at a
spurious root (a loop joint's sense), comes near a direct singularity (cond J_p > robotspec.loops.dynamics.
SAMPLE_CONDITION) or lands farther than WALK_JUMP times the step from the prediction (a jump to another mode).

:func:`loop_rows` then gives every coordinate's rates in one batch, qd = S qd_a and qdd = S qdd_a + s with
s_p = -J_p^{-1} gamma (robotspec.loops.dynamics.loop_rates, here over arrays), and :func:`passive_maps`
S alone at many configurations. :class:`InverseDynamics` is the closed chain's inverse dynamics over many
rows, tau_a = S^T tau_tree (robotspec.loops.dynamics) with tau_tree from the tree's compiled Newton-Euler
recursion (robotspec.dynamics.programs.dynamics_program), the torques a simulated measurement holds.
"""

from __future__ import annotations

import math

import numpy as np

from robotspec.compile.numeric import compile_program
from robotspec.dynamics.joint_frames import acceleration_symbols, velocity_symbols
from robotspec.dynamics.programs import dynamics_program
from robotspec.kinematics.model import angle_coordinates
from robotspec.loops.assembly import close_all
from robotspec.loops.check import LoopStructure
from robotspec.loops.dynamics import SAMPLE_CONDITION, WALK_JUMP
from robotspec.spec.errors import RobotspecError

TRACK_STEP = 0.05
"""The largest change of any actuated coordinate in one continuation step (rad or length unit)."""
MAX_SAMPLE_STEPS = 2_000
"""Continuation steps to one sample at most (100 in the length unit; an angle is at most pi away): the work a
data row can cause stays bounded, a far row failing as soon as it leaves the workspace."""


class Lost(RobotspecError):
    """The continuation could not follow the assembly mode to sample ``index`` (module docstring)."""

    def __init__(self, index: int, reason: str):
        super().__init__(reason)
        self.index = index
        self.reason = reason


def _parts(kernel, rows):
    equations = kernel.equations
    return list(equations.actuated), list(equations.passive), list(rows)


def passive_maps(structure: LoopStructure, Q: np.ndarray) -> np.ndarray:
    """S (N, n, m) at the assembled configurations Q (N, n): qd = S qd_a; a direct singularity is an error."""
    kernel = structure.kernel
    a, p, kept = _parts(kernel, structure.rows)
    Q = np.atleast_2d(np.asarray(Q, dtype=float))
    S = np.zeros((len(Q), structure.spec.n, len(a)))
    S[:, a, :] = np.eye(len(a))
    if p and len(Q):
        J = kernel.kernel(Q)["J"][:, kept]
        Jp = J[:, :, p]
        if np.max(np.linalg.cond(Jp)) > 1e12:
            raise RobotspecError("a configuration is a direct (parallel) singularity: J_p is singular there")
        S[:, p, :] = -np.linalg.solve(Jp, J[:, :, a])
    return S


def loop_rows(structure: LoopStructure, Q: np.ndarray, qd_a: np.ndarray, qdd_a: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray]:
    """(rows [q, qd, qdd] (N, 3n), S (N, n, m)) at the assembled Q with the actuated rates (module docstring)."""
    kernel = structure.kernel
    if kernel.gamma_kernel is None:
        raise RobotspecError("closed-chain rates need the loop kernel with gamma (check_loops(..., True))")
    _, p, kept = _parts(kernel, structure.rows)
    S = passive_maps(structure, Q)
    qd = np.einsum("knm,km->kn", S, qd_a)
    qdd = np.einsum("knm,km->kn", S, qdd_a)
    if p and len(Q):
        J = kernel.kernel(Q)["J"][:, kept]
        gamma = kernel.gamma_kernel(np.hstack([Q, qd]))["gamma"][:, kept, 0]
        qdd[:, p] -= np.linalg.solve(J[:, :, p], gamma[..., None])[..., 0]
    return np.hstack([Q, qd, qdd]), S


def _step(structure: LoopStructure, Q: np.ndarray, steps: np.ndarray) -> tuple[np.ndarray, list]:
    """One continuation step of every row of Q (N, n) by ``steps`` (N, m) of the actuated coordinates:
    (the new rows, each row's reason for refusing the step or None) (module docstring)."""
    kernel = structure.kernel
    a, p, kept = _parts(kernel, structure.rows)
    predicted = Q.copy()
    predicted[:, a] += steps
    if p:
        J = kernel.kernel(Q)["J"][:, kept]
        predicted[:, p] -= np.linalg.solve(J[:, :, p], np.einsum("kra,ka->kr", J[:, :, a], steps)[..., None])[..., 0]
    closures = close_all(kernel, predicted, p)
    new = np.array([c.q for c in closures])
    residuals = np.array([c.residual for c in closures])
    out = kernel.kernel(new)
    closed = np.array([c.closed for c in closures])
    senses = np.all(out["sense"][:, :, 0] > 0.5, axis=1)
    conditions = np.linalg.cond(out["J"][:, kept][:, :, p]) if p else np.ones(len(Q))
    jumps = np.max(np.abs(new - predicted), axis=1, initial=0.0) > WALK_JUMP * np.max(np.abs(steps), axis=1,
                                                                                         initial=0.0) + 1e-9
    reasons = [None] * len(Q)
    for k in np.nonzero(~closed | ~senses | ~(conditions <= SAMPLE_CONDITION) | jumps)[0]:
        if not closed[k]:
            reasons[k] = f"the loops do not close (|h| = {residuals[k]:.2e}): outside the workspace"
        elif not senses[k]:
            reasons[k] = "the loops close only at a spurious root (a loop joint turned over)"
        elif not conditions[k] <= SAMPLE_CONDITION:
            reasons[k] = f"near a direct singularity (cond J_p > {SAMPLE_CONDITION:g})"
        else:
            reasons[k] = "the passive coordinates jump (the assembly mode changes)"
    return new, reasons


def _counts(change: np.ndarray) -> np.ndarray:
    """Steps of at most TRACK_STEP per row of ``change`` (N, m)."""
    return np.maximum(1, np.ceil(np.max(np.abs(change), axis=1, initial=0.0) / TRACK_STEP)).astype(int)


def _changes(structure: LoopStructure, targets: np.ndarray, origins: np.ndarray) -> np.ndarray:
    """targets - origins of the actuated coordinates, an angle's taken modulo 2 pi into (-pi, pi] (the same pose)."""
    spec = structure.spec
    angles = angle_coordinates(spec)
    change = targets - origins
    for column, k in enumerate(structure.kernel.equations.actuated):
        if spec.coordinates[k] in angles:
            change[:, column] = math.pi - (math.pi - change[:, column]) % (2 * math.pi)
    return change


def track(structure: LoopStructure, actuated: np.ndarray, start: np.ndarray) -> np.ndarray:
    """Q (N, n): every coordinate at the actuated positions ``actuated`` (N, m) in the assembly mode of the
    assembled ``start`` (module docstring). Every sample is first reached at once, all rows together, along the
    straight line from start's actuated values (an angle's the shorter way round); a sample whose line leaves
    the regular region is reached instead by continuation from the sample before it (the first from start).
    Raises :class:`Lost` at the first sample neither reaches, or that is more than MAX_SAMPLE_STEPS steps away."""
    a = list(structure.kernel.equations.actuated)
    actuated = np.atleast_2d(np.asarray(actuated, dtype=float))
    start = np.asarray(start, dtype=float)
    N = len(actuated)
    change = _changes(structure, actuated, np.repeat(start[None, a], N, axis=0))
    counts = _counts(change)
    far = np.nonzero(counts > MAX_SAMPLE_STEPS)[0]
    if far.size:
        raise Lost(int(far[0]), f"the actuated coordinates are more than {MAX_SAMPLE_STEPS * TRACK_STEP:g} from the "
                                "start's (outside any workspace the continuation follows)")
    Q = np.repeat(start[None, :], N, axis=0)
    moving = np.ones(N, dtype=bool)
    for step in range(int(counts.max(initial=0))):
        index = np.nonzero(moving & (counts > step))[0]
        if not index.size:
            break
        new, reasons = _step(structure, Q[index], change[index] / counts[index, None])
        good = np.array([r is None for r in reasons])
        Q[index[good]] = new[good]
        moving[index[~good]] = False
    Q[np.ix_(moving, a)] = actuated[moving]  # exact, not the sum of the steps
    for k in np.nonzero(~moving)[0]:
        q = (Q[k - 1] if k > 0 else start)[None, :].copy()
        change = _changes(structure, actuated[k][None, :], q[:, a])
        steps = int(_counts(change)[0])
        if steps > MAX_SAMPLE_STEPS:
            raise Lost(int(k), f"the actuated coordinates move more than {MAX_SAMPLE_STEPS * TRACK_STEP:g} from the "
                               "sample before")
        for _ in range(steps):
            q, reasons = _step(structure, q, change / steps)
            if reasons[0] is not None:
                raise Lost(int(k), reasons[0])
        q[0, a] = actuated[k]
        Q[k] = q[0]
    return Q


class InverseDynamics:
    """tau_a = S^T tau_tree(q, qd, qdd) over rows on the loops (module docstring); call with (rows, S)."""

    def __init__(self, structure: LoopStructure):
        spec = structure.spec
        values = {s: v for s, v in structure.values.items() if s not in set(spec.coordinates)}
        program = dynamics_program(spec, values, ("tau",), prefix="cid")
        self.kernel = compile_program(program, ["tau"], (*spec.coordinates, *velocity_symbols(spec),
                                                         *acceleration_symbols(spec)), values)

    def __call__(self, rows: np.ndarray, S: np.ndarray) -> np.ndarray:
        tree = self.kernel(np.atleast_2d(rows))["tau"][:, :, 0]
        return np.einsum("knm,kn->km", S, tree)
