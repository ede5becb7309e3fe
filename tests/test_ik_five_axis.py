"""A five-axis arm (example-robot-data's so100, its gripper joint locked): what it reaches and every solution.

Oracle: Pinocchio's forward kinematics of the URDF (read by Pinocchio itself). At 200 seeded
configurations the pose is on the set the arm reaches (roll axis coplanar with the base axis,
robotspec.ik.reach), ik(fk(q)) contains q and every solution reproduces the pose to 1e-9; a
many-start damped least-squares search finds no solution the closed form misses. A target
turned off that set is solved at the least rotation of its orientation the arm reaches at its
position: the position reproduced to 1e-9, the orientation that rotation away, no larger than
the turn applied, and equal to what SLSQP finds minimising the orientation error over the
joints with the position as a constraint (Pinocchio's fk throughout).
"""

from __future__ import annotations

import json
import os
import sys

import numpy as np
import pytest
from robotspec.ik.solve import Solver
from robotspec.spec.loader import load_spec

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from example_robots import PinocchioFK, assert_inverts, urdf, wrapped  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.fixture(scope="module")
def so100(tmp_path_factory):
    path = urdf("so100", tmp_path_factory.mktemp("so100"), locked=("gripper",))
    solver = Solver(load_spec(path))
    return path, solver, PinocchioFK(path, "jaw", solver.spec.coordinate_names)


def rotation(w: np.ndarray) -> np.ndarray:
    """exp([w]x) by scipy (independent of robotspec.ik.reach)."""
    from scipy.spatial.transform import Rotation
    return Rotation.from_rotvec(w).as_matrix()


def angle_between(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.arccos(np.clip((np.trace(a.T @ b) - 1) / 2, -1, 1)))


def test_reachable_poses_all_solutions(so100):
    path, solver, fk = so100
    assert solver.method == "closed form" and solver.five is not None
    q = np.random.default_rng(100).uniform(-2.5, 2.5, (200, 5))
    poses = fk(q)
    assert max(solver.five.offset(pose) for pose in poses) < 1e-12
    solutions, valid = solver.closed_form(poses)
    assert_inverts(fk, q, poses, solutions, valid)
    assert solutions.shape[1] == 4
    rng = np.random.default_rng(1)
    for pose, rows, mask in zip(poses[:4], solutions, valid):
        starts = rng.uniform(-np.pi, np.pi, (128, 5))
        found = solver.wrap(solver.dls(pose, starts, 200))
        position, orientation = solver.residuals(pose, found)
        for row in found[np.maximum(position, orientation) < 1e-10]:
            assert np.abs(wrapped(rows[mask] - row)).max(axis=-1).min() < 1e-6, row


def test_target_off_the_reachable_set_gets_the_nearest_orientation(so100):
    from scipy.optimize import minimize
    path, solver, fk = so100
    rng = np.random.default_rng(7)
    q = rng.uniform(-2.0, 2.0, (20, 5))
    for k, pose in enumerate(fk(q)):
        target = pose.copy()
        w = rng.normal(size=3)
        target[:3, :3] = rotation(0.3 * w / np.linalg.norm(w)) @ pose[:3, :3]
        result = solver.solve(target)
        reached = result.reached
        assert reached is not None and reached.offset > 1e-6
        assert reached.angle <= 0.3 + 1e-12
        assert result.solutions
        found = fk(np.array([s.q for s in result.solutions]))
        assert np.abs(found[:, :3, 3] - target[:3, 3]).max() < 1e-9
        for pose_found in found:
            assert abs(angle_between(target[:3, :3], pose_found[:3, :3]) - reached.angle) < 1e-9
        if k < 3:   # the least rotation: SLSQP over the joints, position constrained, from each solution
            def cost(x):
                return 1 - np.trace(target[:3, :3].T @ fk(x)[0][:3, :3])
            best = min(angle_between(target[:3, :3], fk(minimize(
                cost, np.array(s.q), method="SLSQP", options={"ftol": 1e-15, "maxiter": 300},
                constraints=[{"type": "eq", "fun": lambda x: fk(x)[0][:3, 3] - target[:3, 3]}]).x)[0][:3, :3])
                for s in result.solutions)
            assert abs(best - reached.angle) < 1e-8, (best, reached.angle)


def test_command_states_what_it_reaches(so100):
    """The derivation's statement and a target off the reachable set, rendered from the fixture's solver
    (the command would derive the closed form again: seconds), both JSON documents valid."""
    import jsonschema
    from robotspec.render.ik import render_ik
    path, solver, _ = so100
    text = str(render_ik(solver.form, "text", None, reach=solver.five))
    assert "reaches: a five-axis arm reaches a pose only when its roll axis (wrist_roll) lies in the arm's plane " \
           "through the base axis (shoulder_pan)" in text
    schema = json.load(open(os.path.join(ROOT, "docs", "schema", "ik.schema.json")))
    document = json.loads(render_ik(solver.form, "json", None, reach=solver.five))
    jsonschema.validate(document, schema)
    assert document["reach"] == {"base_joint": "shoulder_pan", "roll_joint": "wrist_roll"}
    from robotspec.ik.target import xyz_rpy_pose
    result = solver.solve(xyz_rpy_pose((0.1, -0.2, 0.15), (0.0, 1.0, 0.0)))
    document = json.loads(render_ik(solver.form, "json", result))
    jsonschema.validate(document, schema)
    assert document["reached"]["offset"] > 0.01 and document["reached"]["roll_joint"] == "wrist_roll"
    assert len(document["solutions"]) == 4
