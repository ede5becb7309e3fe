"""Closed-chain singularities against a numeric rank test on a grid, with the loop typed here.

For the five-bar the loop closure and the end effector are typed from the spec's numbers;
their Jacobians are taken by central differences (independent of robotspec's exact
derivative). On a grid of actuated values, in every assembly mode, det J_p and det [J; J_x]
must equal robotspec's factored determinants (constant times the product of its factors),
and each factor's example configuration must close the typed loop and lose rank there.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy

from conftest import ROOT
from robotspec.loops.check import check_loops
from robotspec.loops.kinematics import closed_fk
from robotspec.loops.singular import closed_singularities
from robotspec.spec.loader import load_spec

L1, L2, L3, L4 = 0.4, 0.25, 0.4, 0.25


def e(angle):
    return np.array([math.cos(angle), math.sin(angle)])


def closure(q):
    q1, q2, q3, q4 = q
    return L2 * e(q2) + L3 * e(q2 + q3) - (L1 * e(q1) + L4 * e(q1 + q4))


def tip(q):
    return L2 * e(q[1]) + L3 * e(q[1] + q[2])


def differences(f, q, step=1e-6):
    columns = []
    for k in range(len(q)):
        dq = np.zeros(len(q))
        dq[k] = step
        columns.append((f(q + dq) - f(q - dq)) / (2 * step))
    return np.array(columns).T


@pytest.fixture(scope="module")
def analysis():
    structure = check_loops(load_spec(ROOT / "specs" / "loops" / "five-bar.yaml"))
    return closed_singularities(structure)


def value(analysis, kind, q):
    names = dict(zip(analysis.structure.spec.coordinates, q))
    product = analysis.constants[kind]
    for factor in analysis.factors:
        if factor.kind == kind:
            product *= factor.expr.xreplace(names) ** factor.multiplicity
    return float(sympy.N(product))


def test_grid(analysis):
    structure = analysis.structure
    assert analysis.task_rows == ("vx", "vy")
    checked = 0
    for q1 in np.linspace(-3, 3, 5):
        for q2 in np.linspace(-2.9, 3.1, 5):
            for mode in closed_fk(structure, [q1, q2]).modes:
                q = mode.q
                assert np.max(np.abs(closure(q))) <= 1e-12
                J = differences(closure, q)
                direct = np.linalg.det(J[:, 2:])
                inverse = np.linalg.det(np.vstack([J, differences(tip, q)]))
                assert abs(direct - value(analysis, "direct", q)) <= 1e-8
                assert abs(inverse - value(analysis, "inverse", q)) <= 1e-8
                checked += 1
    assert checked >= 40


def test_examples_lose_rank(analysis):
    assert {f.kind for f in analysis.factors} == {"direct", "inverse"}
    for factor in analysis.factors:
        q = factor.example
        assert q is not None and np.max(np.abs(closure(q))) <= 1e-12
        J = differences(closure, q)
        matrix = J[:, 2:] if factor.kind == "direct" else np.vstack([J, differences(tip, q)])
        values = np.linalg.svd(matrix, compute_uv=False)
        assert values[-1] <= 1e-6 * values[0], (factor.expr, values)


def test_structured_determinants_are_the_determinants():
    """The Delta's det J_p and det [J; J_x] by block structure (block-triangular peeling, components, the
    legs' Laplace expansion) equal the determinants of the numbers at assembled configurations."""
    from robotspec.loops.singular import determinants
    from robotspec.loops.kinematics import task_rows
    structure = check_loops(load_spec(ROOT / "specs" / "loops" / "delta.yaml"))
    dets, rows = determinants(structure)
    kernel = structure.kernel
    passive = list(kernel.equations.passive)
    for th in ([0.5, 0.5, 0.5], [0.2, 0.7, -0.4]):
        for mode in closed_fk(structure, th).modes:
            q = mode.q
            point = dict(zip(structure.spec.coordinates, q))
            J = kernel.jacobian(q)[list(structure.rows)]
            Jx = kernel.end_effector(q)[1][list(task_rows(structure))]
            for kind, matrix in (("direct", J[:, passive]), ("inverse", np.vstack([J, Jx]))):
                expected = np.linalg.det(matrix)
                assert abs(float(sympy.N(dets[kind].xreplace(point))) - expected) <= 1e-9 * max(1.0, abs(expected))
