"""robotspec identify and excite: fits of data simulated by an independent model, bad files, trajectories.

The torques are simulated by tests/reference.py's numeric Newton-Euler (which does not import
robotspec) plus the friction and motor terms written out by hand, with Gaussian noise of known
sigma; the true base parameters are the regrouping formulas evaluated at the typed parameters.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import reference as ref
from robotspec.spec.loader import loads_spec

PI = math.pi
SPEC = """
robotspec: 1
name: rpr-friction
convention: modified
links:
  - joint: revolute
    mass: 3.0
    com: [0.1, 0.05, 0.2]
    inertia: {ixx: 0.05, iyy: 0.06, izz: 0.04, ixy: 0.001, ixz: 0.002, iyz: 0.003}
    limits: [-2, 2]
    friction: {viscous: 0.5, coulomb: 0.8, offset: -0.2}
  - joint: prismatic
    a: 0.3
    alpha: -pi/2
    d: q2 + 0.1
    mass: 2.0
    com: [0.02, -0.03, 0.1]
    inertia: {ixx: 0.02, iyy: 0.025, izz: 0.01, ixy: -0.002}
    limits: [-0.4, 0.4]
    friction: {coulomb: 1.5}
    motor: {inertia: 1e-4, gear_ratio: 20}
  - joint: revolute
    a: 0.1
    alpha: pi/2
    d: 0.7
    mass: 1.0
    com: [0.05, 0.0, -0.04]
    inertia: {ixx: 0.004, iyy: 0.005, izz: 0.003, iyz: 0.0005}
    limits: [-2.5, 2.5]
