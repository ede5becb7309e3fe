"""The seed's question 1 arm (specs/seed-q1-arm.yaml): kinematic decoupling, checked
against tests/reference.py's geometric Jacobian of the DH rows typed in tests/test_ik.py.

- ``robotspec singular``: J12 = 0 at the wrist centre, det J11 (its arm block) is
  Spong's -a2 a3 s3 (a2 c2 + a3 c23) with the shoulder offset d2 changing nothing,
  det J22 = -s5, and det J = det J11 det J22 (at the wrist centre and, the same number,
  at the end effector), at seeded configurations; where a2 c2 + a3 c23 = 0 the
  reference Jacobian loses rank.
- ``robotspec ik``: decoupled, 8 solutions at the ready pose, each reproducing it.
"""

from __future__ import annotations

import json
import math
import os
import sys

import numpy as np
import sympy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import reference as ref  # noqa: E402
from conftest import ROOT  # noqa: E402
from test_ik import ROBOTS, configurations, fk_reference, robot, run  # noqa: E402

SPEC = ROOT / "specs" / "seed-q1-arm.yaml"
ROWS = ROBOTS["seedq1"][2]
A2, A3 = 0.45, 0.4


def value(text: str, q) -> float:
    symbols = {f"q{i + 1}": sympy.Symbol(f"q{i + 1}") for i in range(6)}
    expr = sympy.sympify(text, locals=symbols)
    return float(expr.xreplace({symbols[f"q{i + 1}"]: q[i] for i in range(6)}))


def test_singular_is_the_product_of_the_blocks():
    code, out = run("singular", SPEC, "--numeric", "--format", "json")
    assert code == 0
    document = json.loads(out)
    assert document["method"] == "decoupled" and document["wrist"]["spherical"]
    model = robot(ROWS)
    for q in configurations(ROWS, 20, seed=3):
        centre = ref.fkine_all(model, q)[2][:3, 3]  # o3 = o4 = o5
        j = ref.jacobian_geometric(model, q, point=centre)
        assert np.abs(j[:3, 3:]).max() < 1e-12  # J12 = 0
        arm, wrist = np.linalg.det(j[:3, :3]), np.linalg.det(j[3:, 3:])
        spong = -A2 * A3 * math.sin(q[2]) * (A2 * math.cos(q[1]) + A3 * math.cos(q[1] + q[2]))
        assert abs(arm - spong) < 1e-12 and abs(wrist + math.sin(q[4])) < 1e-12
        assert abs(value(document["blocks"]["arm"], q) - arm) < 1e-9
        assert abs(value(document["blocks"]["wrist"], q) - wrist) < 1e-9
        whole = np.linalg.det(ref.jacobian_geometric(model, q))  # at the end effector: the same determinant
        assert abs(whole - arm * wrist) < 1e-12 and abs(value(document["determinant"], q) - whole) < 1e-9
    code, out = run("singular", SPEC)
    assert code == 0 and "det J = det J11 det J22" in out


def test_shoulder_singularity_with_the_offset():
    model = robot(ROWS)
    for q in configurations(ROWS, 5, seed=8):
        q[1] = math.atan2(A2 + A3 * math.cos(q[2]), A3 * math.sin(q[2]))  # a2 c2 + a3 c23 = 0
        sigma = np.linalg.svd(ref.jacobian_geometric(model, q), compute_uv=False)
        assert sigma[-1] < 1e-12 * sigma[0]


def test_ik_decoupled_with_eight_solutions():
    code, out = run("ik", SPEC)
    assert code == 0 and "kinematic decoupling" in out and "8 solution(s)" in out
    code, out = run("ik", SPEC, "--target-of", "ready", "--format", "json")
    assert code == 0
    document = json.loads(out)
    ready = np.array([0, math.pi / 4, math.pi / 2, math.pi / 6, math.pi / 4, 0])
    pose = fk_reference(ROWS, ready)[0]
    found = np.array([[s["q"][f"q{i + 1}"] for i in range(6)] for s in document["solutions"]])
    assert document["method"] == "closed form" and len(found) == 8
    assert np.abs(fk_reference(ROWS, found) - pose).max() < 1e-9
    assert np.abs(found - ready).max(axis=1).min() < 1e-9
    assert all(s["within_limits"] for s in document["solutions"])
