"""Forward dynamics (robotspec.dynamics.forward) against engines robotspec did not write.

- every shipped spec at seeded random states: qdd of both routes (LTDL of the generated D,
  the articulated-body algorithm where it applies) against Pinocchio's aba built from the
  typed data of tests/robot_data.py (tests/pin_model.py), 1e-9 relative; coordinates
  coupled through a non-square B (theta = B q) against the solve of Pinocchio's B^T M B;
- the test URDFs against MuJoCo (mujoco.mj_forward's qacc with the URDF's damping, contact,
  limits and friction loss off), 1e-8 relative; a mimic joint, which MuJoCo's URDF reader
  ignores, through MuJoCo's M and bias mapped by B;
- a located error, not NaN, for a D that is not positive definite;
- the sparsity of the LTDL factorisation: a tree's branches get no fill.
"""

from __future__ import annotations

import functools
import os
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(__file__))
import pin_model  # noqa: E402
import robot_data  # noqa: E402

from robotspec import load_spec  # noqa: E402
from robotspec.compile.numeric import compile_program  # noqa: E402
from robotspec.dynamics.forward import (aba_program, aba_refusal, elimination_parents, ltdl_program,  # noqa: E402
                                        torque_symbols)
from robotspec.dynamics.joint_frames import joint_frames, velocity_symbols  # noqa: E402
from robotspec.spec.errors import RobotspecError  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
URDFS = os.path.join(ROOT, "tests", "data", "urdf")


def close(actual, expected, what, tol):
    expected = np.asarray(expected, dtype=float)
    scale = max(1.0, float(np.max(np.abs(expected))))
    np.testing.assert_allclose(np.asarray(actual, dtype=float), expected, rtol=tol, atol=tol * scale, err_msg=what)


def states(n, slides=(), count=4, seed=3):
    rng = np.random.default_rng(seed)
    rows = []
    for _ in range(count):
        q = rng.uniform(-np.pi, np.pi, n)
        q[list(slides)] = rng.uniform(0.1, 1.0, len(slides))
        rows.append(np.concatenate([q, rng.uniform(-2, 2, n), rng.uniform(-5, 5, n)]))
    return np.array(rows)


@functools.lru_cache(maxsize=None)
def fd_kernels(path, overrides=()):
    """{route: kernel of (q, qd, tau) -> fd, pivots} of the spec at ``path`` (ABA only where it applies)."""
    spec = load_spec(path)
    values = spec.parameter_values(dict(overrides))
    inputs = (*spec.coordinates, *velocity_symbols(spec), *torque_symbols(spec))
    kernels = {"ltdl": compile_program(ltdl_program(spec, values), ["fd", "pivots"], inputs)}
    if aba_refusal(spec, joint_frames(spec, values)) is None:
        kernels["aba"] = compile_program(aba_program(spec, values), ["fd", "pivots"], inputs)
    return spec, kernels


def pinocchio_qdd(robot, pinocchio, q, qd, tau):
    """qdd from Pinocchio: aba on the joints theta = B q when B is square, else the solve of B^T M B."""
    import pinocchio as pin
    B = pinocchio.B
    if B.shape[0] == B.shape[1] and abs(np.linalg.det(B)) > 1e-12:
        theta, theta_d = B @ q, B @ qd
        joint = np.linalg.solve(B.T, tau - pinocchio.springs(q))
        for j, i in enumerate(pinocchio.order):
            link = robot.links[i]
            joint[j] -= link.damping * theta_d[j]
            if link.spring is not None:
                joint[j] -= link.spring[0] * (theta[j] - link.spring[1])
        return np.linalg.solve(B, pin.aba(pinocchio.model, pinocchio.data, theta, theta_d, joint))
    return np.linalg.solve(pinocchio.M(q), tau - pinocchio.rnea(q, qd, np.zeros(len(q))))


MASSLESS = [name for name in robot_data.SHIPPED
            if not any(link.has_inertia for link in load_spec(os.path.join(ROOT, "specs", f"{name}.yaml")).links)]


