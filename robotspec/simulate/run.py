"""Integrating D(q) qdd + C qd + g + damping + friction + springs = tau from a state, step by step.

Integrators (h = dt):

- ``rk4``: the classical Runge-Kutta method of order 4 on (q, qd) and on the two work
  integrals; its energy error is O(h^4) per unit time and grows with time (not symplectic).
- ``semi-implicit``: symplectic Euler, the variational integrator of the rectangle-rule discrete
  Lagrangian L_d(q0, q1) = h L(q0, (q1 - q0)/h) (Marsden & West sec. 2.5): the velocity
  implicit, D(q0) v = p0 + h (dL/dq + F)(q0, v), then q1 = q0 + h v and p1 = D(q0) v; solved by
  the same iteration as the variational step (D(q0) is the Jacobian's leading term). Order 1;
  symplectic, so its energy error oscillates with an O(h) amplitude instead of growing (the
  explicit velocity form qd+ = qd + h qdd(q, qd), q+ = q + h qd+ is not symplectic for a
  configuration-dependent D, and its energy drifts).
- ``variational``: the midpoint variational integrator (Marsden & West, "Discrete mechanics
  and variational integrators", Acta Numerica 2001, sec. 2 and 3.2.2): the discrete
  Lagrangian L_d(q0, q1) = h L((q0 + q1)/2, (q1 - q0)/h) of L = 1/2 v^T D(q) v - V(q), in
  position-momentum form with the forced discrete Euler-Lagrange equations
  p0 + D1 L_d(q0, q1) + f_d^- = 0 and p1 = D2 L_d(q0, q1) + f_d^+, f_d^+- = h/2 F(q_mid, v) for
  the non-conservative forces F = tau - damping - friction. The implicit equation for q1,
  r(q1) = p0 + h/2 (dL/dq + F)(q_mid, v) - D(q_mid) v = 0, is solved by Newton iterations with
  the Jacobian's leading term -D(q_mid)/h (the rest is O(h |qd|) relative, so each iteration
  gains that factor), to |dq1| <= NEWTON_TOLERANCE. Order 2; symplectic and momentum
  preserving, its energy error stays bounded.

Energy: E = T + V with T = 1/2 qd^T D qd and V gravity's and the springs' potential;
W_in = integral of tau . qd dt (the inputs' work), W_diss = integral of (damping + friction) . qd dt
(the work dissipated), so H = E - W_in + W_diss is conserved by the equations, and its
drift |H - H_0| / max(|E_0|, T_max) measures the integration's error. No contact model:
joint limits are not enforced; where a coordinate leaves its limits, the step is reported.

The loops below are the reference; robotspec.simulate.native_loop runs the same steps in C
(native_loop.c) when every kernel is compiled.
"""

from __future__ import annotations

import time as clock
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from robotspec.simulate import native_loop
from robotspec.simulate.inputs import TorqueInput
from robotspec.simulate.model import SimulationModel
from robotspec.spec.errors import RobotspecError

INTEGRATORS = ("rk4", "semi-implicit", "variational")
MAX_STEPS = 1_000_000
"""The most steps one simulation takes and records (a bound on the work and memory a command can ask for)."""
NEWTON_ITERATIONS = 50
NEWTON_TOLERANCE = 1e-12
"""The variational step's Newton iteration stops when |dq1| <= this times max(1, |q1|) (infinity norms)."""
PROGRESS_EVERY = 1000

Progress = Callable[[int, int], None]


@dataclass(frozen=True)
class LimitExit:
    """Where coordinate ``coordinate`` first left [lower, upper]: its step, time and value, and the bound passed."""

    coordinate: str
    step: int
    time: float
    value: float
    bound: float


