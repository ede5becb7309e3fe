"""A redundant arm (seven joints for the six task directions) at one target (robotspec.ik.solve.Solver
mixes this in): one joint held and the other six solved by elimination (``ik --free``), the solutions
over a range of the held joint's values, and an SRS arm's solutions at given arm angles (``ik --swivel``).

- Holding a joint folds it into the chain (robotspec.ik.elimination.Chain.locked), which leaves the
  general 6-joint arm of robotspec.ik.elimination; ``ik`` holds robotspec.ik.methods.default_free
  when no joint is named.
- With ``--near`` the solution damped least squares reaches from the given configuration with every
  joint moving is listed first: the point of the family it lies closest to, locally.
- An SRS arm (spherical shoulder and wrist) at an arm angle psi is solved by robotspec.ik.swivel,
  each solution checked by the spec's forward kinematics to ACCEPT.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import replace

import numpy as np

from robotspec.ik.methods import default_free, srs_of_kinematics
from robotspec.ik.solution import ACCEPT, POLISH, IKResult, Solution
from robotspec.spec.errors import RobotspecError


class RedundantArm:
    """The redundant-arm methods of robotspec.ik.solve.Solver, which provides ``spec``, ``form``,
    ``kinematics``, ``rows``, ``limits``, ``held`` and ``moving`` (set here by :meth:`hold`),
    ``elimination`` and the methods ``solve``, ``dls``, ``residuals``, ``wrap``, ``within_limits``,
    ``same_configuration`` and ``seeds``."""

    def hold(self, free: Mapping[str, float]) -> None:
        """Hold the coordinates named in ``free`` at their values (``ik --free``) and solve the other six by
        elimination (robotspec.ik.elimination on the chain with those joints folded in), or, where the elimination
        is singular and the first or last joint is held, by the six joints' closed form (:meth:`closed_held`:
        an SRS arm's first joint)."""
        from robotspec.ik.elimination import Elimination, chain_of
        names = list(self.spec.coordinate_names)
        unknown = [name for name in free if name not in names]
        if unknown:
            raise RobotspecError(f"--free {unknown[0]}: not a coordinate; the coordinates are {', '.join(names)}")
        if self.form.found or self.spec.n - len(free) != 6 or len(self.rows) != 6:
            raise RobotspecError(f"--free holds joints of a redundant arm until six are left for the six task "
                                 f"directions; {self.spec.name} has {self.spec.n} joints and {len(self.rows)} "
                                 f"task directions")
        chain = chain_of(self.kinematics, self.spec.n)
        if chain is None:
            raise RobotspecError("--free: the elimination needs revolute or prismatic joints, each driven by its own coordinate")
        held = {names.index(name): float(value) for name, value in free.items()}
        self.moving = [i for i in range(self.spec.n) if i not in held]
        self._ik = None
        elimination = Elimination(chain.locked(held))
        if elimination.reason is None:
            self.held, self.elimination = held, elimination
            return
        closed = self.closed_held(next(iter(free))) if len(free) == 1 else None
        if closed is None:
            joints = ", ".join(free)
            raise RobotspecError(f"--free {joints}: with {joints} held the other six joints' equations are singular "
                                 f"in every ordering of the loop (special axes) and have no closed form; hold another "
                                 f"joint (robotspec ik SPEC names the default)")
        (value,) = held.values()
        ik, self.branches = closed
        self._ik = lambda poses: ik(poses, value)
        self.held, self.elimination = held, None

    def closed_held(self, name: str):
        """(ik(T, v), its branch names): the generated NumPy of the six joints' closed form with ``name``, the first
        or the last joint, held at v (robotspec.ik.held, robotspec.ik.held_code), derived once per joint; None
        where the joint is a middle one or the six have no closed form."""
        cache = self.__dict__.setdefault("_closed_held", {})
        if name not in cache:
            from robotspec.ik.held import closed_six, held_joint
            from robotspec.ik.held_code import numpy_source
            cache[name] = None
            try:
                joint, _ = held_joint(self, name, None)
            except RobotspecError:
                return None
            six = closed_six(self, joint, 0.0, self.overrides)
            if six is not None:
                namespace: dict = {}
                source = numpy_source(six, self.spec.name, self.spec.coordinate_names)
                exec(compile(source, "<robotspec.ik.held_code>", "exec"), namespace)  # generated: numbers and names only
                cache[name] = (namespace["ik"], namespace["BRANCHES"])
        return cache[name]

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
                        f"{self.method}, {name} held", tuple(solutions), distance)

    @property
    def srs(self):
        """robotspec.ik.swivel.SRS of a 7-joint SRS arm (a 6-direction task), else None."""
        if not hasattr(self, "_srs"):
            self._srs = srs_of_kinematics(self.kinematics, self.spec) if len(self.rows) == 6 else None
        return self._srs

    def swivel_arm(self):
        """:attr:`srs`, or RobotspecError (``--swivel``) where the arm is not an SRS arm."""
        if self.srs is None:
            raise RobotspecError(f"--swivel is for an SRS arm (7 revolute joints, axes 1-3 meeting in a shoulder, 5-7 in "
                                 f"a wrist, axis 4 meeting axis 3); {self.spec.name} is not one (--free holds a joint "
                                 "instead)")
        return self.srs

    def solve_swivel(self, target, psis) -> IKResult:
        """An SRS arm's solutions at ``target``: every solution at each arm angle of ``psis``
        (robotspec.ik.swivel; branch "psi = value, elbow +, shoulder -, wrist +"), each checked by the
        spec's fk to ACCEPT, angles in (-pi, pi]."""
        target = np.asarray(target, dtype=float)
        solutions: list[Solution] = []
        kept: list[np.ndarray] = []
        from robotspec.ik.swivel import BRANCHES
        psis = [float(psi) for psi in psis]
        found, produced = self.srs.solve_many(np.repeat(target[None], len(psis), axis=0), psis)   # every psi at once
        rows = np.argwhere(produced)
        if len(rows):
            q = self.wrap(found[produced])
            position, orientation = self.residuals(target, q)
            for row, (i, k), p, o in zip(q, rows, position, orientation):
                if p > ACCEPT or o > ACCEPT or any(self.same_configuration(row, other) for other in kept):
                    continue
                kept.append(row)
                solutions.append(Solution(tuple(float(x) for x in row), f"psi = {psis[i]:.6g}, {BRANCHES[k]}",
                                          float(p), float(o), self.within_limits(row), (), None))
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