@pytest.mark.parametrize("name", MASSLESS)
def test_a_massless_spec_is_refused_with_its_link(name):
    spec = load_spec(os.path.join(ROOT, "specs", f"{name}.yaml"))
    values = spec.parameter_values(robot_data.SAMPLES[name])
    for route in (ltdl_program, aba_program):
        with pytest.raises(RobotspecError, match=r"^link \d+ \(.*\): the inertia matrix D is singular for every q"):
            route(spec, values)


@pytest.mark.parametrize("name", [name for name in robot_data.SHIPPED if name not in MASSLESS])
def test_forward_dynamics_equals_pinocchio_aba(name):
    robot = robot_data.robot(name)
    pinocchio = pin_model.PinRobot(robot)
    spec, kernels = fd_kernels(os.path.join(ROOT, "specs", f"{name}.yaml"),
                               tuple(sorted(robot_data.SAMPLES[name].items())))
    slides = [k for k, link in enumerate(robot.links) if link.body.joint == "P"]
    rows = states(spec.n, slides)
    n = spec.n
    expected = np.array([pinocchio_qdd(robot, pinocchio, r[:n], r[n:2 * n], r[2 * n:]) for r in rows])
    for route, kernel in kernels.items():
        out = kernel(rows)
        close(out["fd"][:, :, 0], expected, f"{name} qdd by {route}", 1e-9)
        assert np.all(out["pivots"] > 0), f"{name} {route}: D's pivots are positive"
    if name in ("puma560", "panda", "ur5", "stanford"):
        assert "aba" in kernels, f"{name}: ABA applies to a chain of one joint per coordinate"


def test_a_wrong_torque_is_seen():
    """The comparison can fail: qdd at tau + e_1 differs from Pinocchio's at tau."""
    robot = robot_data.robot("puma560")
    pinocchio = pin_model.PinRobot(robot)
    spec, kernels = fd_kernels(os.path.join(ROOT, "specs", "puma560.yaml"))
    row = states(6)[0]
    shifted = row.copy()
    shifted[12] += 1.0
    expected = pinocchio_qdd(robot, pinocchio, row[:6], row[6:12], row[12:])
    with pytest.raises(AssertionError):
        close(kernels["ltdl"](shifted)["fd"][0, :, 0], expected, "shifted", 1e-6)


# ----------------------------------------------------------------------------
# MuJoCo


def mujoco_model(path):
    """MuJoCo's model of a URDF with its visual and collision geometry dropped (no meshes needed),
    inertias as given (no balancing), static bodies kept."""
    import mujoco
    root = ET.parse(path).getroot()
    for link in root.iter("link"):
        for tag in ("visual", "collision"):
            for element in link.findall(tag):
                link.remove(element)
    extension = ET.SubElement(root, "mujoco")
    ET.SubElement(extension, "compiler", discardvisual="true", fusestatic="false", balanceinertia="false")
    model = mujoco.MjModel.from_xml_string(ET.tostring(root, encoding="unicode"))
    model.opt.disableflags |= (mujoco.mjtDisableBit.mjDSBL_CONTACT | mujoco.mjtDisableBit.mjDSBL_LIMIT
                               | mujoco.mjtDisableBit.mjDSBL_FRICTIONLOSS)
    return model


@pytest.mark.parametrize("urdf", ["double_pendulum.urdf", "double_pendulum_continuous.urdf", "ur5.urdf",
                                  "panda.urdf"])
