"""robotspec against Pinocchio, an outside library, on every shipped spec.

Pinocchio's models are built (tests/pin_model.py) from the robots typed in
tests/robot_data.py from their sources, never from robotspec's loader; specs
with symbolic parameters get robot_data's typed sample values (passed to
robotspec as --set would). At seeded configurations, to 1e-9:

- every link frame H_0^i (robotspec.kinematics.forward.forward_kinematics) against
  Pinocchio's frame placements oMf;
- the end effector (tool included) and the geometric Jacobian [v; omega] in the
  world frame (geometric_jacobian) against pin.computeFrameJacobian in
  LOCAL_WORLD_ALIGNED;
- D (pin.crba, rotor inertias as armature), C qd (pin.nonLinearEffects minus
  g), g (pin.computeGeneralizedGravity) and tau (pin.rnea plus the point
  springs' k J^T (p - p0)) against robotspec.dynamics.lagrange.numeric, the
  exact equations of motion evaluated at numbers.

Coordinates that are not the joint variables (belt-2r's absolute angles, the
five-bar's tree) go through the coordinate map: Pinocchio's joints move by
theta = B q, so J_q = J B, D_q = B^T D B and tau_q = B^T tau (B is constant).
The oracle of the other tests (tests/reference.py's Robot from the same data)
is checked against Pinocchio here too, and so are the numbers the commands print
(fk, jacobian and dynamics --at, JSON).
"""

from __future__ import annotations

import functools
import json
import os
import sys

import numpy as np
import pytest
import sympy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pin_model  # noqa: E402
import robot_data  # noqa: E402

from robotspec import forward_kinematics, geometric_jacobian, load_spec  # noqa: E402
from robotspec.dynamics.lagrange import equations_of_motion  # noqa: E402
from robotspec.dynamics.checks import numeric  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TOL = 1e-9


def close(actual, expected, what):
    np.testing.assert_allclose(np.asarray(actual, dtype=float), expected, rtol=TOL, atol=TOL, err_msg=what)


def configurations(robot, count=3, seed=0):
    """Seeded (q, qd, qdd): angles in [-pi, pi], slide extensions in [0.1, 1]."""
    rng = np.random.default_rng(seed)
    slides = [k for k, link in enumerate(robot.links) if link.body.joint == "P"]
    for _ in range(count):
        q = rng.uniform(-np.pi, np.pi, robot.n)
        q[slides] = rng.uniform(0.1, 1.0, len(slides))
        yield q, rng.uniform(-2, 2, robot.n), rng.uniform(-2, 2, robot.n)


@functools.lru_cache(maxsize=None)
def robotspec_functions(name):
    """robotspec's frames, end effector, Jacobian and dynamics of spec ``name`` as functions of q."""
    spec = load_spec(os.path.join(ROOT, "specs", f"{name}.yaml"))
    values = spec.parameter_values(robot_data.SAMPLES[name])
    fk = forward_kinematics(spec, values)
    kinematics = sympy.lambdify([spec.coordinates], [list(fk.frames), fk.end_effector, geometric_jacobian(fk)],
                                "numpy")
    return kinematics, numeric(equations_of_motion(spec, values))


@pytest.mark.parametrize("name", robot_data.SHIPPED)
def test_robotspec_equals_pinocchio(name):
    robot = robot_data.robot(name)
    pinocchio = pin_model.PinRobot(robot)
    kinematics, dynamics = robotspec_functions(name)
    for q, qd, qdd in configurations(robot):
        frames, end, J = kinematics(q)
        for i, (frame, expected) in enumerate(zip(frames, pinocchio.frames(q)), 1):
            close(frame, expected, f"{name} H_0^{i}")
        close(end, pinocchio.fk(q), f"{name} end effector")
        close(J, pinocchio.jacobian(q), f"{name} J")
        D, cqd, g, extra, tau = dynamics(q, qd, qdd)
        close(D, pinocchio.M(q), f"{name} D")
        close(cqd, pinocchio.cqd(q, qd), f"{name} C qd")
        close(g, pinocchio.g(q), f"{name} g")
        close(tau, pinocchio.rnea(q, qd, qdd), f"{name} tau")


