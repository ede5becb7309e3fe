"""URDF -> DH spec (convert --dh), checked against Pinocchio's own URDF parser on the same files.

Pinocchio reads the shipped URDF; robotspec reads it, merges fixed joints,
lumps inertials, snaps decimals and rewrites the chain as DH rows. The end
effector's pose and geometric Jacobian, M (crba), g and the rigid-body tau
(rnea, damping taken out) must agree to 1e-9 at seeded configurations.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy

from robotspec.kinematics.forward import geometric_jacobian
from robotspec.convert.dh import dh_document
from robotspec.dynamics.joint_frames import acceleration_symbols, velocity_symbols
from robotspec.dynamics.programs import dynamics_program
from robotspec.kinematics.forward import forward_kinematics
from robotspec.spec.loader import loads_spec
from robotspec.spec.urdf import read_urdf
from test_urdf_general import by_joint, coupling
from urdf_support import URDFS, PinocchioRobot, evaluate_program

TOL = 1e-9
CASES = [  # (file, tip, Pinocchio frame of the tip)
    ("ur5.urdf", None, "ee_link"),
    ("panda.urdf", "panda_hand_tcp", "panda_hand_tcp"),
    ("double_pendulum.urdf", None, "link2"),
    ("double_pendulum_continuous.urdf", None, "link2"),
]


def convert(name, convention, tip):
    path = URDFS / name
    robot = read_urdf(path.read_bytes(), str(path))
    document = dh_document(robot, convention, tip)
    return robot, document, loads_spec(document.text, str(path))


@pytest.mark.parametrize("convention", ["standard", "modified"])
@pytest.mark.parametrize("name, tip, frame", CASES)
def test_dh_spec_matches_pinocchio(name, tip, frame, convention):
    """The chain to the tip as DH rows and the branches off it (the Panda's fingers) as general
    joints: the tip pose, the branches' link frames, J, M, g and tau as Pinocchio has them."""
    robot, document, spec = convert(name, convention, tip)
    oracle = PinocchioRobot(URDFS / name)
    assert [c.name for c in spec.coordinates] == list(document.coordinates)
    B = coupling(spec, oracle)
    values = spec.parameter_values()
    program = dynamics_program(spec, values, base_parameters=False)
    qd_symbols, qdd_symbols = velocity_symbols(spec), acceleration_symbols(spec)
    rates = np.array([[float(sympy.diff(link.joint_value, c)) for c in spec.coordinates] for link in spec.links])
    damping = np.array([float(link.damping or 0) for link in spec.links])
    rng = np.random.default_rng(7)
    for _ in range(3):
        q, qd, qdd = (rng.uniform(-1.5, 1.5, spec.n) for _ in range(3))
        frames, M, g, tau = oracle.compute(by_joint(oracle, B @ q), by_joint(oracle, B @ qd), by_joint(oracle, B @ qdd))
        at = {**values, **{c: sympy.Float(v) for c, v in zip(spec.coordinates, q)}}
        fk = forward_kinematics(spec, at)
        assert np.allclose(np.array(fk.end_effector.evalf(), dtype=float), frames[frame], atol=TOL)
        for link, link_frame in zip(spec.links, fk.frames):
            if link.origin is not None:           # a branch: its frame is the URDF link's own
                assert np.allclose(np.array(link_frame.evalf(), dtype=float), frames[link.name], atol=TOL), link.name
        J = np.array(geometric_jacobian(fk, simplify=False).evalf(), dtype=float)
        assert np.allclose(J, oracle.jacobian(by_joint(oracle, B @ q), frame) @ B, atol=TOL)
        point = {**{c: v for c, v in zip(spec.coordinates, q)}, **dict(zip(qd_symbols, qd)),
                 **dict(zip(qdd_symbols, qdd))}
        ours = evaluate_program(program, point)
        assert np.allclose(ours["M"], B.T @ M @ B, atol=TOL)
        assert np.allclose(ours["g"].ravel(), B.T @ g, atol=TOL)
        damping_force = rates.T @ (damping * (rates @ qd))     # b v on each joint's rate v, to the coordinates
        assert np.allclose(ours["tau"].ravel() - damping_force, B.T @ tau, atol=TOL)


def test_ur5_rows_are_the_textbook_geometry():
    """The UR5's standard DH rows (hand-read from the UR5's data sheet): d1, a2, a3, d4, d5, d6; alpha +-pi/2."""
    _, _, spec = convert("ur5.urdf", "standard", None)
    rows = [(link.a, link.alpha, link.d) for link in spec.links]
    a = [abs(float(r[0])) for r in rows]
    d = [abs(float(r[2])) for r in rows]
    assert a == pytest.approx([0, 0.425, 0.39225, 0, 0, 0], abs=1e-12)
    assert d == pytest.approx([0.089159, 0, 0, 0.10915, 0.09465, 0.0823], abs=1e-12)
    assert [abs(r[1]) for r in rows] == [sympy.pi / 2, 0, 0, sympy.pi / 2, sympy.pi / 2, 0]
    q = spec.coordinates
    assert [link.theta for link in spec.links] == list(q)          # no offsets: exact angles


def test_converting_a_seven_axis_urdf_writes_the_chain_as_dh_rows_and_the_branches_as_general_joints():
    _, document, spec = convert("panda.urdf", "standard", "panda_hand_tcp")
    assert spec.n == 8 and [link.is_dh for link in spec.links] == [True] * 7 + [False, False]
    assert any("as DH rows, the links off it as general joints: panda_leftfinger, panda_rightfinger" in note
               for note in document.notes)
