"""The general 6R by elimination (robotspec.ik.elimination) against independent forward kinematics.

Arms with no closed form: the seed's Q6 arm (issue 25: its joints 2-4 are parallel but the
wrist offsets keep it from decoupling; tests/test_ik.py's typed DH rows and
tests/reference.py's fk), the Panda with joint 7 locked (a 6R; Pinocchio's fk of the
example-robot-data URDF), and a UR5 with 0.005 rad of calibration error on the twists of
joints 2 and 3 (typed here: its axes 2, 3, 4 nearly but not exactly parallel, so the nominal
closed form does not apply and is not used). At 10,000 seeded configurations each:
ik(fk(q)) contains q (angles mod 2 pi, 1e-9; next to a singularity within 1e-12/sigma_min, the
distance a pose error of 1e-12 leaves undetermined along the near-null direction: 3 of 10,000
configurations of the seed's arm)
and every solution reproduces the pose to 1e-9 (the first 2,000 checked with the oracle,
all of them with the robot's own fk to 1e-10); on 25 poses each, a many-start damped
least-squares search (256 seeds) finds no solution the elimination misses.
"""

from __future__ import annotations

import os
import sys

import numpy as np
import pytest
from typer.testing import CliRunner

from robotspec.cli import app
from robotspec.ik.solve import Solver
from robotspec.spec.configuration import parse_overrides
from robotspec.spec.loader import load_spec

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from example_robots import PinocchioFK, assert_inverts, urdf, wrapped  # noqa: E402
from test_ik import PI, R, ROBOTS, assert_contains, fk_reference  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
COUNT = 10_000
CHECKED = 2_000
SEED_SETS = ["l1=0.4", "l2=0.45", "l3=0.1", "l4=0.35", "l5=0.08", "l6=0.1"]
SEED_Q6_ROWS = [(R, 0, PI / 2, 0.4, 0), (R, 0.45, 0, 0, 0), (R, 0.1, 0, 0, PI / 2), (R, 0.35, -PI / 2, 0, -PI / 2),
                (R, 0.08, PI / 2, -0.35, PI / 2), (R, 0.1, 0, 0, 0)]
"""specs/seed-q6-arm.yaml's rows (a, alpha, d, theta offset) at issue 25's values, typed from its table."""
UR5_CALIBRATED = [ROBOTS["ur5"][2][0], (R, -0.425, 0.005, 0, 0), (R, -0.39225, -0.005, 0, 0), *ROBOTS["ur5"][2][3:]]


def calibrated_ur5_spec(tmp_path) -> str:
    lines = open(os.path.join(ROOT, "specs", "ur5.yaml")).read().split("\n")
    names = [i for i, line in enumerate(lines) if line.strip() in ("- name: upper_arm", "- name: forearm")]
    for start, value in zip(names, ("0.005", "-0.005")):
        k = next(i for i in range(start, start + 8) if lines[i].strip() == "alpha: 0")
        lines[k] = lines[k].replace("alpha: 0", f"alpha: {value}")
    path = tmp_path / "ur5-calibrated.yaml"
    path.write_text("\n".join(lines))
    return str(path)


_SOLVERS: dict = {}


def dh_solver(name, tmp_path_factory) -> Solver:
    if name not in _SOLVERS:
        if name == "seedq6":
            spec = load_spec(os.path.join(ROOT, "specs", "seed-q6-arm.yaml"))
            _SOLVERS[name] = Solver(spec, parse_overrides(spec, SEED_SETS))
        else:
            _SOLVERS[name] = Solver(load_spec(calibrated_ur5_spec(tmp_path_factory.mktemp("ur5cal"))))
    return _SOLVERS[name]


@pytest.mark.parametrize("name, rows", [("seedq6", SEED_Q6_ROWS), ("ur5-calibrated", UR5_CALIBRATED)])
def test_elimination_inverts_reference_fk(name, rows, tmp_path_factory):
    solver = dh_solver(name, tmp_path_factory)
    assert solver.method == "elimination", solver.general
    q = np.random.default_rng(len(name)).uniform(-PI, PI, (COUNT, 6))
    poses = fk_reference(rows, q)
    solutions, valid = solver.eliminated(poses)
    assert_contains(name, rows, q, solutions, valid, noise=1e-12)   # a pose error of 1e-12 along the near-null direction
    again = fk_reference(rows, solutions[valid][:CHECKED])
    assert np.abs(again - np.repeat(poses[:, None], solutions.shape[1], 1)[valid][:CHECKED]).max() < 1e-9
    own = solver.poses(solutions[valid])
    assert np.abs(own - np.repeat(poses[:, None], solutions.shape[1], 1)[valid]).max() < 1e-10
    counts = valid.sum(axis=1)
    assert counts.max() <= 16 and np.all(counts % 2 == 0), np.bincount(counts)


