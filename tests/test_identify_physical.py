"""identify --method physical, the identified spec, --evaluate, --compare, --per-file: against Pinocchio.

Torques are simulated by Pinocchio (tests/pin_model.py) from the parameters typed in
tests/robot_data.py (never read by robotspec's loader), with Gaussian noise of known
sigma; the true base parameters are the spec's own (robot_data types the same numbers).
"""

from __future__ import annotations

import math
import pathlib

import numpy as np
import pytest
import yaml

pin = pytest.importorskip("pinocchio")

import pin_model  # noqa: E402
import robot_data  # noqa: E402
from robotspec.identify import methods  # noqa: E402
from robotspec.identify.data import Samples  # noqa: E402
from robotspec.identify.fit import Accumulator  # noqa: E402
from robotspec.identify.passes import Passes  # noqa: E402
from robotspec.identify.identification import regression, spec_base_values  # noqa: E402
from robotspec.identify.physical import pseudo_inertia  # noqa: E402
from robotspec.spec.configuration import substitution  # noqa: E402
from robotspec.spec.loader import load_spec  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parent.parent
RUNS = 8  # seeded runs per robot here; bench/bench_identify.py runs 100


class Setup:
    def __init__(self, name: str, samples: int = 400):
        self.spec = load_spec(str(ROOT / "specs" / f"{name}.yaml"))
        self.values = substitution(self.spec, {}, numeric=True)
        self.result = regression(self.spec, self.values, numeric=True)
        self.pin = pin_model.PinRobot(robot_data.robot(name))
        rng = np.random.default_rng(123)
        n = self.spec.n
        t = np.linspace(0, 10, samples)
        q = np.zeros((samples, n))
        qd = np.zeros((samples, n))
        qdd = np.zeros((samples, n))
        for harmonic in range(1, 4):  # a smooth exciting trajectory, differentiated exactly
            a, b = rng.normal(scale=0.4 / harmonic, size=(2, n))
            w = 2 * math.pi * harmonic / 10
            q += a * np.sin(w * t)[:, None] + b * np.cos(w * t)[:, None]
            qd += w * (a * np.cos(w * t)[:, None] - b * np.sin(w * t)[:, None])
            qdd += -w * w * (a * np.sin(w * t)[:, None] + b * np.cos(w * t)[:, None])
        self.time = t
        self.rows = np.hstack([q, qd, qdd])
        self.tau = np.array([self.pin.rnea(r[:n], r[n:2 * n], r[2 * n:]) for r in self.rows])
        self.Yb = self.result.kernel(self.values, ("Yb",))(self.rows)["Yb"]
        self.truth = spec_base_values(self.result, self.values)

    def torques(self, sigma: float, seed: int) -> np.ndarray:
        return self.tau + np.random.default_rng(seed).normal(scale=sigma, size=self.tau.shape)

    def accumulator(self, sigma: float, seed: int) -> Accumulator:
        acc = Accumulator(self.spec.n, len(self.result.base))
        acc.add(self.Yb, self.torques(sigma, seed))
        return acc

    def passes(self, sigma: float, seed: int, time: bool = True) -> Passes:
        """The samples replayed for irls and iv (with the time column t unless ``time`` is False)."""
        n, tau = self.spec.n, self.torques(sigma, seed)
        chunk = Samples("run", self.rows[:, :n], self.rows[:, n:2 * n], self.rows[:, 2 * n:], tau,
                        self.time if time else None)
        return Passes(self.result.kernel(self.values, ("Yb",)), lambda: [chunk])


@pytest.fixture(scope="module", params=["puma560", "panda"])
def setup(request):
    return Setup(request.param)


def test_the_simulated_torques_are_the_regressor_at_the_truth(setup):
    assert np.max(np.abs(setup.Yb @ setup.truth - setup.tau)) <= 1e-9 * np.max(np.abs(setup.tau))


def test_zero_noise_every_method_recovers_the_truth(setup):
    acc, data = setup.accumulator(0.0, 0), setup.passes(0.0, 0)
    for method in methods.METHODS:
        found = methods.fit(setup.result, acc, setup.values, method, data=data)
        error = np.max(np.abs(found.fit.estimate - setup.truth)) / np.max(np.abs(setup.truth))
        assert error <= 1e-8, (method, error)


