"""Sweeps: configurations, evaluation against independent references, and recordings read back.

Recordings are read with rerun's own reader (rerun.chunk.RrdReader) and their
poses compared with robotspec.kinematics.forward evaluated by sympy substitution at the
logged joint values; measures with closed forms (planar 2R: w = l1 l2 |sin q2|)
and tests/reference.py's numpy DH Jacobian.
"""

import os
import subprocess
import sys
import uuid

import numpy as np
import pytest
import rerun as rr
import sympy
from rerun.blueprint.components import ContainerKind
from rerun.chunk import RrdReader

from conftest import SPECS
from reference import SerialLink, SerialRobot, fkine, fkine_all, gravity_vector, jacobian_geometric
from robotspec import RobotspecError, load_spec
from robotspec import record
from robotspec.spec.configuration import parse_vector
from robotspec.compile.numeric import compile_kernel
from robotspec.compile.kinematics import compile_kinematics
from robotspec.sweep import (evaluate, joint_sweep, limit_warnings, path_sweep,
                             sample_sweep)
from jacobian_support import oracle, reference_robot

FLOAT32 = dict(rtol=1e-5, atol=2e-6)
PLANAR = {"l1": 1, "l2": 0.7}
PLANAR_SET = ["--set", "l1=1", "--set", "l2=0.7"]
DYNAMIC = {**PLANAR, "lc1": 0.5, "lc2": 0.35, "m1": 2, "m2": 1.5, "I1": 0.1, "I2": 0.05, "g": 9.81}


def load(name):
    return load_spec(SPECS / f"{name}.yaml")


def numbers(spec, overrides=None):
    return spec.parameter_values({k: sympy.sympify(v) for k, v in (overrides or {}).items()})


# ----------------------------------------------------------------------------
# configurations


def test_joint_sweep_counts_both_ends_and_holds_the_others():
    spec = load("puma560")
    values = numbers(spec)
    sweep = joint_sweep(spec, values, "q2", -sympy.pi / 4, sympy.pi / 2, steps=5)
    assert sweep.q.shape == (5, 6) and sweep.swept_name == "q2"
    np.testing.assert_array_equal(sweep.q[:, 1], np.linspace(-np.pi / 4, np.pi / 2, 5))
    assert sweep.q[0, 1] == -np.pi / 4 and sweep.q[-1, 1] == np.pi / 2
    np.testing.assert_array_equal(np.delete(sweep.q, 1, axis=1), 0)  # home is all zeros
    ready = joint_sweep(spec, values, "q5", 0, 1, steps=3, at=parse_vector(spec, "ready"))
    np.testing.assert_array_equal(ready.q[:, :4], np.tile([0, np.pi / 2, -np.pi / 2, 0], (3, 1)))
    np.testing.assert_array_equal(ready.swept, [0, 0.5, 1])


def test_joint_sweep_covers_the_limits_by_default_or_a_full_turn():
    spec = load("puma560")
    q3 = joint_sweep(spec, numbers(spec), "q3", steps=3).q[:, 2]
    np.testing.assert_allclose([q3[0], q3[-1]], np.radians([-225, 45]), rtol=1e-15)
    planar = load("planar-2r")
    q2 = joint_sweep(planar, numbers(planar, PLANAR), "q2", steps=3).q[:, 1]
    np.testing.assert_array_equal(q2, [-np.pi, 0, np.pi])


def test_path_sweep_passes_through_each_named_configuration():
    spec = load("puma560")
    sweep = path_sweep(spec, numbers(spec), ["home", "ready", "stretch"], steps=9)
    home, ready, stretch = (np.array(spec.configurations[n], dtype=float) for n in ("home", "ready", "stretch"))
    np.testing.assert_allclose(sweep.q[[0, 4, 8]], [home, ready, stretch], atol=1e-15)
    np.testing.assert_allclose(sweep.q[2], (home + ready) / 2, atol=1e-15)
    np.testing.assert_allclose(sweep.q[7], ready + 0.75 * (stretch - ready), atol=1e-15)
    np.testing.assert_allclose(sweep.swept, np.linspace(0, 2, 9))


def test_samples_are_seeded_and_within_the_limits():
    spec = load("puma560")
    values = numbers(spec)
    first, again, other = (sample_sweep(spec, values, 500, seed) for seed in (3, 3, 4))
    np.testing.assert_array_equal(first.q, again.q)
    assert not np.array_equal(first.q, other.q)
    assert first.swept is None and limit_warnings(spec, values, first) == []
    limits = np.radians([[-160, 160], [-45, 225], [-225, 45], [-110, 170], [-100, 100], [-266, 266]])
    assert np.all(first.q >= limits[:, 0]) and np.all(first.q <= limits[:, 1])


