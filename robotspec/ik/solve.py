"""Every solution for a target pose: the closed form evaluated, checked and repaired by
fk, the elimination of a general 6-joint arm, or a numeric solver where there is neither.

- The closed form (robotspec.ik.closed_form) is evaluated by the same NumPy code that
  ``robotspec codegen --what ik`` writes (robotspec.ik.program), every branch at once.
- Each candidate is checked by forward kinematics (robotspec.compile.kinematics.compile_kinematics:
  the world pose with the tool): position residual |p - p_target| (m) and orientation
  residual, the angle of R_target^T R (rad; only when the task has angular
  directions), all candidates in one kernel call. A valid candidate off by more than
  POLISH (or an invalid one, a square root clamped at the branches' boundary, off by
  less than RESCUE) is polished by POLISH_STEPS of damped least squares
  (robotspec.ik.descent); one that stays off by more than ACCEPT (robotspec.ik.solution)
  is dropped. The Jacobian's rank is tested on all of them in one call; only a
  rank-deficient one is examined for a family (robotspec.ik.family_tracing).
- The numeric method starts damped least squares from the spec's configurations and SEEDS
  seeded random configurations within the limits.
- A redundant arm's held joint and arm angle: robotspec.ik.redundant.
- Angles are returned in (-pi, pi]; ``within_limits`` is True when some q + 2 pi k of
  each angle (each prismatic value itself) lies within the spec's limits.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
import sympy

from robotspec.spec.errors import RobotspecError
from robotspec.spec.configuration import coordinate_limits
from robotspec.spec.loader import RobotSpec
from robotspec.spec.expr import as_sympy
from robotspec.ik.descent import damped_least_squares, gauss_newton, pose_error
from robotspec.ik.family_tracing import FamilyTracing
from robotspec.ik.methods import five_axis_of, general_method
from robotspec.ik.redundant import RedundantArm
from robotspec.ik.solution import ACCEPT, POLISH, SAME, IKResult, Reached, Solution

POLISH_STEPS = 12
RESCUE = 1e-4
"""A branch the closed form marks invalid (a square root of a negative number, clamped to 0) is
polished too when it is off by less than this: a pose on the branches' boundary, up to rounding."""
SEEDS = 32


