"""Every solution for a target pose: the closed form evaluated, checked and repaired by
fk, or a numeric solver where there is no closed form.

- The closed form (robotspec.ik.closed_form) is evaluated by the same NumPy code that
  ``robotspec codegen --what ik`` writes (robotspec.ik.program), every branch at once.
- Each candidate is checked by forward kinematics (robotspec.compile.kinematics.compile_kinematics:
  the world pose with the tool): position residual |p - p_target| (m) and orientation
  residual, the angle of R_target^T R (rad; only when the task has angular
  directions), all candidates in one kernel call. A valid candidate off by more than
  1e-12 (or an invalid one, a square root clamped at the branches' boundary, off by
  less than RESCUE) is polished by POLISH_STEPS of damped least squares (below); one
  that stays off by more than ACCEPT is dropped. The Jacobian's rank is tested on all
  of them in one call; only a rank-deficient one is examined for a family.
- Damped least squares (Wampler 1986; Buss 2004): dq = J^T (J J^T + lambda^2 I)^-1 e on
  the task rows of the geometric Jacobian, e = [p_target - p; theta axis of
  R_target R^T], lambda = min(|e|, 1)/2 (Gauss-Newton near the solution), steps no
  longer than MAX_STEP, all seeds at once. The numeric method starts from the spec's
  configurations and SEEDS seeded random configurations within the limits.
- Free families: at a solution where the task Jacobian loses rank, the null direction v
  is followed 0.5 rad both ways; if the pose stays put the solution is one of a
  straight family, the joints along v are free and their combination orthogonal to v
  (q4 + q6 at q5 = 0 for a PUMA's wrist) is what the pose fixes; it is represented
  once, moved along v so that its first free joint is 0. Otherwise (a square task
  Jacobian) the family may be curved: from q +/- PROBE v damped least squares goes
  back to the pose at about PROBE from q (an isolated solution pulls it back to q).
  A UR arm at q5 = 0 is one: its joints 2, 3, 4 and 6 are parallel, a planar 4R
  with a one-parameter self-motion, along which q2 + q3 + q4 + q6 (the sum with the
  signs orthogonal to v) is fixed. Its representative is the point of the family
  nearest the zero configuration (the closed curve traced in TRACE steps, the best
  point refined by golden-section search), the same from every solution on it, so
  the family is listed once.
- Angles are returned in (-pi, pi]; ``within_limits`` is True when some q + 2 pi k of
  each angle (each prismatic value itself) lies within the spec's limits.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping
from dataclasses import dataclass, replace

import numpy as np
import sympy

from robotspec.spec.errors import RobotspecError
from robotspec.spec.configuration import coordinate_limits
from robotspec.spec.loader import RobotSpec
from robotspec.spec.expr import as_sympy
from robotspec.ik.methods import default_free, five_axis_of, general_method, srs_of_kinematics

ACCEPT = 1e-9
"""A solution reproduces the target to this (m and rad)."""
POLISH = 1e-12
"""A closed-form candidate off by more than this (m, rad) is polished by POLISH_STEPS damped-least-squares steps."""
POLISH_STEPS = 12
RESCUE = 1e-4
"""A branch the closed form marks invalid (a square root of a negative number, clamped to 0) is
polished too when it is off by less than this: a pose on the branches' boundary, up to rounding."""
SEEDS = 32
MAX_STEP = 0.3
"""The largest damped-least-squares step (rad or m, Euclidean over the coordinates)."""
RANK_TOLERANCE = 1e-8
SAME = 1e-7
"""Two solutions closer than this (rad or m, in every coordinate) are one."""
PROBE = 0.05
"""The step (rad or m) along a null direction when testing for a curved family."""
TRACE = 0.1
"""The step (rad or m) along a curved family when tracing it."""
TRACE_STEPS = 4000
GOLDEN_STEPS = 48


@dataclass(frozen=True)
class Solution:
    """One joint configuration reaching the target, in coordinate order."""

    q: tuple[float, ...]
    branch: str
    position: float
    orientation: float | None
    within_limits: bool
    free: tuple[str, ...]
    fixed: str | None

    @property
    def residual(self) -> float:
        return max(self.position, self.orientation or 0.0)