@pytest.mark.parametrize("build, message", [
    (lambda s, v: joint_sweep(s, v, "q7"), r"--joint 'q7' is not a joint coordinate of puma560; expected one of q1"),
    (lambda s, v: joint_sweep(s, v, "qq2"), r"did you mean q2"),
    (lambda s, v: joint_sweep(s, v, "q2", steps=0), r"--steps 0: a sweep needs at least 2 steps"),
    (lambda s, v: joint_sweep(s, v, "q2", steps=1), r"--steps 1: a sweep needs at least 2 steps"),
    (lambda s, v: path_sweep(s, v, ["home", "redy"]), r"'redy' is not a configuration of puma560 \(did you mean ready"),
    (lambda s, v: path_sweep(s, v, ["home"]), r"a path needs at least 2 configurations"),
    (lambda s, v: sample_sweep(s, v, 0), r"--samples 0: expected at least 1"),
])
def test_bad_sweeps_are_explained(build, message):
    spec = load("puma560")
    with pytest.raises(RobotspecError, match=message):
        build(spec, numbers(spec))


def test_prismatic_joints_without_limits_need_a_range():
    spec = load("cartesian-ppp")
    values = numbers(spec, {"l0": 1})
    with pytest.raises(RobotspecError, match="prismatic with no limits in the spec; give --from and --to"):
        joint_sweep(spec, values, "d2")
    with pytest.raises(RobotspecError, match="d1, d2, d3 are prismatic with no limits"):
        sample_sweep(spec, values, 10)
    assert joint_sweep(spec, values, "d2", 0, spec.symbol("l0"), steps=3).q[-1, 1] == 1.0


def test_limit_warnings_name_the_coordinate_and_its_limits():
    spec = load("puma560")
    values = numbers(spec)
    beyond = joint_sweep(spec, values, "q2", -sympy.pi, 0, steps=3)
    assert limit_warnings(spec, values, beyond) == [
        "q2 goes over [-3.14159, 0], outside its limits [-0.785398, 3.92699]"]
    assert limit_warnings(spec, values, joint_sweep(spec, values, "q2", steps=3)) == []
    stanford = load("stanford")  # Corke's qz has the quill at d3 = 0, below its stroke
    held = joint_sweep(stanford, numbers(stanford), "q1", 0, 1, steps=3, at={q: 0 for q in stanford.coordinates})
    assert limit_warnings(stanford, numbers(stanford), held) == ["d3 is held at 0, outside its limits [0.3048, 1.27]"]


# ----------------------------------------------------------------------------
# evaluation


def test_planar_2r_measures_match_the_closed_form():
    """Task Jacobian = rows x, y: det J = l1 l2 sin q2 (Spong Sec. 4.11), w = |det J|."""
    spec = load("planar-2r")
    values = numbers(spec, PLANAR)
    kinematics = compile_kinematics(spec, values)
    assert kinematics.task_rows == (0, 1)
    sweep = joint_sweep(spec, values, "q2", steps=41, at=parse_vector(spec, "q1=0.4,q2=0"))
    result = evaluate(spec, kinematics, sweep)
    q2 = sweep.q[:, 1]
    np.testing.assert_allclose(result.determinant, 0.7 * np.sin(q2), atol=1e-14)
    np.testing.assert_allclose(result.manipulability, 0.7 * np.abs(np.sin(q2)), atol=1e-14)
    robot = reference_robot(spec, {k: sympy.sympify(v) for k, v in DYNAMIC.items()})
    for k, row in enumerate(sweep.q):
        jacobian = jacobian_geometric(robot, row)
        np.testing.assert_allclose(result.jacobian[k], jacobian, atol=1e-14)
        np.testing.assert_allclose(result.sigma_min[k], np.linalg.svd(jacobian[:2], compute_uv=False)[-1], atol=1e-14)


def test_spherical_wrist_measures_are_det_of_j_omega():
    """The wrist's task rows are the angular ones: det [z3 z4 z5] = -sin q5 (Spong Sec. 4.10), whatever d6."""
    spec = load("spherical-wrist")
    values = numbers(spec, {"d6": 0.1})
    kinematics = compile_kinematics(spec, values)
    assert kinematics.task_rows == (3, 4, 5)
    sweep = joint_sweep(spec, values, "q5", steps=37, at=parse_vector(spec, "q4=0.7,q5=0,q6=-0.4"))
    result = evaluate(spec, kinematics, sweep)
    np.testing.assert_allclose(result.determinant, -np.sin(sweep.q[:, 1]), atol=1e-14)
    assert abs(result.manipulability[18]) < 1e-14 and result.manipulability[9] == pytest.approx(1.0)


@pytest.mark.parametrize("name, overrides, rows", [
    ("planar-3r", {}, (0, 1, 5)),                                 # x, y and the rotation about z
    ("scara-alpha", {"a1": 1, "a2": 0.8, "d4": 0.1}, (0, 1, 2, 5)),  # x, y, z and the rotation about z
    ("cartesian-ppp", {"l0": 1}, (0, 1, 2)),                      # x, y, z
    ("five-bar", {"l1": 1, "l2": 0.6, "l3": 1, "l4": 0.6}, (0, 1)),   # a planar positioner
])
def test_task_rows_are_the_directions_the_arm_can_move(name, overrides, rows):
    spec = load(name)
    assert compile_kinematics(spec, numbers(spec, overrides)).task_rows == rows