def test_forward_dynamics_equals_mujoco(urdf, tmp_path, monkeypatch):
    import mujoco
    monkeypatch.chdir(tmp_path)   # MuJoCo writes its warnings (a URDF joint's equal limits) to ./MUJOCO_LOG.TXT
    path = os.path.join(URDFS, urdf)
    spec, kernels = fd_kernels(path)
    model = mujoco_model(path)
    data = mujoco.MjData(model)
    n = spec.n
    address = [model.joint(name).dofadr[0] for name in spec.coordinate_names]
    frames = joint_frames(spec, spec.parameter_values())
    mimic = len(frames) != n
    # B: MuJoCo's dofs as functions of the coordinates; a URDF link is a MuJoCo body of its name
    B = np.zeros((model.nv, n))
    for frame in frames:
        body = model.body(spec.links[frame.index - 1].name).id
        B[model.body_dofadr[body]] = [float(r) for r in frame.rates]
    rng = np.random.default_rng(5)
    for _ in range(3):
        q, qd, tau = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n), rng.uniform(-3, 3, n)
        prismatic = [k for k, c in enumerate(spec.coordinates)
                     if any(link.joint == "prismatic" and link.joint_value.has(c) for link in spec.links)]
        q[prismatic] = rng.uniform(0.0, 0.03, len(prismatic))
        data.qpos[:], data.qvel[:] = B @ q, B @ qd
        if mimic:   # MuJoCo reads no mimic: its M and bias, mapped by B
            mujoco.mj_forward(model, data)
            M = np.zeros((model.nv, model.nv))
            mujoco.mj_fullM(model, data, M)
            bias = data.qfrc_bias - data.qfrc_passive
            expected = np.linalg.solve(B.T @ M @ B, tau - B.T @ bias)
        else:
            data.qfrc_applied[:] = 0.0
            data.qfrc_applied[address] = tau
            mujoco.mj_forward(model, data)
            expected = data.qacc[address].copy()
        for route, kernel in kernels.items():
            got = kernel(np.concatenate([q, qd, tau]))["fd"][0, :, 0]
            close(got, expected, f"{urdf} qdd by {route}", 1e-8)
    assert ("aba" in kernels) == (not mimic), "ABA applies exactly when the joints are one per coordinate"


def test_aba_refuses_a_mimic_joint_with_its_link():
    spec = load_spec(os.path.join(URDFS, "panda.urdf"))
    with pytest.raises(RobotspecError, match=r"^link \d+ \(panda_rightfinger\): its joint moves with panda_finger_joint1 as link \d+'s does \(9 joints for 8 coordinates\)"):
        aba_program(spec, spec.parameter_values())


# ----------------------------------------------------------------------------
# singular D, sparsity


BAD_INERTIA = """
    robotspec: 1
    name: bad-inertia
    convention: standard
    coordinates: [q1, q2]
    gravity: [0, -9.81, 0]
    links:
      - name: upper
        joint: revolute
        theta: q1
        a: 1
        mass: 1
        com: [-0.5, 0, 0]
        inertia: {izz: 0.1}
      - name: tip
        joint: revolute
        theta: q2
        a: 0.5
"""


@pytest.mark.parametrize("tip, message", [
    ("    mass: 0\n", "link 2 (tip): the inertia matrix D is singular for every q"),
    ("    mass: 1\n    com: [-0.5, 0, 0]\n    inertia: {izz: -0.3}\n",
     "link 2 (tip): the inertia matrix D is not positive definite at --at (pivot -0.3 for q2)"),
])
def test_a_bad_inertia_is_a_located_error_not_nan(write_spec, cli, tip, message):
    import textwrap
    path = write_spec(textwrap.dedent(BAD_INERTIA) + tip)
    result = cli("dynamics", path, "--at", "0.1,0.2", "--tau", "1,1")
    assert result.status == 2, result
    assert message in result.stderr
    assert "nan" not in result.stdout.lower()
    result = cli("simulate", path, "--duration", "0.01", "--quiet")
    assert result.status == 2 and "link 2 (tip): the inertia matrix D is" in result.stderr, result
    assert "nan" not in result.stdout.lower()


