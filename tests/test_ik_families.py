"""At a singular pose ``robotspec ik --target`` lists one solution per free family and names
the combination the pose fixes (issue 14), checked with tests/reference.py's fk of the
typed DH rows of tests/test_ik.py and a Gauss-Newton written here, not with robotspec:

- PUMA 560 at q5 = 0: the arm configuration whose wrist axes line up is one family,
  q4 + t, q6 - t reaching the pose for every t (so only q4 + q6 is fixed); the other
  arm configurations are isolated solutions (full-rank Jacobian);
- UR5 at q5 = 0: joints 2, 3, 4 and 6 are parallel, so on that shoulder branch the arm is
  a planar 4R with a one-parameter self-motion; moving q6 and solving q2, q3, q4 again
  (Gauss-Newton on the reference fk, below) reaches the pose with q2 + q3 + q4 + q6
  unchanged. How many families: in frame 1 the joint-6 axis meets the plane at a point P
  the pose fixes, o3 lies on the circle of radius d5 about P, and the elbow's 2R reaches
  it where |o3| is within [||a2| - |a3||, |a2| + |a3|]. Each arc of the circle the 2R
  reaches is one family (elbow up and down meet at its ends); the whole circle reached is
  two (up and down never meet).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import reference as ref
from test_ik import ROBOTS, UR5, angle_mask, fk_reference, robot, solver, wrapped_difference


def least_squares(error, x0, steps: int = 50) -> np.ndarray:
    """Gauss-Newton on error(x) with a central-difference Jacobian (numpy only): x with |error| small."""
    x = np.array(x0, dtype=float)
    for _ in range(steps):
        e = error(x)
        if np.abs(e).max() < 1e-14:
            break
        J = np.stack([(error(x + h) - error(x - h)) / 2e-7 for h in np.eye(len(x)) * 1e-7], axis=1)
        x = x - np.linalg.lstsq(J, e, rcond=None)[0]
    return x


def isolated(rows, q) -> bool:
    sigma = np.linalg.svd(ref.jacobian_geometric(robot(rows), q), compute_uv=False)
    return sigma[-1] > 1e-6 * sigma[0]


@pytest.mark.parametrize("q", [[0.4, 0.9, -1.2, 0.7, 0.0, -0.2], [-1.1, 0.3, 0.5, -2.0, 0.0, 1.3]])
def test_puma_wrist_family(q):
    rows = ROBOTS["puma560"][2]
    q = np.array(q)
    pose = fk_reference(rows, q)[0]
    result = solver("puma560").solve(pose)
    family = [s for s in result.solutions if s.free]
    assert len(family) == 1 and family[0].free == ("q4", "q6") and family[0].fixed == "q4 + q6"
    x = np.array(family[0].q)
    assert np.allclose(x[:3], q[:3], atol=1e-9) and abs(x[3]) < 1e-9  # the arm of q, its first free joint 0
    for t in (-2.0, 0.7, 3.0):  # the whole family reaches the pose
        assert np.abs(fk_reference(rows, x + t * np.array([0, 0, 0, 1, 0, -1])) - pose).max() < 1e-9
    others = [np.array(s.q) for s in result.solutions if not s.free]
    assert len(others) == 6 and all(isolated(rows, y) for y in others)
    assert all(np.abs(fk_reference(rows, y) - pose).max() < 1e-9 for y in others)


def ur_families(pose: np.ndarray, q1: float) -> int:
    """The families of the UR5 at a pose with s5 = 0 on the shoulder branch q1 (module docstring)."""
    _, a2, a3, _, d5, _ = UR5
    model = robot(ROBOTS["ur5"][2])
    p = (np.linalg.inv(ref.link_transform(model, 0, q1)) @ pose)[:2, 3]
    phi = np.linspace(0, 2 * np.pi, 7200, endpoint=False)
    o3 = p[None] + d5 * np.stack([np.cos(phi), np.sin(phi)], 1)
    radius = np.linalg.norm(o3, axis=1)
    reach = (radius > abs(abs(a2) - abs(a3))) & (radius < abs(a2) + abs(a3))
    if reach.all():
        return 2
    return int(np.sum(reach & ~np.roll(reach, 1)))  # arcs: where reach starts


@pytest.mark.parametrize("q", [[0.3, -1.2, 1.1, -0.7, 0.0, 0.4], [0.3, -1.2, 0.05, -0.7, 0.0, 0.4],
                               [1.0, 0.5, -2.9, 1.0, 0.0, -2.0], [-2.2, -0.4, 2.8, 0.3, 0.0, 1.1]])
def test_ur5_planar_family(q):
    rows = ROBOTS["ur5"][2]
    angles = angle_mask(rows)
    q = np.array(q)
    pose = fk_reference(rows, q)[0]
    result = solver("ur5").solve(pose)
    family = [s for s in result.solutions if s.free]
    expected = ur_families(pose, q[0])
    assert expected >= 1 and len(family) == expected
    for s in family:
        x = np.array(s.q)
        assert s.free == ("q2", "q3", "q4", "q6") and s.fixed == "q2 + q3 + q4 + q6"
        assert abs(math.remainder(x[0] - q[0], 2 * math.pi)) < 1e-9 and abs(x[4]) < 1e-9
        assert np.abs(fk_reference(rows, x) - pose).max() < 1e-9
        for dq6 in (0.05, -0.05):  # another member: q6 moved, q2, q3, q4 solved again
            def error(y):
                return (fk_reference(rows, np.array([x[0], *y, 0.0, x[5] + dq6]))[0] - pose)[:3].ravel()
            fit = least_squares(error, x[1:4])
            assert np.abs(error(fit)).max() < 1e-12
            assert abs(math.remainder(fit.sum() + dq6 - x[1:4].sum(), 2 * math.pi)) < 1e-9
    others = [np.array(s.q) for s in result.solutions if not s.free]
    assert all(isolated(rows, y) and np.abs(fk_reference(rows, y) - pose).max() < 1e-9 for y in others)
    for a in range(len(result.solutions)):  # no solution listed twice
        for b in range(a):
            assert np.abs(wrapped_difference(np.array(result.solutions[a].q), np.array(result.solutions[b].q),
                                             angles)).max() > 1e-6
