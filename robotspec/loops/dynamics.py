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
from robotspec.loops.check import LoopStructure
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


def closed_dynamics(structure: LoopStructure, q: np.ndarray, qd_a=None, qdd_a=None) -> ClosedDynamics:
    """The equations of motion in the actuated coordinates at the assembled ``q`` (module docstring)."""
    spec = structure.spec
    kernel = structure.kernel
    if kernel.gamma_kernel is None:
        raise RobotspecError("closed-chain dynamics needs the loop kernel with gamma (check_loops(..., True))")
    equations = kernel.equations
    a, p = list(equations.actuated), list(equations.passive)
    m = len(a)
    S, J = passive_map(structure, q)
    qd_a = np.zeros(m) if qd_a is None else np.asarray(qd_a, dtype=float)
    qd = S @ qd_a
    s = np.zeros(spec.n)
    if p:
        s[p] = -np.linalg.solve(J[:, p], kernel.gamma(q, qd)[list(structure.rows)])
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
