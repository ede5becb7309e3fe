"""Closed-form fk and ik of closed chains (robotspec.loops.closed_form), against formulas typed here.

Oracles: the law of cosines of each two-link leg (five-bar, 3-RRR), the Gauss-Newton route of
robotspec.loops.assembly (the general one, which the closed form must agree with), and a
Stewart-Gough platform's leg lengths |P_i - B_i| from the typed joint positions.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from conftest import ROOT
from robotspec.loops.check import check_loops
from robotspec.loops.kinematics import closed_fk, closed_ik
from robotspec.spec.errors import RobotspecError
from robotspec.spec.loader import load_spec

LOOPS = ROOT / "specs" / "loops"


def e(angle):
    return np.array([math.cos(angle), math.sin(angle)])


def wrap(x):
    return (np.asarray(x) + math.pi) % (2 * math.pi) - math.pi


def circle_angles(point, pivot, a, b):
    """Angles t with |point - pivot - a e(t)| = b (law of cosines): two, or one at a tangency."""
    v = np.asarray(point) - np.asarray(pivot)
    d = float(np.linalg.norm(v))
    c = (d * d + a * a - b * b) / (2 * a * d)
    phase = math.atan2(v[1], v[0])
    alpha = math.acos(max(-1.0, min(1.0, c)))
    return [phase + alpha, phase - alpha] if alpha > 1e-12 else [phase]


def test_five_bar_ik_every_working_mode_with_a_leg_at_its_extreme():
    """At 'home' the target (l1, l2) puts link 3's row at cos = 1 exactly: the tangent root must not be lost."""
    structure = check_loops(load_spec(LOOPS / "five-bar.yaml"))
    l1, l2, l3, l4 = 0.4, 0.25, 0.4, 0.25
    target = np.eye(4)
    target[:3, 3] = [l1, l2, 0.0]
    result = closed_ik(structure, target)
    assert result.method == "closed form"
    expected = set()
    for q2, q1 in itertools.product(circle_angles(target[:2, 3], [0, 0], l2, l3),
                                    circle_angles(target[:2, 3], [0, 0], l1, l4)):
        expected.add((round(float(wrap(q1)), 9), round(float(wrap(q2)), 9)))
    found = {(round(float(wrap(m.q[0])), 9), round(float(wrap(m.q[1])), 9)) for m in result.modes}
    assert len(expected) == 4 and found == expected
    for mode in result.modes:
        q1, q2, q3, q4 = mode.q
        p3 = l2 * e(q2) + l3 * e(q2 + q3)
        p4 = l1 * e(q1) + l4 * e(q1 + q4)
        assert np.max(np.abs(p3 - target[:2, 3])) <= 1e-12 and np.max(np.abs(p4 - p3)) <= 1e-12


@pytest.mark.parametrize("theta", [0.3, 2.2])
def test_four_bar_closed_form_finds_what_gauss_newton_finds(theta):
    structure = check_loops(load_spec(LOOPS / "four-bar.yaml"))
    closed, general = closed_fk(structure, [theta]), closed_fk(structure, [theta], method="Gauss-Newton")
    assert closed.method == "closed form" and general.method == "Gauss-Newton"
    assert any("sphere of coupler_rocker" in step for step in closed.route)
    assert len(closed.modes) == len(general.modes) == 2
    for mode in closed.modes:
        assert any(np.max(np.abs(wrap(mode.q - other.q))) <= 1e-9 for other in general.modes)


RB, RP, L1, L2 = 0.5, 0.15, 0.3, 0.3          # specs/loops/3-rrr.yaml
PHI = [math.pi / 2, 7 * math.pi / 6, 11 * math.pi / 6]


@pytest.fixture(scope="module")
def three_rrr():
    return check_loops(load_spec(LOOPS / "3-rrr.yaml"))


def rrr_platform_points(x, y, phi):
    return [np.array([x, y]) + RP * e(phi + p) for p in PHI]


def test_three_rrr_ik_is_the_law_of_cosines_per_leg(three_rrr):
    pose = (0.03, -0.02, 0.15)
    target = np.eye(4)
    target[:2, 3] = pose[:2]
    target[:2, :2] = [[math.cos(pose[2]), -math.sin(pose[2])], [math.sin(pose[2]), math.cos(pose[2])]]
    result = closed_ik(three_rrr, target)
    assert result.method == "closed form"
    per_leg = [circle_angles(C, RB * e(p), L1, L2) for C, p in zip(rrr_platform_points(*pose), PHI)]
    expected = {tuple(round(float(wrap(t)), 8) for t in th) for th in itertools.product(*per_leg)}
    found = {tuple(round(float(wrap(t)), 8) for t in m.q[[0, 2, 4]]) for m in result.modes}
    assert len(expected) == 8 and found == expected