"""


def _reference_robot():
    def inertia(xx, yy, zz, xy=0.0, xz=0.0, yz=0.0):
        return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    return ref.SerialRobot([
        ref.SerialLink("R", mass=3.0, com=(0.1, 0.05, 0.2), inertia=inertia(0.05, 0.06, 0.04, 0.001, 0.002, 0.003)),
        ref.SerialLink("P", a=0.3, alpha=-PI / 2, d=0.1, mass=2.0, com=(0.02, -0.03, 0.1),
                       inertia=inertia(0.02, 0.025, 0.01, -0.002)),
        ref.SerialLink("R", a=0.1, alpha=PI / 2, d=0.7, mass=1.0, com=(0.05, 0.0, -0.04),
                       inertia=inertia(0.004, 0.005, 0.003, yz=0.0005)),
    ], convention="modified")


def _torque(robot, q, qd, qdd):
    drives = np.array([0.5 * qd[0] + 0.8 * np.sign(qd[0]) - 0.2, 0.04 * qdd[1] + 1.5 * np.sign(qd[1]), 0.0])
    return ref.rnea(robot, q, qd, qdd) + drives


def _write_data(path, rows, tau):
    names = ["q1", "q2", "q3", "q1_dot", "q2_dot", "q3_dot", "q1_ddot", "q2_ddot", "q3_ddot"]
    lines = [",".join(names + ["tau_q1", "tau_q2", "tau_q3"])]
    lines += [",".join(repr(float(x)) for x in [*row, *t]) for row, t in zip(rows, tau)]
    path.write_text("\n".join(lines) + "\n")


@pytest.fixture(scope="module")
def truth():
    from robotspec.identify.identification import regression
    spec = loads_spec(SPEC, "rpr.yaml")
    result = regression(spec)
    values = {p.symbol: p.value for p in result.standard}
    return {p.name: float(p.definition.xreplace(values)) for p in result.base.parameters}


def _simulated(tmp_path, sigma, samples=400, seed=11, spread=(1.0, 2.0, 0.5)):
    robot = _reference_robot()
    rng = np.random.default_rng(seed)
    q = np.column_stack([rng.uniform(-2, 2, samples), rng.uniform(-0.4, 0.4, samples), rng.uniform(-2.5, 2.5, samples)])
    qd, qdd = rng.uniform(-1.5, 1.5, (2, samples, 3))
    tau = np.array([_torque(robot, *x) for x in zip(q, qd, qdd)])
    tau += rng.normal(scale=sigma, size=tau.shape) * np.array(spread)  # sigma per joint
    spec_path = tmp_path / "rpr.yaml"
    spec_path.write_text(SPEC)
    data = tmp_path / "data.csv"
    _write_data(data, np.hstack([q, qd, qdd]), tau)
    return spec_path, data


@pytest.mark.parametrize("method, spread", [("wls", (1.0, 2.0, 0.5)), ("ols", (1.0, 1.0, 1.0))])
def test_estimates_bracket_the_true_base_parameters_within_3_sigma(cli, tmp_path, truth, method, spread):
    """Weighted: a different noise per joint; ordinary least squares assumes one sigma, so it gets one."""
    spec, data = _simulated(tmp_path, 0.05, spread=spread)
    result = cli("identify", spec, data, "--method", method, "-f", "json")
    assert result.status == 0, result.stderr
    document = json.loads(result.stdout)
    assert set(document) >= {"base_parameters", "condition_number", "residual_rms"}
    estimates = document["base_parameters"]
    assert [p["name"] for p in estimates] == list(truth)
    for p in estimates:
        assert abs(p["estimate"] - truth[p["name"]]) <= 3 * p["std"], p
        assert p["relative_std"] == pytest.approx(100 * p["std"] / abs(p["estimate"]), rel=1e-6)
    # the residual RMS per joint is the noise that was added
    assert np.allclose(document["residual_rms"], 0.05 * np.array(spread), rtol=0.15)
    assert 1 < document["condition_number"] < 1e4


def test_zero_noise_recovers_the_base_parameters(cli, tmp_path, truth):
    spec, data = _simulated(tmp_path, 0.0, samples=60)
    document = json.loads(cli("identify", spec, data, "-f", "json").stdout)
    for p in document["base_parameters"]:
        assert abs(p["estimate"] - truth[p["name"]]) <= 1e-8 * max(1.0, abs(truth[p["name"]])), p
    assert max(document["residual_rms"]) < 1e-9


def test_bad_data_files_are_located_errors(cli, tmp_path):
    spec, data = _simulated(tmp_path, 0.0, samples=30)
    lines = data.read_text().splitlines()

    def run(text):
        bad = tmp_path / "bad.csv"
        bad.write_text(text)
        return cli("identify", spec, bad)

    missing = run("\n".join(line.rsplit(",", 1)[0] for line in lines) + "\n")
    assert missing.status == 2 and "row 1: missing column tau_q3" in missing.stderr
    cells = lines[4].split(",")
    cells[2] = "abc"
    text = run("\n".join(lines[:4] + [",".join(cells)] + lines[5:]) + "\n")
    assert text.status == 2 and "row 5, column 3 (q3) is 'abc'; expected a finite decimal number" in text.stderr
    cells[2] = "nan"
    nan = run("\n".join(lines[:4] + [",".join(cells)] + lines[5:]) + "\n")
    assert nan.status == 2 and "row 5, column 3 (q3) is 'nan'" in nan.stderr
    short = run("\n".join(lines[:3]) + "\n")
    assert short.status == 2 and "2 data rows for" in short.stderr and "expected at least" in short.stderr
    assert "Traceback" not in short.stderr + nan.stderr + text.stderr + missing.stderr
    # issue 24: digits with underscores or in hex are not decimal numbers; a value too large for a float
    for cell in ("1_000", "0x10", "1e400"):
        cells[2] = cell
        bad = run("\n".join(lines[:4] + [",".join(cells)] + lines[5:]) + "\n")
        assert bad.status == 2 and "row 5, column 3 (q3)" in bad.stderr, (cell, bad)
    # values that are floats but too large for the regressor: a located refusal, no LinAlgError
    huge = run(lines[0] + "\n" + "\n".join(",".join(["1e308"] * len(lines[0].split(","))) for _ in range(30)) + "\n")
    assert huge.status == 2 and "row 2" in huge.stderr and "Traceback" not in huge.stderr, huge


def test_a_byte_order_mark_before_the_header_is_skipped(cli, tmp_path):
    spec, data = _simulated(tmp_path, 0.0, samples=30)
    plain = cli("identify", spec, data, "-f", "json")
    marked = tmp_path / "bom.csv"
    marked.write_bytes(b"\xef\xbb\xbf" + data.read_bytes())
    result = cli("identify", spec, marked, "-f", "json")
    assert plain.status == 0 and result.status == 0, result
    assert json.loads(result.stdout)["base_parameters"] == json.loads(plain.stdout)["base_parameters"]


def test_torques_of_1e300_fit_with_finite_deviations(cli, tmp_path):
    spec, data = _simulated(tmp_path, 0.01, samples=40)
    base = json.loads(cli("identify", spec, data, "-f", "json").stdout)["base_parameters"]
    lines = data.read_text().splitlines()
    header = lines[0].split(",")
    scaled = [lines[0]]
    for line in lines[1:]:
        cells = line.split(",")
        scaled.append(",".join(repr(float(c) * 1e300) if header[k].startswith("tau_") else c
                               for k, c in enumerate(cells)))
    big = tmp_path / "big.csv"
    big.write_text("\n".join(scaled) + "\n")
    result = cli("identify", spec, big, "-f", "json")
    assert result.status == 0, result
    for small, large in zip(base, json.loads(result.stdout)["base_parameters"]):  # 1e300 is not a power of two:
        assert large["std"] is not None and math.isfinite(large["std"])  # the stacking's Gram route (cond^2 times
        assert large["estimate"] == pytest.approx(small["estimate"] * 1e300, rel=1e-7, abs=1e-300)  # the rounding)
        assert large["std"] == pytest.approx(small["std"] * 1e300, rel=1e-7, abs=1e-300)


def test_many_columns_and_duplicates(cli, tmp_path):
    spec, data = _simulated(tmp_path, 0.0, samples=30)
    lines = data.read_text().splitlines()
    extra = 100_000
    wide = tmp_path / "wide.csv"
    wide.write_text("\n".join([lines[0] + "," + ",".join(f"x{k}" for k in range(extra))]
                              + [line + "," + ",".join(["0"] * extra) for line in lines[1:]]) + "\n")
    assert cli("identify", spec, wide).status == 0
    twice = tmp_path / "twice.csv"
    twice.write_text("\n".join([lines[0] + ",q1"] + [line + ",0" for line in lines[1:]]) + "\n")
    result = cli("identify", spec, twice)
    assert result.status == 2 and "row 1: column q1 appears twice" in result.stderr


def test_excite_writes_a_periodic_trajectory_within_limits_that_identify_reads(cli, tmp_path, truth):
    spec = tmp_path / "rpr.yaml"
    spec.write_text(SPEC)
    trajectory = tmp_path / "traj.csv"
    result = cli("excite", spec, "-o", trajectory, "--samples", "80", "--iterations", "30", "--qd-max", "1.2",
                 "--qdd-max", "3", "-f", "json")
    assert result.status == 0, result.stderr
    summary = json.loads(result.stdout)
    assert summary["condition_number"] <= summary["random_condition_number"]
    header, *rows = trajectory.read_text().splitlines()
    assert header.split(",")[:4] == ["t", "q1", "q2", "q3"] and rows[0].endswith(",,,")  # tau blank
    data = np.array([[float(x) for x in row.split(",")[:10]] for row in rows])
    t, q, qd, qdd = data[:, 0], data[:, 1:4], data[:, 4:7], data[:, 7:10]
    assert np.all(q >= [-2, -0.4, -2.5]) and np.all(q <= [2, 0.4, 2.5])
    assert np.all(np.abs(qd) <= 1.2 + 1e-12) and np.all(np.abs(qdd) <= 3 + 1e-12)
    h = t[1] - t[0]
    assert np.allclose((np.roll(q, -1, 0) - np.roll(q, 1, 0)) / (2 * h), qd, atol=0.02 * np.abs(qd).max())
    assert np.allclose((np.roll(qd, -1, 0) - np.roll(qd, 1, 0)) / (2 * h), qdd, atol=0.02 * np.abs(qdd).max())
    blank = cli("identify", spec, trajectory)
    assert blank.status == 2 and "column 11 (tau_q1) is empty" in blank.stderr
    simulated = tmp_path / "sim.csv"
    assert cli("excite", spec, "-o", simulated, "--samples", "80", "--iterations", "5", "--simulate").status == 0
    fit_path = tmp_path / "fit.rrd"
    document = json.loads(cli("identify", spec, simulated, "-f", "json", "--record", fit_path).stdout)
    for p in document["base_parameters"]:
        assert abs(p["estimate"] - truth[p["name"]]) <= 1e-8 * max(1.0, abs(truth[p["name"]])), p
    assert fit_path.stat().st_size > 0


def test_identify_text_view(cli, tmp_path):
    spec, data = _simulated(tmp_path, 0.01, samples=50)
    text = cli("identify", spec, data).stdout
    assert "condition number of the stacked regressor" in text and "relative std %" in text
    assert "residual RMS per joint: q1" in text


def test_excite_keeps_each_link_velocity_limit_and_bounds_its_work(cli, tmp_path):
    """A link's velocity_limit below --qd-max bounds that joint's speed; absurd sizes are errors, not hangs."""
    spec = tmp_path / "rpr.yaml"
    text = SPEC.replace("limits: [-2.5, 2.5]", "limits: [-2.5, 2.5]\n    velocity_limit: 0.3", 1)
    assert text != SPEC
    spec.write_text(text)
    trajectory = tmp_path / "traj.csv"
    result = cli("excite", spec, "-o", trajectory, "--samples", "80", "--iterations", "10", "--qd-max", "1.2")
    assert result.status == 0, result.stderr
    header, *rows = trajectory.read_text().splitlines()
    names = header.split(",")
    data = np.array([[float(x) for x in row.split(",")[:10]] for row in rows])
    limited = [k for k, link in enumerate(loads_spec(text).links) if link.velocity_limit is not None]
    assert limited
    for k in range(3):
        bound = 0.3 if k in limited else 1.2
        assert np.abs(data[:, names.index(f"q{k + 1}_dot")]).max() <= bound + 1e-12
    for option, value in (("--harmonics", "100000000"), ("--samples", "1000000000"), ("--iterations", "1000000000")):
        refused = cli("excite", spec, "-o", trajectory, option, value)
        assert refused.status == 2 and "at most" in refused.stderr and "Traceback" not in refused.stderr
