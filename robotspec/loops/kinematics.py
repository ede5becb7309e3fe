"""Forward and inverse kinematics of a closed chain, at numbers.

Both questions take the closed form of robotspec.loops.closed_form where the loop equations
allow one (every branch of it evaluated; a branch is kept when it closes every loop to
BRANCH_MATCH (1e-6), then polished by Gauss-Newton to |h| <= 1e-12, and for ik when it also reaches
the target as below); otherwise Gauss-Newton from many starts, as follows. The result says
which (``method``).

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
from robotspec.loops.closed_form import ClosedFormPlan, derive_plan
from robotspec.spec.configuration import parse_vector
from robotspec.spec.errors import RobotspecError
from robotspec.spec.expr import as_sympy
from robotspec.spec.model import limited_variable


POSITION_MATCH = 1e-9
"""An ik mode reaches the target's position in x, y and z to this, also in rows outside the task rows."""
BRANCH_MATCH = 1e-6
"""A closed-form branch is a solution when it closes the loops (and meets the target's task rows) to this."""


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
    method: str = "Gauss-Newton"
    """'closed form' (robotspec.loops.closed_form; ``starts`` then counts the branches that reached its last
    step) or 'Gauss-Newton'."""
    route: tuple[str, ...] = ()
    """The closed form's steps in order (ClosedFormPlan.describe)."""


LIMIT_TOLERANCE = 1e-9


def within_limits(structure: LoopStructure, q: np.ndarray) -> bool:
    """Every link with ``limits`` has its joint variable (``limited_variable``: its coordinate, or a coupled
    joint's value) within them (1e-9) at q; angles are taken modulo 2 pi into the limits when a turn
    brings them in."""
    spec = structure.spec
    point = {**sympy_values(structure.values), **dict(zip(spec.coordinates, (sympy.Float(x) for x in q)))}
    for link in spec.links:
        if link.limits is None:
            continue
        lo, hi = (float(sympy.N(as_sympy(x).xreplace(point))) for x in link.limits)
        value = float(sympy.N(as_sympy(limited_variable(link, spec.coordinates)).xreplace(point)))
        candidates = [value] if link.joint == "prismatic" else [value + 2 * np.pi * k for k in (-1, 0, 1)]
        if not any(lo - LIMIT_TOLERANCE <= v <= hi + LIMIT_TOLERANCE for v in candidates):
            return False
    return True


def coordinate_bounds(structure: LoopStructure) -> dict:
    """{coordinate: (low, high, is_angle)} of every link whose joint value is a coordinate and that has ``limits``
    (numbers at the structure's values): the bounds within_limits applies, for pruning branches early."""
    spec = structure.spec
    numbers = sympy_values(structure.values)
    bounds = {}
    for link in spec.links:
        value = as_sympy(link.joint_value)
        if link.limits is None or value not in set(spec.coordinates):
            continue
        limits = [as_sympy(x).xreplace(numbers) for x in link.limits]
        if all(x.is_number for x in limits):
            bounds[value] = (float(limits[0]), float(limits[1]), link.joint != "prismatic")
    return bounds


def _split_by_limits(structure: LoopStructure, modes) -> tuple[tuple, int]:
    kept = tuple(m for m in modes if within_limits(structure, m.q))
    return kept, len(modes) - len(kept)


def _mode(structure: LoopStructure, closure: Closure) -> Mode:
    kernel = structure.kernel
    J = kernel.jacobian(closure.q)
    Jp = J[np.ix_(structure.rows, kernel.equations.passive)]
    H, _ = kernel.end_effector(closure.q)
    return Mode(closure.q, closure.residual, float(np.linalg.det(Jp)) if Jp.size else 1.0, H)


_PLANS: dict = {}