def test_physical_fits_are_physical_close_to_ols_and_bracket_the_truth(setup):
    sigma = 0.05
    inside, runs = 0, RUNS
    for seed in range(runs):
        acc = setup.accumulator(sigma, seed)
        ols = methods.fit(setup.result, acc, setup.values, "ols")
        found = methods.fit(setup.result, acc, setup.values, "physical")
        for link, index in _links(setup.result).items():
            J = pseudo_inertia(found.beta[index])
            assert np.linalg.eigvalsh(J)[0] >= -1e-9, (seed, link)
        assert found.physical
        total = np.sqrt(np.mean(found.fit.residual_rms ** 2))
        assert total <= 1.05 * np.sqrt(np.mean(ols.fit.residual_rms ** 2))
        D = _definitions(setup)
        assert np.allclose(D @ found.beta, found.fit.estimate, rtol=1e-12, atol=1e-12)
        inside += int(np.sum(np.abs(found.fit.estimate - setup.truth) <= 3 * ols.fit.std + 1e-12))
    # each base parameter within 3 sigma of the truth in >= 95 % of the (run, parameter) pairs; all b at
    # once would be 0.9973^b of the runs even for an ideal estimator (89 % for the Panda's 43)
    assert inside >= 0.95 * runs * len(setup.truth)


def _links(result):
    from robotspec.identify.physical import links_of
    return links_of(result.standard)


def _definitions(setup):
    from robotspec.identify.identification import definition_matrix
    return definition_matrix(setup.result, setup.values)


def _write_csv(path, spec, rows, tau):
    n = spec.n
    names = spec.coordinate_names
    header = [*names, *(f"{c}_dot" for c in names), *(f"{c}_ddot" for c in names), *(f"tau_{c}" for c in names)]
    with open(path, "w") as handle:
        handle.write(",".join(header) + "\n")
        for row, t in zip(rows, tau):
            handle.write(",".join(repr(float(x)) for x in [*row[:3 * n], *t]) + "\n")


@pytest.mark.parametrize("method", ["ols", "wls", "physical"])
def test_identified_spec_reloads_and_reproduces_the_fitted_torques(cli, tmp_path, method):
    setup = Setup("panda", samples=200)
    tau = setup.tau + np.random.default_rng(4).normal(scale=0.05, size=setup.tau.shape)
    data = tmp_path / "run.csv"
    _write_csv(data, setup.spec, setup.rows, tau)
    out = tmp_path / "identified.yaml"
    result = cli("identify", ROOT / "specs" / "panda.yaml", data, "--method", method, "-o", out, "-f", "json")
    assert result.status == 0, result
    import json
    document = json.loads(result.stdout)
    estimate = np.array([p["estimate"] for p in document["base_parameters"]])
    fitted = setup.Yb @ estimate
    written = load_spec(str(out))
    assert "identified by robotspec identify" in out.read_text()
    values = substitution(written, {}, numeric=True)
    again = regression(written, values, numeric=True)
    from robotspec.identify.excitation import spec_beta
    Y = again.kernel(values, ("Y",))(setup.rows)["Y"]
    assert np.max(np.abs(Y @ spec_beta(again, values) - fitted)) <= 1e-9 * np.max(np.abs(fitted))
    if method == "physical":
        assert document["physical"] and not document["warnings"]


def test_evaluate_compare_and_per_file(cli, tmp_path):
    setup = Setup("panda", samples=300)
    files = []
    for k in range(3):
        tau = setup.tau + np.random.default_rng(20 + k).normal(scale=0.05, size=setup.tau.shape)
        if k == 2:
            tau = tau * 1.5  # a robot of other parameters: far from the pooled estimate
        files.append(tmp_path / f"run{k}.csv")
        _write_csv(files[-1], setup.spec, setup.rows, tau)
    spec = ROOT / "specs" / "panda.yaml"
    import json
    result = cli("identify", spec, files[0], "--evaluate", "-f", "json")
    assert result.status == 0, result
    rms = json.loads(result.stdout)["residual_rms"]
    assert len(rms) == 7 and all(0.03 < x < 0.07 for x in rms)  # the noise alone: sigma 0.05
    result = cli("identify", spec, files[0], "--compare", "-f", "json")
    assert result.status == 0, result
    document = json.loads(result.stdout)
    assert [m["method"] for m in document["methods"]] == ["ols", "wls", "irls", "physical"]
    assert [d["method"] for d in document["declined"]] == ["iv"] and "no time column" in document["declined"][0]["reason"]
    result = cli("identify", spec, tmp_path, "--per-file", "-f", "json")
    assert result.status == 0, result
    per = json.loads(result.stdout)["files"]
    assert [f["outlier"] for f in per] == [False, False, True]
    result = cli("identify", spec, *files, "--method", "iv")
    assert result.status == 2 and "has no time column t" in result.stderr