@dataclass(frozen=True)
class SimulationResult:
    """A simulated motion: one row per step 0..N (step 0 is the start).

    ``t`` (N+1,); ``q``, ``qd``, ``qdd``, ``tau`` (N+1, n); ``kinetic``, ``potential``,
    ``work_in``, ``dissipated`` (N+1,). ``limit_exits`` holds the first exit of each coordinate
    that left its limits; ``largest_violation`` is (coordinate, amount beyond the limit) or None.
    """

    integrator: str
    dt: float
    torque: str
    native: bool
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    tau: np.ndarray
    kinetic: np.ndarray
    potential: np.ndarray
    work_in: np.ndarray
    dissipated: np.ndarray
    limit_exits: tuple[LimitExit, ...]
    largest_violation: tuple[str, float] | None
    wall_time: float

    @property
    def steps(self) -> int:
        return len(self.t) - 1

    @property
    def energy(self) -> np.ndarray:
        """E = T + V at every step."""
        return self.kinetic + self.potential

    @property
    def conserved(self) -> np.ndarray:
        """H = E - W_in + W_diss, constant along exact solutions."""
        return self.energy - self.work_in + self.dissipated

    @property
    def drift_scale(self) -> float:
        """max(|E_0|, T_max): what the drift is relative to (never 0: 1 J for a robot at rest at V = 0)."""
        scale = max(abs(float(self.energy[0])), float(np.max(self.kinetic)))
        return scale if scale > 0 else 1.0

    @property
    def drift(self) -> np.ndarray:
        """|H - H_0| / max(|E_0|, T_max) at every step."""
        return np.abs(self.conserved - self.conserved[0]) / self.drift_scale


def steps_for(duration: float, dt: float) -> int:
    """round(duration / dt), checked: positive, finite and at most MAX_STEPS."""
    if not (np.isfinite(dt) and dt > 0):
        raise RobotspecError(f"--dt {dt}: expected a positive number of seconds")
    if not (np.isfinite(duration) and duration > 0):
        raise RobotspecError(f"--duration {duration}: expected a positive number of seconds")
    steps = int(round(duration / dt))
    if steps < 1 or steps > MAX_STEPS:
        raise RobotspecError(f"--duration {duration:g} at --dt {dt:g} is {steps} steps; expected 1 to {MAX_STEPS}")
    return steps


class _Recorder:
    def __init__(self, steps: int, n: int, limits):
        self.t = np.zeros(steps + 1)
        self.q, self.qd, self.qdd, self.tau = (np.zeros((steps + 1, n)) for _ in range(4))
        self.kinetic, self.potential, self.work_in, self.dissipated = (np.zeros(steps + 1) for _ in range(4))
        self.limits = limits

    def put(self, k, t, q, qd, qdd, tau, D, V, work_in, dissipated):
        self.t[k], self.q[k], self.qd[k], self.qdd[k], self.tau[k] = t, q, qd, qdd, tau
        self.kinetic[k] = 0.5 * float(qd @ D @ qd)
        self.potential[k], self.work_in[k], self.dissipated[k] = V, work_in, dissipated

    def exits(self, names) -> tuple[tuple[LimitExit, ...], tuple[str, float] | None]:
        exits, largest = [], None
        for k, bounds in enumerate(self.limits):
            if bounds is None:
                continue
            lower, upper = bounds
            values = self.q[:, k]
            below, above = lower - values, values - upper
            beyond = np.maximum(below, above)
            outside = np.nonzero(beyond > 0)[0]
            if len(outside):
                step = int(outside[0])
                bound = lower if below[step] > 0 else upper
                exits.append(LimitExit(names[k], step, float(self.t[step]), float(values[step]), float(bound)))
                amount = float(np.max(beyond))
                if largest is None or amount > largest[1]:
                    largest = (names[k], amount)
        return tuple(exits), largest


