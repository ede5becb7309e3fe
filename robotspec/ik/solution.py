"""What ``ik`` answers for one target pose: each solution with its branch, fk residuals, limit flag
and family (:class:`Solution`), the pose a five-axis arm is solved at instead (:class:`Reached`), and
all of them with the method used (:class:`IKResult`); and the tolerances a solution is judged by.

A candidate is a solution when forward kinematics reproduces the target to ACCEPT in position
(|p - p_target|, m) and orientation (the angle of R_target^T R, rad); two solutions closer than SAME
in every coordinate (angles mod 2 pi) are one.
"""

from __future__ import annotations

from dataclasses import dataclass

ACCEPT = 1e-9
"""A solution reproduces the target to this (m and rad)."""
POLISH = 1e-12
"""A candidate off by more than this (m, rad) is polished by damped least squares (robotspec.ik.solve);
a hundredth of it is the polish's stopping tolerance."""
SAME = 1e-7
"""Two solutions closer than this (rad or m, in every coordinate) are one."""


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
    there is none. ``method``: "closed form", "elimination" or "numeric" (robotspec.ik.solve.Solver.method),
    "elimination, NAME held" or "swivel" (robotspec.ik.redundant)."""

    coordinates: tuple[str, ...]
    target: tuple[tuple[float, ...], ...]
    method: str
    solutions: tuple[Solution, ...]
    distance: tuple[float, float | None] | None
    reached: "Reached | None" = None

    @property
    def reachable(self) -> bool:
        return bool(self.solutions)

