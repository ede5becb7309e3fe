"""Equations of motion of a closed chain in its actuated coordinates, and the loop forces.

The tree (every coordinate free) has D qdd + C qd + g = tau + J^T lambda, with J the
independent rows of dh/dq (robotspec.loops.check) and lambda the loop joints' reactions.
Along the chain's motions J qd = 0: qd = S qd_a with S = [I; -J_p^{-1} J_a] (actuated rows
first, in the spec's coordinate order), and qdd = S qdd_a + s with s_a = 0,
s_p = -J_p^{-1} gamma (gamma = (d/dq (J qd)) qd, robotspec.loops.constraints). Projecting
the tree's equations by S^T (S^T J^T = 0 removes lambda) gives

    D_a qdd_a + c_a + g_a = tau_a,   D_a = S^T D S,  c_a = S^T (D s + C qd),  g_a = S^T g,

tau_a = S^T tau_tree with tau_tree = D qdd + C qd + g from the tree's recursions
(robotspec.dynamics.numeric), and the passive rows give the loop forces:
J_p^T lambda = tau_tree_p, so tau_a = tau_tree_a - J_a^T lambda. With h = p_A - p_B, the
position entries of lambda are the force (world frame) the loop joint applies to link A at
its origin, minus that on link B.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robotspec.compile.pointwise import cleaned
from robotspec.dynamics.numeric import numeric_dynamics
from robotspec.loops.assembly import close_all
from robotspec.loops.check import LoopStructure, named_configurations
from robotspec.spec.errors import RobotspecError


@dataclass(frozen=True)
class ClosedDynamics:
    """The projected equations at one assembled configuration ``q`` (every coordinate).

    ``qd``/``qdd`` are every coordinate's rates (S qd_a, S qdd_a + s); ``tau`` (tau_a) and
    ``forces`` (lambda, one per independent loop equation) are None without accelerations.
    """

    structure: LoopStructure
    q: np.ndarray
    S: np.ndarray
    D: np.ndarray
    c: np.ndarray
    g: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray | None
    tau: np.ndarray | None
    forces: np.ndarray | None
    tree_tau: np.ndarray | None


def passive_map(structure: LoopStructure, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(S, J): qd = S qd_a along the loops (n x m), and the independent rows of J = dh/dq at q."""
    kernel = structure.kernel
    equations = kernel.equations
    J = kernel.jacobian(q)[list(structure.rows)]
    a, p = list(equations.actuated), list(equations.passive)
    Jp = J[:, p]
    if p and np.linalg.cond(Jp) > 1e12:
        raise RobotspecError("the configuration is a direct (parallel) singularity: J_p is singular there, "
                             "the actuated coordinates do not fix the passive ones")
    S = np.zeros((structure.spec.n, len(a)))
    S[a] = np.eye(len(a))
    if p:
        S[p] = -np.linalg.solve(Jp, J[:, a])
    return S, J


