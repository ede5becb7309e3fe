"""The geometric Jacobian (robotspec.singular.jacobian, robotspec.kinematics.forward) against
independent computations: central finite differences of the forward kinematics
(linear part: dp/dq; angular part: vex(dR/dq R^T)), tests/reference.py's
jacobian_geometric (Spong's column formula in plain numpy), the column formula
of robotspec.singular.analysis in every frame, and Yoshikawa's closed form for the
planar 2R arm's manipulability, w = l1 l2 |sin q2|.
"""

import functools
import json

import numpy as np
import pytest
import sympy

from jacobian_support import (configuration, finite_difference_jacobian, ref, reference_robot, spec_path,
                              values_for)
from robotspec import forward_kinematics, load_spec
from robotspec.singular.jacobian import jacobian_measures, point_jacobian
from robotspec.kinematics.model import jacobian, screws
from robotspec.singular.frames import chain_axes
from robotspec.kinematics.structure import end_effector_point, spherical_wrist


def numeric(matrix, at):
    return np.array(sympy.N(sympy.Matrix(matrix).xreplace(at), 30).tolist(), dtype=float)


@functools.lru_cache(maxsize=None)
def end_effector_jacobian(name):
    """(spec, parameter values, J(q) as a numpy function) for a spec, derived once."""
    spec = load_spec(spec_path(name))
    values = values_for(spec)
    return spec, values, sympy.lambdify(spec.coordinates, point_jacobian(spec, "end_effector", values).matrix, "numpy")


@pytest.mark.parametrize("name", ["puma560", "stanford", "scara-alpha", "panda", "belt-2r", "five-bar",
                                  "cartesian-ppp", "ur5", "cylindrical", "coupled", "elbow-arm"])
def test_matches_finite_differences(name):
    spec, values, function = end_effector_jacobian(name)
    pose = sympy.lambdify(spec.coordinates, forward_kinematics(spec, values).end_effector, "numpy")
    rng = np.random.default_rng(11)
    for _ in range(3):
        at = configuration(spec, rng)
        q = np.array([float(v) for v in at.values()])
        expected = finite_difference_jacobian(lambda x: np.array(pose(*x), dtype=float), q)
        assert np.max(np.abs(np.array(function(*q), dtype=float) - expected)) < 1e-6