def test_three_rrr_fk_has_no_closed_form_and_closes(three_rrr):
    th = [-0.5, 1.5, -2.6]
    result = closed_fk(three_rrr, th)
    assert result.method == "Gauss-Newton" and result.modes
    with pytest.raises(RobotspecError, match="no closed-form fk"):
        closed_fk(three_rrr, th, method="closed form")
    for mode in result.modes:
        x, y, phi = mode.q[6:]
        for i, C in enumerate(rrr_platform_points(x, y, phi)):
            t, psi = mode.q[2 * i], mode.q[2 * i + 1]
            end = RB * e(PHI[i]) + L1 * e(t) + L2 * e(t + psi)
            assert np.max(np.abs(end - C)) <= 1e-12


SB, SP, MASS, G = 0.5, 0.3, 2.0, 9.81           # specs/loops/stewart-gough.yaml
BASE_DEG = [-15, 15, 105, 135, 225, 255]
PLATFORM_DEG = [-45, 45, 75, 165, 195, 285]


def rotation(axis, angle):
    c, s = math.cos(angle), math.sin(angle)
    return {"x": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]), "y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
            "z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]


def stewart_configuration(p, angles):
    """Every coordinate of the spec at the platform pose (p, R = Rx Ry Rz): the leg lengths d_i = |P_i - B_i|
    and the cross angles of the leg direction n = Rx(u1) Ry(u2) z = [sin u2, -sin u1 cos u2, cos u1 cos u2]."""
    R = rotation("x", angles[0]) @ rotation("y", angles[1]) @ rotation("z", angles[2])
    B = [SB * np.array([math.cos(math.radians(b)), math.sin(math.radians(b)), 0.0]) for b in BASE_DEG]
    P = [p + R @ (SP * np.array([math.cos(math.radians(a)), math.sin(math.radians(a)), 0.0])) for a in PLATFORM_DEG]
    q = []
    for Pi, Bi in zip(P, B):
        d = float(np.linalg.norm(Pi - Bi))
        n = (Pi - Bi) / d
        q += [math.atan2(-n[1], n[2]), math.asin(n[0]), d]
    return np.array(q + list(p) + list(angles)), R, B, P


def test_stewart_gough_leg_lengths_close_the_loops_and_the_statics_balance_the_weight():
    """The typed leg lengths and cross angles close robotspec's loops; at rest the dynamics in the leg lengths
    give g_a = J^-T [0, 0, m g, 0, 0, 0] and D_a = J^-T diag(m I, R I_p R^T) J^-1, with the inverse
    Jacobian's rows [n_i, (P_i - p) x n_i] typed from the joint positions (massless legs). The closed-form
    ik of the same pose (d_i = |P_i - B_i|, one working mode) is bench/bench_loops_closed_form.py's (40 s here)."""
    from robotspec.loops.dynamics import closed_dynamics
    structure = check_loops(load_spec(LOOPS / "stewart-gough.yaml"), with_gamma=True)
    p = np.array([0.02, -0.01, 0.82])
    q, R, B, P = stewart_configuration(p, (0.05, -0.04, 0.1))
    assert np.max(np.abs(structure.kernel.residual(q))) <= 1e-12
    n = [(Pi - Bi) / np.linalg.norm(Pi - Bi) for Pi, Bi in zip(P, B)]
    J = np.array([np.concatenate([ni, np.cross(Pi - p, ni)]) for ni, Pi in zip(n, P)])
    dynamics = closed_dynamics(structure, q, np.zeros(6), np.zeros(6))
    Jinv_T = np.linalg.inv(J).T
    expected_g = Jinv_T @ np.array([0, 0, MASS * G, 0, 0, 0])
    assert np.max(np.abs(dynamics.g - expected_g)) <= 1e-9 * np.max(np.abs(expected_g))
    M = np.zeros((6, 6))
    M[:3, :3] = MASS * np.eye(3)
    M[3:, 3:] = R @ np.diag([0.04, 0.04, 0.08]) @ R.T
    expected_D = Jinv_T @ M @ np.linalg.inv(J)
    assert np.max(np.abs(dynamics.D - expected_D)) <= 1e-9 * np.max(np.abs(expected_D))
