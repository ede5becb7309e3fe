"""The Delta robot (specs/loops/delta.yaml) against the textbook's closed forms, typed here.

Inverse kinematics per arm (Williams, "The Delta Parallel Robot", eq. for each arm in its own
vertical plane): with the platform point in arm i's frame, u = x' + r - R,
A cos th + B sin th = C, A = -2 u L, B = 2 z L, C = l^2 - u^2 - y'^2 - z^2 - L^2, so
th = atan2(B, A) +/- acos(C / sqrt(A^2 + B^2)): two per arm, eight working modes.
Forward kinematics: the platform centre is where three spheres of radius l meet, centred at
E_i - r r_i; two solutions, above and below the plane of the centres.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from conftest import ROOT
from robotspec.loops.check import check_loops
from robotspec.loops.kinematics import closed_fk, closed_ik
from robotspec.spec.loader import load_spec

R, r, L, l = 0.2, 0.05, 0.3, 0.8
PHI = [0.0, 2 * math.pi / 3, 4 * math.pi / 3]
ACTUATED = [0, 3, 6]          # th1, th2, th3 in the spec's coordinate order
PLATFORM = [9, 10, 11]        # x, y, z


def radial(phi):
    return np.array([math.cos(phi), math.sin(phi), 0.0])


def elbow(i, th):
    return (R + L * math.cos(th)) * radial(PHI[i]) - L * math.sin(th) * np.array([0, 0, 1.0])


def textbook_ik(p):
    per_arm = []
    for phi in PHI:
        c, s = math.cos(phi), math.sin(phi)
        x, y, z = c * p[0] + s * p[1], -s * p[0] + c * p[1], p[2]
        u = x + r - R
        A, B, C = -2 * u * L, 2 * z * L, l * l - u * u - y * y - z * z - L * L
        base, spread = math.atan2(B, A), math.acos(C / math.hypot(A, B))
        per_arm.append([base + spread, base - spread])
    return [list(choice) for choice in itertools.product(*per_arm)]


def textbook_fk(th):
    centres = [elbow(i, t) - r * radial(PHI[i]) for i, t in enumerate(th)]
    c1, c2, c3 = centres
    M = 2 * np.array([c2 - c1, c3 - c1])
    b = np.array([c2 @ c2 - c1 @ c1, c3 @ c3 - c1 @ c1])
    p0 = np.linalg.lstsq(M, b, rcond=None)[0]
    n = np.cross(c2 - c1, c3 - c1)
    d = p0 - c1
    qa, qb, qc = n @ n, 2 * n @ d, d @ d - l * l
    root = math.sqrt(qb * qb - 4 * qa * qc)
    return [p0 + t * n for t in ((-qb + root) / (2 * qa), (-qb - root) / (2 * qa))]


@pytest.fixture(scope="module")
def delta():
    return check_loops(load_spec(ROOT / "specs" / "loops" / "delta.yaml"))


def wrapped(x):
    return (np.asarray(x) + math.pi) % (2 * math.pi) - math.pi


@pytest.mark.parametrize("th", [(0.5, 0.5, 0.5), (0.2, 0.7, 0.4), (-0.3, 0.1, 0.9)])
def test_fk_is_three_spheres(delta, th):
    result = closed_fk(delta, list(th))
    found = sorted((m.q[PLATFORM] for m in result.modes), key=lambda p: p[2])
    expected = sorted(textbook_fk(th), key=lambda p: p[2])
    assert len(found) == 2
    for a, b in zip(found, expected):
        assert np.max(np.abs(a - b)) <= 1e-10
    for mode in result.modes:
        assert mode.residual <= 1e-12
        for i in range(3):     # each forearm is l long (typed lengths, robotspec's configuration)
            platform_point = mode.q[PLATFORM] + r * radial(PHI[i])
            assert abs(np.linalg.norm(platform_point - elbow(i, mode.q[ACTUATED[i]])) - l) <= 1e-12


@pytest.mark.parametrize("p", [(0.1, -0.05, -0.7), (0.0, 0.0, -0.9), (-0.15, 0.1, -0.6)])
def test_ik_is_the_textbook_arms(delta, p):
    target = np.eye(4)
    target[:3, 3] = p
    result = closed_ik(delta, target)
    found = [wrapped(m.q[ACTUATED]) for m in result.modes]
    expected = [wrapped(x) for x in textbook_ik(p)]
    assert len(found) == len(expected) == 8
    for x in expected:
        assert any(np.max(np.abs(wrapped(x - y))) <= 1e-9 for y in found), x
