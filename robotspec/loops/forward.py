"""Simulating a closed chain: its equations of motion in the actuated coordinates, integrated by RK4.

The state is (q_a, qd_a). At each evaluation the passive coordinates are solved from the actuated
ones by Gauss-Newton over them from the previous values (robotspec.loops.assembly.close: the
chain stays in its assembly mode while the steps are small) — projection onto h(q) = 0 rather
than Baumgarte's stabilisation, so the loops close to 1e-12 at every step and, with qd = S qd_a
(robotspec.loops.dynamics.passive_map), J qd = 0 exactly. The accelerations are

    D_a qdd_a = tau_a - S^T (D s + b),   D_a = S^T D S,   s_p = -J_p^{-1} gamma,

the projection of robotspec.loops.dynamics, with D and the bias b = C qd + g of the tree from its
compiled recursions (robotspec.dynamics.programs.dynamics_program: one kernel of q, qd that also
gives V(q), robotspec.dynamics.forward.potential_program), so that massless intermediate links
(a Stewart-Gough platform's legs) leave D singular but D_a regular. The energy
E = 1/2 qd^T D qd + V is booked at every step; with no torque and no damping it is conserved,
which measures the integration error. The summary reports the largest closure residual |h|_inf
and the largest |J qd|_inf over the run.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from robotspec.compile.numeric import Kernel, compile_program
from robotspec.compile.straightline import Program
from robotspec.dynamics.forward import potential_program
from robotspec.dynamics.joint_frames import velocity_symbols
from robotspec.dynamics.programs import dynamics_program
from robotspec.loops.assembly import close
from robotspec.loops.check import LoopStructure
from robotspec.loops.dynamics import passive_map
from robotspec.spec.errors import RobotspecError

MAX_STEPS = 10_000_000
"""A run of more steps than this is refused (the work a command line can ask for stays bounded)."""


@dataclass(frozen=True)
class ClosedRun:
    """Every step's time, every coordinate q (n), the actuated rates qd_a (m), the tau_a applied, the energy
    E, and the largest |h|_inf and |J qd|_inf over the run."""

    structure: LoopStructure
    dt: float
    t: np.ndarray
    q: np.ndarray
    qd_a: np.ndarray
    tau_a: np.ndarray
    energy: np.ndarray
    closure: float
    velocity_closure: float

    @property
    def drift(self) -> float:
        """max |E(t) - E(0)| over the run."""
        return float(np.max(np.abs(self.energy - self.energy[0]), initial=0.0))


def tree_kernel(structure: LoopStructure) -> Kernel:
    """One kernel of (q, qd) -> D ('M'), b = C qd + g ('bias') and V ('V') of the tree, every parameter a number."""
    spec = structure.spec
    values = {s: v for s, v in structure.values.items() if s not in set(spec.coordinates)}
    program = dynamics_program(spec, values, ("M", "bias"), prefix="cfd")
    potential = potential_program(spec, values)
    merged = Program(program.assignments + potential.assignments, {**program.outputs, **potential.outputs})
    return compile_program(merged, ["M", "bias", "V"], (*spec.coordinates, *velocity_symbols(spec)), values)


class ClosedModel:
    """The closed chain's equations of motion in its actuated coordinates (module docstring)."""

    def __init__(self, structure: LoopStructure):
        if structure.kernel.gamma_kernel is None:
            raise RobotspecError("closed-chain simulation needs the loop kernel with gamma (check_loops(..., True))")
        self.structure = structure
        self.kernel = tree_kernel(structure)
        equations = structure.kernel.equations
        self.actuated, self.passive = list(equations.actuated), list(equations.passive)
        self.n = structure.spec.n

    def assemble(self, q_guess: np.ndarray, q_a: np.ndarray) -> np.ndarray:
        """Every coordinate with the actuated ones ``q_a``: the passive ones closed from ``q_guess``'s."""
        q = q_guess.copy()
        q[self.actuated] = q_a
        closure = close(self.structure.kernel, q, self.passive)
        if not closure.closed:
            raise RobotspecError(f"the loops do not close at {', '.join(f'{x:.6g}' for x in q_a)} (|h| = "
                                 f"{closure.residual:.2e}): the motion left the workspace or crossed a direct singularity")
        return closure.q

    def evaluate(self, q: np.ndarray, qd_a: np.ndarray, tau_a: np.ndarray):
        """(qdd_a, qd (every coordinate), E) at the assembled q."""
        S, J = passive_map(self.structure, q)
        qd = S @ qd_a
        s = np.zeros(self.n)
        if self.passive:
            gamma = self.structure.kernel.gamma(q, qd)[list(self.structure.rows)]
            s[self.passive] = -np.linalg.solve(J[:, self.passive], gamma)
        out = self.kernel(np.concatenate([q, qd])[None, :])
        D, bias, V = out["M"][0], out["bias"][0, :, 0], float(out["V"][0, 0, 0])
        D_a = S.T @ D @ S
        qdd_a = np.linalg.solve(D_a, tau_a - S.T @ (D @ s + bias))
        return qdd_a, qd, 0.5 * qd @ D @ qd + V

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """g_a = S^T g at q (the torque that holds the chain still)."""
        S, _ = passive_map(self.structure, q)
        out = self.kernel(np.concatenate([q, np.zeros(self.n)])[None, :])
        return S.T @ out["bias"][0, :, 0]


