"""Iterative solution of the pose equations on the task rows of the compiled kinematics, every start
at once: the pose error, damped least squares and Gauss-Newton.

- The error of a pose (4, 4) against a target: e = [p_target - p; theta axis of R_target R^T],
  the position difference and the rotation vector of the orientation difference, world frame.
- Damped least squares (Wampler 1986; Buss 2004): dq = J^T (J J^T + lambda^2 I)^-1 e on the task
  rows of the geometric Jacobian, lambda = min(|e|, 1)/2 (Gauss-Newton near the solution), steps
  no longer than MAX_STEP, each start keeping its best iterate.
- Gauss-Newton: dq = J^+ e undamped, which resolves a direction with a small singular value that
  damped least squares leaves where its damping dominates.

``kinematics`` is a robotspec.compile.kinematics.KinematicsKernel (its kernel gives "end_effector"
and "jacobian" for a batch of configurations), ``rows`` the task rows of the error and Jacobian,
``columns`` the coordinates that move.
"""

from __future__ import annotations

import numpy as np

MAX_STEP = 0.3
"""The largest damped-least-squares step (rad or m, Euclidean over the coordinates)."""


def pose_error(target: np.ndarray, poses: np.ndarray) -> np.ndarray:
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


def damped_least_squares(kinematics, rows: list[int], columns: list[int], target: np.ndarray, q: np.ndarray,
                         iterations: int, tolerance: float) -> np.ndarray:
    """Damped least squares (module docstring) from every row of ``q`` at once; each row's best
    iterate, stopping when every row's error is below ``tolerance``."""
    q = np.array(np.atleast_2d(q), dtype=float)
    best, best_norm = q.copy(), np.full(len(q), np.inf)
    for _ in range(iterations):
        out = kinematics.kernel(q)
        e = pose_error(target, out["end_effector"])[:, rows]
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


def gauss_newton(kinematics, rows: list[int], columns: list[int], targets: np.ndarray, q: np.ndarray,
                 steps: int) -> np.ndarray:
    """``steps`` Gauss-Newton steps dq = J^+ e (module docstring) from every row of ``q`` towards its
    own row of ``targets``, each row keeping its best iterate."""
    def error_norm(x):
        return np.linalg.norm(pose_error(targets, kinematics.kernel(np.atleast_2d(x))["end_effector"])[:, rows], axis=-1)

    best = np.array(q, dtype=float)
    best_norm = error_norm(best)
    x = best.copy()
    for _ in range(steps):
        out = kinematics.kernel(x)
        e = pose_error(targets, out["end_effector"])[:, rows]
        j = out["jacobian"][:, rows, :][:, :, columns]
        x[:, columns] += (np.linalg.pinv(j, rcond=1e-15) @ e[..., None])[..., 0]
        norm = error_norm(x)
        better = norm < best_norm
        best[better], best_norm[better] = x[better], norm[better]
    return best
