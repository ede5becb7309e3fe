"""Sweeps: the configurations a robot moves through, and everything evaluated along them.

Pure computation, arrays in and arrays out (no rerun, rich or typer here;
robotspec.record writes the result). Three kinds of sweep build the
configurations q, an (N, n) array with one row per step:

- :func:`joint_sweep`: one coordinate from ``start`` to ``stop`` in N evenly
  spaced steps (both ends included: step 0 is ``start``, step N-1 ``stop``),
  the others held at ``at`` or at the spec's ``home`` configuration (zeros
  without one);
- :func:`path_sweep`: the straight joint-space path through named
  configurations, piecewise linear in the path parameter s (s = k at the k-th
  configuration), N steps evenly spaced in s;
- :func:`sample_sweep`: N seeded uniform random samples within the limits
  (a workspace cloud).

robotspec.compile.kinematics.compile_kinematics derives the frames H_0^i, the end effector and the
geometric Jacobian [J_v; J_omega] (Spong eq. 4.64) symbolically once, with the
parameters' values substituted, and compiles them into one vectorized kernel
(robotspec.compile.numeric). :func:`evaluate` runs it over the configurations and
adds the measures of the task Jacobian J_t (n or fewer rows of J, chosen by
robotspec.compile.kinematics.task_rows: x, y for a planar 2R, the angular rows for a spherical
wrist, all six for a 6-axis arm): Yoshikawa's manipulability
w = sqrt(det(J_t J_t^T)) (= |det J_t| when J_t is square), det J_t when it is
square, and its smallest singular value, all of which dip to zero at a
singular configuration. A compiled gravity kernel g(q) (robotspec.dynamics.lagrange,
through robotspec.compile.numeric) adds the gravity torques.
"""

from __future__ import annotations

import difflib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import sympy

from robotspec.spec.errors import RobotspecError
from robotspec.compile.kinematics import POINTWISE_LINKS, KinematicsKernel, number_text, number_value
from robotspec.compile.pointwise import known_values
from robotspec.compile.numeric import Kernel, compile_kernel
from robotspec.dynamics.numeric import NumericGravity, has_springs
from robotspec.spec.configuration import check_seed, coordinate_limits
from robotspec.spec.loader import RobotSpec

DEFAULT_STEPS = 101
BLOCK_ROWS = 16384
"""Configurations evaluated per pass of :func:`evaluate` (and per progress report)."""
MAX_CONFIGURATIONS = 1_000_000
"""The most configurations one sweep evaluates and records (--steps, --samples): a bound on the
work and memory a command line can ask for (a million steps of a 6-axis arm is about a minute
and a recording of some hundred megabytes)."""
LIMIT_TOLERANCE = 1e-9

Progress = Callable[[int, int], None]
"""progress(done, total): called as a long evaluation goes."""


@dataclass(frozen=True)
class Configurations:
    """The configurations a sweep visits, one row of ``q`` (N, n) per step.

    ``swept`` is the swept value at each step (the joint's value, or the path
    parameter s), named ``swept_name``; None for random samples.
    ``description`` is the sweep in canonical words and numbers: it names the
    recording and derives its id.
    """

    kind: str
    q: np.ndarray
    swept_name: str | None
    swept: np.ndarray | None
    description: tuple[tuple[str, str], ...]
    series: tuple[tuple[str, np.ndarray], ...] = ()
    """Further values per step to plot (a --line sweep: the ik branch followed)."""
    events: tuple = ()
    """A --line sweep's events (robotspec.ik.line.LinePath.events): where it crosses a
    singularity or leaves the workspace."""

    @property
    def steps(self) -> int:
        return len(self.q)


def _coordinate_index(spec: RobotSpec, name: str) -> int:
    names = spec.coordinate_names
    if name not in names:
        close = difflib.get_close_matches(name, names, n=2)
        hint = f" (did you mean {' or '.join(close)}?)" if close else ""
        raise RobotspecError(f"--joint '{name}' is not a joint coordinate of {spec.name}{hint}; "
                             f"expected one of {', '.join(names)}")
    return names.index(name)


def _is_prismatic(spec: RobotSpec, index: int) -> bool:
    """A length, not an angle: the coordinate moves a prismatic joint and is no revolute joint's variable
    (moving-origin's q1 turns link 1 and enters the slide ``q3 - q1``: an angle)."""
    coordinate = spec.coordinates[index]
    if any(link.joint != "prismatic" for link in spec.coordinate_joints[index]):
        return False
    return any(link.joint == "prismatic" and coordinate in link.joint_value.free_symbols for link in spec.links)


def coordinate_ranges(spec: RobotSpec, values: Mapping) -> list[tuple[float, float] | None]:
    """The range a sweep covers by default: the limits, else [-pi, pi] for an angle, else None."""
    return [limits if limits is not None else (None if _is_prismatic(spec, k) else (-np.pi, np.pi))
            for k, limits in enumerate(coordinate_limits(spec, values))]


