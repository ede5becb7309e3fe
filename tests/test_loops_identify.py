"""Identification of closed chains: excite's trajectories in the actuated coordinates, torques from the closed
chain's inverse dynamics, and identify's fit of the closed chain's base parameters.

The truth is typed here (masses, centres of mass and inertias unlike the specs'), given to excite as --set
values, and the same numbers build Pinocchio's constraint models (the loop joint a CONTACT_3D constraint, as in
tests/test_loops_dynamics.py): fed the simulated tau_a on the actuated joints, Pinocchio's constraintDynamics
must give back every coordinate's accelerations the data file holds. identify must then recover the truth's
base parameters to 1e-9 from noise-free data and within 3 sigma from noisy data; the identified model's torques
at states not in the data must again be Pinocchio's. (The fits use the regression excite sampled: Y_a and its
base columns are the geometry's, the inertial values enter only the prior the standard parameters are chosen
near, so the estimates cannot see the truth.)
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from conftest import ROOT
from test_loops_dynamics import five_bar_model, four_bar_model
from test_loops_regressor import pinocchio_accelerations
from test_loops_spec import run_all
from robotspec.cli.closed_identification import (actuated_path, closed_identification, closed_torques,
                                                 excite_limits)
from robotspec.identify import methods
from robotspec.identify.excitation import excite, simulate, write_csv
from robotspec.identify.identification import accumulate_files, data_passes
from robotspec.loops.dynamics import random_states
from robotspec.spec.configuration import parse_overrides
from robotspec.spec.loader import load_spec

LOOPS = ROOT / "specs" / "loops"

# the truth: the five-bar's and the four-bar's inertial parameters, unlike specs/loops/*.yaml's (lengths kept)
FIVE_BAR = dict(l1=0.4, l2=0.25, l3=0.4, l4=0.25, lc1=0.17, lc2=0.11, lc3=0.23, lc4=0.08, m1=1.5, m2=0.7, m3=0.9,
                m4=0.45, I1=0.021, I2=0.0037, I3=0.012, I4=0.0022, g=9.81)
FOUR_BAR = dict(m2=0.65, m3=1.05, m4=1.3, g=9.81)   # the lengths are test_loops_dynamics' A, B, C, D
INERTIAL = {"five-bar.yaml": ["lc1", "lc2", "lc3", "lc4", "m1", "m2", "m3", "m4", "I1", "I2", "I3", "I4"],
            "four-bar.yaml": ["m2", "m3", "m4"]}


CHAINS = {"five-bar.yaml": (FIVE_BAR, five_bar_model),
          "four-bar.yaml": (FOUR_BAR, lambda v: four_bar_model((v["m2"], v["m3"], v["m4"]), v["g"]))}


def pinocchio_qdd(structure, name, row, tau_a):
    """Pinocchio's accelerations (robotspec's order) at the row's q, qd under the truth, tau_a on the actuated joints."""
    truth, model_of = CHAINS[name]
    return pinocchio_accelerations(structure, *model_of(truth), row, tau_a)


def truth_overrides(name, robot):
    truth = CHAINS[name][0]
    return parse_overrides(robot, [f"{key}={truth[key]!r}" for key in INERTIAL[name]])


def excited(name, tmp_path, samples=60):
    """(the truth's closed identification, the data file, the trajectory, tau): excite --simulate at the truth."""
    robot = load_spec(LOOPS / name)
    truth = closed_identification(robot, truth_overrides(name, robot), rigid=True, seed=0)
    values = truth.structure.values
    found = excite(truth.result, values, excite_limits(truth, values, 1.0, 2.0), 4.0, 3, samples, candidates=4,
                   iterations=4, seed=1, path=actuated_path(truth))
    tau = simulate(truth.result, values, found.optimized.rows(), 0.0, 2, closed_torques(truth))
    path = str(tmp_path / f"{name}.csv")
    write_csv(path, robot, found.optimized, tau, list(truth.result.equation_names))
    return truth, path, found.optimized, tau