@dataclass(frozen=True)
class Reached:
    """A five-axis arm's target off the poses it reaches (robotspec.ik.reach): the roll axis ``offset`` (m)
    from the arm's plane through the base axis; solved instead at ``pose``, the target's orientation
    turned by ``angle`` (rad) about the target point; ``names`` (base joint, roll joint)."""

    offset: float
    angle: float
    pose: tuple[tuple[float, ...], ...]
    names: tuple[str, str]


@dataclass(frozen=True)
class IKResult:
    """The solutions for one target; ``distance``: (m, rad) to the nearest pose found when
    there is none. ``method``: "closed form" or "numeric"."""

    coordinates: tuple[str, ...]
    target: tuple[tuple[float, ...], ...]
    method: str
    solutions: tuple[Solution, ...]
    distance: tuple[float, float | None] | None
    reached: "Reached | None" = None

    @property
    def reachable(self) -> bool:
        return bool(self.solutions)


def _error(target: np.ndarray, poses: np.ndarray) -> np.ndarray:
    """(N, 6): [p_t - p, theta axis of R_t R^T] (the rotation vector, world frame); ``target`` one
    pose (4, 4) or one per row (N, 4, 4)."""
    e = np.empty(poses.shape[:-2] + (6,))
    e[..., :3] = target[..., :3, 3] - poses[..., :3, 3]
    r = target[..., :3, :3] @ np.swapaxes(poses[..., :3, :3], -1, -2)
    vee = 0.5 * np.stack([r[..., 2, 1] - r[..., 1, 2], r[..., 0, 2] - r[..., 2, 0], r[..., 1, 0] - r[..., 0, 1]], -1)
    sin = np.linalg.norm(vee, axis=-1)
    cos = 0.5 * (np.trace(r, axis1=-2, axis2=-1) - 1.0)
    angle = np.arctan2(sin, cos)
    scale = np.where(sin > 1e-12, angle / np.where(sin > 1e-12, sin, 1.0), 1.0)
    e[..., 3:] = vee * scale[..., None]
    return e


