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
