"""Exciting trajectories for identification: periodic Fourier series (Swevers et al.).

Swevers, Ganseman, Tukel, De Schutter & Van Brussel, "Optimal robot excitation
and identification", IEEE Trans. Robotics and Automation 13(5), 1997, eq. 7:
each coordinate follows a finite Fourier series of base pulsation w = 2 pi / T,

    q_j(t)   = q0_j + sum_l a_jl / (w l) sin(w l t) - b_jl / (w l) cos(w l t)
    qd_j(t)  = sum_l a_jl cos(w l t) + b_jl sin(w l t)
    qdd_j(t) = sum_l -a_jl w l sin(w l t) + b_jl w l cos(w l t)      (l = 1 .. L)

periodic, so that the data can be averaged over periods and the velocities and
accelerations are known exactly. Each candidate's oscillation is centred in the
joint's position range and scaled down (never up) until it stays within 90 % of
the half-range and within the velocity and acceleration limits. The criterion
is the condition number of the base regressor Yb stacked over one period's
samples; it is minimized by a seeded random search (``candidates`` draws) then
a shrinking random-perturbation descent (``iterations`` steps). The first random
draw is reported beside it (a random trajectory, for comparison).

A closed chain's series drives its actuated coordinates only (``path``, :class:`ActuatedPath`): the limits
are the actuated ones' (centred on the start of the assembly mode), the caller's ``path.rows`` solves the
passive coordinates along each candidate (None when the chain cannot follow it in the start's assembly
mode: out of the workspace, near a direct singularity or a passive joint past its limits), and a candidate
it cannot follow is shrunk (SHRINK, up to SHRINKS times) before it is given up; Yb is then the closed
chain's, m rows per sample (robotspec.identify.closed).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from robotspec.spec.errors import RobotspecError
from robotspec.spec.configuration import coordinate_limits
from robotspec.spec.expr import as_sympy
from robotspec.spec.loader import RobotSpec
from robotspec.spec.output import write_file
from robotspec.identify.data import sample_columns
from robotspec.identify.fit import condition_number

DEFAULT_RANGE = {"revolute": (-math.pi, math.pi), "prismatic": (-0.5, 0.5)}


@dataclass(frozen=True)
class Limits:
    """Per coordinate: position range [low, high], velocity and acceleration bounds (absolute values)."""

    low: np.ndarray
    high: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray


@dataclass(frozen=True)
class Trajectory:
    """Samples of one period of a Fourier trajectory and its coefficients (n x L) and offsets."""

    time: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    a: np.ndarray
    b: np.ndarray
    q0: np.ndarray
    period: float
    condition: float

    def rows(self) -> np.ndarray:
        return np.hstack([self.q, self.qd, self.qdd])


@dataclass(frozen=True)
class ActuatedPath:
    """A closed chain's trajectories (module docstring): ``rows(q_a, qd_a, qdd_a)`` (each (N, m)) -> the rows
    [q, qd, qdd] of every coordinate (N, 3n), or None when the chain cannot follow them; ``mode`` names the
    assembly mode they stay in."""

    rows: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray | None]
    mode: str


SHRINK = 0.6
SHRINKS = 6


@dataclass(frozen=True)
class Excitation:
    """The optimized trajectory and the random one it started from."""

    optimized: Trajectory
    random: Trajectory
    harmonics: int
    evaluations: int


MAX_HARMONICS = 100
MAX_EVALUATIONS = 1_000_000
"""Bounds on the work the command line can ask of :func:`excite`: each of its candidates and
iterations evaluates Yb at every sample (a million evaluations of a 6-axis arm's Yb take
some seconds)."""
PERIODS = (1e-3, 1e6)
"""The trajectory's period T, seconds: finite, and not so short that its rates overflow."""


