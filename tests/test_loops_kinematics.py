"""fk and ik of closed chains against formulas typed here: Freudenstein's four-bar, the five-bar's legs.

The oracles are the textbook closed forms, written from the specs' numbers (not read through
robotspec): Norton's solution of Freudenstein's equation for the four-bar's rocker angle, and
the two-link law of cosines for each leg of the five-bar. Every mode robotspec returns must
close its loop to 1e-12 by the typed link positions, and the sets of modes must match.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import ROOT
from robotspec.loops.check import check_loops
from robotspec.loops.kinematics import closed_fk, closed_ik
from robotspec.spec.loader import load_spec

LOOPS = ROOT / "specs" / "loops"
A, B, C, D = 0.1, 0.35, 0.25, 0.3              # specs/loops/four-bar.yaml
L1, L2, L3, L4 = 0.4, 0.25, 0.4, 0.25          # specs/loops/five-bar.yaml


def e(angle):
    return np.array([math.cos(angle), math.sin(angle)])


def same_sets(found, expected, tol=1e-9):
    def wrap(x):
        return (np.asarray(x) + math.pi) % (2 * math.pi) - math.pi
    assert len(found) == len(expected), (found, expected)
    for x in expected:
        assert any(np.max(np.abs(wrap(np.subtract(x, y)))) < tol for y in found), (x, found)


@pytest.fixture(scope="module")
def four_bar():
    return check_loops(load_spec(LOOPS / "four-bar.yaml"))


@pytest.fixture(scope="module")
def five_bar():
    return check_loops(load_spec(LOOPS / "five-bar.yaml"))


def norton_rocker(theta2: float) -> list[float]:
    """Norton, Design of Machinery, eq. 4.10: theta4 = 2 atan((-B -/+ sqrt(B^2 - 4AC)) / 2A)."""
    K1, K2, K3 = D / A, D / C, (A * A - B * B + C * C + D * D) / (2 * A * C)
    a = math.cos(theta2) - K1 - K2 * math.cos(theta2) + K3
    b = -2 * math.sin(theta2)
    c = K1 - (K2 + 1) * math.cos(theta2) + K3
    root = math.sqrt(b * b - 4 * a * c)
    return [2 * math.atan((-b - root) / (2 * a)), 2 * math.atan((-b + root) / (2 * a))]


@pytest.mark.parametrize("theta2", [0.0, 0.7, math.pi / 3, 2.5, -1.9])
def test_four_bar_fk_is_freudenstein(four_bar, theta2):
    result = closed_fk(four_bar, [theta2])
    for mode in result.modes:
        q1, q2, q3 = mode.q
        coupler_end = A * e(q1) + B * e(q1 + q2)        # the coupler hangs on the crank, q2 relative
        rocker_end = np.array([D, 0.0]) + C * e(q3)
        assert np.max(np.abs(coupler_end - rocker_end)) <= 1e-12
        assert mode.residual <= 1e-12
    same_sets([[m.q[2]] for m in result.modes], [[t] for t in norton_rocker(theta2)])


def five_bar_legs(point) -> list[tuple[float, float, float, float]]:
    """Every (q1, q2, q3, q4) putting both legs' far ends at ``point``: the law of cosines for each leg."""
    x, y = point
    solutions = []

    def leg(la, lb):
        c = (x * x + y * y - la * la - lb * lb) / (2 * la * lb)
        out = []
        for inner in (math.acos(c), -math.acos(c)):
            outer = math.atan2(y, x) - math.atan2(lb * math.sin(inner), la + lb * math.cos(inner))
            out.append((outer, inner))
        return out
    for q2, q3 in leg(L2, L3):
        for q1, q4 in leg(L1, L4):
            solutions.append((q1, q2, q3, q4))
    return solutions


@pytest.mark.parametrize("point", [(0.3, 0.35), (-0.2, 0.4), (0.5, -0.1)])
def test_five_bar_ik_is_the_two_legs(five_bar, point):
    target = np.eye(4)
    target[:2, 3] = point
    result = closed_ik(five_bar, target)
    same_sets([m.q for m in result.modes], five_bar_legs(point))
    for mode in result.modes:
        q1, q2, q3, q4 = mode.q
        assert np.max(np.abs(L2 * e(q2) + L3 * e(q2 + q3) - (L1 * e(q1) + L4 * e(q1 + q4)))) <= 1e-12


@pytest.mark.parametrize("q1, q2", [(0.3, 1.9), (0.0, math.pi / 2), (-0.4, 2.2)])
def test_five_bar_fk_modes(five_bar, q1, q2):
    """Both assembly modes: the parallelogram (q3 = q1 - q2, q4 = q2 - q1) and the folded one, which
    puts the far ends on the circle of both legs: |p - l2 e2| = l3 and |p - l1 e1| = l4."""
    result = closed_fk(five_bar, [q1, q2])
    assert len(result.modes) == 2
    parallelogram = [m for m in result.modes if abs(math.remainder(m.q[2] - (q1 - q2), 2 * math.pi)) < 1e-9]
    assert len(parallelogram) == 1
    assert abs(math.remainder(parallelogram[0].q[3] - (q2 - q1), 2 * math.pi)) < 1e-9
    for mode in result.modes:
        p = mode.pose[:2, 3]
        assert abs(np.linalg.norm(p - L2 * e(q2)) - L3) < 1e-12
        assert abs(np.linalg.norm(p - L1 * e(q1)) - L4) < 1e-12
        assert mode.residual <= 1e-12


def test_unreachable_has_no_mode(five_bar):
    target = np.eye(4)
    target[:2, 3] = (2.0, 0.0)      # beyond either leg's reach (0.65)
    assert closed_ik(five_bar, target).modes == ()
