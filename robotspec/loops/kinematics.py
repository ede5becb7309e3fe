"""Forward and inverse kinematics of a closed chain, at numbers.

Forward (``fk``): for given actuated coordinates, every assembly mode found
(robotspec.loops.assembly.assembly_modes), each with its passive coordinates, its closure
residual |h|_inf, det J_p (zero at a direct singularity) and the end-effector pose.

Inverse (``ik``): for a target pose of the end effector (the platform), every working mode
found: Gauss-Newton over every coordinate on h(q) = 0 together with the task rows of the
pose error, p(q) - p* for the position rows and vee(R R*^T - R* R^T) / 2 (the world-frame
rotation error, whose Jacobian is J_omega at the target) for the angular ones; a mode is kept
when it also reaches the target's position in the other position rows (x, y, z all within
1e-9; orientation is matched in the task's angular rows only). The task
rows are the end-effector rows that, stacked under the independent loop rows, reach rank n
at a generic assembly (x, y for a planar five-bar; x, y, z for a Delta; all six for a
Stewart-Gough platform).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import sympy

from robotspec.compile.pointwise import sympy_values
from robotspec.kinematics.structure import ROWS, numeric_rank
from robotspec.loops.assembly import SEEDED_STARTS, Closure, assembly_modes, close_all, distinct, seeded_starts
from robotspec.loops.check import LoopStructure, named_configurations
from robotspec.spec.configuration import parse_vector
from robotspec.spec.errors import RobotspecError
from robotspec.spec.expr import as_sympy


POSITION_MATCH = 1e-9
"""An ik mode reaches the target's position in x, y and z to this, also in rows outside the task rows."""


@dataclass(frozen=True)
class Mode:
    """One assembled configuration: every coordinate, |h|_inf, det J_p and the end-effector pose H_0^e."""

    q: np.ndarray
    residual: float
    det_passive: float
    pose: np.ndarray


@dataclass(frozen=True)
class ClosedKinematics:
    """The modes found for one question (``kind`` 'fk' with actuated values, 'ik' with a target);
    ``outside_limits`` counts the modes found with some joint beyond the spec's ``limits`` (left out)."""

    structure: LoopStructure
    kind: str
    given: np.ndarray
    modes: tuple[Mode, ...]
    starts: int
    task_rows: tuple[str, ...] = ()
    outside_limits: int = 0


LIMIT_TOLERANCE = 1e-9


def within_limits(structure: LoopStructure, q: np.ndarray) -> bool:
    """Every link with ``limits`` has its joint value within them (1e-9) at q; angles are taken modulo
    2 pi into the limits when a turn brings them in."""
    spec = structure.spec
    point = {**sympy_values(structure.values), **dict(zip(spec.coordinates, (sympy.Float(x) for x in q)))}
    for link in spec.links:
        if link.limits is None:
            continue
        lo, hi = (float(sympy.N(as_sympy(x).xreplace(point))) for x in link.limits)
        value = float(sympy.N(as_sympy(link.joint_value).xreplace(point)))
        candidates = [value] if link.joint == "prismatic" else [value + 2 * np.pi * k for k in (-1, 0, 1)]
        if not any(lo - LIMIT_TOLERANCE <= v <= hi + LIMIT_TOLERANCE for v in candidates):
            return False
    return True


def _split_by_limits(structure: LoopStructure, modes) -> tuple[tuple, int]:
    kept = tuple(m for m in modes if within_limits(structure, m.q))
    return kept, len(modes) - len(kept)


def _mode(structure: LoopStructure, closure: Closure) -> Mode:
    kernel = structure.kernel
    J = kernel.jacobian(closure.q)
    Jp = J[np.ix_(structure.rows, kernel.equations.passive)]
    H, _ = kernel.end_effector(closure.q)
    return Mode(closure.q, closure.residual, float(np.linalg.det(Jp)) if Jp.size else 1.0, H)