def home(spec: RobotSpec, values: Mapping) -> np.ndarray:
    """The spec's ``home`` configuration, or zeros without one."""
    if "home" not in spec.configurations:
        return np.zeros(spec.n)
    return np.array([number_value(v, values, "configuration 'home'") for v in spec.configurations["home"]])


def _check_steps(steps: int, what: str = "--steps") -> None:
    if steps < 2:
        raise RobotspecError(f"{what} {steps}: a sweep needs at least 2 steps (they count both ends)")
    if steps > MAX_CONFIGURATIONS:
        raise RobotspecError(f"{what} {steps}: at most {MAX_CONFIGURATIONS:,} steps in one sweep; split it into "
                             "several recordings")


def joint_sweep(spec: RobotSpec, values: Mapping, joint: str, start=None, stop=None,
                steps: int = DEFAULT_STEPS, at: Mapping[sympy.Symbol, sympy.Expr] | None = None) -> Configurations:
    """Coordinate ``joint`` from ``start`` to ``stop`` (default: its range) in ``steps`` steps.

    ``start``, ``stop`` and the values of ``at`` are numbers or expressions in
    the parameters, evaluated with ``values``.
    """
    index = _coordinate_index(spec, joint)
    _check_steps(steps)
    default = coordinate_ranges(spec, values)[index]
    if (start is None or stop is None) and default is None:
        raise RobotspecError(f"--joint {joint}: prismatic with no limits in the spec; give --from and --to")
    start = default[0] if start is None else number_value(start, values, "--from")
    stop = default[1] if stop is None else number_value(stop, values, "--to")
    if at is None:
        base = home(spec, values)
    else:
        base = np.array([number_value(at[c], values, f"--at {c.name}") for c in spec.coordinates])
    q = np.tile(base, (steps, 1))
    q[:, index] = np.linspace(start, stop, steps)
    description = (("kind", "joint"), ("joint", joint), ("from", number_text(start)), ("to", number_text(stop)),
                   ("steps", str(steps)), ("at", ", ".join(number_text(v) for v in base)))
    return Configurations("joint", q, joint, q[:, index].copy(), description)


def _waypoints(spec: RobotSpec, values: Mapping, names: Sequence[str], option: str) -> list[tuple[str, np.ndarray]]:
    """(name, joint values) of each named configuration; an unknown name is an error naming ``option``."""
    known = list(spec.configurations)
    for name in names:
        if name not in spec.configurations:
            close = difflib.get_close_matches(name, known, n=2)
            hint = f" (did you mean {' or '.join(close)}?)" if close else ""
            listed = ", ".join(known) if known else "none: add a 'configurations:' mapping to the spec"
            raise RobotspecError(f"{option}: '{name}' is not a configuration of {spec.name}{hint}; it has {listed}")
    return [(name, np.array([number_value(v, values, f"configuration '{name}'") for v in spec.configurations[name]]))
            for name in names]


def path_sweep(spec: RobotSpec, values: Mapping, names: Sequence[str],
               steps: int = DEFAULT_STEPS) -> Configurations:
    """The straight joint-space path through the named configurations, in ``steps`` steps.

    q(s) = W_k + (s - k)(W_{k+1} - W_k) for k <= s <= k + 1, with s evenly
    spaced over [0, K - 1] for K configurations W_0..W_{K-1}.
    """
    named = _waypoints(spec, values, names, "--path")
    if len(names) < 2:
        raise RobotspecError(f"--path {','.join(names)}: a path needs at least 2 configurations, e.g. home,ready")
    _check_steps(steps)
    waypoints = np.array([q for _, q in named])
    s = np.linspace(0.0, len(names) - 1, steps)
    segment = np.minimum(np.floor(s).astype(int), len(names) - 2)
    q = waypoints[segment] + (s - segment)[:, None] * (waypoints[segment + 1] - waypoints[segment])
    description = (("kind", "path"), ("path", ", ".join(names)), ("steps", str(steps)))
    return Configurations("path", q, "s", s, description)


def sample_sweep(spec: RobotSpec, values: Mapping, samples: int, seed: int = 0) -> Configurations:
    """``samples`` configurations drawn uniformly within each coordinate's range (numpy PCG64, ``seed``)."""
    if samples < 1:
        raise RobotspecError(f"--samples {samples}: expected at least 1 sample")
    if samples > MAX_CONFIGURATIONS:
        raise RobotspecError(f"--samples {samples}: at most {MAX_CONFIGURATIONS:,} samples in one sweep; split it "
                             "into several recordings (--seed)")
    check_seed(seed)
    ranges = coordinate_ranges(spec, values)
    missing = [spec.coordinates[k].name for k, r in enumerate(ranges) if r is None]
    if missing:
        raise RobotspecError(f"--samples: {', '.join(missing)} {'is' if len(missing) == 1 else 'are'} prismatic "
                             "with no limits in the spec; samples need a range for every coordinate")
    lo, hi = np.array(ranges).T
    q = lo + (hi - lo) * np.random.default_rng(seed).random((samples, spec.n))
    description = (("kind", "samples"), ("samples", str(samples)), ("seed", str(seed)))
    return Configurations("samples", q, None, None, description)