def test_puma_evaluation_matches_the_numpy_reference():
    spec = load("puma560")
    values = numbers(spec)
    sweep = sample_sweep(spec, values, 40, seed=1)
    result = evaluate(spec, compile_kinematics(spec, values), sweep)
    robot = reference_robot(spec)
    for k, row in enumerate(sweep.q):
        np.testing.assert_allclose(result.frames[k], fkine_all(robot, row), atol=1e-12)
        np.testing.assert_allclose(result.end_effector[k], fkine(robot, row), atol=1e-12)
        jacobian = jacobian_geometric(robot, row)
        np.testing.assert_allclose(result.determinant[k], np.linalg.det(jacobian), atol=1e-12)
        np.testing.assert_allclose(result.manipulability[k], abs(np.linalg.det(jacobian)), atol=1e-12)
        np.testing.assert_allclose(result.sigma_min[k], np.linalg.svd(jacobian, compute_uv=False)[-1], atol=1e-12)


def test_redundant_arm_uses_sqrt_det_j_jt_and_has_no_determinant(write_spec):
    """A planar 4R: task rows x, y, wz (3 < 4), w = sqrt(det(J J^T)) (Yoshikawa)."""
    links = "".join(f"  - {{joint: R, a: {length}}}\n" for length in (1, 0.8, 0.6, 0.4))
    spec = load_spec(write_spec(f"robotspec: 1\nconvention: standard\nlinks:\n{links}"))
    values = numbers(spec)
    result = evaluate(spec, compile_kinematics(spec, values), sample_sweep(spec, values, 20, seed=2))
    assert result.kinematics.task_rows == (0, 1, 5) and result.determinant is None
    robot = SerialRobot([SerialLink("R", a=length) for length in (1, 0.8, 0.6, 0.4)])  # the spec above, typed
    for k, row in enumerate(result.configurations.q):
        task = jacobian_geometric(robot, row)[[0, 1, 5]]
        np.testing.assert_allclose(result.manipulability[k], np.sqrt(np.linalg.det(task @ task.T)), rtol=1e-10)


def planar_gravity_kernel(spec, values):
    """Spong's closed-form gravity vector of the planar elbow arm (Sec. 7.4), compiled."""
    q1, q2 = spec.coordinates
    l1, lc1, lc2, m1, m2, g = (spec.symbol(name) for name in ("l1", "lc1", "lc2", "m1", "m2", "g"))
    phi = sympy.Matrix([(m1 * lc1 + m2 * l1) * g * sympy.cos(q1) + m2 * lc2 * g * sympy.cos(q1 + q2),
                        m2 * lc2 * g * sympy.cos(q1 + q2)])
    return compile_kernel({"g": phi}, spec.coordinates, values)


def test_a_gravity_kernel_adds_the_gravity_torques():
    spec = load("planar-2r")
    values = numbers(spec, DYNAMIC)
    sweep = sample_sweep(spec, values, 25, seed=3)
    result = evaluate(spec, compile_kinematics(spec, values), sweep, gravity=planar_gravity_kernel(spec, values))
    robot = reference_robot(spec, {k: sympy.sympify(v) for k, v in DYNAMIC.items()})
    for k, row in enumerate(sweep.q):
        np.testing.assert_allclose(result.gravity[k], gravity_vector(robot, row), atol=1e-12)
    wrong = compile_kernel({"g": sympy.Matrix([spec.coordinates[0]])}, spec.coordinates)
    with pytest.raises(ValueError, match="output 'g' of 2 entries"):
        evaluate(spec, result.kinematics, sweep, gravity=wrong)


# ----------------------------------------------------------------------------
# recordings read back


def read_recording(path):
    """{entity: {component: {step: row}}} of the recording store; static rows under step None."""
    data = {}
    for chunk in RrdReader(path).stream():
        batch = chunk.to_record_batch()
        steps = batch.column("step").to_pylist() if "step" in batch.schema.names else [None] * batch.num_rows
        for name in batch.schema.names:
            if name == "step" or name.startswith("rerun.controls"):
                continue
            rows = data.setdefault(chunk.entity_path, {}).setdefault(name, {})
            rows.update(zip(steps, batch.column(name).to_pylist()))
    return data


def blueprint_rows(path):
    """[(entity, {component: value})] of the blueprint store."""
    reader = RrdReader(path)
    (store,) = reader.blueprints()
    rows = []
    for chunk in reader.stream(store=store):
        batch = chunk.to_record_batch()
        for k in range(batch.num_rows):
            rows.append((chunk.entity_path, {name: batch.column(name)[k].as_py()
                                             for name in batch.schema.names if ":" in name}))
    return rows