def joint_limits(spec: RobotSpec, values, velocity: float, acceleration: float) -> Limits:
    """The spec's position limits (``coordinate_limits``; default +-pi rad, +-0.5 m) of each coordinate,
    and its speed bound: the lowest ``velocity_limit`` of the links whose joint variable it is when
    lower than ``velocity``, else ``velocity``."""
    low, high, speeds = [], [], []
    for q, joints, limits in zip(spec.coordinates, spec.coordinate_joints, coordinate_limits(spec, values)):
        link = next(iter(joints), None) or next((link for link in spec.links if link.joint_value.has(q)), None)
        lo, hi = limits if limits is not None else DEFAULT_RANGE[link.joint if link is not None else "revolute"]
        low.append(lo)
        high.append(hi)
        speed = velocity
        for joint in joints:
            if joint.velocity_limit is None:
                continue
            bound = joint.velocity_limit.subs(values)
            if not bound.is_number:
                raise RobotspecError(f"the velocity limit of {q.name} needs numbers; give its parameters with --set")
            speed = min(speed, float(bound)) if float(bound) > 0 else speed
        speeds.append(speed)
    if not (0 < velocity < math.inf and 0 < acceleration < math.inf):
        raise RobotspecError(f"--qd-max and --qdd-max must be finite and > 0 (got {velocity:g}, {acceleration:g})")
    return Limits(np.array(low), np.array(high), np.array(speeds), np.full(spec.n, acceleration))


def fourier(a: np.ndarray, b: np.ndarray, q0: np.ndarray, period: float, time: np.ndarray):
    """(q, qd, qdd) at ``time`` (N,), each (N, n), of Swevers' series (module docstring)."""
    w = 2 * math.pi / period
    L = a.shape[1]
    l = np.arange(1, L + 1)
    phase = w * np.outer(time, l)  # (N, L)
    s, c = np.sin(phase), np.cos(phase)
    q = q0 + (s @ (a / (w * l)).T) - (c @ (b / (w * l)).T)
    qd = c @ a.T + s @ b.T
    qdd = -(s @ (a * w * l).T) + c @ (b * w * l).T
    return q, qd, qdd


def _feasible(a, b, limits: Limits, period, time):
    """Centre each joint's oscillation in its range and scale it into the limits."""
    oscillation, qd, qdd = fourier(a, b, np.zeros(len(a)), period, time)
    half = 0.9 * (limits.high - limits.low) / 2
    spread = (oscillation.max(axis=0) - oscillation.min(axis=0)) / 2
    with np.errstate(divide="ignore"):
        factor = np.minimum.reduce([np.ones(len(a)), half / spread,
                                    limits.velocity / np.abs(qd).max(axis=0),
                                    limits.acceleration / np.abs(qdd).max(axis=0)])
    factor = np.where(np.isfinite(factor), factor, 1.0)
    a, b = a * factor[:, None], b * factor[:, None]
    middle = (oscillation.max(axis=0) + oscillation.min(axis=0)) / 2 * factor
    q0 = (limits.high + limits.low) / 2 - middle
    return a, b, q0