def truth_base(truth) -> np.ndarray:
    """The truth's base parameters, D beta_truth (each base parameter's definition at the truth)."""
    from robotspec.identify.identification import definition_matrix
    beta = np.array([float(p.value) for p in truth.result.standard])
    return definition_matrix(truth.result, truth.structure.values) @ beta


@pytest.fixture(scope="module", params=sorted(CHAINS))
def noise_free(request, tmp_path_factory):
    return request.param, excited(request.param, tmp_path_factory.mktemp("closedid"))


def test_simulated_torques_are_pinocchios(noise_free):
    """The data file's tau_a, fed to Pinocchio's constraint dynamics at the file's (q, qd), give back its qdd."""
    name, (truth, path, trajectory, tau) = noise_free
    structure = truth.structure
    n, actuated = structure.spec.n, list(structure.kernel.equations.actuated)
    table = np.loadtxt(path, delimiter=",", skiprows=1)
    assert table.shape == (len(trajectory.time), 1 + 3 * n + len(actuated))
    for row in table[::7]:
        q, qdd, tau_a = row[1:1 + n], row[1 + 2 * n:1 + 3 * n], row[1 + 3 * n:]
        assert np.max(np.abs(structure.kernel.residual(q))) <= 1e-12
        ddq = pinocchio_qdd(structure, name, row[1:], tau_a)
        assert np.max(np.abs(ddq - qdd)) <= 1e-8 * max(1.0, float(np.max(np.abs(qdd))))


def test_identify_recovers_the_truth(noise_free):
    """Noise-free data: the wls estimate is the truth's base parameters to 1e-9; physical reproduces it with every
    pseudo-inertia PSD; the fitted model's torques at fresh states are Pinocchio's."""
    name, (truth, path, _, _) = noise_free
    result, values = truth.result, truth.structure.values
    acc = accumulate_files(result, [path], values)
    expected = truth_base(truth)
    wls = methods.fit(result, acc, values, "wls")
    assert np.max(np.abs(wls.fit.estimate - expected)) <= 1e-9 * max(1.0, float(np.max(np.abs(expected))))
    assert np.max(wls.fit.residual_rms) <= 1e-9
    physical = methods.fit(result, acc, values, "physical")
    assert physical.physical and min(physical.eigenvalues.values()) >= -1e-9
    assert np.max(np.abs(physical.fit.estimate - expected)) <= 1e-8 * max(1.0, float(np.max(np.abs(expected))))
    structure = truth.structure
    n = structure.spec.n
    rows, S = random_states(structure, 3, np.random.default_rng(11))
    for row, Yb in zip(rows, result.at(rows, S)["Yb"]):
        ddq = pinocchio_qdd(structure, name, row, Yb @ wls.fit.estimate)
        assert np.max(np.abs(ddq - row[2 * n:])) <= 1e-7 * max(1.0, float(np.max(np.abs(row[2 * n:]))))


def test_noisy_data_within_three_sigma(noise_free, tmp_path):
    """The same trajectory with Gaussian noise on tau (sigma 1 % of its largest |tau|): every base parameter within
    3 of its standard deviations, the residual RMS near sigma; IDIM-IV declines with its reason."""
    name, (truth, _, trajectory, tau) = noise_free
    sigma = 0.01 * float(np.max(np.abs(tau)))
    path = str(tmp_path / "noisy.csv")
    write_csv(path, truth.structure.spec, trajectory, tau + np.random.default_rng(5).normal(0, sigma, tau.shape),
              list(truth.result.equation_names))
    result, values = truth.result, truth.structure.values
    acc = accumulate_files(result, [path], values)
    found = methods.fit(result, acc, values, "wls").fit
    assert np.all(np.abs(found.estimate - truth_base(truth)) <= 3 * found.std)
    assert np.all(found.std > 0) and np.all(np.abs(found.residual_rms - sigma) <= 0.4 * sigma)
    with pytest.raises(methods.Declined, match="IDIM-IV simulates the base-parameter model of a tree"):
        methods.fit(result, acc, values, "iv", data=data_passes(result, [path], values))


