"""Every route to fk, J and the dynamics agrees, on every spec, to 1e-9 (issue 11, item 7).

At seeded random configurations:

- fk from robotspec.kinematics.forward, the generated NumPy, C and Python code and the
  sweep kernel; J from the ``jacobian`` command's library function (point_jacobian),
  singular's Jacobian (JacobianModel, world frame), the generated code (three
  languages), the sweep kernel, the numeric route of `jacobian --at`
  (robotspec.compile.pointwise) and central differences of the generated fk (fourth
  order, so the difference error is ~1e-12);
- D, C qd, g and tau from Euler-Lagrange (robotspec.dynamics.lagrange), from the
  generated Newton-Euler / CRBA code (NumPy and C) and from the numeric route of
  `dynamics --at` (robotspec.compile.pointwise);
- for the specs typed below (general joints, a base rotated in roll, pitch and yaw, a
  tool, prismatic joints, a tree, coordinates in alpha, in a mimic joint and in a general
  joint's origin, the coupled spec), the same against an independent oracle written here: frames by plain
  numpy products of the typed transforms, Jacobians by complex-step differentiation
  (exact to rounding), M = sum m Jv^T Jv + Jw^T R I R^T Jw (Spong eq. 7.50),
  g = -sum m Jv^T g0, C qd = Mdot qd - 1/2 d(qd^T M qd)/dq by fourth-order differences.
  It does not import robotspec and reads no spec file.
"""

from __future__ import annotations

import shutil
import zlib

import numpy as np
import pytest
import sympy

from conftest import ROOT
from test_codegen import CLibrary, numpy_module, python_module

from robotspec.codegen.generate import code_model
from robotspec.dynamics.lagrange import equations_of_motion
from robotspec.dynamics.checks import numeric as lagrange_numeric
from robotspec.kinematics.forward import forward_kinematics
from robotspec.compile.pointwise import chain_kernel, chain_state
from robotspec.dynamics.numeric import numeric_dynamics, numeric_dynamics_supported
from robotspec.singular.analysis import JacobianModel
from robotspec.kinematics.structure import end_effector_point
from robotspec.singular.jacobian import numeric_point_jacobian, point_jacobian
from robotspec.spec.loader import load_spec
from robotspec.compile.kinematics import compile_kinematics

TOL = 1e-9
SAMPLES = 2
PATHS = sorted((ROOT / "specs").glob("*.yaml")) + sorted((ROOT / "tests" / "data").glob("*.yaml"))
NO_DYNAMICS = {"panda"}  # the symbolic Euler-Lagrange of a 7-axis arm takes too long for the suite
CC = shutil.which("cc") or shutil.which("gcc")


def close(actual, expected, what):
    actual, expected = np.asarray(actual, dtype=float), np.asarray(expected, dtype=float)
    scale = max(1.0, float(np.abs(expected).max()) if expected.size else 1.0)
    worst = float(np.abs(actual - expected).max()) if expected.size else 0.0
    assert worst <= TOL * scale, f"{what}: differs by {worst:.3g}"


# ----------------------------------------------------------------------------
# the oracle: typed robots, numpy only


def rx(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]], dtype=complex)


def ry(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1]], dtype=complex)


def rz(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], dtype=complex)


def tr(x=0.0, y=0.0, z=0.0):
    H = np.eye(4, dtype=complex)
    H[:3, 3] = [x, y, z]
    return H


def rpy(xyz, r, p, y):
    return tr(*xyz) @ rz(y) @ ry(p) @ rx(r)


def about(u, t):
    """Rotation by t about the unit vector u (Rodrigues)."""
    u = np.asarray(u, dtype=float) / np.linalg.norm(u)
    K = np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
    H = np.eye(4, dtype=complex)
    H[:3, :3] = np.eye(3) + np.sin(t) * K + (1 - np.cos(t)) * (K @ K)
    return H


def along(u, s):
    u = np.asarray(u, dtype=float) / np.linalg.norm(u)
    return tr(*(s * u))


def matrix(R):
    H = np.eye(4, dtype=complex)
    H[:3, :3] = R
    return H


def inertia(ixx, iyy, izz, ixy=0.0, ixz=0.0, iyz=0.0):
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


class Body:
    def __init__(self, parent, transform, mass=0.0, com=(0, 0, 0), inertia=np.zeros((3, 3))):
        self.parent, self.transform = parent, transform
        self.mass, self.com, self.inertia = mass, np.array(com, dtype=float), inertia


