"""A URDF read as general joints (any command's SPEC may be a .urdf), checked against Pinocchio.

Pinocchio's own parser reads the same file. At seeded configurations: every
moving link's frame and the tip frame, the tip's geometric Jacobian, M (crba),
g and the rigid-body tau (rnea; the spec's damping, read from <dynamics
damping>, taken out) agree to 1e-9. Pinocchio takes a continuous joint's
configuration as (cos, sin) and a mimic joint as an independent one, so its
quantities are mapped by B (Pinocchio's rates = B times the coordinates' rates).
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy

from robotspec.codegen.generate import code_model
from robotspec.kinematics.forward import geometric_jacobian
from robotspec.dynamics.lagrange import equations_of_motion
from robotspec.dynamics.checks import numeric
from robotspec.kinematics.forward import forward_kinematics
from robotspec.spec.loader import load_spec
from robotspec.spec.urdf import read_urdf, welded
from test_codegen import numpy_module
from urdf_support import URDFS, PinocchioRobot

TOL = 1e-9
FILES = ["ur5.urdf", "panda.urdf", "double_pendulum.urdf", "double_pendulum_continuous.urdf"]


def coupling(spec, oracle) -> np.ndarray:
    """B (Pinocchio nv x n): the joint whose child is spec link l moves at d(value_l)/dq . qd."""
    B = np.zeros((oracle.model.nv, spec.n))
    for link in spec.links:
        joint = oracle.model.frames[oracle.model.getFrameId(link.name)].parentJoint
        for k, q in enumerate(spec.coordinates):
            B[oracle.model.idx_vs[joint], k] = float(sympy.diff(link.joint_value, q))
    return B


def by_joint(oracle, vector):
    return {oracle.model.names[j]: vector[oracle.model.idx_vs[j]] for j in range(1, oracle.model.njoints)}


@pytest.mark.parametrize("name", FILES)
def test_urdf_spec_matches_pinocchio(name):
    spec = load_spec(URDFS / name)
    oracle = PinocchioRobot(URDFS / name)
    B = coupling(spec, oracle)
    values = spec.parameter_values()
    dynamics = numeric(equations_of_motion(spec, values))
    robot = read_urdf((URDFS / name).read_bytes(), name)
    tip = robot.default_tip()
    tool = np.array(sympy.Matrix(welded(robot).weld[tip]).evalf().tolist(), dtype=float)
    generated = numpy_module(code_model(spec, ("fk", "jacobian", "M", "g", "tau")))   # Newton-Euler, CRBA
    rng = np.random.default_rng(11)
    for _ in range(3):
        q, qd, qdd = (rng.uniform(-1.2, 1.2, spec.n) for _ in range(3))
        frames, M, g, tau = oracle.compute(by_joint(oracle, B @ q), by_joint(oracle, B @ qd), by_joint(oracle, B @ qdd))
        at = {**values, **{c: sympy.Float(v) for c, v in zip(spec.coordinates, q)}}
        fk = forward_kinematics(spec, at)
        for link, frame in zip(spec.links, fk.frames):
            assert np.allclose(np.array(frame.evalf(), dtype=float), frames[link.name], atol=TOL), link.name
        assert np.allclose(np.array(fk.end_effector.evalf(), dtype=float), frames[tip], atol=TOL)
        assert np.allclose(np.array(fk.end_effector.evalf(), dtype=float),
                           frames[spec.links[spec.end_effector - 1].name] @ tool, atol=TOL)
        J = np.array(geometric_jacobian(fk, simplify=False).evalf(), dtype=float)
        assert np.allclose(J, oracle.jacobian(by_joint(oracle, B @ q), tip) @ B, atol=TOL)
        assert np.allclose(generated.fk(q), frames[tip], atol=TOL)            # codegen's chosen forms
        assert np.allclose(generated.jacobian(q), J, atol=TOL)
        D, _, gravity, extra, total = dynamics(q, qd, qdd)
        assert np.allclose(D, B.T @ M @ B, atol=TOL)
        assert np.allclose(gravity, B.T @ g, atol=TOL)
        assert np.allclose(total - extra, B.T @ tau, atol=TOL)   # extra: the damping terms
        assert np.allclose(generated.M(q), B.T @ M @ B, atol=TOL)
        assert np.allclose(generated.g(q), B.T @ g, atol=TOL)
        still = oracle.compute(by_joint(oracle, B @ q), by_joint(oracle, B @ (0 * q)), by_joint(oracle, B @ qdd))[3]
        assert np.allclose(generated.tau(q, 0 * q, qdd), B.T @ still, atol=TOL)   # at rest: no damping force


def test_the_urdf_damping_and_names_reach_the_spec():
    spec = load_spec(URDFS / "panda.urdf")
    assert [c.name for c in spec.coordinates][-1] == "panda_finger_joint1"   # finger_joint2 mimics it
    assert spec.link_named("panda_rightfinger").joint_value == spec.coordinates[-1]
    assert float(spec.link_named("panda_leftfinger").damping) == 0.3            # <dynamics damping="0.3"/>
    assert spec.link_named("panda_link1").friction is None                     # friction="0.0": no term


def test_urdf_friction_is_the_coulomb_friction(tmp_path):
    text = (URDFS / "double_pendulum.urdf").read_text().replace('damping="0.05"', 'damping="0.05" friction="0.2"', 1)
    path = tmp_path / "p.urdf"
    path.write_text(text)
    spec = load_spec(path)
    friction = spec.links[0].friction
    assert float(friction.coulomb) == 0.2 and friction.viscous is None and friction.offset is None


def test_singular_ur5_urdf_gives_the_known_conditions(cli):
    """s3 = 0 (elbow), s5 = 0 (wrist) and a2 c2 + a3 c23 + d5 s234 = 0 (shoulder) in the URDF's numbers
    (a2 = 0.425, a3 = 0.39225, d5 = 0.09465, typed here; d5's sign is the URDF's axis convention) and names."""
    import json
    from robotspec.spec.expr import parse_expression
    result = cli("singular", URDFS / "ur5.urdf", "--format", "json")
    assert result.status == 0, result
    names = {n: sympy.Symbol(n) for n in ("shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
                                           "wrist_1_joint", "wrist_2_joint", "wrist_3_joint")}
    factors = {item["name"]: parse_expression(item["factor"], names) for item in json.loads(result.stdout)["singularities"]}
    q2, q3, q4, q5 = (names[n] for n in ("shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint"))
    expected = {"shoulder": 0.425 * sympy.cos(q2) + 0.39225 * sympy.cos(q2 + q3) - 0.09465 * sympy.sin(q2 + q3 + q4),
                "elbow": sympy.sin(q3), "wrist": sympy.sin(q5)}
    assert set(factors) == set(expected)
    rng = np.random.default_rng(2)
    points = [{s: float(rng.uniform(-3, 3)) for s in names.values()} for _ in range(3)]
    for name, factor in factors.items():     # each factor is its known condition times a constant
        ratios = [float(factor.subs(p)) / float(expected[name].subs(p)) for p in points]
        assert np.ptp(ratios) < 1e-9 * abs(ratios[0]), (name, factor)


@pytest.mark.parametrize("route", ["general joints", "convert --dh standard"])
def test_codegen_operation_counts_of_the_ur5_urdf_within_5_percent_of_the_dh_spec(route):
    """fk, J, M, C, g and tau of the UR5 read from its URDF (as it is, and as DH rows) against specs/ur5.yaml."""
    from robotspec.convert.dh import dh_document
    from robotspec.spec.loader import loads_spec
    robot = read_urdf((URDFS / "ur5.urdf").read_bytes(), "ur5.urdf")
    spec = load_spec(URDFS / "ur5.urdf") if route == "general joints" else loads_spec(dh_document(robot, "standard").text)
    typed = load_spec(URDFS.parent.parent.parent / "specs" / "ur5.yaml")
    urdf = {**code_model(spec, ("fk", "jacobian")).stats(), **code_model(spec, ("M", "C", "g", "tau")).stats()}
    dh = {**code_model(typed, ("fk", "jacobian")).stats(), **code_model(typed, ("M", "C", "g", "tau")).stats()}
    for name in ("fk", "jacobian", "M", "C", "g", "tau"):   # the URDF's inertias are simpler: M, g, tau smaller
        assert urdf[name]["total"] <= 1.05 * dh[name]["total"], (name, urdf[name], dh[name])