def test_elimination_parents_of_a_tree_have_no_fill():
    # 0 <- 1 <- 2 and 0 <- 3 <- 4 (two branches on the root)
    pattern = np.zeros((5, 5), dtype=bool)
    for i, j in [(1, 0), (2, 1), (2, 0), (3, 0), (4, 3), (4, 0)]:
        pattern[i, j] = pattern[j, i] = True
    assert elimination_parents(pattern.tolist()) == (-1, 0, 1, 0, 3)
    # a coupling 4-1 across the branches: eliminating 4 couples 3 and 1 (fill), so 3 hangs below 1 ... 0
    pattern[4, 1] = pattern[1, 4] = True
    parents = elimination_parents(pattern.tolist())
    assert parents[4] == 3 and parents[3] == 1


def test_dynamics_tau_and_qdd_together_is_an_error(cli):
    result = cli("dynamics", os.path.join(ROOT, "specs", "puma560.yaml"), "--at", "home", "--qdd", "0,0,0,0,0,0",
                 "--tau", "0,0,0,0,0,0")
    assert result.status == 2 and "--tau and --qdd" in result.stderr, result


def test_dynamics_tau_answers_qdd_as_pinocchio(cli):
    import json
    robot = robot_data.robot("puma560")
    pinocchio = pin_model.PinRobot(robot)
    q, qd, tau = np.array([0.1, -0.4, 0.3, 0.2, -0.5, 0.7]), np.array([0.3, 0.1, -0.2, 0, 0.5, -1]), np.arange(6.0)
    result = cli("dynamics", os.path.join(ROOT, "specs", "puma560.yaml"), "--at", ",".join(map(str, q)),
                 "--qd", ",".join(map(str, qd)), "--tau", ",".join(map(str, tau)), "-f", "json")
    assert result.status == 0, result
    document = json.loads(result.stdout)
    import jsonschema
    with open(os.path.join(ROOT, "docs", "schema", "dynamics-forward.schema.json")) as handle:
        jsonschema.validate(document, json.load(handle))
    got = [document["qdd"][name] for name in document["coordinates"]]
    close(got, pinocchio_qdd(robot, pinocchio, q, qd, tau), "dynamics --tau", 1e-9)


# ----------------------------------------------------------------------------
# every robot class: against the Euler-Lagrange route


CLASSES = ["coupled", "general-arm", "general-tree", "moving-origin", "skew-3r", "elbow-arm"]


@pytest.mark.parametrize("name", CLASSES)
def test_forward_dynamics_of_every_robot_class_equals_euler_lagrange(name):
    """Coupled coordinates, general joints, a tree, moving origins: qdd = D^-1 (tau - tau(q, qd, 0)) with D and
    tau of robotspec.dynamics.lagrange (the symbolic Euler-Lagrange route, not the recursions)."""
    import zlib

    import sympy
    from robotspec.dynamics.checks import numeric as lagrange_numeric
    from robotspec.dynamics.lagrange import equations_of_motion
    path = os.path.join(ROOT, "tests", "data", f"{name}.yaml")
    spec = load_spec(path)
    if not any(link.has_inertia for link in spec.links):   # kinematics only: refused, its first link named
        with pytest.raises(RobotspecError, match=r"^link 1 \(.*\): the inertia matrix D is singular"):
            fd_kernels(path)
        return
    rng = np.random.default_rng(zlib.crc32(spec.name.encode()))
    overrides = tuple(sorted((p.name, float(rng.uniform(0.3, 1.2))) for p in spec.parameters if p.value is None))
    spec, kernels = fd_kernels(path, overrides)
    values = spec.parameter_values({k: sympy.Float(v) for k, v in overrides})
    lagrange = lagrange_numeric(equations_of_motion(spec, values))
    n = spec.n
    for row in states(n, count=2, seed=9):
        q, qd, tau = row[:n], row[n:2 * n], row[2 * n:]
        D, _, _, _, bias = lagrange(q, qd, np.zeros(n))
        expected = np.linalg.solve(D, tau - bias)
        for route, kernel in kernels.items():
            close(kernel(row)["fd"][0, :, 0], expected, f"{name} qdd by {route}", 1e-9)