@pytest.mark.parametrize("name", ["puma560", "stanford", "panda", "ur5", "scara-alpha", "elbow-arm"])
def test_matches_reference_and_column_formula_in_every_frame(name):
    spec, values, function = end_effector_jacobian(name)
    robot = reference_robot(spec, values)
    at = configuration(spec, np.random.default_rng(5))
    q = np.array([float(v) for v in at.values()])
    expected = ref.jacobian_geometric(robot, q)
    assert np.max(np.abs(np.array(function(*q), dtype=float) - expected)) < 1e-9
    world = forward_kinematics(spec, {**values, **at})
    for frame in (None, 0, spec.n // 2, spec.n):
        point = end_effector_point(spec)
        axes, frames = chain_axes(spec, point, frame)
        local = jacobian(spec, screws(spec, frames, point.body), axes.point)
        rotation = np.eye(3) if frame is None else numeric(world.frame(frame)[:3, :3], {})
        rotate = np.block([[rotation, np.zeros((3, 3))], [np.zeros((3, 3)), rotation]])
        local = np.array(sympy.lambdify(spec.coordinates, local.xreplace(values), "numpy")(*q), dtype=float)
        assert np.max(np.abs(rotate @ local - expected)) < 1e-9


def test_link_and_wrist_points_match_reference():
    spec = load_spec(spec_path("puma560"))
    values = values_for(spec)
    robot = reference_robot(spec, values)
    at = configuration(spec, np.random.default_rng(3))
    q = np.array([float(v) for v in at.values()])
    frames = ref.fkine_all(robot, q)
    at_link = point_jacobian(spec, "link3", values, at).matrix
    assert np.max(np.abs(numeric(at_link, {}) - ref.jacobian_geometric(robot, q, frames[2][:3, 3], link=3))) < 1e-9
    at_wrist = point_jacobian(spec, "wrist", values, at)
    centre = frames[3][:3, 3]
    assert np.allclose(numeric(at_wrist.position, {}).ravel(), centre)
    assert np.max(np.abs(numeric(at_wrist.matrix, {}) - ref.jacobian_geometric(robot, q, centre))) < 1e-9


def test_wrist_point_has_zero_j12_symbolically():
    spec = load_spec(spec_path("puma560-symbolic"))
    assert all(entry == 0 for entry in point_jacobian(spec, "wrist").matrix[:3, 3:])
    assert spherical_wrist(spec).center == (0, 0, spec.symbol("d4"))
    elbow = load_spec(spec_path("elbow-arm"))  # d6 != 0: the end effector is off the wrist centre
    assert all(entry == 0 for entry in point_jacobian(elbow, "wrist").matrix[:3, 3:])
    assert any(entry != 0 for entry in point_jacobian(elbow, "end_effector").matrix[:3, 3:])


def test_planar_2r_measures_match_yoshikawa():
    spec = load_spec(spec_path("planar-2r"))
    l1, l2 = spec.symbol("l1"), spec.symbol("l2")
    values = {**values_for(spec), l1: sympy.Rational(1), l2: sympy.Rational(4, 5)}
    q1, q2 = spec.coordinates
    for angle in (0.3, 1.2, 2.5):
        at = {q1: sympy.Float(0.7), q2: sympy.Float(angle)}
        result = jacobian_measures(spec, "end_effector", values, at)
        assert result.task_rows == ("vx", "vy")
        assert result.manipulability == pytest.approx(0.8 * abs(np.sin(angle)), rel=1e-12)
        sigma = np.linalg.svd(ref.jacobian_geometric(reference_robot(spec, values), [0.7, angle])[:2], compute_uv=False)
        assert result.smallest_singular_value == pytest.approx(sigma[-1], rel=1e-12)
        assert result.condition_number == pytest.approx(sigma[0] / sigma[-1], rel=1e-12)
    stretched = jacobian_measures(spec, "end_effector", values, {q1: 0, q2: 0})
    assert stretched.manipulability == pytest.approx(0, abs=1e-15)
    assert stretched.condition_number == float("inf")


def test_jacobian_command_json(cli):
    result = cli("jacobian", spec_path("puma560"), "--point", "wrist", "-f", "json")
    assert result.status == 0
    document = json.loads(result.stdout)
    assert document["command"] == "jacobian"
    assert document["rows"] == ["vx", "vy", "vz", "wx", "wy", "wz"]
    assert document["columns"] == ["q1", "q2", "q3", "q4", "q5", "q6"]
    assert document["point"]["kind"] == "wrist"
    assert len(document["jacobian"]) == 6 and all(len(row) == 6 for row in document["jacobian"])
    assert all(document["jacobian"][r][c] == 0 for r in range(3) for c in range(3, 6))


def test_jacobian_command_measures_and_output_file(cli, tmp_path):
    target = tmp_path / "j.json"
    result = cli("jacobian", spec_path("planar-2r"), "--at", "q1=0.7,q2=0.3", "--set", "l1=1", "--set", "l2=0.8",
                 "--measures", "-f", "json", "-o", target)
    assert result.status == 0 and result.stdout == ""
    document = json.loads(target.read_text())
    assert document["measures"]["manipulability"] == pytest.approx(0.8 * np.sin(0.3), rel=1e-11)
    assert document["at"] == {"q1": 0.7, "q2": 0.3}
    for fmt in ("text", "latex", "markdown"):
        result = cli("jacobian", spec_path("planar-2r"), "--at", "0.7, 0.3", "--numeric", "--set", "l1=1",
                     "--set", "l2=0.8", "--measures", "-f", fmt)
        assert result.status == 0 and "condition number" in result.stdout


@pytest.mark.parametrize("args, message", [
    (["--point", "wrist", "ur5"], "no spherical wrist"),
    (["--measures", "planar-2r"], "--measures needs a configuration"),
    (["--point", "nosuch", "puma560"], "is not wrist, end_effector or a link"),
    (["--measures", "--at", "0,0", "planar-2r"], "have no value"),
])
def test_jacobian_command_errors(cli, args, message):
    *options, name = args
    result = cli("jacobian", spec_path(name), *options)
    assert result.status == 2 and message in result.stderr and "Traceback" not in result.stderr