def test_mass_bounds_and_com_box_hold_in_the_physical_fit(cli, tmp_path):
    setup = Setup("panda", samples=200)
    tau = setup.tau + np.random.default_rng(7).normal(scale=0.05, size=setup.tau.shape)
    data = tmp_path / "run.csv"
    _write_csv(data, setup.spec, setup.rows, tau)
    document = yaml.safe_load((ROOT / "specs" / "panda.yaml").read_text())
    link = document["links"][6]  # link 7: its mass is not identifiable alone, so only the bounds fix it
    link["mass_bounds"] = [0.2, 0.3]
    link["com_box"] = [[-0.01, -0.01, 0.05], [0.01, 0.01, 0.07]]
    bounded = tmp_path / "bounded.yaml"
    bounded.write_text(yaml.safe_dump(document, sort_keys=False))
    import json
    result = cli("identify", bounded, data, "--method", "physical", "-f", "json")
    assert result.status == 0, result
    beta = {p["name"]: p["estimate"] for p in json.loads(result.stdout)["standard_parameters"]}
    mass = beta["M7"]
    assert 0.2 - 1e-9 <= mass <= 0.3 + 1e-9
    for axis, name in enumerate(("MX7", "MY7", "MZ7")):
        c = beta[name] / mass
        assert link["com_box"][0][axis] - 1e-7 <= c <= link["com_box"][1][axis] + 1e-7
    link["mass_bounds"] = [0.3, 0.2]
    bounded.write_text(yaml.safe_dump(document, sort_keys=False))
    result = cli("validate", bounded)
    assert result.status == 2 and "mass_bounds [0.3, 0.2] have lo > hi" in result.stderr


def test_identify_refuses_what_it_cannot_do(cli, tmp_path):
    setup = Setup("panda", samples=120)
    data = tmp_path / "run.csv"
    _write_csv(data, setup.spec, setup.rows, setup.tau)
    spec = ROOT / "specs" / "panda.yaml"
    result = cli("identify", spec, data, "-o", tmp_path / "fit.rrd")
    assert result.status == 2 and "--record" in result.stderr and not (tmp_path / "fit.rrd").exists()
    result = cli("identify", spec, data, "--jobs", "0", "--per-file")
    assert result.status == 2 and "--jobs" in result.stderr
    result = cli("identify", spec, data, data, "--per-file", "--jobs", "2", "-f", "json")
    assert result.status == 0, result
    import json
    assert [f["outlier"] for f in json.loads(result.stdout)["files"]] == [False, False]


def test_the_gram_route_weighs_the_joints_as_qr_does(setup):
    """A joint that does not see a parameter has a zero column in W_j: the Gram route's factor must keep it
    exactly rank deficient, or the joint's own fit absorbs noise and its weight 1 / sigma_j shifts (4e-5 on the
    Panda before GRAM_FLOOR)."""
    n, b = setup.spec.n, len(setup.result.base)
    gram, qr = Accumulator(n, b, "gram"), Accumulator(n, b)
    tau = setup.torques(0.05, 11)
    gram.add(setup.Yb, tau)
    qr.add(setup.Yb, tau)
    assert gram.precise()
    names = [p.name for p in setup.result.base.parameters]
    by_gram, by_qr = (methods.least_squares(names, acc, "wls") for acc in (gram, qr))
    assert np.allclose(by_gram.weights, by_qr.weights, rtol=1e-4)  # sigma_j from W_j alone, less conditioned
    assert np.all(np.abs(by_gram.estimate - by_qr.estimate) <= 1e-4 * by_qr.std)  # far within the noise
    assert np.max(np.abs(by_gram.estimate - by_qr.estimate)) <= 1e-6 * np.max(np.abs(by_qr.estimate))