def closed_fk(structure: LoopStructure, actuated_values: Sequence[float]) -> ClosedKinematics:
    """Every assembly mode found for the actuated coordinates' ``actuated_values`` (module docstring)."""
    named = named_configurations(structure.spec, structure.values)
    closures = assembly_modes(structure.kernel, np.asarray(actuated_values, dtype=float), named)
    modes, outside = _split_by_limits(structure, [_mode(structure, c) for c in closures])
    return ClosedKinematics(structure, "fk", np.asarray(actuated_values, dtype=float), modes,
                            len(named) + SEEDED_STARTS, outside_limits=outside)


def task_rows(structure: LoopStructure) -> tuple[int, ...]:
    """The end-effector rows (0-5 of [v; omega]) that complete the loop rows to rank n at the generic assembly:
    linear rows first, each kept when it raises the rank."""
    kernel = structure.kernel
    q = structure.generic
    J = kernel.jacobian(q)[list(structure.rows)]
    _, Jx = kernel.end_effector(q)
    chosen: list[int] = []
    n = structure.spec.n
    for candidates in ((0, 1, 2), (3, 4, 5)):
        for i in candidates:
            stacked = np.vstack([J, Jx[chosen + [i]]])
            if len(structure.rows) + len(chosen) < n and numeric_rank(stacked) > len(structure.rows) + len(chosen):
                chosen.append(i)
    return tuple(chosen)


def _pose_error(kernel, target: np.ndarray, rows: Sequence[int]):
    """q -> (task rows of the pose error, their Jacobian rows) for Gauss-Newton (module docstring)."""
    rows = list(rows)

    def extra(Q):
        out = kernel.kernel(Q)
        H, Jx = out["H"], out["Jx"]
        error = np.zeros((Q.shape[0], 6))
        error[:, :3] = H[:, :3, 3] - target[:3, 3]
        M = H[:, :3, :3] @ target[:3, :3].T
        error[:, 3:] = 0.5 * np.stack([M[:, 2, 1] - M[:, 1, 2], M[:, 0, 2] - M[:, 2, 0], M[:, 1, 0] - M[:, 0, 1]], axis=1)
        return error[:, rows], Jx[:, rows]
    return extra


def closed_ik(structure: LoopStructure, target: np.ndarray) -> ClosedKinematics:
    """Every working mode found for the end-effector ``target`` (4 x 4): all coordinates solved at once."""
    kernel = structure.kernel
    spec = structure.spec
    rows = task_rows(structure)
    extra = _pose_error(kernel, target, rows)
    named = named_configurations(spec, structure.values)
    starts = named + seeded_starts(kernel, named)
    closures = close_all(kernel, np.array(starts), range(spec.n), structure.rows, extra)
    modes, outside = _split_by_limits(structure, [
        _mode(structure, c) for c in distinct(kernel, closures)
        if np.max(np.abs(kernel.end_effector(c.q)[0][:3, 3] - target[:3, 3])) <= POSITION_MATCH])
    return ClosedKinematics(structure, "ik", target, modes, len(starts), tuple(ROWS[i] for i in rows), outside)


def parse_actuated(spec, text: str, values, what: str = "--at") -> np.ndarray:
    """The actuated coordinates' values from ``text`` (robotspec.spec.configuration.parse_vector over
    the actuated coordinates: a named configuration's entries, name=value pairs or values in order),
    as numbers with the parameters' ``values``."""
    actuated = spec.loops.actuated
    numbers = sympy_values({s: v for s, v in values.items() if s not in set(spec.coordinates)})
    given = parse_vector(spec, text, what, coordinates=actuated, kind="an actuated coordinate")

    def number(expr) -> float:
        value = as_sympy(expr).xreplace(numbers)
        if value.free_symbols:
            raise RobotspecError(f"{what}: no numeric value for {', '.join(sorted(map(str, value.free_symbols)))}; "
                                 "give it one (--set NAME=VALUE)")
        return float(sympy.N(value, 17))
    return np.array([number(given[q]) for q in actuated])