def pose(data, entity, step):
    """The 4x4 pose logged at ``entity``: translation + column-major 3x3."""
    matrix = np.eye(4)
    matrix[:3, :3] = np.reshape(data[entity]["Transform3D:mat3x3"][step][0], (3, 3), order="F")
    matrix[:3, 3] = data[entity]["Transform3D:translation"][step][0]
    return matrix


def check_poses_against_fk(spec, values, data, steps):
    """At each step: the logged joint values -> the oracle's frames (tests/robot_data.py) -> the logged poses."""
    robot = oracle(spec, values)
    for step in steps:
        q = [data[f"/plots/joints/{c.name}"]["Scalars:scalars"][step][0] for c in spec.coordinates]
        frames = robot.frames(q)
        for i, frame in enumerate(frames, 1):
            np.testing.assert_allclose(pose(data, f"/world/frames/{i}", step), frame, **FLOAT32)
        end = robot.fk(q)
        np.testing.assert_allclose(pose(data, "/world/frames/ee", step), end, **FLOAT32)
        np.testing.assert_allclose(data["/world/end_effector"]["Points3D:positions"][step], [end[:3, 3]], **FLOAT32)
        np.testing.assert_allclose(data["/world/trail"]["Points3D:positions"][step], [end[:3, 3]], **FLOAT32)
        strips = np.array(data["/world/links"]["LineStrips3D:strips"][step])
        origins = [robot.base[:3, 3]] + [f[:3, 3] for f in frames]
        expected = [[origins[link.parent], origins[i]] for i, link in enumerate(robot.links, 1)]
        np.testing.assert_allclose(strips, expected, **FLOAT32)


def test_puma_path_recording_holds_the_fk_poses(cli, tmp_path):
    spec = load("puma560")
    out = tmp_path / "puma.rrd"
    result = cli("sweep", SPECS / "puma560.yaml", "--path", "home,ready,stretch", "--steps", "9", "-o", out)
    assert result.status == 0, result
    assert result.stdout == f"wrote {out}: 9 steps of puma560; open it with: rerun {out}\n"
    data = read_recording(out)
    assert sorted(data["/plots/joints/q1"]["Scalars:scalars"]) == list(range(9))
    check_poses_against_fk(spec, numbers(spec), data, [0, 3, 4, 8])
    ready = [data[f"/plots/joints/q{k}"]["Scalars:scalars"][4][0] for k in range(1, 7)]
    np.testing.assert_allclose(ready, [0, np.pi / 2, -np.pi / 2, 0, 0, 0], atol=1e-15)
    np.testing.assert_allclose([data["/plots/sweep/s"]["Scalars:scalars"][k][0] for k in range(9)],
                               np.linspace(0, 2, 9))
    assert "/plots/jacobian/det" in data
    robot = reference_robot(spec)
    for step in (0, 3, 8):
        q = [data[f"/plots/joints/q{k}"]["Scalars:scalars"][step][0] for k in range(1, 7)]
        logged = [data[f"/plots/gravity/q{k}"]["Scalars:scalars"][step][0] for k in range(1, 7)]
        np.testing.assert_allclose(logged, gravity_vector(robot, q), rtol=1e-6, atol=1e-9)
    z_up = rr.ViewCoordinates.RIGHT_HAND_Z_UP.as_arrow_array().to_pylist()  # gravity [0, 0, -g]
    assert data["/world"]["ViewCoordinates:xyz"][None] == z_up


def test_planar_2r_recording_dips_where_the_arm_stretches_out(cli, tmp_path):
    spec = load("planar-2r")
    out = tmp_path / "planar.rrd"
    result = cli("sweep", SPECS / "planar-2r.yaml", "--joint", "q2", "--from", "-pi", "--to", "pi",
                 "--steps", "101", "--at", "q1=0.3,q2=0", *PLANAR_SET, "--set", "g=9.81", "-o", out, "--quiet")
    assert result.status == 0 and result.stdout == "", result
    data = read_recording(out)
    check_poses_against_fk(spec, numbers(spec, {**PLANAR, "g": 9.81}), data, [0, 25, 50, 77, 100])
    w = {step: row[0] for step, row in data["/plots/jacobian/manipulability"]["Scalars:scalars"].items()}
    q2 = {step: row[0] for step, row in data["/plots/sweep/q2"]["Scalars:scalars"].items()}
    assert abs(q2[50]) < 1e-12 and abs(w[50]) < 1e-9                         # stretched out: q2 = 0
    assert abs(w[0]) < 1e-9 and abs(w[100]) < 1e-9                           # folded back: q2 = -pi, pi
    assert w[75] == pytest.approx(0.7) and w[25] == pytest.approx(0.7)       # l1 l2 at q2 = +-pi/2
    assert min(w[k] for k in range(101) if k not in (0, 50, 100)) > 0.04
    static = {entity: components for entity, components in data.items() if None in next(iter(components.values()))}
    assert static["/robot/name"]["TextDocument:text"][None][0].startswith("planar-2r\n")
    dh = static["/robot/dh"]["TextDocument:text"][None][0]
    assert "| i | joint | a_i | alpha_i | d_i | theta_i | parent |" in dh and "`l1`" in dh
    y_up = rr.ViewCoordinates.RIGHT_HAND_Y_UP.as_arrow_array().to_pylist()  # against gravity [0, -g, 0]
    assert static["/world"]["ViewCoordinates:xyz"][None] == y_up
    check_blueprint(out, spec.name)


