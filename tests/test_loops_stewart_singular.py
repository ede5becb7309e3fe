"""The Stewart-Gough platform's direct singularities by the legs' lines, against data typed here.

The platform is typed from its description (specs/loops/stewart-gough.yaml's comment): base joints
B_i = Rb [cos b_i, sin b_i, 0], platform joints P_i = p + R r_i with r_i = rp [cos a_i, sin a_i, 0] and
R = Rx(rx) Ry(ry) Rz(rz); leg i is Rx(u1_i) Ry(u2_i) [0, 0, d_i] from B_i. Its loop closure, typed here,
gives J_p = dh/dq_passive by central differences; ik is typed too (d_i = |P_i - B_i|, the cross angles from
the leg's direction). Checked: robotspec's det J_p = s prod kappa_i det J_P[:, X] det L against the typed
det J_p on a grid of poses; det L = 0 exactly where the typed J_p loses rank (Fichter's platform turned by
90 degrees about the vertical, Merlet ch. 6, and a grid across it); det L's degree in x, y, z against the
typed line matrix's polynomial along a line.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import ROOT
from robotspec.compile.numeric import compile_kernel
from robotspec.loops.check import check_loops
from robotspec.loops.singular import determinant_pieces
from robotspec.spec.loader import load_spec

RB, RP = 0.5, 0.3
BASE_DEG = (-15, 15, 105, 135, 225, 255)
PLATFORM_DEG = (-45, 45, 75, 165, 195, 285)
BASE = np.array([[RB * math.cos(math.radians(b)), RB * math.sin(math.radians(b)), 0.0] for b in BASE_DEG])
PLATFORM = np.array([[RP * math.cos(math.radians(a)), RP * math.sin(math.radians(a)), 0.0] for a in PLATFORM_DEG])


def rx(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def ry(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rz(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def closure(q):
    """h(q): leg i's end minus platform joint i, 18 rows (coordinates in the spec's order)."""
    pose = q[18:]
    R = rx(pose[3]) @ ry(pose[4]) @ rz(pose[5])
    rows = []
    for i in range(6):
        u1, u2, d = q[3 * i:3 * i + 3]
        rows.append(BASE[i] + rx(u1) @ ry(u2) @ np.array([0, 0, d]) - (pose[:3] + R @ PLATFORM[i]))
    return np.concatenate(rows)


def ik(pose):
    """Every coordinate at a platform pose (x, y, z, rx, ry, rz): d_i = |P_i - B_i|, the cross from the
    leg's unit direction w = [sin u2, -sin u1 cos u2, cos u1 cos u2]."""
    R = rx(pose[3]) @ ry(pose[4]) @ rz(pose[5])
    q = []
    for i in range(6):
        leg = np.asarray(pose[:3]) + R @ PLATFORM[i] - BASE[i]
        d = float(np.linalg.norm(leg))
        w = leg / d
        q += [math.atan2(-w[1], w[2]), math.asin(w[0]), d]
    return np.array(q + list(pose))


def passive_jacobian(q, step=1e-6):
    passive = [k for k in range(24) if k % 3 != 2 or k >= 18]
    columns = []
    for k in passive:
        dq = np.zeros(24)
        dq[k] = step
        columns.append((closure(q + dq) - closure(q - dq)) / (2 * step))
    return np.array(columns).T


def typed_lines(pose):
    """The legs' lines typed: row i = [P_i - B_i, (P_i - p) x (P_i - B_i)]."""
    R = rx(pose[3]) @ ry(pose[4]) @ rz(pose[5])
    rows = []
    for i in range(6):
        arm = R @ PLATFORM[i]
        leg = np.asarray(pose[:3]) + arm - BASE[i]
        rows.append(np.concatenate([leg, np.cross(arm, leg)]))
    return np.array(rows)


@pytest.fixture(scope="module")
def lines():
    structure = check_loops(load_spec(ROOT / "specs" / "loops" / "stewart-gough.yaml"))
    pieces, _, found = determinant_pieces(structure)
    assert found is not None
    numbers = {s: v for s, v in structure.values.items() if s not in set(structure.spec.coordinates)}
    kernel = compile_kernel({"L": found.matrix, "kappa": np.array(found.kappa).reshape(-1, 1),
                             "platform": np.array([[found.platform_det]])}, structure.spec.coordinates, numbers)
    return found, kernel, pieces, structure


def formula(lines, q):
    found, kernel, _, _ = lines
    out = kernel(q[None, :])
    return found.sign * np.prod(out["kappa"]) * out["platform"][0, 0, 0] * np.linalg.det(out["L"][0]), \
        np.linalg.det(out["L"][0])