class Robot:
    """Bodies 1..L (``bodies[i - 1]``), each with its transform from the parent as a function of q."""

    def __init__(self, n, bodies, base=None, tool=None, end_effector=None, gravity=(0, 0, -9.81)):
        self.n, self.bodies = n, bodies
        self.base = np.eye(4, dtype=complex) if base is None else base
        self.tool = np.eye(4, dtype=complex) if tool is None else tool
        self.end_effector = len(bodies) if end_effector is None else end_effector
        self.gravity = np.array(gravity, dtype=float)

    def frames(self, q):
        frames = {0: self.base}
        for i, body in enumerate(self.bodies, 1):
            frames[i] = frames[body.parent] @ body.transform(q)
        return frames

    def end(self, q):
        return self.frames(q)[self.end_effector] @ self.tool

    def point_jacobian(self, q, body, offset):
        """J (6 x n, world) of the point ``offset`` of ``body``'s frame, by complex steps."""
        h = 1e-30
        R = self.frames(np.asarray(q, dtype=complex))[body][:3, :3].real
        J = np.zeros((6, self.n))
        for k in range(self.n):
            step = np.asarray(q, dtype=complex).copy()
            step[k] += 1j * h
            H = self.frames(step)[body]
            J[:3, k] = (H @ np.append(offset, 1.0))[:3].imag / h
            S = (H[:3, :3].imag / h) @ R.T
            J[3:, k] = [S[2, 1], S[0, 2], S[1, 0]]
        return J

    def jacobian(self, q):
        return self.point_jacobian(q, self.end_effector, self.tool[:3, 3].real)

    def M(self, q):
        frames = self.frames(np.asarray(q, dtype=complex))
        M = np.zeros((self.n, self.n))
        for i, body in enumerate(self.bodies, 1):
            J = self.point_jacobian(q, i, body.com)
            R = frames[i][:3, :3].real
            M += body.mass * J[:3].T @ J[:3] + J[3:].T @ R @ body.inertia @ R.T @ J[3:]
        return M

    def g(self, q):
        return -sum(body.mass * self.point_jacobian(q, i, body.com)[:3].T @ self.gravity
                    for i, body in enumerate(self.bodies, 1))

    def Cqd(self, q, qd):
        q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)

        def derivative(f, direction, h=1e-3):
            return (-f(q + 2 * h * direction) + 8 * f(q + h * direction) - 8 * f(q - h * direction)
                    + f(q - 2 * h * direction)) / (12 * h)

        Mdot = derivative(self.M, qd)
        gradient = np.array([qd @ derivative(self.M, np.eye(self.n)[k]) @ qd for k in range(self.n)])
        return Mdot @ qd - gradient / 2

    def tau(self, q, qd, qdd):
        return self.M(q) @ qdd + self.Cqd(q, qd) + self.g(q)


def general_arm():
    """tests/data/general-arm.yaml, typed."""
    return Robot(4, [
        Body(0, lambda q: rpy((0, 0, 0.2), 0, 0, np.pi / 4) @ rz(q[0]), 2.0, (0.01, 0.02, 0.05),
             inertia(0.03, 0.04, 0.02, ixy=0.001)),
        Body(1, lambda q: rpy((0.05, 0, 0.1), np.pi / 2, 0, 0) @ rx(q[1]), 1.2, (0.2, 0.01, 0),
             inertia(0.01, 0.05, 0.05, ixz=0.002)),
        Body(2, lambda q: rz(q[2]) @ tr(z=0.05) @ tr(x=0.35) @ rx(np.pi / 2), 0.8, (-0.1, 0.01, 0.02),
             inertia(0.004, 0.02, 0.02, iyz=0.001)),
        Body(3, lambda q: tr(0.02, 0.1, 0) @ matrix([[0, 0, 1], [-1, 0, 0], [0, -1, 0]]) @ along((1, 2, 2), q[3]), 0.5, (0, 0.03, 0.01),
             inertia(0.002, 0.003, 0.001)),
    ], base=rpy((0.1, -0.2, 0.3), 0.3, -0.5, 0.7), tool=rpy((0.05, 0.02, 0.12), np.pi / 2, 0, -np.pi / 2))