@pytest.mark.parametrize("name", sorted(robot_data.BUILDERS))
def test_the_oracle_equals_pinocchio(name):
    """tests/reference.py's Robot (the oracle of the other tests) from the same typed data."""
    robot = robot_data.robot(name)
    pinocchio = pin_model.PinRobot(robot)
    for q, qd, qdd in configurations(robot, seed=1):
        for i, (frame, expected) in enumerate(zip(robot.frames(q), pinocchio.frames(q)), 1):
            close(frame, expected, f"{name} H_0^{i}")
        close(robot.fk(q), pinocchio.fk(q), f"{name} end effector")
        close(robot.jacobian(q), pinocchio.jacobian(q), f"{name} J")
        close(robot.M(q), pinocchio.M(q), f"{name} M")
        close(robot.cqd(q, qd), pinocchio.cqd(q, qd), f"{name} C qd")
        close(robot.g(q), pinocchio.g(q), f"{name} g")
        close(robot.tau(q, qd, qdd), pinocchio.rnea(q, qd, qdd), f"{name} tau")


def test_a_wrong_model_is_seen():
    """The comparison can fail: the PUMA with one COM component changed differs from Pinocchio's."""
    robot = robot_data.robot("puma560")
    pinocchio = pin_model.PinRobot(robot)
    robot.links[2].body.com[1] += 1e-3
    q, qd, qdd = next(configurations(robot))
    with pytest.raises(AssertionError):
        close(robot.tau(q, qd, qdd), pinocchio.rnea(q, qd, qdd), "tau")


def vector(values):
    return ",".join(repr(float(v)) for v in values)


@pytest.mark.parametrize("name", robot_data.SHIPPED)
def test_command_numbers_equal_pinocchio(cli, name):
    """What a user reads: `fk`, `jacobian` and `dynamics` --at (JSON, 12 significant digits) against
    Pinocchio, the symbolic parameters given their typed sample values with --set."""
    robot = robot_data.robot(name)
    pinocchio = pin_model.PinRobot(robot)
    q, qd, qdd = next(configurations(robot, count=1, seed=2))
    path = os.path.join(ROOT, "specs", f"{name}.yaml")
    sets = [arg for key, value in robot_data.SAMPLES[name].items() for arg in ("--set", f"{key}={value!r}")]
    at = ["--at", vector(q), *sets, "-f", "json"]

    def run(*args):
        result = cli(*args)
        assert result.status == 0, result
        return json.loads(result.stdout)

    def near(actual, expected, what):
        np.testing.assert_allclose(np.asarray(actual, dtype=float), expected, rtol=1e-9, atol=1e-9, err_msg=what)

    fk = run("fk", path, *at)
    for i, (frame, expected) in enumerate(zip(fk["frames"], pinocchio.frames(q)), 1):
        near(frame["matrix"], expected, f"{name} fk H_0^{i}")
    near(fk["end_effector"]["matrix"], pinocchio.fk(q), f"{name} fk end effector")
    near(run("jacobian", path, *at)["jacobian"], pinocchio.jacobian(q), f"{name} jacobian")
    dynamics = run("dynamics", path, *at, "--qd", vector(qd), "--qdd", vector(qdd))
    near(dynamics["D"], pinocchio.M(q), f"{name} dynamics D")
    near(np.asarray(dynamics["C"], dtype=float) @ qd, pinocchio.cqd(q, qd), f"{name} dynamics C qd")
    near(dynamics["g"], pinocchio.g(q), f"{name} dynamics g")
    near(dynamics["tau"], pinocchio.rnea(q, qd, qdd), f"{name} dynamics tau")