def simulate(model: SimulationModel, q0, qd0, duration: float, dt: float, integrator: str = "rk4",
             torque: TorqueInput | None = None, limits=None, progress: Progress | None = None,
             compiled_loop: bool = True) -> SimulationResult:
    """Integrate from (q0, qd0) for ``duration`` seconds at ``dt`` (module docstring); in C
    (robotspec.simulate.native_loop) where it applies and ``compiled_loop``, else in Python."""
    if integrator not in INTEGRATORS:
        raise RobotspecError(f"--integrator '{integrator}' is not known; expected one of {', '.join(INTEGRATORS)}")
    spec, n = model.spec, model.n
    steps = steps_for(duration, dt)
    if torque is None:
        from robotspec.simulate.inputs import zero_input
        torque = zero_input(n)
    q, qd = np.array(q0, dtype=float), np.array(qd0, dtype=float)
    if q.shape != (n,) or qd.shape != (n,) or not (np.all(np.isfinite(q)) and np.all(np.isfinite(qd))):
        raise RobotspecError(f"the start state needs {n} finite coordinates and rates")
    record = _Recorder(steps, n, limits or [None] * n)
    model.set_scale(q)
    started = clock.perf_counter()
    if compiled_loop and native_loop.applies(model, torque, integrator):
        failed = native_loop.run(model, torque, integrator, q, qd, dt, steps, record, progress, _where,
                                 NEWTON_ITERATIONS, NEWTON_TOLERANCE)
        if failed is not None:
            diverged, step = failed
            raise newton_failure(integrator, diverged, _where(step, step * dt)())
    else:
        stepper = {"rk4": _rk4, "semi-implicit": _semi_implicit, "variational": _variational}[integrator]
        stepper(model, torque, q, qd, dt, steps, record, progress)
    wall = clock.perf_counter() - started
    exits, largest = record.exits(spec.coordinate_names)
    return SimulationResult(integrator, dt, torque.description, model.state.native, record.t, record.q, record.qd,
                            record.qdd, record.tau, record.kinetic, record.potential, record.work_in,
                            record.dissipated, exits, largest, wall)


def _where(k: int, t: float) -> Callable[[], str]:
    return lambda: f"at step {k} (t = {t:.6g} s)"


def _tick(progress, k, steps):
    if progress is not None and (k % PROGRESS_EVERY == 0 or k == steps):
        progress(k, steps)


def _forces(model: SimulationModel, torque: TorqueInput, k: int, t: float, q, qd):
    """(qdd, tau, D, V, input power tau.qd, dissipated power) at one state."""
    tau = np.asarray(torque.law(t, q, qd), dtype=float)
    qdd, D, V, dissipative = model.evaluate(q, qd, tau, _where(k, t))
    return qdd, tau, D, V, float(tau @ qd), float(dissipative @ qd)


def _rk4(model, torque, q, qd, h, steps, record, progress):
    work_in = dissipated = 0.0
    t = 0.0
    a1, tau, D, V, p1, l1 = _forces(model, torque, 0, t, q, qd)
    for k in range(steps):
        record.put(k, t, q, qd, a1, tau, D, V, work_in, dissipated)
        q2, v2 = q + 0.5 * h * qd, qd + 0.5 * h * a1
        a2, _, _, _, p2, l2 = _forces(model, torque, k, t + 0.5 * h, q2, v2)
        q3, v3 = q + 0.5 * h * v2, qd + 0.5 * h * a2
        a3, _, _, _, p3, l3 = _forces(model, torque, k, t + 0.5 * h, q3, v3)
        q4, v4 = q + h * v3, qd + h * a3
        a4, _, _, _, p4, l4 = _forces(model, torque, k, t + h, q4, v4)
        q = q + h / 6 * (qd + 2 * v2 + 2 * v3 + v4)
        qd = qd + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
        work_in += h / 6 * (p1 + 2 * p2 + 2 * p3 + p4)
        dissipated += h / 6 * (l1 + 2 * l2 + 2 * l3 + l4)
        t = (k + 1) * h
        a1, tau, D, V, p1, l1 = _forces(model, torque, k + 1, t, q, qd)
        _tick(progress, k + 1, steps)
    record.put(steps, t, q, qd, a1, tau, D, V, work_in, dissipated)