POSES = [(0, 0, 0.8, 0, 0, 0), (0.05, -0.03, 0.75, 0.1, -0.2, 0.3), (-0.1, 0.08, 0.9, -0.25, 0.15, -0.6),
         (0.12, 0.1, 0.65, 0.3, 0.05, 1.2), (0, 0, 0.8, 0, 0, 1.4), (0.02, -0.02, 1.1, 0.0, 0.4, -1.0)]


@pytest.mark.parametrize("pose", POSES)
def test_det_jp_by_the_lines_equals_the_typed_determinant(lines, pose):
    q = ik(pose)
    assert np.max(np.abs(closure(q))) <= 1e-12
    expected = np.linalg.det(passive_jacobian(q))
    value, _ = formula(lines, q)
    assert abs(value - expected) <= 1e-7 * max(abs(expected), 1e-6), (value, expected)


def test_the_pieces_are_the_legs_and_the_platform_coordinates(lines):
    found, _, pieces, _ = lines
    assert found.legs == tuple(f"ball{i}" for i in range(1, 7))
    assert [x.name for x in found.coordinates] == ["x", "y", "z", "rx", "ry", "rz"]
    assert [str(k) for k in found.kappa] == [f"d{i}*cos(u2{i})" for i in range(1, 7)]
    assert str(found.platform_det) == "cos(ry)"
    assert len(pieces["direct"]) == 8   # the sign, six legs, the platform coordinates


def test_det_l_vanishes_where_the_typed_jacobian_loses_rank(lines):
    """Fichter's singularity: the symmetric platform turned by +-90 degrees about the vertical, centred,
    at any height; across rz the typed J_p's smallest singular value and det L vanish together."""
    for z in (0.6, 0.9):
        for turn in (math.pi / 2, -math.pi / 2):
            q = ik((0, 0, z, 0, 0, turn))
            values = np.linalg.svd(passive_jacobian(q), compute_uv=False)
            assert values[-1] <= 1e-8 * values[0]
            _, det_l = formula(lines, q)
            assert abs(det_l) <= 1e-12 * np.prod(np.linalg.norm(typed_lines((0, 0, z, 0, 0, turn)), axis=1))
    grid = np.linspace(1.2, 1.45, 6)
    for turn in grid:
        q = ik((0, 0, 0.8, 0, 0, turn))
        values = np.linalg.svd(passive_jacobian(q), compute_uv=False)
        _, det_l = formula(lines, q)
        assert values[-1] > 1e-4 * values[0] and abs(det_l) > 1e-8     # regular off the family
        assert np.sign(det_l) == np.sign(np.linalg.det(typed_lines((0, 0, 0.8, 0, 0, turn))))


def test_det_l_is_a_cubic_in_the_position(lines):
    """At a fixed orientation the typed det L along a line in (x, y, z) is a polynomial of degree 3 (the
    constant-orientation singularity surface is a cubic, Merlet ch. 6); robotspec reports the same degree."""
    found, _, _, _ = lines
    assert found.degree == 3 and [x.name for x in found.slides] == ["x", "y", "z"]
    start, direction = np.array([0.03, -0.05, 0.7]), np.array([0.3, 0.5, 0.4])
    t = np.linspace(-1, 1, 13)
    values = [np.linalg.det(typed_lines((*(start + s * direction), 0.2, -0.1, 0.4))) for s in t]
    coefficients = np.polynomial.polynomial.polyfit(t, values, 6)
    scale = np.max(np.abs(coefficients))
    assert np.all(np.abs(coefficients[4:]) <= 1e-10 * scale) and abs(coefficients[3]) > 1e-4 * scale


def test_the_lines_route_is_rendered(lines):
    """singular's text and JSON carry the lines' product, each leg's kappa, the platform's factor and det L's
    degree (robotspec.render.loops, on the route's data)."""
    import json
    from robotspec.loops.singular import LINES, ClosedFactor, ClosedSingularities
    from robotspec.render.loops import render_closed_singular
    found, _, _, structure = lines
    result = ClosedSingularities(structure, ("vx", "vy", "vz", "wx", "wy", "wz"), {"direct": LINES, "inverse": 1},
                                 {"direct": 1, "inverse": 1}, {"direct": (), "inverse": ()},
                                 (ClosedFactor("direct", LINES, 1, None, None, None),), (), found)
    text = render_closed_singular(result, "text")
    text = text if isinstance(text, str) else text.plain
    assert "by the legs' lines" in text and "kappa_ball1 = d1*cos(u21)" in text
    assert "det J_platform[:, x, y, z, rx, ry, rz] = cos(ry)" in text and "degree 3 in x, y, z" in text
    assert "det(L) = 0  (the legs' lines linearly dependent)" in text
    document = json.loads(str(render_closed_singular(result, "json")))
    assert document["lines"]["degree"] == 3 and document["lines"]["kappa"]["ball6"] == "d6*cos(u26)"
    assert document["lines"]["platform"] == "platform" and len(document["lines"]["matrix"]) == 6
