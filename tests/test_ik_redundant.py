"""Redundant (7-joint) arms: one joint held (``ik --free``), the other six by elimination.

Against Pinocchio's fk of example-robot-data's URDFs (the Panda with its fingers locked, the
xArm7): at 10,000 seeded configurations with the default held joint at 0.3 rad, ik(fk(q))
with that joint held at 0.3 contains q and every solution reproduces the pose (1e-9, the
first 2,000 with Pinocchio, all with robotspec's fk to 1e-10); with the held joint at
several values, one of them the configuration's, the family's points contain q. The
command: the default held joint named, --free with values, --near listing first the
solution reached from a configuration (the configuration itself when it reaches the pose).
"""

from __future__ import annotations

import json
import os
import sys

import numpy as np
import pytest
from typer.testing import CliRunner

from robotspec.cli import app
from robotspec.ik.solve import Solver
from robotspec.spec.loader import load_spec

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from example_robots import PinocchioFK, assert_inverts, urdf, wrapped  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ARMS = {"panda": (("panda_finger_joint1", "panda_finger_joint2"), "panda_hand_tcp", "panda_joint7"),
        "xarm7": ((), "link7", "joint7")}


@pytest.fixture(scope="module", params=sorted(ARMS))
def arm(request, tmp_path_factory):
    locked, frame, default = ARMS[request.param]
    path = urdf(request.param, tmp_path_factory.mktemp(request.param), locked)
    solver = Solver(load_spec(path))
    return request.param, solver, PinocchioFK(path, frame, solver.spec.coordinate_names), default


def test_default_free_joint_and_held_solutions_invert_pinocchio_fk(arm):
    name, solver, fk, default = arm
    assert solver.spec.n == 7 and solver.method == "numeric"
    assert solver.default_free() == default
    index = list(solver.spec.coordinate_names).index(default)
    q = np.random.default_rng(21).uniform(-2.8, 2.8, (10_000, 7))
    q[:, index] = 0.3
    poses = fk(q)
    solver.hold({default: 0.3})
    solutions, valid = solver.eliminated(poses)
    assert np.abs(solutions[valid][:, index] - 0.3).max() < 1e-15   # held (wrapped into (-pi, pi])
    assert_inverts(fk, q[:2_000], poses[:2_000], solutions[:2_000], valid[:2_000], noise=1e-12)
    distance = np.where(valid, np.abs(wrapped(solutions - q[:, None])).max(axis=-1), np.inf).min(axis=1)
    assert np.mean(distance < 1e-9) > 0.999, np.sort(distance)[-5:]
    own = solver.poses(solutions[valid])
    assert np.abs(own - np.repeat(poses[:, None], solutions.shape[1], 1)[valid]).max() < 1e-10


def test_family_points_contain_the_configuration(arm):
    name, solver, fk, default = arm
    index = list(solver.spec.coordinate_names).index(default)
    for q in np.random.default_rng(4).uniform(-2.5, 2.5, (4, 7)):
        pose = fk(q)[0]
        values = [-1.0, float(q[index]), 1.5]
        result = solver.solve_family(pose, default, values, near=q + 0.05)
        found = np.array([s.q for s in result.solutions])
        assert np.abs(fk(found) - pose).max() < 1e-9
        assert result.solutions[0].branch == "nearest the given configuration"
        assert np.abs(wrapped(found[1:] - q)).max(axis=-1).min() < 1e-9
        assert {s.branch for s in result.solutions[1:]} <= {f"{default} = {v:.6g}" for v in values}


def test_command_free_near_and_default():
    spec = os.path.join(ROOT, "specs", "panda.yaml")
    result = CliRunner().invoke(app, ["ik", spec])
    assert result.exit_code == 0 and "by default q7" in result.output, result.output
    result = CliRunner().invoke(app, ["ik", spec, "--target-of", "ready", "--free", "q7=pi/4,0.3", "--near", "ready",
                                      "--format", "json"])
    assert result.exit_code == 0, result.output
    document = json.JSONDecoder().raw_decode(result.output[result.output.index("{"):])[0]   # warnings follow
    assert document["method"] == "elimination, q7 held"
    ready = [0, -np.pi / 4, 0, -3 * np.pi / 4, 0, np.pi / 2, np.pi / 4]
    first = document["solutions"][0]
    assert first["branch"] == "nearest the given configuration"
    assert np.allclose([first["q"][f"q{i + 1}"] for i in range(7)], ready, atol=1e-9)
    held = [s for s in document["solutions"] if s["branch"] == "q7 = 0.785398"]
    assert any(np.allclose([s["q"][f"q{i + 1}"] for i in range(7)], ready, atol=1e-9) for s in held)
    result = CliRunner().invoke(app, ["ik", spec, "--target-of", "ready", "--free", "q7", "--samples", "3"])
    assert result.exit_code == 0 and "a redundant arm: the solutions form a one-parameter family" in result.output
    for args, message in ((["--free", "q9=1"], "not a coordinate"), (["--free", "q7", "--samples", "0"], "--samples 0"),
                          (["--free", "q7=1", "--samples", "3"], "lists the values")):
        result = CliRunner().invoke(app, ["ik", spec, "--target-of", "ready", *args])
        assert result.exit_code != 0 and message in result.output + str(result.exception), (args, result.output)


HELD_JOINT_4 = {"panda": -3 * np.pi / 4, "xarm7": 1.0}
"""Joint 4 held within its limits (the Panda's ready value; its URDF zero is outside [-3.07, -0.07] and puts
axes 3 and 5 on one line, five directions left)."""


def test_joint_4_held_solved_by_elimination(arm):
    """Issue 25: the Panda with joint 4 locked fell back to numeric (EAIK: 8 solutions a pose); held within
    its limits the other six are solved by elimination: at 200 configurations ik(fk(q)) contains q and
    reproduces the pose (Pinocchio), 8 solutions a pose for the Panda."""
    name, solver, fk, _ = arm
    joint = solver.spec.coordinate_names[3]
    q = np.random.default_rng(44).uniform(-2.8, 2.8, (200, 7))
    q[:, 3] = HELD_JOINT_4[name]
    poses = fk(q)
    solver.hold({joint: HELD_JOINT_4[name]})
    solutions, valid = solver.eliminated(poses)
    assert_inverts(fk, q, poses, solutions, valid, noise=1e-12)
    if name == "panda":
        assert np.all(valid.sum(axis=1) == 8)