def _symplectic(model, torque, q, qd, h, steps, record, progress, advance):
    """The position-momentum loop of both symplectic methods: ``advance(k, t, q, qd, a, D, p)`` gives
    (q1, p1, work in, work dissipated) of one step; qd1 = D(q1)^-1 p1 (solved, not inverted)."""
    n = model.n
    work_in = dissipated = 0.0
    t = 0.0
    a, tau, D, V, _, _ = _forces(model, torque, 0, t, q, qd)
    p = D @ qd
    for k in range(steps):
        record.put(k, t, q, qd, a, tau, D, V, work_in, dissipated)
        q, p, supplied, lost = advance(k, t, q, qd, a, D, p)
        work_in += supplied
        dissipated += lost
        t = (k + 1) * h
        _, D, _, _ = model.evaluate(q, np.zeros(n), np.zeros(n), _where(k + 1, t))
        qd = np.linalg.solve(D, p)
        a, tau, D, V, _, _ = _forces(model, torque, k + 1, t, q, qd)
        _tick(progress, k + 1, steps)
    record.put(steps, t, q, qd, a, tau, D, V, work_in, dissipated)


def _iterate(correction, x, name: str, where):
    """x + dx until |dx| <= NEWTON_TOLERANCE max(1, |x|): ``correction(x)`` gives (dx, what it evaluated at x)."""
    for _ in range(NEWTON_ITERATIONS):
        dx, evaluated = correction(x)
        if not np.all(np.isfinite(dx)):
            raise newton_failure(name, True, where())
        if np.max(np.abs(dx)) <= NEWTON_TOLERANCE * max(1.0, float(np.max(np.abs(x)))):
            return x, evaluated
        x = x + dx
    raise newton_failure(name, False, where())


def newton_failure(name: str, diverged: bool, where: str) -> RobotspecError:
    """The error of an implicit step whose iteration diverged or did not converge."""
    if diverged:
        return RobotspecError(f"the {name} step {where} diverged; reduce --dt")
    return RobotspecError(f"the {name} step {where}: its Newton iteration did not converge in {NEWTON_ITERATIONS} "
                          "iterations; reduce --dt")


def _dissipated_force(lagrangian, n: int):
    """The damping and friction force in the Lagrangian kernel's output (zeros without any)."""
    part = lagrangian.offsets().get("dissipation")
    zeros = np.zeros(n)
    return (lambda out: out[part]) if part is not None else (lambda out: zeros)


def _semi_implicit(model, torque, q, qd, h, steps, record, progress):
    lagrangian = model.lagrangian
    slices = lagrangian.offsets()
    dissipated_force = _dissipated_force(lagrangian, model.n)

    def advance(k, t, q, qd, a, D, p):
        def correction(v):
            out = lagrangian(np.concatenate([q, v]))
            forcing, lost = np.asarray(torque.law(t, q, v), dtype=float), dissipated_force(out)
            return np.linalg.solve(D, p + h * (out[slices["dLdq"]] + forcing - lost)) - v, (forcing, lost)
        v, (forcing, lost) = _iterate(correction, qd + h * a, "semi-implicit", _where(k, t))
        return q + h * v, D @ v, h * float(forcing @ v), h * float(lost @ v)
    _symplectic(model, torque, q, qd, h, steps, record, progress, advance)


def _variational(model, torque, q, qd, h, steps, record, progress):
    lagrangian = model.lagrangian
    n = model.n
    slices = lagrangian.offsets()
    dissipated_force = _dissipated_force(lagrangian, n)

    def advance(k, t, q, qd, a, D, p):
        def correction(q1):
            mid, v = 0.5 * (q + q1), (q1 - q) / h
            out = lagrangian(np.concatenate([mid, v]))
            Dm = out[slices["M"]].reshape(n, n)
            forcing, lost = np.asarray(torque.law(t + 0.5 * h, mid, v), dtype=float), dissipated_force(out)
            impulse = 0.5 * h * (out[slices["dLdq"]] + forcing - lost)
            return h * np.linalg.solve(Dm, p + impulse - Dm @ v), (Dm @ v + impulse, forcing, lost)
        q1, (p1, forcing, lost) = _iterate(correction, q + h * qd + 0.5 * h * h * a, "variational", _where(k, t))
        return q1, p1, float(forcing @ (q1 - q)), float(lost @ (q1 - q))
    _symplectic(model, torque, q, qd, h, steps, record, progress, advance)