BASE_AND_TOOL = """
robotspec: 1
name: mounted
convention: {convention}
gravity: [0.5, -1.2, -9.7]
base: {{xyz: [0.1, -0.2, 0.3], rpy: [pi/2, pi/2, 0]}}
tool: {{xyz: [0.05, 0, 0.1], rpy: [pi/2, 0, pi/2]}}
links:
  - {{joint: R, a: 0.3, alpha: pi/3, d: 0.2, theta: q1 + 0.4, mass: 2.0, com: [0.1, 0.02, -0.05],
     inertia: {{ixx: 0.05, iyy: 0.04, izz: 0.03, ixy: 0.002, ixz: -0.001, iyz: 0.003}}}}
  - {{joint: P, a: 0.1, alpha: -pi/2, theta: 0.7, d: q2 + 0.15, mass: 1.2, com: [0, 0.05, 0.1],
     inertia: {{ixx: 0.02, iyy: 0.025, izz: 0.01, ixy: -0.001}}}}
  - {{joint: R, a: 0.25, alpha: pi/4, d: -0.1, mass: 0.8, com: [0.12, 0, 0.01],
     inertia: {{ixx: 0.004, iyy: 0.006, izz: 0.005, iyz: 0.0005}}}}
"""

# base and tool written out by hand from URDF's rpy (R = Rz(yaw) Ry(pitch) Rx(roll)):
# roll = pitch = 90 deg maps x -> -z, y -> x, z -> -y; roll = yaw = 90 deg maps x -> y, y -> z, z -> x
MOUNT = np.array([[0, 1, 0, 0.1], [0, 0, -1, -0.2], [-1, 0, 0, 0.3], [0, 0, 0, 1.0]])
FLANGE = np.array([[0, 0, 1, 0.05], [1, 0, 0, 0], [0, 1, 0, 0.1], [0, 0, 0, 1.0]])


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_a_mounted_robot_with_base_tool_and_gravity_equals_pinocchio(write_spec, convention):
    """No shipped spec has a base: a rotated, moved base, a tool with rpy, a slanted gravity, offsets on
    every joint and full inertia matrices, typed here and given to Pinocchio."""
    from reference import Robot, SerialLink, TreeLink

    spec = load_spec(write_spec(BASE_AND_TOOL.format(convention=convention)))
    bodies = [
        SerialLink("R", a=0.3, alpha=np.pi / 3, d=0.2, theta=0.4, mass=2.0, com=(0.1, 0.02, -0.05),
                   inertia=robot_data.inertia(0.05, 0.04, 0.03, 0.002, -0.001, 0.003)),
        SerialLink("P", a=0.1, alpha=-np.pi / 2, theta=0.7, d=0.15, mass=1.2, com=(0, 0.05, 0.1),
                   inertia=robot_data.inertia(0.02, 0.025, 0.01, -0.001)),
        SerialLink("R", a=0.25, alpha=np.pi / 4, d=-0.1, mass=0.8, com=(0.12, 0, 0.01),
                   inertia=robot_data.inertia(0.004, 0.006, 0.005, iyz=0.0005)),
    ]
    robot = Robot("mounted", ["q1", "q2", "q3"], [TreeLink(b, i, np.eye(3)[i]) for i, b in enumerate(bodies)],
                  convention=convention, gravity=(0.5, -1.2, -9.7), base=MOUNT, tool=FLANGE)
    pinocchio = pin_model.PinRobot(robot)
    values = spec.parameter_values()
    fk = forward_kinematics(spec, values)
    kinematics = sympy.lambdify([spec.coordinates], [list(fk.frames), fk.end_effector, geometric_jacobian(fk)],
                                "numpy")
    dynamics = numeric(equations_of_motion(spec, values))
    for q, qd, qdd in configurations(robot, count=2, seed=5):
        frames, end, J = kinematics(q)
        for i, (frame, expected) in enumerate(zip(frames, pinocchio.frames(q)), 1):
            close(frame, expected, f"H_0^{i}")
        close(end, pinocchio.fk(q), "end effector")
        close(J, pinocchio.jacobian(q), "J")
        D, cqd, g, _, tau = dynamics(q, qd, qdd)
        close(D, pinocchio.M(q), "D")
        close(cqd, pinocchio.cqd(q, qd), "C qd")
        close(g, pinocchio.g(q), "g")
        close(tau, pinocchio.rnea(q, qd, qdd), "tau")
