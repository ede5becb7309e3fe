"""The regressor of a closed chain, tau_a = S^T Y_tree beta (robotspec.identify.closed).

Oracles: Pinocchio's constraint dynamics on the models typed again in tests/test_loops_dynamics.py
(fed Y_a beta as the actuated torques it must give back the chosen accelerations), and the tree
spec specs/five-bar.yaml (Spong's parallelogram in absolute angles, the same links and frames),
whose regressor the closed five-bar's must equal in the parallelogram mode, with the same number
of base parameters spanning the same columns.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pinocchio as pin
import pytest

from conftest import ROOT
from test_loops_dynamics import five_bar_model, four_bar_model
from robotspec.identify.closed import closed_regression
from robotspec.identify.identification import regression
from robotspec.loops.check import check_loops
from robotspec.loops.dynamics import loop_rates, mode_start, random_states
from robotspec.spec.loader import load_spec

LOOPS = ROOT / "specs" / "loops"


def closed(name):
    structure = check_loops(load_spec(LOOPS / name), with_gamma=True)
    start = mode_start(structure)[1]
    result = closed_regression(structure.spec, structure.values,
                               lambda count, rng: random_states(structure, count, rng, start))
    return structure, result


@pytest.fixture(scope="module")
def five_bar():
    return closed("five-bar.yaml")


@pytest.fixture(scope="module")
def four_bar():
    return closed("four-bar.yaml")


def pinocchio_accelerations(structure, model, loops, order, row, tau_a):
    """Pinocchio's qdd (robotspec's order) at the row's q, qd with tau_a on the actuated joints, 0 elsewhere."""
    n = structure.spec.n
    P = np.zeros((n, n))
    P[order, range(n)] = 1.0
    data = model.createData()
    models, datas = pin.StdVec_RigidConstraintModel(), pin.StdVec_RigidConstraintData()
    for loop in loops:
        models.append(loop)
        datas.append(loop.createData())
    tau = np.zeros(n)
    tau[list(structure.kernel.equations.actuated)] = tau_a
    pin.initConstraintDynamics(model, data, models, datas)
    ddq = pin.constraintDynamics(model, data, P @ row[:n], P @ row[n:2 * n], P @ tau, models, datas,
                                 pin.ProximalSettings(1e-14, 1e-10, 200))
    return P.T @ ddq


@pytest.mark.parametrize("which, model_of", [("five_bar", five_bar_model), ("four_bar", four_bar_model)])
def test_Y_beta_is_pinocchios_constraint_dynamics(which, model_of, request):
    structure, result = request.getfixturevalue(which)
    n = structure.spec.n
    rows, S = random_states(structure, 4, np.random.default_rng(7))
    beta = np.array([float(p.value) for p in result.standard])
    out = result.at(rows, S)
    model, loops, order = model_of()
    beta_b = np.array([float(p.value) for p in result.base.parameters])
    for row, Y, Yb in zip(rows, out["Y"], out["Yb"]):
        ddq = pinocchio_accelerations(structure, model, loops, order, row, Y @ beta)
        assert np.max(np.abs(ddq - row[2 * n:])) <= 1e-8 * max(1.0, float(np.max(np.abs(row[2 * n:]))))
        assert np.allclose(Yb @ beta_b, Y @ beta, rtol=1e-9, atol=1e-9)
    assert result.check.rank == len(result.base.parameters) and result.check.error < 1e-8