def loop_rates(structure: LoopStructure, q: np.ndarray, qd_a) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(S, J, qd, s) at the assembled q: qd = S qd_a and s with qdd = S qdd_a + s (s_a = 0,
    s_p = -J_p^{-1} gamma(q, qd); module docstring)."""
    kernel = structure.kernel
    if kernel.gamma_kernel is None:
        raise RobotspecError("closed-chain rates need the loop kernel with gamma (check_loops(..., True))")
    p = list(kernel.equations.passive)
    S, J = passive_map(structure, q)
    qd = S @ np.asarray(qd_a, dtype=float)
    s = np.zeros(structure.spec.n)
    if p:
        s[p] = -np.linalg.solve(J[:, p], kernel.gamma(q, qd)[list(structure.rows)])
    return S, J, qd, s


WALK_STEP = 0.15
"""random_states moves the actuated coordinates by normal(0, WALK_STEP) per step of its walks."""
WALK_STEPS = 12
WALK_JUMP = 0.5
"""random_states refuses a step whose closure lands farther than WALK_JUMP times the step from the first-order
prediction q + S dq_a (a jump into another assembly mode across a singularity)."""
SAMPLE_CONDITION = 1e6
"""random_states refuses a step to where cond(J_p) exceeds this (near a direct singularity)."""


def mode_start(structure: LoopStructure) -> tuple[str, np.ndarray]:
    """(name, q): the first of the spec's configurations whose passive coordinates close the loops by
    Gauss-Newton from it (its actuated values kept), else ('the generic assembly', structure.generic): the
    assembly mode random_states samples."""
    kernel = structure.kernel
    named = named_configurations(structure.spec, structure.values)
    if named:
        for name, closure in zip(structure.spec.configurations, close_all(kernel, np.array(named),
                                                                          kernel.equations.passive)):
            if closure.closed and kernel.assembled(closure.q):
                return name, closure.q
    return "the generic assembly", structure.generic


def random_states(structure: LoopStructure, count: int, rng: np.random.Generator,
                  start: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(rows (N, 3n) of [q, qd, qdd] on the loops, S (N, n, m)): ``count`` assembled states in the assembly mode
    of ``start`` (default the first of the spec's configurations that closes, else the generic assembly).

    ``count`` random walks from ``start``, WALK_STEPS steps each: the actuated coordinates move by
    normal(0, WALK_STEP), the passive ones are closed by Gauss-Newton from the walk's last assembly
    (robotspec.loops.assembly.close_all) from the first-order prediction q + S dq_a of the walk's last assembly; a
    step that does not close, comes near a direct singularity (cond J_p > SAMPLE_CONDITION) or jumps from the
    prediction (WALK_JUMP) is not taken, so each walk stays in start's mode. Then qd_a, qdd_a uniform in [-1, 1],
    qd = S qd_a and qdd = S qdd_a + s."""
    kernel = structure.kernel
    n = structure.spec.n
    a, p, rows_kept = list(kernel.equations.actuated), list(kernel.equations.passive), list(structure.rows)
    if start is None:
        start = mode_start(structure)[1]

    def regular(q):
        return not p or np.linalg.cond(kernel.jacobian(q)[np.ix_(rows_kept, p)]) <= SAMPLE_CONDITION

    walkers = np.repeat(np.asarray(start, dtype=float)[None, :], count, axis=0)
    for _ in range(WALK_STEPS):
        steps = rng.normal(0, WALK_STEP, (count, len(a)))
        J = kernel.kernel(walkers)["J"][:, rows_kept]
        predicted = walkers.copy()
        predicted[:, a] += steps
        if p:
            predicted[:, p] -= np.linalg.solve(J[:, :, p], np.einsum("kra,ka->kr", J[:, :, a], steps)[..., None])[..., 0]
        for k, closure in enumerate(close_all(kernel, predicted, p)):
            moved = np.max(np.abs(closure.q - predicted[k]), initial=0.0)
            if (closure.closed and kernel.assembled(closure.q) and regular(closure.q)
                    and moved <= WALK_JUMP * np.max(np.abs(steps[k]))):
                walkers[k] = closure.q
    rows, maps = np.empty((count, 3 * n)), np.empty((count, n, len(a)))
    for k, q in enumerate(walkers):
        qd_a, qdd_a = rng.uniform(-1, 1, len(a)), rng.uniform(-1, 1, len(a))
        S, _, qd, s = loop_rates(structure, q, qd_a)
        rows[k], maps[k] = np.concatenate([q, qd, S @ qdd_a + s]), S
    return rows, maps


def closed_dynamics(structure: LoopStructure, q: np.ndarray, qd_a=None, qdd_a=None) -> ClosedDynamics:
    """The equations of motion in the actuated coordinates at the assembled ``q`` (module docstring)."""
    spec = structure.spec
    equations = structure.kernel.equations
    p = list(equations.passive)
    S, J, qd, s = loop_rates(structure, q, np.zeros(len(equations.actuated)) if qd_a is None else qd_a)
    qdd = None if qdd_a is None else S @ np.asarray(qdd_a, dtype=float) + s
    coordinates = spec.coordinates
    at = dict(zip(coordinates, q.tolist()))
    rates = dict(zip(coordinates, qd.tolist()))
    accelerations = dict(zip(coordinates, (qdd if qdd is not None else s).tolist()))
    tree = numeric_dynamics(spec, structure.values, at, rates, accelerations)
    D = S.T @ tree.D @ S
    c = S.T @ (tree.D @ s + tree.C @ qd)
    g = S.T @ tree.gravity
    tau = forces = tree_tau = None
    if qdd is not None:
        tree_tau = tree.tau
        tau = S.T @ tree_tau
        forces = np.linalg.solve(J[:, p].T, tree_tau[p]) if p else np.zeros(0)
    return ClosedDynamics(structure, q, cleaned(S), cleaned(D), cleaned(c), cleaned(g), qd, qdd,
                          None if tau is None else cleaned(tau), None if forces is None else cleaned(forces), tree_tau)