def line_sweep(spec: RobotSpec, overrides: Mapping, names: Sequence[str], steps: int = DEFAULT_STEPS,
               start: np.ndarray | None = None, end: np.ndarray | None = None) -> tuple[Configurations, tuple]:
    """A straight task-space line between two poses, solved by the closed-form ik on one
    branch (robotspec.ik.line); (configurations, events).

    Each end is a pose (``start``, ``end``: 4 x 4, world frame, tool included) or, where
    that is None, the pose of a named configuration: ``names`` fill the ends not given as
    poses, in order. A configuration at the start picks the branch (the solution nearest
    it); a pose there takes the first branch with a real solution.
    """
    from robotspec.ik.line import line_path
    from robotspec.ik.solve import Solver
    poses = (start, end)
    needed = sum(pose is None for pose in poses)
    if len(names) != needed:
        given = " and ".join(option for option, pose in zip(("--line-from-pose", "--line-to-pose"), poses)
                             if pose is not None)
        expected = ("two configurations A,B" if needed == 2 else
                    f"one configuration (the {'end' if start is not None else 'start'}), with {given}"
                    if needed == 1 else f"no configuration: {given} give both ends")
        raise RobotspecError(f"--line {','.join(names)}: expected {expected}")
    values = spec.parameter_values(overrides)
    configurations = iter(_waypoints(spec, values, names, "--line"))
    _check_steps(steps)
    solver = Solver(spec, overrides)
    ends, labels, described = [], [], []
    for pose, side in zip(poses, ("from", "to")):
        if pose is None:
            name, q = next(configurations)
            ends.append((solver.poses(q)[0], q))
            labels.append(name)
        else:
            ends.append((np.asarray(pose, dtype=float), None))
            labels.append("pose")
            described.append((f"{side} pose", "[" + ", ".join("[" + ", ".join(number_text(x) for x in row) + "]"
                                                              for row in ends[-1][0][:3]) + "]"))
    line = line_path(solver, ends[0][0], ends[1][0], steps, reference=ends[0][1])
    description = (("kind", "line"), ("line", ", ".join(labels)), *described, ("steps", str(steps)),
                   ("branch", line.names[int(line.branch[0])]))
    configurations = Configurations("line", line.q, "t", line.t, description,
                                    (("branch", line.branch.astype(float)),), line.events)
    return configurations, line.events


def simulation_configurations(simulation, overrides: Mapping | None = None) -> Configurations:
    """The configurations a simulation (robotspec.simulate.run.SimulationResult) moved through, one per step,
    described by its integrator, step, duration and input (for the recording's name and id)."""
    description = (("kind", "simulation"), ("integrator", simulation.integrator),
                   ("dt", number_text(simulation.dt)), ("duration", number_text(float(simulation.t[-1]))),
                   ("steps", str(simulation.steps)), ("torque", simulation.torque),
                   ("start", ",".join(number_text(float(x)) for x in simulation.q[0])),
                   ("start rates", ",".join(number_text(float(x)) for x in simulation.qd[0])),
                   *((f"set {name}", str(value)) for name, value in sorted((overrides or {}).items())))
    return Configurations("simulation", simulation.q, None, None, description)


def limit_warnings(spec: RobotSpec, values: Mapping, configurations: Configurations) -> list[str]:
    """One message per coordinate whose swept values leave its limits."""
    messages = []
    for k, limits in enumerate(coordinate_limits(spec, values)):
        if limits is None:
            continue
        lo, hi = limits
        column = configurations.q[:, k]
        if column.min() < lo - LIMIT_TOLERANCE or column.max() > hi + LIMIT_TOLERANCE:
            name, low, high = spec.coordinates[k].name, column.min(), column.max()
            where = f"is held at {low:.6g}" if low == high else f"goes over [{low:.6g}, {high:.6g}]"
            messages.append(f"{name} {where}, outside its limits [{lo:.6g}, {hi:.6g}]")
    return messages


# ----------------------------------------------------------------------------
# evaluation