def simulate_closed(model: ClosedModel, q0: np.ndarray, qd_a0, duration: float, dt: float,
                    torque: Callable[[float, np.ndarray, np.ndarray], np.ndarray] | None = None) -> ClosedRun:
    """RK4 on (q_a, qd_a) from the assembled ``q0`` and actuated rates ``qd_a0`` (module docstring);
    ``torque(t, q, qd_a)`` gives tau_a (zero when None)."""
    if not (np.isfinite(duration) and np.isfinite(dt)) or dt <= 0 or duration <= 0:
        raise RobotspecError(f"--duration {duration} and --dt {dt}: expected positive finite seconds")
    steps = int(round(duration / dt))
    if steps > MAX_STEPS:
        raise RobotspecError(f"--duration / --dt = {steps} steps; expected at most {MAX_STEPS}")
    structure = model.structure
    m = len(model.actuated)
    zero = np.zeros(m)
    push = torque or (lambda t, q, qd_a: zero)
    q = model.assemble(np.asarray(q0, dtype=float), np.asarray(q0, dtype=float)[model.actuated])
    qd_a = np.asarray(qd_a0, dtype=float)
    times, Q, rates, taus, energies = [], [], [], [], []
    closure = velocity = 0.0

    def derivative(t, q_guess, q_a, v):
        q_here = model.assemble(q_guess, q_a)
        tau = push(t, q_here, v)
        a, qd, E = model.evaluate(q_here, v, tau)
        return q_here, a, qd, E, tau

    for k in range(steps + 1):
        t = k * dt
        q, a1, qd, E, tau = derivative(t, q, q[model.actuated], qd_a)
        closure = max(closure, float(np.max(np.abs(structure.kernel.residual(q)), initial=0.0)))
        J = structure.kernel.jacobian(q)[list(structure.rows)]
        velocity = max(velocity, float(np.max(np.abs(J @ qd), initial=0.0)))
        times.append(t)
        Q.append(q)
        rates.append(qd_a)
        taus.append(tau)
        energies.append(E)
        if k == steps:
            break
        q_a = q[model.actuated]
        _, a2, *_ = derivative(t + dt / 2, q, q_a + dt / 2 * qd_a, qd_a + dt / 2 * a1)
        _, a3, *_ = derivative(t + dt / 2, q, q_a + dt / 2 * (qd_a + dt / 2 * a1), qd_a + dt / 2 * a2)
        _, a4, *_ = derivative(t + dt, q, q_a + dt * (qd_a + dt / 2 * a2), qd_a + dt * a3)
        q_next = q.copy()
        q_next[model.actuated] = q_a + dt * qd_a + dt * dt / 6 * (a1 + a2 + a3)
        qd_a = qd_a + dt / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
        q = q_next
    return ClosedRun(structure, dt, np.array(times), np.array(Q), np.array(rates), np.array(taus),
                     np.array(energies), closure, velocity)