class Solver:
    """Inverse kinematics of one spec with every parameter valued (``overrides`` applied)."""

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

    def hold(self, free: Mapping[str, float]) -> None:
        """Hold the coordinates named in ``free`` at their values (``ik --free``) and solve the other six
        by elimination (robotspec.ik.elimination on the chain with those joints folded in)."""
        from robotspec.ik.elimination import Elimination, chain_of
        names = list(self.spec.coordinate_names)
        unknown = [name for name in free if name not in names]
        if unknown:
            raise RobotspecError(f"--free {unknown[0]}: not a coordinate; the coordinates are {', '.join(names)}")
        if self._ik is not None or self.spec.n - len(free) != 6 or len(self.rows) != 6:
            raise RobotspecError(f"--free holds joints of a redundant arm until six are left for the six task "
                                 f"directions; {self.spec.name} has {self.spec.n} joints and {len(self.rows)} "
                                 f"task directions")
        chain = chain_of(self.kinematics, self.spec.n)
        if chain is None:
            raise RobotspecError("--free: the elimination needs revolute or prismatic joints, each driven by its own coordinate")
        held = {names.index(name): float(value) for name, value in free.items()}
        elimination = Elimination(chain.locked(held))
        if elimination.reason is not None:
            joints = ", ".join(free)
            raise RobotspecError(f"--free {joints}: with {joints} held the other six joints' equations are singular "
                                 f"in every ordering of the loop (special axes); hold another joint "
                                 f"(robotspec ik SPEC names the default)")
        self.held, self.elimination = held, elimination
        self.moving = [i for i in range(self.spec.n) if i not in held]

    def default_free(self) -> str | None:
        """The joint ``ik`` holds by default (robotspec.ik.methods.default_free)."""
        if len(self.rows) != 6:
            return None
        return default_free(self.kinematics, self.spec.coordinate_names)

    def free_values(self, name: str, samples: int) -> list[float]:
        """``samples`` values evenly over the coordinate's limits (or (-pi, pi]), ends included when limited."""
        index = list(self.spec.coordinate_names).index(name)
        limits = self.limits[index]
        if limits is None:
            return list(np.linspace(-math.pi, math.pi, samples, endpoint=False) + math.pi / samples)
        return list(np.linspace(limits[0], limits[1], samples))

    def solve_family(self, target, name: str, values, near: np.ndarray | None = None) -> IKResult:
        """A redundant arm's solutions at ``target``: every solution with coordinate ``name`` held at each
        of ``values`` (branch "name = value"), and with ``near`` first the solution damped least squares
        reaches from that configuration with every joint moving (branch "nearest the given configuration":
        the point of the family it lies closest to, locally)."""
        target = np.asarray(target, dtype=float)
        solutions: list[Solution] = []
        if near is not None:
            q = self.wrap(self.dls(target, near[None], 200, POLISH * 1e-2, list(range(self.spec.n)))[0])
            p, o = self.residuals(target, q)
            if p[0] <= ACCEPT and (o is None or o[0] <= ACCEPT):
                solutions.append(Solution(tuple(float(x) for x in q), "nearest the given configuration", float(p[0]),
                                          None if o is None else float(o[0]), self.within_limits(q), (), None))
        for value in values:
            self.hold({name: value})
            result = self.solve(target)
            solutions += [replace(s, branch=f"{name} = {value:.6g}") for s in result.solutions]
        distance = None if solutions else result.distance
        return IKResult(self.spec.coordinate_names, tuple(tuple(float(x) for x in row) for row in target),
                        f"elimination, {name} held", tuple(solutions), distance)

    @property
    def srs(self):
        """robotspec.ik.swivel.SRS of a 7-joint SRS arm (a 6-direction task), else None."""
        if not hasattr(self, "_srs"):
            self._srs = srs_of_kinematics(self.kinematics, self.spec) if len(self.rows) == 6 else None
        return self._srs

    def solve_swivel(self, target, psis) -> IKResult:
        """An SRS arm's solutions at ``target``: every solution at each arm angle of ``psis``
        (robotspec.ik.swivel; branch "psi = value, elbow +, shoulder -, wrist +"), each checked by the
        spec's fk to ACCEPT, angles in (-pi, pi]."""
        target = np.asarray(target, dtype=float)
        solutions: list[Solution] = []
        kept: list[np.ndarray] = []
        for psi in psis:
            found = self.srs.solve(target, float(psi))
            if not found:
                continue
            q = self.wrap(np.array([x for x, _ in found]))
            position, orientation = self.residuals(target, q)
            for row, (_, branch), p, o in zip(q, found, position, orientation):
                if p > ACCEPT or o > ACCEPT or any(self._same(row, other) for other in kept):
                    continue
                kept.append(row)
                solutions.append(Solution(tuple(float(x) for x in row), f"psi = {psi:.6g}, {branch}", float(p),
                                          float(o), self.within_limits(row), (), None))
        distance = None
        if not solutions:
            nearest = self.dls(target, self.seeds(), 200, columns=list(range(self.spec.n)))
            p, o = self.residuals(target, nearest)
            best = int(np.argmin(p + o))
            distance = (float(p[best]), float(o[best]))
            if max(distance) <= ACCEPT:
                raise RobotspecError("--swivel: the arm angle is not defined at this pose (the wrist centre on the base "
                                     "axis, the elbow on the shoulder-wrist line, or the shoulder or wrist at a "
                                     "singularity): its solutions form families there; --free holds a joint instead")
        return IKResult(self.spec.coordinate_names, tuple(tuple(float(x) for x in row) for row in target),
                        "swivel", tuple(solutions), distance)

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
        pose to ACCEPT, repeated roots once: (q (N, 24, 6), valid (N, 24)), angles in (-pi, pi]."""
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
        e = np.abs(_error(targets, self.poses(polished))).max(axis=-1)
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
        e = _error(target, self.poses(q))
        position = np.linalg.norm(e[:, :3], axis=-1)
        return position, (np.linalg.norm(e[:, 3:], axis=-1) if self.angular else None)

    def dls(self, target: np.ndarray, q: np.ndarray, iterations: int = 60, tolerance: float = 1e-14,
            columns=None) -> np.ndarray:
        """Damped least squares from every row of ``q`` at once (module docstring); each row's best
        iterate, stopping when every row's error is below ``tolerance``; only the coordinates
        ``columns`` move (default: those not held by --free)."""
        q = np.array(np.atleast_2d(q), dtype=float)
        columns = self.moving if columns is None else columns
        rows = self.rows
        best, best_norm = q.copy(), np.full(len(q), np.inf)
        for _ in range(iterations):
            out = self.kinematics.kernel(q)
            e = _error(target, out["end_effector"])[:, rows]
            norm = np.linalg.norm(e, axis=-1)
            better = norm < best_norm
            best[better], best_norm[better] = q[better], norm[better]
            if np.all(norm < tolerance):
                break
            j = out["jacobian"][:, rows, :][:, :, columns]
            damping = (0.5 * np.minimum(1.0, norm))[:, None, None] ** 2 + 1e-12
            jjt = j @ np.swapaxes(j, -1, -2) + damping * np.eye(len(rows))
            step = (np.swapaxes(j, -1, -2) @ np.linalg.solve(jjt, e[..., None]))[..., 0]
            size = np.linalg.norm(step, axis=-1, keepdims=True)
            q[:, columns] += step * np.minimum(1.0, MAX_STEP / np.maximum(size, 1e-300))
        return best

    def newton(self, targets: np.ndarray, q: np.ndarray, steps: int = 2) -> np.ndarray:
        """Gauss-Newton steps dq = J^+ e (undamped, so that a direction with a small singular value,
        which damped least squares leaves where its damping dominates, is resolved too), each row
        keeping its best iterate."""
        best = np.array(q, dtype=float)
        best_norm = np.linalg.norm(_error(targets, self.poses(best))[:, self.rows], axis=-1)
        x = best.copy()
        for _ in range(steps):
            out = self.kinematics.kernel(x)
            e = _error(targets, out["end_effector"])[:, self.rows]
            j = out["jacobian"][:, self.rows, :][:, :, self.moving]
            x[:, self.moving] += (np.linalg.pinv(j, rcond=1e-15) @ e[..., None])[..., 0]
            norm = np.linalg.norm(_error(targets, self.poses(x))[:, self.rows], axis=-1)
            better = norm < best_norm
            best[better], best_norm[better] = x[better], norm[better]
        return best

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

    def family(self, target: np.ndarray, q: np.ndarray, traced: list | None = None
               ) -> tuple[np.ndarray, tuple[str, ...], str | None]:
        """(q moved to the family's representative, free coordinates, fixed combination) or (q, (), None)
        (module docstring, "Free families"). ``traced`` collects the curved families traced so far
        for one target, (points, representative): a solution on one of them is not traced again."""
        j = self.kinematics.kernel(q[None])["jacobian"][0][self.rows][:, self.moving]
        _, sigma, vt = np.linalg.svd(j)
        if len(sigma) == 0 or len(sigma) == len(self.moving) and sigma[-1] > RANK_TOLERANCE * sigma[0]:
            return q, (), None
        v = np.zeros(self.spec.n)
        v[self.moving] = vt[-1]
        names = self.spec.coordinate_names
        involved = [i for i in range(len(v)) if abs(v[i]) > 1e-6]
        if self._stays(target, np.array([q + 0.5 * v, q - 0.5 * v])):  # a straight family (q4 + q6 at q5 = 0)
            first = involved[0]
            representative = self.dls(target, (q - (q[first] / v[first]) * v)[None], 20)[0]
        elif len(sigma) == len(self.moving) and self._curved(target, q, v):
            traced = [] if traced is None else traced
            known = [r for points, r in traced if self._distance(points, q[None]).min() < 0.75 * TRACE]
            if known:
                representative = known[0]
            else:
                points, representative = self._representative(target, q, v)
                traced.append((points, representative))
        else:
            return q, (), None
        return representative, tuple(names[i] for i in involved), self._fixed(v, involved)

    def _regular(self, q: np.ndarray) -> np.ndarray:
        """Per row of ``q``: the task Jacobian has full column rank (no family through it; the
        test of :meth:`family`, on every row in one kernel call)."""
        if len(self.rows) < len(self.moving) or not len(q):
            return np.zeros(len(q), dtype=bool)
        finite = np.nan_to_num(q)
        jacobian = self.kinematics.kernel(finite)["jacobian"][:, self.rows][:, :, self.moving]
        sigma = np.linalg.svd(jacobian, compute_uv=False)
        return sigma[:, -1] > RANK_TOLERANCE * sigma[:, 0]

    def _stays(self, target: np.ndarray, q: np.ndarray) -> bool:
        position, orientation = self.residuals(target, q)
        return max(position.max(), 0.0 if orientation is None else orientation.max()) <= ACCEPT

    def _curved(self, target: np.ndarray, q: np.ndarray, v: np.ndarray) -> bool:
        """Both probes q +/- PROBE v, taken back to the pose by damped least squares, land near
        themselves and PROBE from q: the solutions continue through q along v."""
        probes = np.array([q + PROBE * v, q - PROBE * v])
        landed = self.dls(target, probes, 20)
        away = self._distance(landed, q[None])
        return self._stays(target, landed) and bool(np.all(away > 0.5 * PROBE)) and \
            bool(np.all(self._distance(landed, probes) < 0.5 * PROBE))

    def _null(self, q: np.ndarray, previous: np.ndarray) -> np.ndarray:
        v = np.zeros(self.spec.n)
        v[self.moving] = np.linalg.svd(self.kinematics.kernel(q[None])["jacobian"][0][self.rows][:, self.moving])[2][-1]
        return v if v @ previous >= 0 else -v

    def _representative(self, target: np.ndarray, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(the traced points, the point of a curved family nearest the zero configuration,
        angles in (-pi, pi]): the family traced as a closed curve, steps of TRACE along its null
        direction each taken back to the pose, then the best point refined by golden-section
        search along the curve. The same point from any solution on the family, so that the
        family is listed once."""
        points, x, direction = [q], q, v
        for _ in range(TRACE_STEPS):
            direction = self._null(x, direction)
            x = self.dls(target, (x + TRACE * direction)[None], 10)[0]
            if not self._stays(target, x[None]):
                return np.array(points), q  # not followed round: the solution itself
            points.append(x)
            if len(points) > 3 and self._distance(x[None], q[None])[0] < 0.75 * TRACE:
                break
        else:
            return np.array(points), q
        size = self._distance(self.wrap(np.array(points)), np.zeros((1, len(q))))
        best = points[int(np.argmin(size))]
        tangent = self._null(best, direction)

        def point(s):
            return self.dls(target, (best + s * tangent)[None], 10)[0]

        def cost(s):
            return float(np.sum(self.wrap(point(s)) ** 2))

        lo, hi = -TRACE, TRACE
        golden = (math.sqrt(5) - 1) / 2
        a, b = hi - golden * (hi - lo), lo + golden * (hi - lo)
        fa, fb = cost(a), cost(b)
        for _ in range(GOLDEN_STEPS):
            if fa < fb:
                hi, b, fb = b, a, fa
                a = hi - golden * (hi - lo)
                fa = cost(a)
            else:
                lo, a, fa = a, b, fb
                b = lo + golden * (hi - lo)
                fb = cost(b)
        return np.array(points), point((lo + hi) / 2)

    def _fixed(self, v: np.ndarray, involved: list[int]) -> str | None:
        """The combination of the free coordinates the pose fixes, when one is linear: two
        coordinates, the one orthogonal to v (q4 + q6); more, a sum with signs +/-1 orthogonal
        to v (q2 + q3 + q4 + q6 for a UR arm's parallel axes at q5 = 0), else None."""
        names = self.spec.coordinate_names
        if len(involved) == 2:
            a, b = involved
            ratio = -v[a] / v[b]
            coefficient = "" if abs(abs(ratio) - 1) < 1e-9 else f"{abs(ratio):.6g}*"
            return f"{names[a]} {'+' if ratio > 0 else '-'} {coefficient}{names[b]}"
        for signs in itertools.product((1, -1), repeat=len(involved) - 1):
            signs = (1, *signs)
            if abs(sum(c * v[i] for c, i in zip(signs, involved))) < 1e-6:
                return names[involved[0]] + "".join(f" {'+' if c > 0 else '-'} {names[i]}"
                                                    for c, i in zip(signs[1:], involved[1:]))
        return None

    def _difference(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """a - b, angles mod 2 pi in (-pi, pi]."""
        d = a - b
        d[..., self.angles] = np.pi - np.mod(np.pi - d[..., self.angles], 2 * np.pi)
        return d

    def _distance(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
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
        regular = self._regular(starts)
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
            if any(self._same(q, other) for other in kept):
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

    def _same(self, a: np.ndarray, b: np.ndarray) -> bool:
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
