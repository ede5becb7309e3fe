"""A closed chain's regression, data and excitation: robotspec.identify's pieces fed by robotspec.loops.

Every command of identification on a closed chain works in one assembly mode: the mode of
robotspec.loops.dynamics.mode_start (the first of the spec's configurations that closes, else the generic
assembly). The regression (robotspec.identify.closed) takes its samples there; a data file's rows give the
actuated coordinates (q, q_dot, q_ddot, tau of each), the passive ones are tracked in that mode
(robotspec.loops.trajectory.track) and their rates follow from the loops (loop_rows); an exciting
trajectory moves the actuated coordinates about the mode's start (within EXCITE_SPAN and the spec's limits)
and must stay in the mode with every passive joint within its limits.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robotspec.spec.errors import RobotspecError

EXCITE_SPAN = 0.5
"""An exciting trajectory of a closed chain keeps each actuated coordinate within this of the mode's start
(rad or the length unit), and within the spec's limits (its oscillation is then shrunk until the chain
follows it: robotspec.identify.excitation)."""


@dataclass(frozen=True)
class ClosedIdentification:
    """The loop structure, the assembly mode (its name and configuration) and the closed regression."""

    structure: object
    mode: str
    start: np.ndarray
    result: object


def closed_identification(robot, overrides, rigid: bool, seed: int) -> ClosedIdentification:
    """The closed regression of ``robot`` after --set (module docstring), with its passive maps and data reader."""
    from robotspec.cli.common import closed_structure
    from robotspec.identify.closed import closed_regression
    from robotspec.loops.dynamics import mode_start, random_states
    from robotspec.loops.trajectory import passive_maps
    structure = closed_structure(robot, overrides, gamma=True)
    if structure.generic_parameters:
        raise RobotspecError(f"identification of a closed chain is numeric: {', '.join(structure.generic_parameters)} "
                             "have no value (give each with --set NAME=VALUE)")
    mode, start = mode_start(structure)
    n = robot.n

    def reader(path):
        return _tracked_chunks(structure, start, path)
    result = closed_regression(robot, structure.values, lambda count, rng: random_states(structure, count, rng, start),
                               drives=not rigid, seed=seed, maps=lambda rows: passive_maps(structure, rows[:, :n]),
                               reader=reader)
    return ClosedIdentification(structure, mode, start, result)


def _tracked_chunks(structure, start, path):
    """The file's chunks with every coordinate: the actuated columns read, the passive ones tracked from start."""
    from robotspec.identify.data import Samples, read_chunks
    from robotspec.loops.trajectory import Lost, loop_rows, track
    spec = structure.spec
    actuated = [q.name for q in spec.loops.actuated]
    for chunk in read_chunks(path, spec, coordinates=actuated):
        if chunk.count == 0:
            continue
        try:
            Q = track(structure, chunk.q, start)
        except Lost as lost:
            raise RobotspecError(f"{path}: row {chunk.first_row + lost.index}: the passive coordinates cannot be "
                                 f"solved in the assembly mode of the start: {lost.reason}") from None
        rows, _ = loop_rows(structure, Q, chunk.qd, chunk.qdd)
        q, qd, qdd = np.split(rows, 3, axis=1)
        yield Samples(chunk.path, q, qd, qdd, chunk.tau, chunk.time, chunk.first_row)


def excite_limits(identification: ClosedIdentification, values, qd_max: float, qdd_max: float):
    """The actuated coordinates' Limits (robotspec.identify.excitation): symmetric about the mode's start, within
    EXCITE_SPAN and the spec's position limits; the speed and acceleration bounds of joint_limits."""
    from robotspec.identify.excitation import Limits, joint_limits
    robot = identification.structure.spec
    a = list(identification.structure.kernel.equations.actuated)
    every = joint_limits(robot, values, qd_max, qdd_max)
    centre = identification.start[a]
    half = np.minimum.reduce([np.full(len(a), EXCITE_SPAN), centre - every.low[a], every.high[a] - centre])
    if np.any(half <= 0):
        names = [robot.coordinate_names[i] for i, h in zip(a, half) if h <= 0]
        raise RobotspecError(f"excite: the assembly mode's start ({identification.mode}) has {', '.join(names)} at "
                             "or past its limits; expected a start within them")
    return Limits(centre - half, centre + half, every.velocity[a], every.acceleration[a])


def actuated_path(identification: ClosedIdentification):
    """The ActuatedPath of robotspec.identify.excitation: a periodic trajectory of the actuated coordinates ->
    the rows of every coordinate, or None when the chain leaves the mode (robotspec.loops.trajectory.track
    fails, or consecutive samples, the last to the first included, jump from the first-order prediction by more
    than WALK_JUMP times the step) or a coordinate its limits (robotspec.loops.kinematics.coordinate_bounds,
    angles modulo 2 pi)."""
    from robotspec.identify.excitation import ActuatedPath
    from robotspec.loops.dynamics import WALK_JUMP
    from robotspec.loops.kinematics import coordinate_bounds
    from robotspec.loops.trajectory import Lost, loop_rows, track
    structure, start = identification.structure, identification.start
    index = {symbol: k for k, symbol in enumerate(structure.spec.coordinates)}
    bounds = [(index[symbol], low, high, angle) for symbol, (low, high, angle) in coordinate_bounds(structure).items()]

    def within(Q):
        for k, low, high, angle in bounds:
            value = Q[:, k] if not angle else low + (Q[:, k] - low) % (2 * np.pi)
            if np.any(value > high + 1e-9):
                return False
        return True

    def rows(q_a, qd_a, qdd_a):
        try:
            Q = track(structure, q_a, start)
        except Lost:
            return None
        out, S = loop_rows(structure, Q, qd_a, qdd_a)
        step = np.roll(q_a, -1, axis=0) - q_a
        predicted = Q + np.einsum("knm,km->kn", S, step)
        error = np.max(np.abs(np.roll(Q, -1, axis=0) - predicted), axis=1)
        if np.any(error > WALK_JUMP * np.max(np.abs(step), axis=1) + 1e-9):
            return None
        if not within(Q):
            return None
        return out
    return ActuatedPath(rows, identification.mode)


def closed_torques(identification: ClosedIdentification):
    """rows -> tau_a: the closed chain's inverse dynamics (robotspec.loops.trajectory.InverseDynamics)."""
    from robotspec.loops.trajectory import InverseDynamics, passive_maps
    dynamics = InverseDynamics(identification.structure)
    n = identification.structure.spec.n
    return lambda rows: dynamics(rows, passive_maps(identification.structure, rows[:, :n]))