@pytest.fixture(scope="module")
def panda7(tmp_path_factory):
    path = urdf("panda", tmp_path_factory.mktemp("panda"),
                locked=("panda_joint7", "panda_finger_joint1", "panda_finger_joint2"))
    solver = Solver(load_spec(path))
    return solver, PinocchioFK(path, "panda_hand_tcp", solver.spec.coordinate_names)   # the leaf robotspec takes


def test_panda_with_joint_7_locked_inverts_pinocchio_fk(panda7):
    """Issue 25: the Panda with joint 7 locked was declined (EAIK: 6.7 solutions a pose)."""
    solver, fk = panda7
    assert solver.method == "elimination", solver.general
    q = np.random.default_rng(7).uniform(-PI, PI, (COUNT, 6))
    poses = fk(q)
    solutions, valid = solver.eliminated(poses)
    assert_inverts(fk, q[:CHECKED], poses[:CHECKED], solutions[:CHECKED], valid[:CHECKED], noise=1e-12)
    distance = np.where(valid, np.abs(wrapped(solutions - q[:, None])).max(axis=-1), np.inf).min(axis=1)
    assert np.mean(distance < 1e-9) > 0.999, np.sort(distance)[-10:]
    own = solver.poses(solutions[valid])
    assert np.abs(own - np.repeat(poses[:, None], solutions.shape[1], 1)[valid]).max() < 1e-10


def multistart(solver: Solver, pose: np.ndarray, seeds: int = 256) -> np.ndarray:
    """Distinct configurations reaching ``pose`` by damped least squares from seeded random starts."""
    starts = np.random.default_rng(11).uniform(-PI, PI, (seeds, 6))
    found = solver.wrap(solver.dls(pose, starts, 200))
    position, orientation = solver.residuals(pose, found)
    found = found[np.maximum(position, orientation) < 1e-10]
    distinct = []
    for row in found:
        if not any(np.abs(wrapped(row - other)).max() < 1e-6 for other in distinct):
            distinct.append(row)
    return np.array(distinct).reshape(-1, 6)


@pytest.mark.parametrize("name", ["seedq6", "panda7"])
def test_no_solution_missed_against_many_start_search(name, panda7, tmp_path_factory):
    solver = panda7[0] if name == "panda7" else dh_solver(name, tmp_path_factory)
    q = np.random.default_rng(99).uniform(-PI, PI, (25, 6))
    poses = solver.poses(q)
    solutions, valid = solver.eliminated(poses)
    numeric_total = 0
    for pose, rows, mask in zip(poses, solutions, valid):
        found = multistart(solver, pose)
        numeric_total += len(found)
        ours = rows[mask]
        for row in found:
            assert np.abs(wrapped(ours - row)).max(axis=-1).min() < 1e-6, (name, row)
    assert numeric_total >= 25


def test_command_names_the_nearly_parallel_axes(tmp_path):
    result = CliRunner().invoke(app, ["ik", calibrated_ur5_spec(tmp_path)])
    assert result.exit_code == 0, result.output
    assert "all solutions by elimination instead" in result.output
    for pair in ("joints 2 and 3", "joints 3 and 4"):
        assert f"the axes of {pair} are nearly parallel (0.005 rad from parallel" in result.output
    assert "nearly intersecting" not in result.output


def test_command_says_elimination_and_why_not():
    seed = ["ik", os.path.join(ROOT, "specs", "seed-q6-arm.yaml"), *[x for s in SEED_SETS for x in ("--set", s)]]
    result = CliRunner().invoke(app, seed)
    assert result.exit_code == 0, result.output
    assert "all solutions by elimination instead" in result.output
    result = CliRunner().invoke(app, [*seed, "--target-of", "home", "--format", "json"])
    assert result.exit_code == 0, result.output
    import json
    document = json.loads(result.output[result.output.index("{"):])
    assert document["method"] == "elimination" and len(document["solutions"]) >= 1
    result = CliRunner().invoke(app, ["ik", os.path.join(ROOT, "specs", "seed-q6-arm.yaml")])
    assert "no elimination either: it needs every length valued" in result.output
