"""Inverse kinematics of URDF arms (example-robot-data) against Pinocchio's forward kinematics.

Issue 25's findings, each a regression test: the z1's generated C (a bare branch sign
in a formula), a constant angle in a URDF origin (the so100's rpy of 1 rad) taken as a
number, the Stanford arm's symbolic derivation with its angle parameter valued, and the
work of ``ik --target`` on a closed form (fk kernel calls, not time).
"""

from __future__ import annotations

import dataclasses
import os
import shutil
import sys

import numpy as np
import pytest
import sympy
from typer.testing import CliRunner

from robotspec.cli import app
from robotspec.ik.solve import Solver
from robotspec.kinematics.structure import exact_spec
from robotspec.spec.loader import load_spec

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from example_robots import PinocchioFK, assert_inverts, urdf  # noqa: E402

CC = shutil.which("cc") or shutil.which("gcc")
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.fixture(scope="module")
def z1(tmp_path_factory):
    path = urdf("z1", tmp_path_factory.mktemp("z1"), locked=("jointGripper",))
    solver = Solver(load_spec(path))
    return path, solver, PinocchioFK(path, "gripperMover", solver.spec.coordinate_names)


@pytest.mark.skipif(CC is None, reason="no C compiler")
def test_z1_generated_c_inverts_pinocchio_fk(z1, tmp_path):
    """`codegen --lang c --what ik` of the z1 raised AttributeError (a formula that is a bare branch sign)."""
    from test_codegen_ik import CompiledIK
    path, solver, fk = z1
    assert solver.method == "closed form"
    compiled = CompiledIK(solver, tmp_path)
    q = np.random.default_rng(25).uniform(-3, 3, (1_000, 6))
    poses = fk(q)
    solutions, valid, found = compiled(poses)
    assert_inverts(fk, q, poses, solutions, valid)
    numpy_q, numpy_valid = solver.closed_form(poses)
    assert np.array_equal(valid, numpy_valid)
    assert np.abs(np.where(valid[..., None], solutions - numpy_q, 0)).max() < 1e-9


ARM_WITH_ONE_RADIAN = """<robot name="one-radian">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="l3"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0.05 0.1" rpy="1 0 0"/><axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="0 0.3 0" rpy="-1 0 0"/><axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
</robot>
"""


def test_constant_angle_in_urdf_origin_is_a_number(tmp_path):
    """rpy="1 0 0" (an integer: cos(1) exactly) made the closed form decline with "a constant
    angle whose cosine is not algebraic"; now a number: the 3R's position closed form, checked
    against Pinocchio's fk of the same file."""
    path = tmp_path / "one-radian.urdf"
    path.write_text(ARM_WITH_ONE_RADIAN)
    spec = load_spec(path)
    exact, _, _ = exact_spec(spec)
    assert not any(e.atoms(sympy.sin, sympy.cos) for link in exact.links for e in link.origin)
    solver = Solver(spec)
    assert solver.method == "closed form", solver.form.reason
    fk = PinocchioFK(path, "l3", solver.spec.coordinate_names)
    q = np.random.default_rng(5).uniform(-3, 3, (500, 3))
    poses = fk(q)
    solutions, valid = solver.closed_form(poses)
    distance = np.abs(np.remainder(solutions - q[:, None] + np.pi, 2 * np.pi) - np.pi).max(axis=-1)
    assert np.all(np.where(valid, distance, np.inf).min(axis=-1) < 1e-9)
    assert np.abs(fk(solutions[valid])[:, :3, 3] - np.repeat(poses[:, None], solutions.shape[1], 1)[valid][:, :3, 3]
                  ).max() < 1e-9


def test_so100_no_longer_declined_for_algebra():
    from example_robots import ROBOTS, FILES
    result = CliRunner().invoke(app, ["ik", str(ROBOTS / FILES["so100"])])
    assert result.exit_code == 0, result.output
    assert "not polynomials" not in result.output and "not algebraic" not in result.output


def test_stanford_symbolic_derivation_values_its_angle_parameter():
    """`ik specs/stanford.yaml` found no closed form: theta3 (-pi/2, the prismatic joint's
    angle) left symbolic is outside the polynomial algebra; it now takes its value, and says so."""
    result = CliRunner().invoke(app, ["ik", os.path.join(ROOT, "specs", "stanford.yaml")])
    assert result.exit_code == 0, result.output
    assert "theta3 = -pi/2 (an angle)" in result.output
    assert "kinematic decoupling at the spherical wrist" in result.output
    assert "8 solution(s)" in result.output


class Counting:
    def __init__(self, kernel):
        self.kernel, self.calls = kernel, 0

    def __call__(self, *args, **kwargs):
        self.calls += 1
        return self.kernel(*args, **kwargs)


def test_target_on_a_closed_form_evaluates_fk_a_few_times():
    """`ik --target` polished every branch, valid or not, by up to 60 damped-least-squares steps
    and checked each solution's rank and residual one at a time (8.5-50 ms a pose): now the
    generated ik, one batch residual, one batch rank test, a polish only where needed."""
    solver = Solver(load_spec(os.path.join(ROOT, "specs", "puma560.yaml")))
    counting = Counting(solver.kinematics.kernel)
    solver.kinematics = dataclasses.replace(solver.kinematics, kernel=counting)
    rng = np.random.default_rng(3)
    poses = solver.poses(rng.uniform(-3, 3, (20, 6)))
    counting.calls = 0
    counts = [len(solver.solve(pose).solutions) for pose in poses]
    assert counts == [8] * 20
    assert counting.calls <= 20 * 4, counting.calls