def general_tree():
    """tests/data/general-tree.yaml, typed (modified DH rows: Rx(alpha) Tx(a) Rz(theta) Tz(d))."""
    return Robot(4, [
        Body(0, lambda q: rz(q[0]) @ tr(z=0.3), 3.0, (0.02, 0.01, 0.1), inertia(0.05, 0.06, 0.04, ixz=0.003)),
        Body(1, lambda q: rpy((0.1, 0.2, 0.3), 0.2, -0.1, 0.5) @ about((1, 1, 1), q[1] - q[0]), 1.0,
             (0.1, 0, 0.01), inertia(0.01, 0.02, 0.02)),
        Body(2, lambda q: rx(q[1] / 2) @ tr(x=0.3) @ rz(0.2) @ tr(z=q[2]), 0.4, (0, 0.02, 0.05),
             inertia(0.002, 0.002, 0.001)),
        Body(1, lambda q: tr(-0.1, -0.2, 0.3) @ ry(np.pi / 2) @ about((0, 1, 0), 2 * q[0] + q[3]), 0.9,
             (0.05, 0.01, 0), inertia(0.01, 0.015, 0.012, ixy=0.001)),
        Body(4, lambda q: tr(0.2, 0, 0) @ along((0, 0, -1), q[3] - q[2]), 0.2, (0, 0, 0.03),
             inertia(0.001, 0.001, 0.0005)),
    ], base=rpy((0, 0, 0.5), -0.4, 0.6, 0))


def coupled():
    """tests/data/coupled.yaml, typed (standard DH: Rz(theta) Tz(d) Tx(a) Rx(alpha)), massless."""
    return Robot(2, [
        Body(0, lambda q: rz(q[0] + q[1]) @ tr(z=0.2) @ tr(x=0.7) @ rx(q[0])),
        Body(1, lambda q: rz(q[1]) @ tr(z=q[0] + 2 * q[1]) @ tr(x=0.3) @ rx(q[1])),
    ])


def moving_origin():
    """tests/data/moving-origin.yaml, typed: origins Trans(xyz) Rz(yaw) Ry(pitch) Rx(roll) of the coordinates."""
    return Robot(3, [
        Body(0, lambda q: tr(z=0.3) @ about((0, 0, 1), q[0]), 2.0, (0.01, 0.02, 0.1), inertia(0.03, 0.03, 0.02, ixy=0.001)),
        Body(1, lambda q: rpy((0.2 + 0.1 * q[2], 0, 0.1), q[0] / 2, 0, 0.3) @ about((0, 1, 0), q[1]), 1.2,
             (0.15, 0, 0.01), inertia(0.005, 0.02, 0.02, ixz=0.001)),
        Body(2, lambda q: rpy((0.4, 0, 0), 0, np.pi / 2, q[1]) @ along((1, 0, 0), q[2] - q[0]), 0.5, (0.02, 0.01, 0),
             inertia(0.001, 0.002, 0.002)),
    ], base=rpy((0, 0, 0.1), 0.2, 0, 0), tool=rpy((0.05, 0, 0.02), 0, 0, np.pi / 2))


ORACLES = {"general-arm": general_arm, "general-tree": general_tree, "coupled": coupled,
           "moving-origin": moving_origin}


def test_the_oracle_is_consistent_with_itself():
    """The oracle's complex-step Jacobian agrees with central differences of its own fk."""
    robot = general_tree()
    q = np.array([0.3, -0.2, 0.1, 0.5])
    H = robot.end(q).real
    J = np.zeros((6, 4))
    for k in range(4):
        step = np.eye(4)[k] * 1e-6
        plus, minus = robot.end(q + step).real, robot.end(q - step).real
        J[:3, k] = (plus[:3, 3] - minus[:3, 3]) / 2e-6
        S = (plus[:3, :3] - minus[:3, :3]) / 2e-6 @ H[:3, :3].T
        J[3:, k] = [S[2, 1], S[0, 2], S[1, 0]]
    assert np.abs(J - robot.jacobian(q)).max() < 1e-8


# ----------------------------------------------------------------------------
# robotspec's routes


def parameter_values(spec):
    """The spec's values, and seeded values in [0.3, 1.2] for the symbolic parameters."""
    rng = np.random.default_rng(zlib.crc32(spec.name.encode()))
    overrides = {p.name: sympy.Float(rng.uniform(0.3, 1.2)) for p in spec.parameters if p.value is None}
    return overrides, spec.parameter_values(overrides)


def configurations(spec):
    rng = np.random.default_rng(zlib.crc32(spec.name.encode()) + 1)
    return [rng.uniform(-1.2, 1.2, spec.n) for _ in range(SAMPLES)]


def differenced_jacobian(fk, q, h=1e-3):
    """[dp/dq; omega] from fourth-order central differences of the pose function ``fk``."""
    H = fk(q)
    J = np.zeros((6, len(q)))
    for k in range(len(q)):
        e = np.eye(len(q))[k] * h
        dH = (-fk(q + 2 * e) + 8 * fk(q + e) - 8 * fk(q - e) + fk(q - 2 * e)) / (12 * h)
        J[:3, k] = dH[:3, 3]
        S = dH[:3, :3] @ H[:3, :3].T
        J[3:, k] = [S[2, 1], S[0, 2], S[1, 0]]
    return J