def excite(result, values, limits: Limits, period: float = 10.0, harmonics: int = 5, samples: int = 100,
           candidates: int = 20, iterations: int = 80, seed: int = 0, path: ActuatedPath | None = None) -> Excitation:
    """A Fourier trajectory with a small condition number of the stacked Yb (module docstring); ``limits`` of
    the series' coordinates (a closed chain's actuated ones, with ``path``)."""
    if not PERIODS[0] <= period <= PERIODS[1] or harmonics < 1 or samples < 2:
        raise RobotspecError(f"--period must be within [{PERIODS[0]:g}, {PERIODS[1]:g}] s (got {period:g}), "
                             "--harmonics >= 1 and --samples >= 2")
    if harmonics > MAX_HARMONICS or not 0 <= iterations or samples * (iterations + candidates) > MAX_EVALUATIONS:
        raise RobotspecError(f"--harmonics at most {MAX_HARMONICS}, and --samples times (--iterations + "
                             f"{candidates}) at most {MAX_EVALUATIONS:,} evaluations of the regressor "
                             f"(got {harmonics}; {samples} x {iterations + candidates})")
    n = result.equations
    if samples * n <= len(result.base):
        raise RobotspecError(f"--samples {samples} gives {samples * n} equations for {len(result.base)} base "
                             "parameters; expected more samples")
    kernel = result.kernel(values, ("Yb",))
    rng = np.random.default_rng(seed)
    time = np.arange(samples) * period / samples

    def evaluate(a, b):
        a, b, q0 = _feasible(a, b, limits, period, time)
        rows = np.hstack(fourier(a, b, q0, period, time))
        if path is not None:
            for attempt in range(SHRINKS + 1):
                tracked = path.rows(*np.split(rows, 3, axis=1))
                if tracked is not None or attempt == SHRINKS:
                    break
                a, b, q0 = _feasible(a * SHRINK, b * SHRINK, limits, period, time)
                rows = np.hstack(fourier(a, b, q0, period, time))
            if tracked is None:
                return Trajectory(time, *np.split(np.full(rows.shape, np.nan), 3, axis=1), a, b, q0, period, math.inf)
            rows = tracked
        W = kernel(rows)["Yb"].reshape(samples * n, -1)
        return Trajectory(time, *np.split(rows, 3, axis=1), a, b, q0, period, condition_number(W))

    draws = [evaluate(*rng.normal(size=(2, n, harmonics))) for _ in range(max(candidates, 1))]
    first = draws[0]
    best = min(draws, key=lambda t: t.condition)
    if not math.isfinite(best.condition) and path is not None:
        raise RobotspecError(f"excite: none of {len(draws)} random trajectories, each shrunk {SHRINKS} times by "
                             f"{SHRINK}, stays in the assembly mode of {path.mode} (within the workspace, the "
                             "limits and away from direct singularities); expected a start away from them")
    step = 0.3
    for _ in range(iterations):
        scale = np.maximum(np.abs(best.a).max(), np.abs(best.b).max()) or 1.0
        trial = evaluate(best.a + step * scale * rng.normal(size=best.a.shape),
                         best.b + step * scale * rng.normal(size=best.b.shape))
        if trial.condition < best.condition:
            best = trial
        else:
            step = max(step * 0.95, 0.01)
    return Excitation(best, first, harmonics, len(draws) + iterations)


def spec_beta(result, values) -> np.ndarray:
    """beta at the spec's values (``values`` for its parameters); an error names those without one."""
    beta = [as_sympy(p.value).xreplace(values) for p in result.standard]
    missing = sorted({s.name for b in beta for s in b.free_symbols})
    if missing:
        raise RobotspecError(f"simulating needs a value for every parameter; without one: {', '.join(missing)} "
                             "(give them with --set NAME=VALUE)")
    return np.array([float(b) for b in beta])


def simulate(result, values, rows: np.ndarray, noise: float, seed: int = 0, dynamics=None) -> np.ndarray:
    """tau = Y beta at the spec's beta (+ Gaussian noise of standard deviation ``noise``) at ``rows``, (N, n);
    ``dynamics(rows)`` gives the torques instead where given (a closed chain's inverse dynamics)."""
    tau = result.kernel(values, ("Y",))(rows)["Y"] @ spec_beta(result, values) if dynamics is None else dynamics(rows)
    if noise > 0:
        tau = tau + np.random.default_rng(seed).normal(scale=noise, size=tau.shape)
    return tau


def write_csv(path: str, spec: RobotSpec, trajectory: Trajectory, tau: np.ndarray | None,
              torques: list[str] | None = None) -> None:
    """DATA.csv: t, q1.., q1_dot.., q1_ddot.., tau_q1.. (tau blank without ``tau``), numbers in repr form;
    ``torques`` names the coordinates with a torque column (default all; a closed chain's actuated ones)."""
    q, qd, qdd, names = sample_columns(spec)
    names = names if torques is None else sample_columns(spec, torques)[3]
    lines = [",".join(["t", *q, *qd, *qdd, *names])]
    for k, t in enumerate(trajectory.time):
        cells = [t, *trajectory.q[k], *trajectory.qd[k], *trajectory.qdd[k]]
        text = [repr(float(x)) for x in cells]
        text += [repr(float(x)) for x in tau[k]] if tau is not None else [""] * len(names)
        lines.append(",".join(text))
    write_file(path, "\n".join(lines) + "\n")