def check_blueprint(path, name, gravity=False, trail_end=0):
    """The viewport's root is a Horizontal container: the 3D view of /world beside a Vertical stack of plots."""
    rows = {}
    for entity, components in blueprint_rows(path):
        rows.setdefault(entity, {}).update(components)
    root = rows["/viewport"]["ViewportBlueprint:root_container"][0]
    horizontal = rows[f"/container/{uuid.UUID(bytes=bytes(root))}"]
    assert horizontal["ContainerBlueprint:container_kind"] == [ContainerKind.Horizontal.value]
    view, stack = (rows[f"/{item}"] for item in horizontal["ContainerBlueprint:contents"])
    assert view["ViewBlueprint:class_identifier"] == ["3D"] and view["ViewBlueprint:space_origin"] == ["/world"]
    assert view["ViewBlueprint:display_name"] == [name]
    assert stack["ContainerBlueprint:container_kind"] == [ContainerKind.Vertical.value]
    plots = [rows[f"/{item}"] for item in stack["ContainerBlueprint:contents"] if item.startswith("view/")]
    assert [(p["ViewBlueprint:class_identifier"][0], p["ViewBlueprint:space_origin"][0]) for p in plots] == [
        ("TimeSeries", "/plots/joints"), ("TimeSeries", "/plots/jacobian")] + (
        [("TimeSeries", "/plots/gravity")] if gravity else [])
    trail = [c for entity, c in rows.items() if entity.endswith("/overrides/world/trail/visualizers")]
    assert trail[0]["VisibleTimeRanges:ranges"] == [{"timeline": "step", "range": {"start": None, "end": trail_end}}]


def test_a_sample_cloud_with_gravity_records_the_torques(tmp_path):
    """Library use: a gravity kernel plugs into evaluate and the recording plots g(q); samples show all at once."""
    spec = load("planar-2r")
    values = numbers(spec, DYNAMIC)
    sweep = sample_sweep(spec, values, 12, seed=4)
    result = evaluate(spec, compile_kinematics(spec, values), sweep, gravity=planar_gravity_kernel(spec, values))
    with record.RecordingFile(str(tmp_path / "cloud.rrd")) as recording:
        identity = recording.write(result)
    assert RrdReader(tmp_path / "cloud.rrd").recordings()[0].recording_id == identity == record.recording_id(result)
    data = read_recording(tmp_path / "cloud.rrd")
    robot = reference_robot(spec, {k: sympy.sympify(v) for k, v in DYNAMIC.items()})
    for step in (0, 5, 11):
        logged = [data[f"/plots/gravity/{c}"]["Scalars:scalars"][step][0] for c in ("q1", "q2")]
        np.testing.assert_allclose(logged, gravity_vector(robot, sweep.q[step]), rtol=1e-12)
    assert not any(entity.startswith("/plots/sweep") for entity in data)
    check_blueprint(tmp_path / "cloud.rrd", "planar-2r", gravity=True, trail_end=None)


def test_identical_sweeps_give_equal_recordings(cli, tmp_path):
    paths = [tmp_path / name for name in ("a.rrd", "b.rrd", "c.rrd")]
    arguments = ["sweep", SPECS / "planar-2r.yaml", "--samples", "30", "--seed", "7", *PLANAR_SET, "--quiet"]
    for path, seed in zip(paths, ("7", "7", "8")):
        assert cli(*arguments[:5], seed, *arguments[6:], "-o", path).status == 0
    ids = [RrdReader(path).recordings()[0].recording_id for path in paths]
    assert ids[0] == ids[1] != ids[2]
    compare = [sys.executable, "-m", "rerun", "rrd", "compare"]
    assert subprocess.run([*compare, paths[0], paths[1]], capture_output=True).returncode == 0
    assert subprocess.run([*compare, paths[0], paths[2]], capture_output=True).returncode != 0


def test_limits_are_a_warning_that_stops_without_force(cli, tmp_path):
    out = tmp_path / "beyond.rrd"
    arguments = ["sweep", SPECS / "puma560.yaml", "--joint", "q2", "--from", "-pi", "--to", "0", "--steps", "5",
                 "-o", out]
    refused = cli(*arguments)
    assert refused.status == 2
    assert "robotspec: warning: q2 goes over [-3.14159, 0], outside its limits [-0.785398, 3.92699]" in refused.stderr
    assert "pass --force to sweep anyway" in refused.stderr and not out.exists()
    forced = cli(*arguments, "--force")
    assert forced.status == 0 and "robotspec: warning: q2 goes over" in forced.stderr and out.exists()