def test_data_needs_the_actuated_columns(noise_free, tmp_path):
    """A closed chain's data file holds the actuated coordinates' columns (the passive ones are not read)."""
    from robotspec.spec.errors import RobotspecError
    _, (truth, _, _, _) = noise_free
    missing = tmp_path / "missing.csv"
    names = truth.result.equation_names
    missing.write_text(",".join([*names, *(f"{q}_dot" for q in names), *(f"tau_{q}" for q in names)]) + "\n"
                       + ",".join(["0"] * 3 * len(names)) + "\n", encoding="utf-8")
    with pytest.raises(RobotspecError, match=f"row 1: missing columns? {names[0]}_ddot"):
        accumulate_files(truth.result, [str(missing)], truth.structure.values)


def test_identify_json(noise_free):
    """identify --format json of a closed chain: the schema's document, the actuated coordinates named."""
    import jsonschema
    from robotspec.render.identification import render_identify
    _, (truth, path, _, _) = noise_free
    result, values = truth.result, truth.structure.values
    document = json.loads(render_identify(result, methods.fit(result, accumulate_files(result, [path], values),
                                                              values, "wls"), "json"))
    schema = json.loads((ROOT / "docs" / "schema" / "identify.schema.json").read_text(encoding="utf-8"))
    jsonschema.validate(document, schema)
    assert document["actuated"] == list(result.equation_names) == [q.name for q in result.spec.loops.actuated]
    assert len(document["residual_rms"]) == len(document["actuated"])


def test_cli_excite_and_bad_data(tmp_path):
    """excite --simulate --format json through the CLI (schema checked, the data file's columns); identify of a
    data row the chain cannot reach in its assembly mode is a located error (exit 2, no traceback)."""
    import jsonschema
    spec = LOOPS / "five-bar.yaml"
    data, bad = tmp_path / "five.csv", tmp_path / "bad.csv"
    # q1 = q2: links 1 and 2 aligned, a direct singularity of the parallelogram (any other (q1, q2) assembles)
    bad.write_text("q1,q2,q1_dot,q2_dot,q1_ddot,q2_ddot,tau_q1,tau_q2\n0,1.5,0,0,0,0,0,0\n1,1,0,0,0,0,0,0\n",
                   encoding="utf-8")
    (status, out, err), (refused, _, message) = run_all([   # one subprocess, each command as the CLI runs it
        (spec, ["excite", "-o", str(data), "--simulate", "--samples", "20", "--harmonics", "1", "--iterations", "0",
                "--format", "json"]),
        (spec, ["identify", str(data), str(bad)])])
    assert status == 0, err
    document = json.loads(out)
    jsonschema.validate(document, json.loads((ROOT / "docs" / "schema" / "excite.schema.json").read_text(
        encoding="utf-8")))
    assert document["actuated"] == ["q1", "q2"] and document["mode"] == "home" and np.shape(document["a"]) == (2, 1)
    lines = data.read_text(encoding="utf-8").splitlines()
    assert lines[0] == ("t,q1,q2,q3,q4,q1_dot,q2_dot,q3_dot,q4_dot,q1_ddot,q2_ddot,q3_ddot,q4_ddot,tau_q1,tau_q2")
    assert len(lines) == 21
    assert refused == 2 and "Traceback" not in message
    assert message.startswith(f"robotspec: error: {bad}: row 3: the passive coordinates cannot be solved in the "
                              "assembly mode of the start: near a direct singularity"), message


def test_tracking_takes_angles_modulo_two_pi(noise_free):
    """A data row whose actuated angles are turned by whole turns is the same pose: its passive coordinates are
    the unturned row's (the continuation goes the shorter way round, not 3 turns through the workspace)."""
    from robotspec.loops.trajectory import track
    _, (truth, _, trajectory, _) = noise_free
    structure = truth.structure
    a = list(structure.kernel.equations.actuated)
    rows = trajectory.q[::10, a]
    turned = rows + 6 * np.pi
    Q, R = track(structure, rows, truth.start), track(structure, turned, truth.start)
    passive = list(structure.kernel.equations.passive)
    assert np.max(np.abs(Q[:, passive] - R[:, passive])) <= 1e-9 and np.array_equal(R[:, a], turned)
