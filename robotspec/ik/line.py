"""A straight task-space line between two poses, solved by the closed form on one branch.

The poses T(t), t in [0, 1]: the position p_A + t (p_B - p_A) and the rotation
R_A exp(t log(R_A^T R_B)) (the shortest rotation, Rodrigues' formula), every step solved
at once by the generated ik (robotspec.ik.program through robotspec.ik.solve.Solver).
The branch is the solution at t = 0 nearest (Euclidean, angles mod 2 pi) a reference
configuration when there is one (the line's first configuration: that configuration
itself, or at a wrist singularity the family's representative with the same arm
joints), else the first branch with a real solution there (the closed form's order);
each next step takes the same branch. Where that branch has no
real solution the line leaves the workspace (on that branch) and the path stops at
the last step reached; where the branch's solution jumps (a joint moves more than
JUMP (Euclidean, rad) in one step, or the nearest valid solution belongs to another branch) the
line crosses a singularity and the path goes on along the nearest solution, under
the branch it now follows. Events are data: (kind, step, t, position of the line's
pose at that step).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robotspec.spec.errors import RobotspecError

JUMP = 0.5


@dataclass(frozen=True)
class LinePath:
    """Joint values along the line, one row per step reached; ``branch`` (steps,) the
    index of the closed form's branch followed, ``names`` the branch names;
    ``events``: ("singularity" | "leaves", step, t, (x, y, z) of the line's pose there)."""

    q: np.ndarray
    t: np.ndarray
    branch: np.ndarray
    names: tuple[str, ...]
    events: tuple[tuple[str, int, float, tuple[float, float, float]], ...]


def _log(r: np.ndarray) -> np.ndarray:
    """The rotation vector theta u of a rotation matrix (theta in [0, pi])."""
    vee = 0.5 * np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    sin, cos = np.linalg.norm(vee), 0.5 * (np.trace(r) - 1.0)
    angle = np.arctan2(sin, cos)
    if sin > 1e-9:
        return vee * angle / sin
    if cos > 0:
        return vee
    # angle near pi: the axis from the symmetric part
    axis = np.sqrt(np.maximum((np.diag(r) + 1.0) / 2.0, 0.0))
    k = int(np.argmax(axis))
    axis = (r[:, k] + r[k, :]) / (4.0 * axis[k]) if axis[k] > 0 else axis
    return axis / np.linalg.norm(axis) * angle


def _exp(v: np.ndarray) -> np.ndarray:
    """Rodrigues: exp of the skew matrix of v."""
    angle = np.linalg.norm(v)
    if angle < 1e-15:
        return np.eye(3)
    k = v / angle
    s = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * s + (1 - np.cos(angle)) * (s @ s)


def line_poses(a: np.ndarray, b: np.ndarray, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """(t, poses (steps, 4, 4)) evenly spaced on the straight line from pose a to pose b."""
    t = np.linspace(0.0, 1.0, steps)
    relative = _log(a[:3, :3].T @ b[:3, :3])
    poses = np.tile(np.eye(4), (steps, 1, 1))
    for i, s in enumerate(t):
        poses[i, :3, :3] = a[:3, :3] @ _exp(s * relative)
        poses[i, :3, 3] = a[:3, 3] + s * (b[:3, 3] - a[:3, 3])
    return t, poses


def line_path(solver, a: np.ndarray, b: np.ndarray, steps: int, reference: np.ndarray | None = None) -> LinePath:
    """Solve the line from pose ``a`` to pose ``b`` (4 x 4, world frame, tool included) on the
    branch nearest the configuration ``reference`` at ``a`` (module docstring)."""
    if solver.method != "closed form":
        raise RobotspecError(f"--line follows a branch of the closed form; {solver.spec.name} has none "
                             "(robotspec ik SPEC says why)")
    t, poses = line_poses(a, b, steps)
    solutions, valid = solver.closed_form(poses)
    angles = solver.angles

    def distance(q, to):
        d = q - to
        d[..., angles] = np.pi - np.mod(np.pi - d[..., angles], 2 * np.pi)
        return np.sqrt(np.sum(d * d, axis=-1))

    if reference is not None:
        first = np.where(valid[0], distance(np.nan_to_num(solutions[0]), reference), np.inf)
    else:
        first = np.where(valid[0], np.arange(len(valid[0]), dtype=float), np.inf)
    branch = int(np.argmin(first))
    if not np.isfinite(first[branch]):
        x, y, z = (float(v) for v in a[:3, 3])
        raise RobotspecError(f"the first pose of the line (position [{x:.6g}, {y:.6g}, {z:.6g}]) has no "
                             "closed-form solution: it is out of reach")

    def where(i):
        return tuple(float(v) for v in poses[i, :3, 3])

    path, branches, events = [solutions[0, branch]], [branch], []
    for i in range(1, steps):
        if not valid[i, branch]:
            candidates = np.where(valid[i], distance(np.nan_to_num(solutions[i]), path[-1]), np.inf)
            nearest = int(np.argmin(candidates))
            if not np.isfinite(candidates[nearest]) or candidates[nearest] > JUMP:
                events.append(("leaves", i, float(t[i]), where(i)))
                break
            events.append(("singularity", i, float(t[i]), where(i)))
            branch = nearest
        elif distance(solutions[i, branch], path[-1]) > JUMP:
            candidates = np.where(valid[i], distance(np.nan_to_num(solutions[i]), path[-1]), np.inf)
            branch = int(np.argmin(candidates))
            events.append(("singularity", i, float(t[i]), where(i)))
        path.append(solutions[i, branch])
        branches.append(branch)
    q = np.array(path)
    q[:, angles] = np.unwrap(q[:, angles], axis=0)
    return LinePath(q, t[:len(q)], np.array(branches), tuple(solver.branches), tuple(events))