def test_five_bar_equals_the_parallelogram_tree(five_bar):
    structure, result = five_bar
    tree = load_spec(ROOT / "specs" / "five-bar.yaml")
    numbers = {p.name: structure.values[p.symbol] for p in structure.spec.parameters}
    tree_values = {p.symbol: numbers[p.name] for p in tree.parameters}
    other = regression(tree, tree_values, numeric=True)
    assert [p.name for p in other.standard] == [p.name for p in result.standard]
    rows, S = random_states(structure, 12, np.random.default_rng(3))
    q = rows[:, :4]
    wrapped = (q[:, 2] - (q[:, 0] - q[:, 1]) + np.pi) % (2 * np.pi) - np.pi
    assert np.max(np.abs(wrapped)) < 1e-9                 # the walks stayed in the parallelogram mode
    mine = result.at(rows, S)
    theirs = other.sampled(rows[:, [0, 1, 4, 5, 8, 9]])
    assert np.max(np.abs(mine["Y"] - theirs["Y"])) <= 1e-10 * max(1.0, float(np.max(np.abs(theirs["Y"]))))
    assert len(result.base.parameters) == len(other.base.parameters) == 8
    stack = np.hstack([mine["Yb"].reshape(-1, 8), theirs["Yb"].reshape(-1, 8)])
    singular = np.linalg.svd(stack, compute_uv=False)
    assert singular[7] > 1e-6 * singular[0] and singular[8] < 1e-9 * singular[0]   # one column space


def test_walks_keep_rates_on_the_loops(four_bar):
    structure, _ = four_bar
    rows, S = random_states(structure, 5, np.random.default_rng(1))
    n = structure.spec.n
    for row, Sk in zip(rows, S):
        q, qd = row[:n], row[n:2 * n]
        assert np.max(np.abs(structure.kernel.residual(q))) <= 1e-12
        J = structure.kernel.jacobian(q)[list(structure.rows)]
        assert np.max(np.abs(J @ qd)) <= 1e-12 and np.max(np.abs(J @ Sk)) <= 1e-12
        assert np.allclose(loop_rates(structure, q, qd[list(structure.kernel.equations.actuated)])[0], Sk)


def test_cli_regressor_and_refusals():
    """regressor --format json at an actuated configuration (validated against the schema); a command that does
    not answer for a closed chain (sweep) refuses it at its loops key, exit 2, no traceback."""
    import jsonschema
    spec = LOOPS / "five-bar.yaml"
    done = subprocess.run([sys.executable, "-m", "robotspec", "regressor", str(spec), "--at", "0.3,1.9", "--qd",
                           "0.5,-1", "--qdd", "1,2", "--format", "json"], capture_output=True, text=True, cwd=ROOT,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    document = json.loads(done.stdout)
    schema = json.loads((ROOT / "docs" / "schema" / "regressor.schema.json").read_text(encoding="utf-8"))
    jsonschema.validate(document, schema)
    assert document["actuated"] == ["q1", "q2"] and document["mode"] == "home"
    assert np.array(document["Y"]).shape == (2, 40) and np.array(document["Yb"]).shape == (2, 8)
    assert document["at"]["q1"] == 0.3 and document["qd"]["q2"] == -1
    lines = spec.read_text(encoding="utf-8").splitlines()
    loops_line = next(i for i, line in enumerate(lines, 1) if line.startswith("loops:"))
    for command in (["sweep", str(spec), "--samples", "3"],):        # every refusal takes this path (cli.common.load)
        refused = subprocess.run([sys.executable, "-m", "robotspec", *command], capture_output=True, text=True,
                                 cwd=ROOT, timeout=60)
        assert refused.returncode == 2 and "Traceback" not in refused.stderr
        place = refused.stderr.split(": ", 1)[0].rsplit(":", 2)
        assert place[0] == str(spec) and int(place[1]) >= loops_line and "closed chain" in refused.stderr


def test_singular_of_a_closed_chain_stops_at_its_budget():
    """singular honours --budget on a closed chain (it did not before: the 3-RRR ran past 88 s of CPU with
    --budget 10): exit 2, the stage it was in and the numeric alternative named, no traceback."""
    spec = LOOPS / "3-rrr.yaml"
    done = subprocess.run([sys.executable, "-m", "robotspec", "singular", str(spec), "--budget", "0.5"],
                          capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert "stopped at its budget of 0.5 s of CPU time while" in done.stderr
    assert f"'robotspec fk {spec} --at Q_A' gives det J_p" in done.stderr
