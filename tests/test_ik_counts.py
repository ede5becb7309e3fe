"""How many solutions the closed form finds, against counts found without it (issue 14).

Two oracles, neither importing robotspec:

- a numeric multi-start solver written here: damped least squares on the typed DH rows
  of tests/test_ik.py (a vectorized standard-DH product), from SEEDS seeded random
  configurations (prismatic strokes of either sign), every converged one (task error
  below 1e-10 and, where orientation is a task direction, the pose to 1e-9) kept once
  (angles mod 2 pi). At each of POSES seeded poses per robot it must
  find exactly the closed form's valid solutions: none missed, none extra;
- for the UR5, the count by the structure of UR arms (tests/test_ik.py ``ur_count``, at
  the 10,000 configurations of the generated-ik test).
"""

from __future__ import annotations

import math
import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from test_ik import ROBOTS, configurations, fk_reference, generated_ik, wrapped_difference  # noqa: E402

SEEDS = 600
POSES = 8
TASK = {"scara": [0, 1, 2, 5], "planar3r": [0, 1, 5], "planar2r": [0, 1]}
"""Rows of [v; w] the pose fixes where not all six (the task directions)."""


def dh_batch(rows, q: np.ndarray) -> np.ndarray:
    """(N, 4, 4): A_1 ... A_n, A = Rz(theta) Tz(d) Tx(a) Rx(alpha), for every row of q."""
    q = np.atleast_2d(q)
    pose = np.tile(np.eye(4), (len(q), 1, 1))
    for j, (joint, a, alpha, d, theta) in enumerate(rows):
        th = theta + (q[:, j] if joint == "R" else 0.0)
        dd = d + (q[:, j] if joint == "P" else 0.0)
        c, s, ca, sa = np.cos(th), np.sin(th), math.cos(alpha), math.sin(alpha)
        link = np.zeros((len(q), 4, 4))
        link[:, 0] = np.stack([c, -s * ca, s * sa, a * c], -1)
        link[:, 1] = np.stack([s, c * ca, -c * sa, a * s], -1)
        link[:, 2, 1], link[:, 2, 2], link[:, 2, 3], link[:, 3, 3] = sa, ca, dd, 1.0
        pose = pose @ link
    return pose


def _error(target: np.ndarray, poses: np.ndarray, task) -> np.ndarray:
    """[p_t - p, vee(R_t R^T)] on the task rows."""
    e = np.empty((len(poses), 6))
    e[:, :3] = target[:3, 3] - poses[:, :3, 3]
    r = target[:3, :3] @ np.swapaxes(poses[:, :3, :3], 1, 2)
    e[:, 3:] = 0.5 * np.stack([r[:, 2, 1] - r[:, 1, 2], r[:, 0, 2] - r[:, 2, 0], r[:, 1, 0] - r[:, 0, 1]], 1)
    return e[:, task]


def numeric_solutions(rows, target: np.ndarray, task, rng) -> list[np.ndarray]:
    """Every distinct solution the multi-start damped least squares converges to."""
    n = len(rows)
    prismatic = np.array([row[0] == "P" for row in rows])
    q = rng.uniform(-np.pi, np.pi, (SEEDS, n))
    q[:, prismatic] = rng.uniform(-1.5, 1.5, (SEEDS, int(prismatic.sum())))
    h = 1e-7
    for _ in range(80):
        e = _error(target, dh_batch(rows, q), task)
        jac = np.empty((SEEDS, len(task), n))
        for j in range(n):  # forward differences: d(pose)/dq = -d(error)/dq
            dq = np.zeros(n)
            dq[j] = h
            jac[:, :, j] = -(_error(target, dh_batch(rows, q + dq), task) - e) / h
        damping = (0.1 * np.minimum(np.linalg.norm(e, axis=1), 1.0)) ** 2 + 1e-12
        jt = np.swapaxes(jac, 1, 2)
        step = np.linalg.solve(jt @ jac + damping[:, None, None] * np.eye(n), jt @ e[..., None])[..., 0]
        size = np.linalg.norm(step, axis=1, keepdims=True)
        q = q + step * np.minimum(1.0, 0.5 / np.maximum(size, 1e-300))
    poses = dh_batch(rows, q)
    converged = np.linalg.norm(_error(target, poses, task), axis=1) < 1e-10
    if any(row >= 3 for row in task):  # vee(R_t R^T) also vanishes at a half turn: compare the rotations
        converged &= np.abs(poses - target).max(axis=(1, 2)) < 1e-9
    angles = ~prismatic
    found: list[np.ndarray] = []
    for x in q[converged]:
        if not any(np.abs(wrapped_difference(x, y, angles)).max() < 1e-6 for y in found):
            found.append(x)
    return found


@pytest.mark.parametrize("name", ["puma560", "stanford", "seedq1", "ur5", "scara", "planar3r", "planar2r"])
def test_closed_form_misses_no_real_solution(name):
    rows = ROBOTS[name][2]
    task = TASK.get(name, list(range(6)))
    angles = np.array([row[0] == "R" for row in rows])
    q = configurations(rows, POSES, seed=40 + len(name))
    poses = fk_reference(rows, q)
    solutions, valid = generated_ik(name)["ik"](poses)
    rng = np.random.default_rng(7)
    for pose, closed, ok in zip(poses, solutions, valid):
        closed = closed[ok]
        numeric = numeric_solutions(rows, pose, task, rng)
        assert len(numeric) == len(closed), (name, len(numeric), len(closed))
        for x in numeric:  # each numeric solution is one of the closed form's
            assert np.abs(wrapped_difference(closed, x[None], angles)).max(axis=-1).min() < 1e-6, (name, x)