@dataclass(frozen=True)
class SweepResult:
    """Everything evaluated along a sweep; arrays have one leading row per step.

    ``frames`` (N, L, 4, 4) are H_0^1..H_0^L; ``end_effector`` (N, 4, 4);
    ``jacobian`` (N, 6, n); ``manipulability`` and ``sigma_min`` (N,);
    ``determinant`` (N,) when the task Jacobian is square, else None;
    ``gravity`` (N, n) when a gravity kernel was given, else None.
    """

    spec: RobotSpec
    configurations: Configurations
    kinematics: KinematicsKernel
    frames: np.ndarray
    end_effector: np.ndarray
    jacobian: np.ndarray
    manipulability: np.ndarray
    sigma_min: np.ndarray
    determinant: np.ndarray | None
    gravity: np.ndarray | None

    @property
    def steps(self) -> int:
        return self.configurations.steps

    def link_segments(self) -> np.ndarray:
        """(N, S, 2, 3): each link drawn from its parent frame's origin to its own frame's origin,
        and, with a tool, the end-effector link's origin to the tool point."""
        steps = self.steps
        origins = np.concatenate([np.broadcast_to(self.kinematics.base[:3, 3], (steps, 1, 3)),
                                  self.frames[:, :, :3, 3]], axis=1)
        parents = np.array(self.kinematics.parents)
        segments = np.stack([origins[:, parents], origins[:, 1:]], axis=2)
        if self.kinematics.has_tool:
            tool = np.stack([origins[:, self.spec.end_effector], self.end_effector[:, :3, 3]], axis=1)
            segments = np.concatenate([segments, tool[:, None]], axis=1)
        return segments


def compile_gravity(spec: RobotSpec, values: Mapping) -> Kernel | NumericGravity | None:
    """g(q) of the Euler-Lagrange equations (robotspec.dynamics.lagrange) as a kernel, or None.

    None when no link has a mass or an inertia, or when a parameter that g
    needs (a mass, a centre of mass, g itself) has no value. A spec of more than
    robotspec.compile.kinematics.POINTWISE_LINKS links with every value known and no springs gets
    robotspec.dynamics.numeric.NumericGravity instead (-sum_i m_i J_v(c_i)^T g0 on the pointwise
    kinematics: its symbolic g would take minutes to derive).
    """
    if not any(link.has_inertia for link in spec.links):
        return None
    if len(spec.links) > POINTWISE_LINKS and known_values(spec, values, dynamics=True) is not None \
            and not has_springs(spec):
        return NumericGravity(spec, values)
    from robotspec.dynamics.lagrange import equations_of_motion
    eom = equations_of_motion(spec, values)
    gravity = sympy.Matrix([eom.to_sympy(entry) for entry in eom.gravity])
    if gravity.free_symbols - set(spec.coordinates):
        return None
    return compile_kernel({"g": gravity}, spec.coordinates, values)


def _check_gravity(spec: RobotSpec, gravity: Kernel | NumericGravity) -> None:
    if gravity.inputs != spec.coordinates or "g" not in gravity.shapes or \
            gravity.shapes["g"][0] * gravity.shapes["g"][1] != spec.n:
        raise ValueError(f"the gravity kernel must map the coordinates {', '.join(spec.coordinate_names)} "
                         f"to an output 'g' of {spec.n} entries; got inputs "
                         f"{', '.join(s.name for s in gravity.inputs)} and outputs {dict(gravity.shapes)}")


def evaluate(spec: RobotSpec, kinematics: KinematicsKernel, configurations: Configurations,
             gravity: Kernel | NumericGravity | None = None, progress: Progress | None = None) -> SweepResult:
    """Frames, end effector, Jacobian, its measures and g(q) at every configuration."""
    if gravity is not None:
        _check_gravity(spec, gravity)
    q = configurations.q
    steps, n, links = len(q), spec.n, len(spec.links)
    rows = list(kinematics.task_rows)
    square = len(rows) == n
    frames = np.empty((steps, links, 4, 4))
    end_effector = np.empty((steps, 4, 4))
    jacobian = np.empty((steps, 6, n))
    manipulability = np.empty(steps)
    sigma_min = np.empty(steps)
    determinant = np.empty(steps) if square else None
    torques = np.empty((steps, n)) if gravity is not None else None
    for start in range(0, steps, BLOCK_ROWS):
        block = slice(start, min(start + BLOCK_ROWS, steps))
        out = kinematics.kernel(q[block])
        for i in range(links):
            frames[block, i] = out[f"frame{i + 1}"]
        end_effector[block] = out["end_effector"]
        jacobian[block] = out["jacobian"]
        task = out["jacobian"][:, rows, :]
        sigma = np.linalg.svd(task, compute_uv=False)
        manipulability[block] = np.prod(sigma, axis=1)
        sigma_min[block] = sigma[:, -1]
        if square:
            determinant[block] = np.linalg.det(task)
        if gravity is not None:
            torques[block] = gravity(q[block])["g"].reshape(-1, n)
        if progress is not None:
            progress(block.stop, steps)
    return SweepResult(spec, configurations, kinematics, frames, end_effector, jacobian,
                       manipulability, sigma_min, determinant, torques)
