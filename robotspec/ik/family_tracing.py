"""Free families of numeric solutions: a solution where the task Jacobian loses rank, followed along
its null direction and represented once (robotspec.ik.solve.Solver mixes this in).

At a solution q where the task Jacobian loses rank, the null direction v (the last right singular
vector) is followed 0.5 rad both ways; if the pose stays put the solution is one of a straight
family, the joints along v are free and their combination orthogonal to v (q4 + q6 at q5 = 0 for a
PUMA's wrist) is what the pose fixes; it is represented once, moved along v so that its first free
joint is 0. Otherwise (a square task Jacobian) the family may be curved: from q +/- PROBE v damped
least squares goes back to the pose at about PROBE from q (an isolated solution pulls it back to q).
A UR arm at q5 = 0 is one: its joints 2, 3, 4 and 6 are parallel, a planar 4R with a one-parameter
self-motion, along which q2 + q3 + q4 + q6 (the sum with the signs orthogonal to v) is fixed. Its
representative is the point of the family nearest the zero configuration (the closed curve traced
in TRACE steps of predictor (along the null direction) and corrector (damped least squares back to
the pose), the best point refined by golden-section search along the curve), the same from every
solution on it, so the family is listed once.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from robotspec.ik.solution import ACCEPT

RANK_TOLERANCE = 1e-8
"""The task Jacobian has lost rank when its smallest singular value is below this times its largest."""
PROBE = 0.05
"""The step (rad or m) along a null direction when testing for a curved family."""
TRACE = 0.1
"""The step (rad or m) along a curved family when tracing it."""
TRACE_STEPS = 4000
GOLDEN_STEPS = 48


class FamilyTracing:
    """The family methods of robotspec.ik.solve.Solver, which provides ``kinematics``, ``rows`` (task
    rows), ``moving`` (the coordinates not held), ``spec`` and the methods ``dls`` (damped least
    squares), ``residuals``, ``wrap`` and ``joint_distance``."""

    def family(self, target: np.ndarray, q: np.ndarray, traced: list | None = None
               ) -> tuple[np.ndarray, tuple[str, ...], str | None]:
        """(q moved to the family's representative, free coordinates, fixed combination) or (q, (), None)
        (module docstring). ``traced`` collects the curved families traced so far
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
            known = [r for points, r in traced if self.joint_distance(points, q[None]).min() < 0.75 * TRACE]
            if known:
                representative = known[0]
            else:
                points, representative = self._representative(target, q, v)
                traced.append((points, representative))
        else:
            return q, (), None
        return representative, tuple(names[i] for i in involved), self._fixed(v, involved)

    def full_rank(self, q: np.ndarray) -> np.ndarray:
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
        away = self.joint_distance(landed, q[None])
        return self._stays(target, landed) and bool(np.all(away > 0.5 * PROBE)) and \
            bool(np.all(self.joint_distance(landed, probes) < 0.5 * PROBE))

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
            if len(points) > 3 and self.joint_distance(x[None], q[None])[0] < 0.75 * TRACE:
                break
        else:
            return np.array(points), q
        size = self.joint_distance(self.wrap(np.array(points)), np.zeros((1, len(q))))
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