@pytest.mark.parametrize("arguments, message", [
    ([], "choose what to sweep: --joint NAME, --path A,B, --line A,B or --samples N"),
    (["--joint", "q1", "--samples", "3"], "choose one of --joint NAME, --path A,B, --line A,B or --samples N (got --joint and --samples)"),
    (["--path", "home,ready", "--at", "home"], "--at does not apply to --path"),
    (["--samples", "3", "--steps", "4"], "--steps does not apply to --samples"),
    (["--joint", "q1", "--spawn", "--connect", "localhost:9876"], "--spawn and --connect both name a viewer"),
    (["--joint", "q9"], "--joint 'q9' is not a joint coordinate of puma560"),
    (["--joint", "q1", "--steps", "0"], "--steps 0: a sweep needs at least 2 steps"),
    (["--joint", "q1", "--from", "q2"], "--from: undeclared name 'q2'"),
    (["--samples", "3", "--seed", "-1"], "--seed -1: expected a seed in [0, 2^63 - 1]"),
])
def test_cli_errors(cli, tmp_path, arguments, message):
    result = cli("sweep", SPECS / "puma560.yaml", *arguments, "-o", tmp_path / "x.rrd")
    assert result.status == 2 and message in result.stderr, result
    assert "Traceback" not in result.stderr and os.listdir(tmp_path) == []


def test_missing_parameter_values_are_asked_for(cli, tmp_path):
    result = cli("sweep", SPECS / "planar-2r.yaml", "--joint", "q1", "-o", tmp_path / "x.rrd")
    assert result.status == 2 and "no numeric value for l1, l2" in result.stderr and os.listdir(tmp_path) == []


def test_unwritable_output_leaves_nothing_behind(cli, tmp_path, monkeypatch):
    arguments = ["sweep", SPECS / "planar-2r.yaml", "--joint", "q2", "--steps", "5", *PLANAR_SET]
    missing = cli(*arguments, "-o", tmp_path / "no" / "such" / "dir.rrd")
    assert missing.status == 2 and f"cannot write {tmp_path / 'no' / 'such' / 'dir.rrd'}: No such file" in missing.stderr
    directory = cli(*arguments, "-o", tmp_path)
    assert directory.status == 2 and "it is a directory" in directory.stderr

    def fail(*args):
        raise RobotspecError("disk full")
    monkeypatch.setattr(record, "_send_block", fail)
    broken = cli(*arguments, "-o", tmp_path / "half.rrd")
    assert broken.status == 2 and "disk full" in broken.stderr
    assert os.listdir(tmp_path) == []


def test_default_output_stays_in_the_working_directory(cli, tmp_path, monkeypatch):
    """A spec's name picks the default file name but never its directory (a spec is untrusted)."""
    work = tmp_path / "work"
    work.mkdir()
    spec = work / "spec.yaml"
    spec.write_text("robotspec: 1\nname: ../../escaped/x\nconvention: standard\nlinks:\n  - {joint: R, a: 1}\n")
    monkeypatch.chdir(work)
    result = cli("sweep", spec, "--joint", "q1", "--steps", "3", "-q")
    assert result.status == 0, result
    assert sorted(os.listdir(work)) == ["_.._escaped_x-sweep.rrd", "spec.yaml"]
    assert sorted(os.listdir(tmp_path)) == ["work"]


# ----------------------------------------------------------------------------
# --line: a straight task-space line, each end a configuration or a pose


def rotz(yaw):
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def logged_q(spec, data, step):
    return [data[f"/plots/joints/{c.name}"]["Scalars:scalars"][step][0] for c in spec.coordinates]


def test_line_from_a_configuration_to_a_pose(cli, tmp_path):
    spec = load("planar-3r")  # links 1, 0.8, 0.5 (specs/planar-3r.yaml)
    robot = oracle(spec, numbers(spec))
    out = tmp_path / "line.rrd"
    result = cli("sweep", SPECS / "planar-3r.yaml", "--line", "ready", "--line-to-pose", "1.2,0.5,0,0,0,0.3",
                 "--steps", "11", "-o", out)
    assert result.status == 0 and result.stderr == "", result
    assert result.stdout == f"wrote {out}: 11 steps of planar-3r; open it with: rerun {out}\n"
    data = read_recording(out)
    check_poses_against_fk(spec, numbers(spec), data, [0, 5, 10])
    ready = np.array([np.pi / 4, -np.pi / 2, np.pi / 4])
    np.testing.assert_allclose(logged_q(spec, data, 0), ready, atol=1e-12)  # the branch of ready
    start, target = robot.fk(ready), np.eye(4)
    target[:3, 3] = [1.2, 0.5, 0]
    target = target @ rotz(0.3)
    for step in range(11):  # on the straight line, turning at a constant rate
        t = step / 10
        pose = robot.fk(logged_q(spec, data, step))
        np.testing.assert_allclose(pose[:3, 3], start[:3, 3] + t * (target[:3, 3] - start[:3, 3]), atol=1e-9)
        np.testing.assert_allclose(pose[:3, :3], (start @ rotz(t * (0.3 - 0.0)))[:3, :3], atol=1e-9)
    branch = {step: row[0] for step, row in data["/plots/line/branch"]["Scalars:scalars"].items()}
    assert sorted(branch) == list(range(11)) and len(set(branch.values())) == 1
    text = data["/robot/sweep"]["TextDocument:text"][None][0]
    assert "line: ready, pose" in text and "to pose: [[0.955336489126, -0.295520206661, 0.0, 1.2]" in text