def plan_of(structure: LoopStructure, kind: str) -> ClosedFormPlan | None:
    """The closed-form plan of ``kind`` ('fk' or 'ik') for ``structure``, derived once per structure."""
    key = (id(structure), kind)
    if key not in _PLANS or _PLANS[key][0] is not structure:
        if len(_PLANS) >= 16:
            _PLANS.clear()
        rows = tuple(ROWS[i] for i in task_rows(structure)) if kind == "ik" else ()
        _PLANS[key] = (structure, derive_plan(structure, kind, rows))
    return _PLANS[key][1]


def _closed_form_modes(structure: LoopStructure, plan: ClosedFormPlan, given: np.ndarray, free, rows=None,
                       extra=None) -> tuple[list[Closure], int]:
    """(the branches of ``plan`` at ``given`` that close the loops (and meet ``extra``'s rows) to BRANCH_MATCH,
    polished by Gauss-Newton over ``free``, one per mode; the count of branches that reached the end)."""
    kernel = structure.kernel
    candidates = plan.solve(given, coordinate_bounds(structure))
    if not candidates.size:
        return [], 0
    h = kernel.kernel(candidates)["h"][:, :, 0]
    if extra is not None:
        h = np.concatenate([h, extra(candidates)[0]], axis=1)
    kept = candidates[np.max(np.abs(h), axis=1, initial=0.0) <= BRANCH_MATCH]
    if not kept.size:
        return [], len(candidates)
    return distinct(kernel, close_all(kernel, kept, free, rows, extra)), len(candidates)


METHODS = ("auto", "closed form", "Gauss-Newton")
"""``method`` of closed_fk and closed_ik: 'auto' takes the closed form where there is one."""


def _plan(structure: LoopStructure, kind: str, method: str) -> ClosedFormPlan | None:
    if method not in METHODS:
        raise RobotspecError(f"method '{method}': expected one of {', '.join(METHODS)}")
    plan = None if method == "Gauss-Newton" else plan_of(structure, kind)
    if plan is None and method == "closed form":
        raise RobotspecError(f"{structure.spec.name}: no closed-form {kind} for this chain "
                             "(robotspec.loops.closed_form found an unknown it cannot isolate)")
    return plan


def closed_fk(structure: LoopStructure, actuated_values: Sequence[float], method: str = "auto") -> ClosedKinematics:
    """Every assembly mode for the actuated coordinates' ``actuated_values``: the closed form's where
    there is one (``method`` 'auto'), else those Gauss-Newton finds (module docstring)."""
    given = np.asarray(actuated_values, dtype=float)
    plan = _plan(structure, "fk", method)
    if plan is not None:
        closures, branches = _closed_form_modes(structure, plan, given, structure.kernel.equations.passive)
        modes, outside = _split_by_limits(structure, [_mode(structure, c) for c in closures])
        return ClosedKinematics(structure, "fk", given, modes, branches, outside_limits=outside,
                                method="closed form", route=plan.describe())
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


def closed_ik(structure: LoopStructure, target: np.ndarray, method: str = "auto") -> ClosedKinematics:
    """Every working mode found for the end-effector ``target`` (4 x 4): all coordinates solved at once."""
    kernel = structure.kernel
    spec = structure.spec
    rows = task_rows(structure)
    extra = _pose_error(kernel, target, rows)
    plan = _plan(structure, "ik", method)
    if plan is not None:
        found, starts = _closed_form_modes(structure, plan, np.asarray(target, dtype=float)[:3, :4],
                                           range(spec.n), structure.rows, extra)
        method, route = "closed form", plan.describe()
    else:
        named = named_configurations(spec, structure.values)
        initial = named + seeded_starts(kernel, named)
        found = distinct(kernel, close_all(kernel, np.array(initial), range(spec.n), structure.rows, extra))
        starts, method, route = len(initial), "Gauss-Newton", ()
    modes, outside = _split_by_limits(structure, [
        _mode(structure, c) for c in found
        if np.max(np.abs(kernel.end_effector(c.q)[0][:3, 3] - target[:3, 3])) <= POSITION_MATCH])
    return ClosedKinematics(structure, "ik", target, modes, starts, tuple(ROWS[i] for i in rows), outside,
                            method, route)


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
