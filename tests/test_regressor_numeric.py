"""The numeric route of the regressor (robotspec.identify.sampled) and the general robot classes.

- On URDFs, Y(q, qd, qdd) beta at the spec's beta equals Pinocchio's rnea of the same URDF
  (read by Pinocchio, not by robotspec), and the number of base parameters equals the numeric
  rank of Pinocchio's joint torque regressor stacked over random samples.
- On general joints, trees, moving origins and coupled coordinates, the numeric route's Y
  equals the symbolic route's Y (two derivations of the columns: floats through the
  recursion against the straight-line program of linear forms) and Y beta equals the
  torques of the numeric equations of motion, which tests/test_cross_route.py checks
  against Euler-Lagrange.
- The regressor, excite and identify commands answer on those specs.
"""

from __future__ import annotations

import pathlib

import numpy as np
import pytest

from robotspec.identify.excitation import spec_beta
from robotspec.identify.identification import numeric_robot, regression
from robotspec.spec.configuration import substitution
from robotspec.spec.loader import load_spec

DATA = pathlib.Path(__file__).resolve().parent / "data"
GENERAL = ["general-arm", "general-tree", "moving-origin", "coupled"]


def _rows(n: int, count: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.hstack([rng.uniform(-2, 2, (count, n)), rng.uniform(-1, 1, (count, 2 * n))])


@pytest.mark.parametrize("name", ["ur5", "double_pendulum"])
def test_numeric_regressor_of_a_urdf_matches_pinocchio(name):
    pin = pytest.importorskip("pinocchio")
    path = DATA / "urdf" / f"{name}.urdf"
    spec = load_spec(str(path))
    assert numeric_robot(spec)
    values = substitution(spec, {}, numeric=True)
    result = regression(spec, values, drives=False, numeric=True)
    assert result.check.ok
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    assert model.nq == spec.n  # revolute joints only: q is Pinocchio's configuration
    rows = _rows(spec.n, 8, 1)
    Y = result.sampled(rows)["Y"]
    beta = spec_beta(result, values)
    n = spec.n
    stack = []
    for k, row in enumerate(rows):
        q, qd, qdd = row[:n], row[n:2 * n], row[2 * n:]
        expected = pin.rnea(model, data, q, qd, qdd)
        assert np.max(np.abs(Y[k] @ beta - expected)) <= 1e-9 * max(1.0, np.max(np.abs(expected)))
        stack.append(pin.computeJointTorqueRegressor(model, data, q, qd, qdd).copy())
    for k, row in enumerate(_rows(n, 40, 2)):
        stack.append(pin.computeJointTorqueRegressor(model, data, row[:n], row[n:2 * n], row[2 * n:]).copy())
    W = np.vstack(stack)
    norms = np.linalg.norm(W, axis=0)
    W = W[:, norms > 1e-10 * norms.max()]
    singular = np.linalg.svd(W / np.linalg.norm(W, axis=0), compute_uv=False)
    assert len(result.base) == int(np.sum(singular > 1e-9 * singular[0]))


@pytest.mark.parametrize("name", GENERAL)
def test_numeric_route_equals_symbolic_route_and_the_equations_of_motion(name):
    from robotspec.dynamics.numeric import numeric_dynamics
    spec = load_spec(str(DATA / f"{name}.yaml"))
    values = substitution(spec, {}, numeric=True)
    numeric = regression(spec, values, drives=False, numeric=True)
    assert numeric.check.ok
    n = spec.n
    rows = _rows(n, 4, 5)
    Y = numeric.sampled(rows)["Y"]
    beta = spec_beta(numeric, values)
    for k, row in enumerate(rows):
        at, qd, qdd = (dict(zip(spec.coordinates, row[i * n:(i + 1) * n])) for i in range(3))
        tau = numeric_dynamics(spec, values, at, qd, qdd).tau
        assert np.max(np.abs(Y[k] @ beta - tau)) <= 1e-10 * max(1.0, np.max(np.abs(tau)))
    if name in ("general-arm", "moving-origin"):  # the symbolic route, at the same values
        symbolic = regression(spec, values, drives=False)
        assert symbolic.check.ok
        assert len(symbolic.base) == len(numeric.base)
        Ys = symbolic.kernel(values, ("Y",))(rows)["Y"]
        assert np.max(np.abs(Ys - Y)) <= 1e-10 * max(1.0, np.max(np.abs(Y)))


def test_numeric_and_symbolic_base_parameter_counts_agree_on_the_puma():
    spec = load_spec(str(pathlib.Path(__file__).resolve().parent.parent / "specs" / "puma560.yaml"))
    assert not numeric_robot(spec)  # its parameters are symbols with values: the symbolic route by default
    values = substitution(spec, {}, numeric=True)
    numeric = regression(spec, values, numeric=True)
    assert numeric.check.ok and len(numeric.base) == 40
    beta = spec_beta(numeric, values)
    rows = _rows(spec.n, 5, 9)
    out = numeric.sampled(rows)
    base = np.array([float(p.value) for p in numeric.base.parameters])
    assert np.allclose(out["Yb"] @ base, out["Y"] @ beta, rtol=1e-10, atol=1e-10)


@pytest.mark.parametrize("name", GENERAL)
def test_regressor_excite_identify_answer_on_general_specs(cli, tmp_path, name):
    path = DATA / f"{name}.yaml"
    result = cli("regressor", path, "--numeric")
    assert result.status == 0, result
    assert "[FAILED]" not in result.stdout
    result = cli("regressor", path, "--numeric", "--at", ",".join(["0.1"] * load_spec(str(path)).n))
    assert result.status == 0, result
    data = tmp_path / "data.csv"
    result = cli("excite", path, "-o", data, "--simulate", "--samples", "60", "--iterations", "5", "--numeric")
    assert result.status == 0, result
    result = cli("identify", path, data, "--numeric", "-f", "json")
    assert result.status == 0, result


def test_regressor_labels_velocities_and_accelerations(cli):
    result = cli("regressor", DATA / "urdf" / "double_pendulum.urdf", "--at", "0.1,0.2", "--qd", "1,2",
                 "--qdd", "3,4")
    assert result.status == 0, result
    line = next(x for x in result.stdout.splitlines() if x.startswith("at:"))
    assert line == "at: joint1 = 0.1, joint2 = 0.2; joint1_dot = 1, joint2_dot = 2; joint1_ddot = 3, joint2_ddot = 4"


def test_identify_kernel_answers_by_the_recursion_then_compiles(monkeypatch):
    """identify's numeric kernel takes the recursion over arrays for its first SAMPLED_ROWS data rows (no
    compilation: talos' left arm identified in about 1.8 s of CPU instead of 2.6) and the compiled
    program after them; on both routes Y beta is Pinocchio's rnea of the URDF and Yb Y's base columns."""
    pin = pytest.importorskip("pinocchio")
    import robotspec.identify.identification as identification
    path = DATA / "urdf" / "double_pendulum.urdf"
    spec = load_spec(str(path))
    values = substitution(spec, {}, numeric=True)
    result = regression(spec, values, drives=False, numeric=True)
    beta = spec_beta(result, values)
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    monkeypatch.setattr(identification, "SAMPLED_ROWS", 10)
    kernel = result.kernel({})
    rows = _rows(spec.n, 8, 3)
    routes = [kernel(rows)]
    assert "Y" not in result.compiled  # 8 rows: the recursion
    routes.append(kernel(rows))
    assert "Y" in result.compiled  # 16 rows: compiled
    n = spec.n
    for out in routes:
        assert np.array_equal(out["Yb"], out["Y"][:, :, list(result.sampled.base)])
        for k, row in enumerate(rows):
            expected = pin.rnea(model, data, row[:n], row[n:2 * n], row[2 * n:])
            assert np.max(np.abs(out["Y"][k] @ beta - expected)) <= 1e-9 * max(1.0, np.max(np.abs(expected)))
