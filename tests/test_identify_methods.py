"""identify --method irls and --method iv, the Gram route of the stacking: against Pinocchio and numpy.

Torques come from Pinocchio (tests/pin_model.py) on parameters typed in tests/robot_data.py;
the Huber estimate is checked by its defining equations (psi of the scaled residuals
orthogonal to the regressor, s = 1.4826 MAD) computed here with numpy; the simulated model
of IDIM-IV against Pinocchio's mass matrix and an RK4 of Pinocchio's forward dynamics written here.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

pin = pytest.importorskip("pinocchio")

from test_identify_physical import ROOT, Setup  # noqa: E402
from robotspec.identify import methods  # noqa: E402
from robotspec.identify.blas import single_thread, thread_controls  # noqa: E402
from robotspec.identify.fit import Accumulator, Declined  # noqa: E402
from robotspec.identify.instrumental import mass_and_bias, segment_samples, simulate_segments  # noqa: E402


@pytest.fixture(scope="module")
def planar():
    return Setup("planar-3r", samples=300)


def _error(found, setup):
    return np.max(np.abs(found.fit.estimate - setup.truth)) / np.max(np.abs(setup.truth))


def test_the_model_mass_matrix_is_pinocchios(planar):
    n = planar.spec.n
    q, qd = planar.rows[:5, :n], planar.rows[:5, n:2 * n]
    M, h = mass_and_bias(planar.result.kernel(planar.values, ("Yb",)), planar.truth, q, qd)
    for k in range(5):
        assert np.allclose(M[k], planar.pin.M(q[k]), rtol=1e-10, atol=1e-10)
        assert np.allclose(h[k], planar.pin.rnea(q[k], qd[k], np.zeros(n)), rtol=1e-10, atol=1e-10)


def test_the_simulation_is_an_rk4_of_pinocchios_dynamics_with_held_torques(planar):
    n = planar.spec.n
    t, q, qd, tau = planar.time[:40], planar.rows[:40, :n], planar.rows[:40, n:2 * n], planar.tau[:40]
    SEGMENT = 16
    qs, qds, qdds = simulate_segments(planar.result.kernel(planar.values, ("Yb",)), planar.truth, t, q, qd, tau, "x",
                                      SEGMENT)

    def f(state, u):  # Pinocchio's forward dynamics: M(q)^-1 (u - rnea(q, qd, 0))
        q_, qd_ = state[:n], state[n:]
        return np.concatenate([qd_, np.linalg.solve(planar.pin.M(q_), u - planar.pin.rnea(q_, qd_, np.zeros(n)))])
    for k in range(1, 40):
        start = (k - 1) // SEGMENT * SEGMENT
        state = np.concatenate([q[start], qd[start]])
        for i in range(start, k):
            dt, u = t[i + 1] - t[i], tau[i]
            k1 = f(state, u)
            k2 = f(state + dt / 2 * k1, u)
            k3 = f(state + dt / 2 * k2, u)
            k4 = f(state + dt * k3, u)
            state = state + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        assert np.allclose(qs[k - 1], state[:n], atol=1e-9) and np.allclose(qds[k - 1], state[n:], atol=1e-9)
        assert np.allclose(qdds[k - 1], f(state, tau[k - 1])[n:], atol=1e-8)
    assert np.max(np.abs(qs[:3] - q[1:4])) < 5e-3  # HORIZON after a restart the simulation follows the data
    assert segment_samples(t) == 3 and segment_samples(np.arange(0, 1, 1e-3)) == 100


def test_zero_noise_irls_and_iv_recover_the_truth(planar):
    acc, data = planar.accumulator(0.0, 0), planar.passes(0.0, 0)
    for method in ("irls", "iv"):
        found = methods.fit(planar.result, acc, planar.values, method, data=data)
        assert _error(found, planar) <= 1e-8 and found.fit.method == method, method


def test_irls_solves_hubers_equations_and_resists_outliers(planar):
    n = planar.spec.n
    tau = planar.torques(0.05, 3)
    rng = np.random.default_rng(9)
    hit = rng.random(tau.shape) < 0.03
    tau = tau + hit * rng.choice([-1, 1], tau.shape) * 20.0  # 3 % gross outliers of 20 N m
    acc = Accumulator(n, len(planar.result.base))
    acc.add(planar.Yb, tau)
    from robotspec.identify.data import Samples
    from robotspec.identify.passes import Passes
    chunk = Samples("run", planar.rows[:, :n], planar.rows[:, n:2 * n], planar.rows[:, 2 * n:], tau, planar.time)
    data = Passes(planar.result.kernel(planar.values, ("Yb",)), lambda: [chunk])
    ols = methods.fit(planar.result, acc, planar.values, "ols")
    found = methods.fit(planar.result, acc, planar.values, "irls", data=data)
    x = found.fit.estimate
    r = tau - planar.Yb @ x
    s = 1.4826 * np.median(np.abs(r - np.median(r, axis=0)), axis=0)
    psi = np.clip(r / s, -1.345, 1.345) / s
    gradient = np.einsum("ij,ijk->k", psi, planar.Yb)
    assert np.max(np.abs(gradient)) <= 1e-6 * np.einsum("ij,ijk->k", np.abs(psi), np.abs(planar.Yb)).max()
    assert 0.03 < s.min() and s.max() < 0.08  # the MAD sees the Gaussian noise, not the outliers
    assert _error(found, planar) < _error(ols, planar) / 3
    assert found.iterations >= 2


def test_iv_with_noise_is_near_the_truth_and_declines_with_reasons(planar):
    acc, data = planar.accumulator(0.05, 5), planar.passes(0.05, 5)
    found = methods.fit(planar.result, acc, planar.values, "iv", data=data)
    assert np.all(np.abs(found.fit.estimate - planar.truth) <= 4 * found.fit.std)
    assert 1 <= found.iterations < 30 and np.all(np.isfinite(found.fit.std)) and np.all(found.fit.std > 0)
    with pytest.raises(Declined, match="no time column"):
        methods.fit(planar.result, acc, planar.values, "iv", data=planar.passes(0.05, 5, time=False))
    n = planar.spec.n
    kernel = planar.result.kernel(planar.values, ("Yb",))
    with pytest.raises(Declined, match="mass matrix is not positive definite"):
        simulate_segments(kernel, -planar.truth, planar.time, planar.rows[:, :n], planar.rows[:, n:2 * n],
                          planar.tau, "x", 3)
    comparison = methods.compare(planar.result, acc, planar.values, data=planar.passes(0.05, 5, time=False))
    assert [m for m, _ in comparison.rows] == ["ols", "wls", "irls", "physical"] and "iv" in comparison.declined


def test_the_gram_route_matches_qr_and_falls_back_on_exact_data(planar):
    n, b = planar.spec.n, len(planar.result.base)
    for sigma, precise in ((0.05, True), (0.0, False)):
        gram, qr = Accumulator(n, b, "gram"), Accumulator(n, b)
        tau = planar.torques(sigma, 1)
        for start in range(0, 300, 70):
            gram.add(planar.Yb[start:start + 70], tau[start:start + 70])
            qr.add(planar.Yb[start:start + 70], tau[start:start + 70])
        assert gram.precise() is precise
        if precise:  # joint 3 does not see links 1 and 2: its W_3's zero columns stay rank deficient
            names = [p.name for p in planar.result.base.parameters]
            by_gram, by_qr = (methods.least_squares(names, acc, "wls") for acc in (gram, qr))
            assert np.allclose(by_gram.weights, by_qr.weights, rtol=1e-4)
            assert np.all(np.abs(by_gram.estimate - by_qr.estimate) <= 1e-4 * by_qr.std)
        for G, R in zip(gram.R, qr.R):
            assert np.allclose(G.T @ G, R.T @ R, rtol=1e-9, atol=1e-9 * np.abs(R.T @ R).max())
            assert np.allclose(np.triu(G), G)


def _write(path, setup, tau, time=True):
    names = setup.spec.coordinate_names
    header = ["t"] * time + [*names, *(f"{c}_dot" for c in names), *(f"{c}_ddot" for c in names),
                             *(f"tau_{c}" for c in names)]
    rows = np.hstack([setup.time[:, None], setup.rows, tau]) if time else np.hstack([setup.rows, tau])
    np.savetxt(path, rows, delimiter=",", header=",".join(header), comments="", fmt="%.17g")


def test_cli_irls_iv_compare_and_a_time_that_goes_back(cli, planar, tmp_path):
    spec = ROOT / "specs" / "planar-3r.yaml"
    data = tmp_path / "run.csv"
    _write(data, planar, planar.torques(0.05, 2))
    result = cli("identify", spec, data, "--compare", "--numeric", "-f", "json")
    assert result.status == 0, result
    document = json.loads(result.stdout)
    from test_schema import check
    check("identify", document, "identify planar-3r --compare")
    assert [m["method"] for m in document["methods"]] == list(methods.METHODS) and document["declined"] == []
    for method in ("irls", "iv"):
        result = cli("identify", spec, data, "--numeric", "--method", method, "-f", "json", "-o", tmp_path / f"{method}.yaml")
        assert result.status == 0, result
        document = json.loads(result.stdout)
        check("identify", document, f"identify planar-3r --method {method}")
        assert document["method"] == method and document["iterations"] >= 1
        estimate = np.array([p["estimate"] for p in document["base_parameters"]])
        std = np.array([p["std"] for p in document["base_parameters"]])
        assert np.all(np.abs(estimate - planar.truth) <= 4 * std + 1e-12)
        assert (tmp_path / f"{method}.yaml").exists()
    lines = data.read_text().splitlines()
    cells = lines[5].split(",")
    cells[0] = repr(float(lines[3].split(",")[0]))
    lines[5] = ",".join(cells)
    data.write_text("\n".join(lines) + "\n")
    result = cli("identify", spec, data, "--method", "iv")
    assert result.status == 2 and "row 6: the time t does not increase" in result.stderr, result


def test_single_thread_restores_the_thread_count():
    before = [get() for _, get in thread_controls()]
    with single_thread():
        assert all(get() == 1 for _, get in thread_controls())
    assert [get() for _, get in thread_controls()] == before
    assert math.isfinite(sum(before))


def test_hostile_times_through_a_real_process(planar, tmp_path):
    """Time columns that IDIM-IV cannot simulate along, in one child process: exit 2, a located reason."""
    from real_process import run_many
    spec = str(ROOT / "specs" / "planar-3r.yaml")
    tau = planar.torques(0.05, 2)
    cases = {}
    for name, value in (("nan", "nan"), ("huge", "1e308"), ("repeat", None)):
        path = tmp_path / f"{name}.csv"
        _write(path, planar, tau)
        lines = path.read_text().splitlines()
        cells = lines[10].split(",")
        cells[0] = value if value is not None else lines[9].split(",")[0]
        lines[10] = ",".join(cells)
        path.write_text("\n".join(lines) + "\n")
        cases[name] = ["identify", spec, str(path), "--numeric", "--method", "iv"]
    bare = tmp_path / "bare.csv"
    _write(bare, planar, tau, time=False)
    cases["bare"] = ["identify", spec, str(bare), "--numeric", "--method", "iv"]
    results = dict(zip(cases, run_many(list(cases.values()), None)))
    for name, found in results.items():
        assert found["status"] == 2 and "Traceback" not in found["stderr"], (name, found)
    for name in ("nan", "repeat"):
        assert "row 11: the time t does not increase" in results[name]["stderr"], results[name]
    assert "row 12: the time t does not increase" in results["huge"]["stderr"]  # 1e308 then back down
    assert "has no time column t" in results["bare"]["stderr"]