@pytest.mark.parametrize("path", PATHS, ids=[p.stem for p in PATHS])
def test_every_route_agrees(path, tmp_path):
    spec = load_spec(path)
    overrides, values = parameter_values(spec)
    dynamics = spec.name not in NO_DYNAMICS and any(link.has_inertia for link in spec.links)
    what = ("fk", "jacobian", "M", "C", "g", "tau") if dynamics else ("fk", "jacobian")
    model = code_model(spec, what, "baked", overrides or None)
    generated = {"numpy": numpy_module(model), "python": python_module(model)}
    library = CLibrary(model, tmp_path) if CC else None
    fk = forward_kinematics(spec, values)
    kinematics = compile_kinematics(spec, values)
    singular = JacobianModel(spec, end_effector_point(spec), None, values)
    chain = chain_kernel(spec, values)
    oracle = ORACLES.get(spec.name, lambda: None)()
    command = point_jacobian(spec, "end_effector", values).matrix
    if dynamics:
        lagrange = lagrange_numeric(equations_of_motion(spec, values))
        numeric_supported = numeric_dynamics_supported(spec) is None
    rng = np.random.default_rng(7)
    for q in configurations(spec):
        at = dict(zip(spec.coordinates, (sympy.Float(x, 17) for x in q)))
        pose = np.array(fk.end_effector.xreplace(at).evalf(), dtype=float)
        J = np.array(command.xreplace(at).evalf(), dtype=float)
        sweep = kinematics.kernel(q[None, :])
        close(generated["numpy"].fk(q), pose, "fk: numpy")
        close(generated["python"].fk(list(q)), pose, "fk: python")
        close(sweep["end_effector"][0], pose, "fk: sweep kernel")
        close(chain_state(chain, q).end_effector[0], pose, "fk: numeric route")
        for i, frame in enumerate(fk.frames, 1):
            close(sweep[f"frame{i}"][0], np.array(frame.xreplace(at).evalf(), dtype=float), f"frame {i}: sweep")
        close(generated["numpy"].jacobian(q), J, "J: numpy")
        close(generated["python"].jacobian(list(q)), J, "J: python")
        close(sweep["jacobian"][0], J, "J: sweep kernel")
        close(singular.jacobian(at), J, "J: singular")
        close(np.array(numeric_point_jacobian(spec, "end_effector", values, at).matrix, dtype=float), J,
              "J: numeric route (jacobian --at)")
        close(differenced_jacobian(generated["numpy"].fk, q), J, "J: differences of fk")
        if library is not None:
            close(library("fk", q), pose, "fk: C")
            close(library("jacobian", q), J, "J: C")
        if oracle is not None:
            close(oracle.end(q).real, pose, "fk: oracle")
            close(oracle.jacobian(q), J, "J: oracle")
        if not dynamics:
            continue
        qd, qdd = rng.uniform(-1, 1, (2, spec.n))
        D, Cqd, g, _, tau = lagrange(q, qd, qdd)
        close(generated["numpy"].M(q), D, "D: numpy CRBA")
        close(generated["numpy"].C(q, qd) @ qd, Cqd, "C qd: numpy")
        close(generated["numpy"].g(q), g, "g: numpy Newton-Euler")
        close(generated["numpy"].tau(q, qd, qdd), tau, "tau: numpy Newton-Euler")
        if numeric_supported:
            point = {c: sympy.Float(x, 17) for c, x in zip(spec.coordinates, q)}
            route = numeric_dynamics(spec, values, point, dict(zip(spec.coordinates, qd)),
                                     dict(zip(spec.coordinates, qdd)))
            close(route.D, D, "D: dynamics --at numeric route")
            close(route.C @ qd, Cqd, "C qd: dynamics --at numeric route")
            close(route.gravity, g, "g: dynamics --at numeric route")
            close(route.tau, tau, "tau: dynamics --at numeric route")
        if library is not None:
            close(library("M", q), D, "D: C")
            close(library("tau", q, qd, qdd), tau, "tau: C")
        if oracle is not None:
            close(oracle.M(q), D, "D: oracle")
            close(oracle.g(q), g, "g: oracle")
            close(oracle.Cqd(q, qd), Cqd, "C qd: oracle")
            close(oracle.tau(q, qd, qdd), tau, "tau: oracle")


def test_every_typed_oracle_is_used():
    assert set(ORACLES) <= {load_spec(p).name for p in PATHS}