class Solver(RedundantArm, FamilyTracing):
    """Inverse kinematics of one spec with every parameter valued (``overrides`` applied); the
    redundant-arm methods (hold, solve_family, solve_swivel) from robotspec.ik.redundant, the family
    of a rank-deficient solution from robotspec.ik.family_tracing."""

    def __init__(self, spec: RobotSpec, overrides: Mapping | None = None):
        from robotspec.ik.program import numpy_source
        from robotspec.ik.closed_form import derive
        from robotspec.kinematics.structure import ROWS, exact_spec
        from robotspec.compile.kinematics import compile_kinematics

        values = spec.parameter_values(overrides)
        kinematic = set().union(*(as_sympy(e).free_symbols for link in spec.links
                                  for e in (link.a, link.alpha, link.d, link.theta)),
                                spec.base.free_symbols, spec.tool.free_symbols)
        missing = [p.name for p in spec.parameters if p.symbol not in values and p.symbol in kinematic]
        if missing:
            raise RobotspecError(f"no value for {', '.join(missing)}; give "
                                 f"{'it' if len(missing) == 1 else 'each'} a value (--set NAME=VALUE)")
        self.spec = spec
        self.overrides = overrides
        self.values = values
        self.kinematics = compile_kinematics(spec, values)
        self.rows = list(self.kinematics.task_rows)
        self.task = tuple(ROWS[i] for i in self.rows)
        exact, _, constants = exact_spec(spec, values)
        self.exact = exact
        self.form = derive(exact, self.task)
        self.angles = np.array([link.joint == "revolute" for link in self._joint_links()])
        self.limits = coordinate_limits(spec, values)
        self._ik = None
        self.elimination, self.general_reason = None, None
        self.held: dict[int, float] = {}
        self.moving = list(range(spec.n))
        if self.form.found:
            namespace: dict = {}
            source = numpy_source(self.form, exact.base, exact.tool, header=False)
            exec(compile(source, "<robotspec.ik.program>", "exec"), namespace)  # generated: numbers and names only
            self._ik = namespace["ik"]
            self.branches = namespace["BRANCHES"]
        elif len(self.rows) == 6:
            self.elimination, self.general_reason = general_method(self.kinematics, spec.n)
        self.five = five_axis_of(self.kinematics, spec) if len(self.rows) == 5 else None
        self.angular = any(r >= 3 for r in self.rows)

    def closed_form(self, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The generated ik(T) on a batch of poses: (q (N, k, n), valid (N, k))."""
        return self._ik(poses)

    @property
    def geometry(self) -> tuple:
        """Without a closed form: nearly special consecutive axes (robotspec.ik.elimination.near_special)."""
        from robotspec.ik.elimination import chain_of, near_special
        if self._ik is not None:
            return ()
        chain = chain_of(self.kinematics, self.spec.n)
        return near_special(chain) if chain is not None else ()

    @property
    def general(self) -> str | None:
        """Without a closed form: "elimination" or why not (robotspec.ik.methods.general_method); None otherwise."""
        if self._ik is not None:
            return None
        return "elimination" if self.elimination is not None else self.general_reason

    @property
    def method(self) -> str:
        return "closed form" if self._ik is not None else "elimination" if self.elimination is not None else "numeric"

    def eliminated(self, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Every solution of each pose by the elimination (robotspec.ik.elimination), each root polished by
        NEWTON_STEPS damped-least-squares steps on the spec's kinematics and kept when it reproduces the
        pose to ACCEPT, repeated roots once: (q (N, K, 6), valid (N, K)), K the roots' slots
        (robotspec.ik.elimination.Elimination.candidates), angles in (-pi, pi]."""
        from robotspec.ik.elimination import NEWTON_STEPS
        poses = np.asarray(poses, dtype=float).reshape(-1, 4, 4)
        moving, real = self.elimination.candidates(poses)
        q = np.empty(moving.shape[:2] + (self.spec.n,))
        q[..., self.moving] = moving
        for i, value in self.held.items():
            q[..., i] = value
        rows = np.flatnonzero(real.ravel())
        flat = q.reshape(-1, self.spec.n)
        targets = np.repeat(poses, q.shape[1], axis=0)[rows]
        polished = self.wrap(self.newton(targets, self.dls(targets, flat[rows], NEWTON_STEPS, POLISH * 1e-2)))
        e = np.abs(pose_error(targets, self.poses(polished))).max(axis=-1)
        flat = np.full_like(flat, np.nan)
        flat[rows] = polished
        valid = np.zeros(flat.shape[0], dtype=bool)
        valid[rows] = e <= ACCEPT * 1e-1
        q, valid = flat.reshape(q.shape), valid.reshape(real.shape)
        for k in range(1, q.shape[1]):        # a repeated root: kept once
            d = np.abs(self._difference(q[:, :k], q[:, k:k + 1])).max(axis=-1)
            valid[:, k] &= ~np.any(valid[:, :k] & (d < SAME), axis=1)
        return q, valid

    def _joint_links(self):
        links = []
        for q in self.spec.coordinates:
            link = next((link for link in self.spec.links if link.joint_value.has(q)), None)
            links.append(link if link is not None else self.spec.links[0])
        return links

    # -- evaluation -------------------------------------------------------------------
    def poses(self, q: np.ndarray) -> np.ndarray:
        return self.kinematics.kernel(np.atleast_2d(q))["end_effector"]

    def residuals(self, target: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        e = pose_error(target, self.poses(q))
        position = np.linalg.norm(e[:, :3], axis=-1)
        return position, (np.linalg.norm(e[:, 3:], axis=-1) if self.angular else None)

    def dls(self, target: np.ndarray, q: np.ndarray, iterations: int = 60, tolerance: float = 1e-14,
            columns=None) -> np.ndarray:
        """Damped least squares (robotspec.ik.descent.damped_least_squares) from every row of ``q`` at
        once; only the coordinates ``columns`` move (default: those not held by --free)."""
        columns = self.moving if columns is None else columns
        return damped_least_squares(self.kinematics, self.rows, columns, target, q, iterations, tolerance)

    def newton(self, targets: np.ndarray, q: np.ndarray, steps: int = 2) -> np.ndarray:
        """Gauss-Newton steps (robotspec.ik.descent.gauss_newton) on the coordinates not held, each row
        of ``q`` towards its row of ``targets``."""
        return gauss_newton(self.kinematics, self.rows, self.moving, targets, q, steps)

    def wrap(self, q: np.ndarray) -> np.ndarray:
        q = np.array(q, dtype=float)
        q[..., self.angles] = np.pi - np.mod(np.pi - q[..., self.angles], 2 * np.pi)
        return q

    def within_limits(self, q: np.ndarray) -> bool:
        for value, limits, angle in zip(q, self.limits, self.angles):
            if limits is None:
                continue
            lo, hi = limits
            if angle:
                k = math.ceil((lo - value) / (2 * math.pi) - 1e-12)
                value = value + 2 * math.pi * k
            if not lo - 1e-9 <= value <= hi + 1e-9:
                return False
        return True

    def _difference(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """a - b, angles mod 2 pi in (-pi, pi]."""
        d = a - b
        d[..., self.angles] = np.pi - np.mod(np.pi - d[..., self.angles], 2 * np.pi)
        return d

    def joint_distance(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Euclidean distance, angles mod 2 pi."""
        return np.sqrt(np.sum(self._difference(a, b) ** 2, axis=-1))

    # -- solving ----------------------------------------------------------------------
    def solve(self, target) -> IKResult:
        """Every solution of ``target``; a five-axis arm's target off the poses it reaches is solved at the
        nearest orientation it reaches at the target's position (robotspec.ik.reach), said in ``reached``."""
        from robotspec.ik.reach import REACHED
        target = given = np.asarray(target, dtype=float)
        reached = None
        if self.five is not None and self.five.offset(target) > REACHED:
            pose, angle = self.five.nearest(target)
            reached = Reached(self.five.offset(target), angle, tuple(tuple(float(x) for x in row) for row in pose),
                              (self.five.names[0], self.five.names[4]))
            target = pose
        if self._ik is not None:
            q, valid = self._ik(target)
            candidates = [(np.nan_to_num(q[k]), self.branches[k], bool(valid[k])) for k in range(len(valid))]
        elif self.elimination is not None:
            q, valid = self.eliminated(target)
            candidates = [(q[0, k], "root", True) for k in np.flatnonzero(valid[0])] or [(np.nan_to_num(q[0, 0]), "root", False)]
        else:
            candidates = [(seed, "numeric", True) for seed in self.seeds()]
        starts = np.array([c[0] for c in candidates])
        position, orientation = self.residuals(target, starts)
        worst = position if orientation is None else np.maximum(position, orientation)
        if self.elimination is not None:
            polish, iterations = worst > POLISH, POLISH_STEPS
        elif self._ik is not None:   # a valid branch off by rounding, an invalid one at its boundary: a few Newton steps
            polish = (worst > POLISH) & (np.array([c[2] for c in candidates]) | (worst < RESCUE))
            iterations = POLISH_STEPS
        else:
            polish, iterations = worst > POLISH, 200
        if np.any(polish):
            starts[polish] = self.dls(target, starts[polish], iterations, POLISH * 1e-2)
        starts = self.wrap(starts)
        position, orientation = self.residuals(target, starts)
        solutions: list[Solution] = []
        kept: list[np.ndarray] = []
        traced: list = []
        regular = self.full_rank(starts)
        for k, (start, branch, _) in enumerate(candidates):
            bad = position[k] > ACCEPT or (orientation is not None and orientation[k] > ACCEPT)
            if bad or not np.all(np.isfinite(starts[k])):
                continue
            if regular[k]:
                q, free, fixed, p, o = starts[k], (), None, position[k:k + 1], \
                    None if orientation is None else orientation[k:k + 1]
            else:       # moved to its family's representative: checked again
                q, free, fixed = self.family(target, starts[k], traced)
                q = self.wrap(q)
                p, o = self.residuals(target, q)
            if any(self.same_configuration(q, other) for other in kept):
                continue
            if p[0] > ACCEPT or (o is not None and o[0] > ACCEPT):
                continue
            kept.append(q)
            solutions.append(Solution(tuple(float(x) for x in q), branch, float(p[0]),
                                      None if o is None else float(o[0]), self.within_limits(q), free, fixed))
        distance = None
        if not solutions:
            nearest = self.dls(target, np.vstack([starts, self.seeds()]), 200)
            p, o = self.residuals(target, nearest)
            best = int(np.argmin(p + (0 if o is None else o)))
            distance = (float(p[best]), None if o is None else float(o[best]))
        return IKResult(self.spec.coordinate_names, tuple(tuple(float(x) for x in row) for row in given),
                        self.method, tuple(solutions), distance, reached)

    def same_configuration(self, a: np.ndarray, b: np.ndarray) -> bool:
        """Every coordinate of a - b (angles mod 2 pi) within SAME: one solution."""
        return bool(np.all(np.abs(self._difference(a, b)) < SAME))

    def seeds(self) -> np.ndarray:
        """The spec's configurations and SEEDS seeded random configurations within the limits."""
        rng = np.random.default_rng(0)
        rows = []
        for values in self.spec.configurations.values():
            rows.append([float(as_sympy(v).xreplace(self.values)) for v in values])
        for _ in range(SEEDS):
            row = []
            for limits, angle in zip(self.limits, self.angles):
                lo, hi = limits if limits is not None else ((-math.pi, math.pi) if angle else (-1.0, 1.0))
                row.append(rng.uniform(lo, hi))
            rows.append(row)
        return np.array(rows, dtype=float)


def task_of(spec: RobotSpec, values: Mapping) -> tuple[str, ...]:
    """The task directions (robotspec.compile.kinematics.task_rows at generic configurations); parameters
    without a value get generic ones (the directions do not depend on the lengths)."""
    from robotspec.kinematics.structure import ROWS
    from robotspec.compile.kinematics import compile_kinematics
    values = dict(values)
    rng = np.random.default_rng(0)
    for p in spec.parameters:
        values.setdefault(p.symbol, sympy.Float(rng.uniform(0.3, 1.3)))
    return tuple(ROWS[i] for i in compile_kinematics(spec, values).task_rows)