def test_line_between_two_poses_takes_the_first_branch(cli, tmp_path):
    spec = load("planar-3r")
    robot = oracle(spec, numbers(spec))
    a = rotz(0.2)
    a[:3, 3] = [1.5, 0.3, 0]
    out = tmp_path / "poses.rrd"
    result = cli("sweep", SPECS / "planar-3r.yaml", "--line-from-pose", str(a.tolist()),
                 "--line-to-pose", "1.0,1.0,0", "--steps", "5", "-o", out, "--quiet")
    assert result.status == 0, result
    data = read_recording(out)
    np.testing.assert_allclose(robot.fk(logged_q(spec, data, 0)), a, atol=1e-9)
    np.testing.assert_allclose(robot.fk(logged_q(spec, data, 4))[:3, 3], [1.0, 1.0, 0], atol=1e-9)
    assert data["/plots/line/branch"]["Scalars:scalars"][0][0] == 0  # elbow up, the first branch
    assert "line: pose, pose" in data["/robot/sweep"]["TextDocument:text"][None][0]


def test_a_line_that_leaves_the_workspace_says_where(cli, tmp_path):
    out = tmp_path / "out.rrd"
    result = cli("sweep", SPECS / "planar-2r.yaml", *PLANAR_SET, "--line-from-pose", "1.2,0.3,0",
                 "--line-to-pose", "2.2,0.3,0", "--steps", "11", "-o", out)
    assert result.status == 0, result
    # l1 + l2 = 1.7: the line x = 1.2 .. 2.2 at y = 0.3 leaves where x^2 + 0.09 > 2.89, x > 1.6733: step 5 (x = 1.7)
    message = ("robotspec: warning: the line leaves the workspace on its branch; the sweep stops there at step 5 "
               "(t = 0.5, target position [1.7, 0.3, 0])")
    assert message in result.stderr
    assert "5 steps of planar-2r" in result.stdout
    assert "event: the line leaves the workspace" in read_recording(out)["/robot/sweep"]["TextDocument:text"][None][0]


@pytest.mark.parametrize("arguments, message", [
    (["--line", "ready"], "--line ready: expected two configurations A,B"),
    (["--line", "home,ready", "--line-to-pose", "1,0,0"],
     "--line home,ready: expected one configuration (the start), with --line-to-pose"),
    (["--line", "home", "--line-from-pose", "1,0,0", "--line-to-pose", "1,1,0"],
     "--line home: expected no configuration: --line-from-pose and --line-to-pose give both ends"),
    (["--line", "nope", "--line-to-pose", "1,0,0"], "--line: 'nope' is not a configuration of planar-3r"),
    (["--line-from-pose", "1,0", "--line-to-pose", "1,1,0"],
     "--line-from-pose '1,0': expected three values X,Y,Z or six values X,Y,Z,R,P,Y"),
    (["--line-from-pose", "[[1, 0]]", "--line-to-pose", "1,1,0"], "--line-from-pose: expected a 4 x 4 matrix"),
    (["--line-from-pose", "5,0,0", "--line-to-pose", "1,1,0"],
     "the first pose of the line (position [5, 0, 0]) has no closed-form solution: it is out of reach"),
    (["--line-to-pose", "1,1,0", "--path", "home,ready"], "choose one of --joint NAME, --path A,B, --line A,B"),
])
def test_line_errors(cli, tmp_path, arguments, message):
    result = cli("sweep", SPECS / "planar-3r.yaml", *arguments, "-o", tmp_path / "x.rrd")
    assert result.status == 2 and message in result.stderr, result
    assert "Traceback" not in result.stderr and os.listdir(tmp_path) == []


def test_sweep_sizes_are_bounded(cli, tmp_path):
    """--steps and --samples beyond MAX_CONFIGURATIONS are located errors, before any work."""
    out = tmp_path / "x.rrd"
    for args in (("--samples", "99999999999"), ("--joint", "q1", "--steps", "1000001")):
        result = cli("sweep", "specs/planar-3r.yaml", *args, "-o", out)
        assert result.status == 2 and "at most 1,000,000" in result.stderr and "Traceback" not in result.stderr
        assert not out.exists()


def test_spawn_starts_a_viewer_and_streams_to_it(tmp_path):
    """Issue 18: --spawn called rr.spawn without a global recording, which rerun ignores ('Rerun is
    disabled'), then failed to stream. A stand-in 'rerun' first on PATH records how it is started
    and serves gRPC on the viewer's port (the real rerun --serve-grpc: no window needed); the sweep
    must start it with --port=9876, stream to it and exit 0 with the file written."""
    import shutil
    import signal
    import socket
    real = shutil.which("rerun") or os.path.join(os.path.dirname(sys.executable), "rerun")
    if not os.path.exists(real):
        pytest.skip("the rerun executable of rerun-sdk is not installed")
    with socket.socket() as probe:
        if probe.connect_ex(("127.0.0.1", 9876)) == 0:
            pytest.skip("port 9876 (rerun's viewer) is in use by another process")
    log = tmp_path / "rerun.log"
    fake = tmp_path / "bin" / "rerun"
    fake.parent.mkdir()
    fake.write_text('#!/bin/sh\necho "$$ $*" >> "$FAKE_RERUN_LOG"\n'
                    'case "$*" in *--port=*) exec "$REAL_RERUN" --serve-grpc --port 9876 ;; esac\n'
                    'exec "$REAL_RERUN" "$@"\n')
    fake.chmod(0o755)
    env = dict(os.environ, PATH=f"{fake.parent}{os.pathsep}{os.environ['PATH']}", FAKE_RERUN_LOG=str(log),
               REAL_RERUN=real, PYTHONPATH=str(SPECS.parent) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    output = tmp_path / "arm.rrd"
    with open(tmp_path / "out", "w") as out, open(tmp_path / "err", "w") as err:  # the viewer keeps pipes open
        done = subprocess.run([sys.executable, "-m", "robotspec", "sweep", str(SPECS / "puma560.yaml"), "--samples",
                               "5", "-q", "--spawn", "-o", str(output)], stdout=out, stderr=err, env=env,
                              timeout=180)
    try:
        started = [line.split() for line in log.read_text().splitlines()] if log.exists() else []
        assert done.returncode == 0, (tmp_path / "err").read_text()[-2000:]
        assert any("--port=9876" in line for line in started), started
        assert output.stat().st_size > 0
    finally:
        for line in started if log.exists() else []:
            if any(word.startswith("--port=") for word in line[1:]):
                try:
                    os.killpg(int(line[0]), signal.SIGTERM)
                except (ProcessLookupError, PermissionError):
                    pass


# ----------------------------------------------------------------------------
# large trees: the pointwise kernels


def test_a_large_tree_sweeps_pointwise_with_pinocchios_frames_jacobian_and_gravity():
    """Issue 18: ``sweep --samples 3`` on example-robot-data's alex_nub_hands (19 joints, a tree) spent
    395 s of CPU deriving its frames symbolically. Above POINTWISE_LINKS links with every value known the
    kernels are the pointwise ones (link transforms composed in floats, g by the recursion); their frames,
    end effector, Jacobian and g against Pinocchio reading the URDF itself."""
    import pinocchio as pin

    from example_robots import ROBOTS
    from robotspec.compile.kinematics import PointwiseKernel
    from robotspec.dynamics.numeric import NumericGravity
    from robotspec.spec.configuration import substitution
    from robotspec.sweep import compile_gravity

    path = ROBOTS / "alex_description" / "urdf" / "alex_nub_hands.urdf"
    if not path.exists():
        pytest.skip("example-robot-data has no alex_nub_hands.urdf")
    spec = load_spec(path)
    values = substitution(spec, {}, numeric=True)
    kinematics, gravity = compile_kinematics(spec, values), compile_gravity(spec, values)
    assert isinstance(kinematics.kernel, PointwiseKernel) and isinstance(gravity, NumericGravity)
    result = evaluate(spec, kinematics, sample_sweep(spec, values, 3, seed=5), gravity)

    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    joints = [model.getJointId(name) for name in spec.coordinate_names]
    tip = model.getFrameId(spec.links[spec.end_effector - 1].name)
    tool = np.array(spec.tool.evalf(), dtype=float)
    for k, q in enumerate(result.configurations.q):
        x = pin.neutral(model)
        x[[model.idx_qs[j] for j in joints]] = q
        pin.framesForwardKinematics(model, data, x)
        for i, link in enumerate(spec.links):
            np.testing.assert_allclose(result.frames[k, i], data.oMf[model.getFrameId(link.name)].homogeneous,
                                       atol=1e-12)
        end = data.oMf[tip].homogeneous @ tool
        np.testing.assert_allclose(result.end_effector[k], end, atol=1e-12)
        J = pin.computeFrameJacobian(model, data, x, tip, pin.LOCAL_WORLD_ALIGNED)[:, [model.idx_vs[j] for j in joints]]
        arm = end[:3, 3] - data.oMf[tip].translation  # the tool's point: v_p = v_o + w x (p - o)
        J[:3] -= np.cross(arm[None, :], J[3:].T).T
        np.testing.assert_allclose(result.jacobian[k], J, atol=1e-12)
        g = pin.computeGeneralizedGravity(model, data, x)[[model.idx_vs[j] for j in joints]]
        np.testing.assert_allclose(result.gravity[k], g, atol=1e-9)
