"""robotspec simulate against closed forms, an independent integrator and the energy identity.

- a pendulum and the seed's belt-driven arm (specs/belt-2r.yaml) against their small-angle
  periods from matrices typed here (2 pi / omega, omega^2 the eigenvalues of M^-1 K at the
  equilibrium), 1e-6 relative, and against scipy's solve_ivp (DOP853, rtol 1e-12) of the
  equations of motion typed here from the spec's comments (Spong sec. 7.4);
- energy: the passive, undamped PUMA 560 and Panda (ceiling-mounted, from home) 10 s at dt = 1 ms
  with rk4 drift below 1e-8 (relative to max(|E0|, T_max)); the upright Panda falling from home
  drifts more, by rk4's truncation (fourth order in dt); dE/dt along qdd is the input power less
  the dissipated (the energy and qdd agree); semi-implicit Euler and the variational integrator
  show no secular growth (the spread of E over the last second is within 2x of the first's);
- the work bookkeeping: with damping and a time-varying input, E - W_in + W_diss stays put;
- inputs: gravity compensation holds a robot still, PD reaches its target;
- the command: JSON against docs/schema/simulate.schema.json, the CSV read back by identify's
  reader, the recording read back by rerun's, limit exits, hostile torque text through a
  real subprocess.
"""

from __future__ import annotations

import functools
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(__file__))
import robot_data  # noqa: E402

from robotspec import load_spec  # noqa: E402
from robotspec.simulate.model import SimulationModel  # noqa: E402
from robotspec.simulate.run import simulate  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SPECS = os.path.join(ROOT, "specs")

PENDULUM = """
    robotspec: 1
    name: pendulum
    convention: standard
    coordinates: [q]
    parameters:
      l: 0.7
      m: 1.3
      g: 9.81
    gravity: [0, -g, 0]
    links:
      - name: rod
        joint: revolute
        theta: q
        a: l
        mass: m
        com: [0, 0, 0]
"""


@functools.lru_cache(maxsize=None)
def model(path, overrides=()):
    spec = load_spec(path)
    return SimulationModel(spec, spec.parameter_values(dict(overrides)))


def crossings(t, x):
    """Times where x crosses 0 upward, linearly interpolated."""
    k = np.nonzero((x[:-1] < 0) & (x[1:] >= 0))[0]
    return t[k] - x[k] * (t[k + 1] - t[k]) / (x[k + 1] - x[k])


def period(t, x):
    up = crossings(t, x)
    assert len(up) >= 3, "at least two whole periods"
    return (up[-1] - up[0]) / (len(up) - 1)


# ----------------------------------------------------------------------------
# closed forms and solve_ivp


def test_pendulum_small_angle_period_and_solve_ivp(write_spec):
    from scipy.integrate import solve_ivp
    path = str(write_spec(PENDULUM))
    l, m, g = 0.7, 1.3, 9.81
    sim = model(path)
    down = -math.pi / 2
    result = simulate(sim, [down + 1e-4], [0.0], 6.0, 1e-3, "rk4")
    expected = 2 * math.pi * math.sqrt(l / g)   # the amplitude's correction theta0^2/16 is 6e-10
    assert abs(period(result.t, result.q[:, 0] - down) / expected - 1) < 1e-6

    # a large swing against m l^2 q'' + m g l cos q = 0, typed here
    result = simulate(sim, [0.3], [0.5], 3.0, 1e-3, "rk4")
    exact = solve_ivp(lambda t, y: [y[1], -g / l * math.cos(y[0])], (0, 3.0), [0.3, 0.5], method="DOP853",
                      rtol=1e-12, atol=1e-12, t_eval=result.t)
    np.testing.assert_allclose(result.q[:, 0], exact.y[0], atol=1e-9)
    np.testing.assert_allclose(result.qd[:, 0], exact.y[1], atol=1e-8)
    assert abs(result.energy[0] - (0.5 * m * l**2 * 0.25 + m * g * l * math.sin(0.3))) < 1e-12


BELT = {"l1": 1.0, "l2": 0.8, "m1": 2.0, "m2": 1.5, "I1": 0.17, "I2": 0.08, "k": 3.5, "g": 9.81}


def belt_equations(p):
    """The belt-driven arm's D(q), C(q, qd) qd and g(q) + spring forces, typed from specs/belt-2r.yaml's comments."""
    l1, l2, m1, m2, I1, I2, k, g = (p[x] for x in ("l1", "l2", "m1", "m2", "I1", "I2", "k", "g"))
    h = m2 * l1 * l2 / 2

    def D(q):
        d12 = h * math.cos(q[1] - q[0])
        return np.array([[m1 * l1**2 / 4 + m2 * l1**2 + I1, d12], [d12, m2 * l2**2 / 4 + I2]])

    def rest(q, qd):
        s = math.sin(q[1] - q[0])
        coriolis = np.array([-h * s * qd[1] ** 2, h * s * qd[0] ** 2])     # c221 qd2^2, c112 qd1^2
        gravity = np.array([(m1 / 2 + m2) * g * l1 * math.cos(q[0]), m2 * g * l2 / 2 * math.cos(q[1])])
        spring = k * l1 * l2 * np.array([s, -s])
        return coriolis + gravity + spring

    stiffness = np.array([[(m1 / 2 + m2) * g * l1 - k * l1 * l2, k * l1 * l2],
                          [k * l1 * l2, m2 * g * l2 / 2 - k * l1 * l2]])   # Hessian of V at q1 = q2 = -pi/2
    return D, rest, stiffness


def test_belt_arm_modes_and_solve_ivp():
    from scipy.integrate import solve_ivp
    from scipy.linalg import eigh
    D, rest, K = belt_equations(BELT)
    sim = model(os.path.join(SPECS, "belt-2r.yaml"), tuple(sorted(robot_data.SAMPLES["belt-2r"].items())))
    down = np.array([-math.pi / 2, -math.pi / 2])
    squares, modes = eigh(K, D(down))
    assert np.all(squares > 0), "the hanging arm is stable"
    for omega2, mode in zip(squares, modes.T):
        expected = 2 * math.pi / math.sqrt(omega2)
        shape = 1e-4 * mode / np.max(np.abs(mode))
        result = simulate(sim, down + shape, [0.0, 0.0], 3 * expected, 1e-3, "rk4")
        k = int(np.argmax(np.abs(mode)))
        assert abs(period(result.t, result.q[:, k] - down[k]) / expected - 1) < 1e-6, f"mode at omega^2 {omega2}"

    q0, qd0 = np.array([0.2, 1.1]), np.array([0.5, -0.3])
    result = simulate(sim, q0, qd0, 2.0, 1e-3, "rk4")

    def field(t, y):
        return np.concatenate([y[2:], np.linalg.solve(D(y[:2]), -rest(y[:2], y[2:]))])
    exact = solve_ivp(field, (0, 2.0), np.concatenate([q0, qd0]), method="DOP853", rtol=1e-12, atol=1e-12,
                      t_eval=result.t)
    np.testing.assert_allclose(result.q, exact.y[:2].T, atol=1e-8)
    np.testing.assert_allclose(result.qd, exact.y[2:].T, atol=1e-7)


# ----------------------------------------------------------------------------
# energy


def windows(result, seconds=1.0):
    """The largest drift over the first and over the last ``seconds``."""
    k = int(round(seconds / result.dt)) + 1
    return float(np.max(result.drift[:k])), float(np.max(result.drift[-k:]))


PANDA_HOME = [0, -math.pi / 4, 0, -3 * math.pi / 4, 0, math.pi / 2, math.pi / 4]


@pytest.mark.parametrize("name, start, overrides", [
    ("puma560", [0, 0.5, -0.5, 0, 0.3, 0], ()),
    # mounted on the ceiling (g = -9.81: gravity along +z of the base), released at home, inside its limits;
    # upright from home the arm whirls to 95 rad/s and rk4 at 1 ms drifts 1.2e-7 (its truncation:
    # test_rk4_drift_of_the_falling_panda_is_fourth_order)
    ("panda", PANDA_HOME, (("g", -9.81),)),
])
def test_rk4_energy_drift_10_s_at_1_ms(name, start, overrides):
    sim = model(os.path.join(SPECS, f"{name}.yaml"), overrides)
    result = simulate(sim, start, np.zeros(len(start)), 10.0, 1e-3, "rk4")
    assert result.steps == 10000 and not sim.dissipative
    drift = float(np.max(result.drift))
    print(f"{name}: rk4 10 s at 1 ms, relative energy drift {drift:.3g} (T_max {np.max(result.kinetic):.3g} J)")
    assert drift < 1e-8
    assert np.max(result.kinetic) > 1.0, "the robot moves"


def test_rk4_drift_of_the_falling_panda_is_fourth_order():
    """The upright Panda falling from home: over its first second (before runs at different dt part ways,
    the motion being chaotic) halving dt divides the drift by 2^4, as rk4's truncation does; an
    inconsistency between the energy and qdd (a gravity vector, an inertia or a constant not the same in
    both) would leave a floor that no dt removes."""
    sim = model(os.path.join(SPECS, "panda.yaml"))
    drifts = [float(np.max(simulate(sim, PANDA_HOME, np.zeros(7), 1.0, dt, "rk4").drift)) for dt in (1e-3, 5e-4)]
    print(f"panda from home, rk4 1 s: drift {drifts[0]:.3g} at 1 ms, {drifts[1]:.3g} at 0.5 ms")
    assert 13 < drifts[0] / drifts[1] < 20


@pytest.mark.parametrize("path, overrides", [
    ("specs/panda.yaml", ()),
    ("specs/belt-2r.yaml", tuple(sorted(robot_data.SAMPLES["belt-2r"].items()))),
    ("tests/data/urdf/double_pendulum.urdf", ()),
])
def test_the_energy_rate_along_qdd_is_the_power_in_less_the_power_dissipated(path, overrides):
    """dE/dt = tau . qd - (damping + friction) . qd along the equations of motion, by central differences
    of E = 1/2 qd^T D qd + V along (qd, qdd) at random states (the energy and the forward dynamics
    agree), and the Panda's T and V differences against Pinocchio's computeKineticEnergy and
    computePotentialEnergy."""
    sim = model(os.path.join(ROOT, path), overrides)
    n, rng = sim.n, np.random.default_rng(5)

    def energy(q, qd):
        _, D, V, _ = sim.evaluate(q, qd, np.zeros(n), lambda: "")
        return 0.5 * qd @ D @ qd + V
    for _ in range(3):
        q, qd, tau = rng.uniform(-1.5, 1.5, n), rng.uniform(-2, 2, n), rng.uniform(-3, 3, n)
        qdd, _, _, dissipative = sim.evaluate(q, qd, tau, lambda: "")
        h = 1e-5
        rate = (energy(q + h * qd, qd + h * qdd) - energy(q - h * qd, qd - h * qdd)) / (2 * h)
        power = tau @ qd - dissipative @ qd
        if "double_pendulum" in path:   # damping="0.05" on both joints of the URDF, typed here
            np.testing.assert_allclose(dissipative, 0.05 * qd, rtol=1e-14, atol=1e-15)
        assert abs(rate - power) < 1e-6 * max(1.0, abs(tau @ qd)), (rate, power)
    if "panda" in path:
        import pin_model
        import pinocchio as pin
        robot = pin_model.PinRobot(robot_data.robot("panda"))
        q0, q, qd = rng.uniform(-1.5, 1.5, (3, n))
        _, D, V, _ = sim.evaluate(q, qd, np.zeros(n), lambda: "")
        _, _, V0, _ = sim.evaluate(q0, qd, np.zeros(n), lambda: "")
        theta, theta0, rate = robot.B @ q, robot.B @ q0, robot.B @ qd
        kinetic = pin.computeKineticEnergy(robot.model, robot.data, theta, rate)
        potential = (pin.computePotentialEnergy(robot.model, robot.data, theta)
                     - pin.computePotentialEnergy(robot.model, robot.data, theta0))
        assert 0.5 * qd @ D @ qd == pytest.approx(kinetic, rel=1e-12)
        assert V - V0 == pytest.approx(potential, rel=1e-12, abs=1e-12)


@pytest.mark.skipif(__import__("shutil").which("cc") is None,
                    reason="no C compiler (cc): 10^5 steps in the Python loop take minutes")
@pytest.mark.parametrize("integrator", ["semi-implicit", "variational"])
def test_symplectic_energy_error_stays_bounded(integrator):
    """10^5 steps of 1 ms on the PUMA 560 (the C loop, robotspec/simulate/native_loop.c): the largest drift
    over the last second is within 2x of the first second's, and over the last tenth of the run within 2x
    of the first tenth's (no secular growth; rk4's error, by contrast, grows)."""
    sim = model(os.path.join(SPECS, "puma560.yaml"))
    result = simulate(sim, [0, 0.5, -0.5, 0, 0.3, 0], np.zeros(6), 100.0, 1e-3, integrator)
    assert result.steps == 100_000
    first, last = windows(result)
    early, late = windows(result, 10.0)
    print(f"puma560: {integrator} 10^5 steps, largest drift over the first / last second {first:.3g} / {last:.3g}, "
          f"first / last 10 s {early:.3g} / {late:.3g}")
    assert last <= 2 * first and late <= 2 * early
    assert np.max(result.drift) < (1e-2 if integrator == "semi-implicit" else 1e-5)


@pytest.mark.skipif(__import__("shutil").which("cc") is None,
                    reason="no C compiler (cc): 10^5 steps in the Python loop take minutes")
def test_variational_energy_error_of_the_panda_stays_bounded():
    """10^5 steps of 1 ms on the Panda (ceiling-mounted, released at home): the largest drift over the last
    tenth of the run (10 s) is within 2x of the first tenth's. The first *second* is the fall from rest, slower
    than anything after it, and a symplectic method's error follows the speed, not the time, so on the
    Panda the second-by-second comparison measures the motion, not growth (first 3.1e-6, last 2.5e-5)."""
    sim = model(os.path.join(SPECS, "panda.yaml"), (("g", -9.81),))
    result = simulate(sim, PANDA_HOME, np.zeros(7), 100.0, 1e-3, "variational")
    early, late = windows(result, 10.0)
    print(f"panda: variational 10^5 steps, largest drift over the first / last 10 s {early:.3g} / {late:.3g}")
    assert late <= 2 * early and np.max(result.drift) < 1e-4
    assert np.max(result.kinetic) > 1.0, "the robot moves"


def test_the_variational_integrator_is_second_order():
    """Halving dt divides the error in q(1 s) against a fine rk4 run by about 4 (a first-order method: 2)."""
    sim = model(os.path.join(SPECS, "planar-2r.yaml"), tuple(sorted(robot_data.SAMPLES["planar-2r"].items())))
    reference = simulate(sim, [0.3, 0.2], [0.0, 0.0], 1.0, 1e-4, "rk4").q[-1]
    errors = [np.max(np.abs(simulate(sim, [0.3, 0.2], [0.0, 0.0], 1.0, dt, "variational").q[-1] - reference))
              for dt in (4e-3, 2e-3)]
    assert 3.5 < errors[0] / errors[1] < 4.5


def test_work_in_and_dissipated_balance_the_energy(tmp_path):
    """The double pendulum URDF has damping 0.05 per joint; a sinusoidal input: E - W_in + W_diss is constant."""
    from robotspec.simulate.inputs import expression_input
    path = os.path.join(ROOT, "tests", "data", "urdf", "double_pendulum.urdf")
    sim = model(path)
    assert sim.dissipative
    law = expression_input(sim.spec, sim.values, "0.5*sin(2*t), -0.2*joint2_dot + 0.1")
    result = simulate(sim, [0.4, -0.3], [0.0, 0.0], 5.0, 1e-3, "rk4", law)
    assert result.dissipated[-1] > 1e-3 and abs(result.work_in[-1]) > 1e-3
    assert np.max(result.drift) < 1e-8
    # the input really is what was written
    np.testing.assert_allclose(result.tau[:, 0], 0.5 * np.sin(2 * result.t), atol=1e-15)
    np.testing.assert_allclose(result.tau[:, 1], -0.2 * result.qd[:, 1] + 0.1, atol=1e-15)


def test_gravity_compensation_holds_and_pd_reaches_its_target():
    from robotspec.simulate.inputs import gravity_input, pd_input
    sim = model(os.path.join(SPECS, "puma560.yaml"))
    start = np.array([0.1, 0.5, -0.5, 0.2, 0.3, 0.1])
    held = simulate(sim, start, np.zeros(6), 1.0, 1e-3, "rk4", gravity_input(sim.gravity))
    assert np.max(np.abs(held.q - start)) < 1e-10
    target = np.array([0.3, 0.2, -0.1, 0.0, 0.5, -0.2])
    moved = simulate(sim, start, np.zeros(6), 5.0, 1e-3, "rk4", pd_input(sim.gravity, 400.0, 40.0, target, "x"))
    assert np.max(np.abs(moved.q[-1] - target)) < 1e-4


# ----------------------------------------------------------------------------
# the command


def test_simulate_command_outputs(cli, tmp_path):
    import jsonschema
    from rerun.chunk import RrdReader
    from robotspec.identify.data import read_samples
    spec_path = os.path.join(SPECS, "planar-2r.yaml")
    sets = [f"--set={k}={v}" for k, v in robot_data.SAMPLES["planar-2r"].items()]
    rrd, csv = tmp_path / "run.rrd", tmp_path / "run.csv"
    result = cli("simulate", spec_path, *sets, "--from", "0.3,0.2", "--duration", "0.5", "--dt", "0.01",
                 "-o", rrd, "--csv", csv, "-f", "json", "--quiet")
    assert result.status == 0, result
    document = json.loads(result.stdout)
    with open(os.path.join(ROOT, "docs", "schema", "simulate.schema.json")) as handle:
        jsonschema.validate(document, json.load(handle))
    assert document["steps"] == 50 and document["outputs"] == [str(csv), str(rrd)]
    samples = read_samples(str(csv), load_spec(spec_path))
    assert samples.q.shape == (51, 2)
    np.testing.assert_allclose(samples.q[0], [0.3, 0.2])
    header = csv.read_text().splitlines()[0].split(",")
    assert header == ["t", "q1", "q2", "q1_dot", "q2_dot", "q1_ddot", "q2_ddot", "tau_q1", "tau_q2", "energy"]
    energy = {}
    times = []
    for chunk in RrdReader(rrd).stream():
        if chunk.entity_path == "/plots/energy/total":
            batch = chunk.to_record_batch()
            energy.update(zip(batch.column("step").to_pylist(),
                              [row[0] for row in batch.column("Scalars:scalars").to_pylist()]))
            times += batch.column("time").to_pylist()
    table = np.loadtxt(csv, delimiter=",", skiprows=1)
    assert sorted(energy) == list(range(51))
    np.testing.assert_allclose([energy[k] for k in range(51)], table[:, -1], rtol=1e-12)
    assert len(times) == 51
    for text in ("markdown", "text"):
        result = cli("simulate", spec_path, *sets, "--duration", "0.1", "-f", text, "--quiet")
        assert result.status == 0 and "drift" in result.stdout, result


def test_simulate_reports_limit_exits(cli):
    result = cli("simulate", os.path.join(SPECS, "panda.yaml"), "--duration", "1", "-f", "json", "--quiet")
    assert result.status == 0, result
    document = json.loads(result.stdout)
    exits = document["limits"]["exits"]
    assert exits and document["limits"]["largest_violation"]["amount"] > 0
    assert "no contact model" in document["limits"]["note"]
    spec = load_spec(os.path.join(SPECS, "panda.yaml"))
    for exit in exits:
        link = spec.links[spec.coordinate_names.index(exit["coordinate"])]
        lower, upper = (float(x) for x in link.limits)
        assert not lower <= exit["value"] <= upper and exit["bound"] in (lower, upper)


@pytest.mark.parametrize("torque, message", [
    ("__import__('os').system('touch /tmp/robotspec-pwned'), 0", "column 1"),
    ("q1**q1**q1**q1**q1**q1, 0", "column 1"),
    ("0, 1", None),
    ("sin(t)", "1 expression for 2 coordinates"),
    ("0, nosuch", "column 4"),
])
def test_hostile_torque_text_is_refused_through_a_subprocess(torque, message):
    spec_path = os.path.join(SPECS, "planar-2r.yaml")
    sets = [f"--set={k}={v}" for k, v in robot_data.SAMPLES["planar-2r"].items()]
    run = subprocess.run([sys.executable, "-m", "robotspec", "simulate", spec_path, *sets, "--duration", "0.01",
                          "--torque", torque, "--quiet"], capture_output=True, text=True, timeout=120,
                         env={**os.environ, "PYTHONPATH": ROOT})
    if message is None:
        assert run.returncode == 0, run.stderr
        return
    assert run.returncode == 2, run
    assert message in run.stderr and "Traceback" not in run.stderr
    assert not os.path.exists("/tmp/robotspec-pwned")


@pytest.mark.skipif(__import__("shutil").which("cc") is None, reason="no C compiler (cc): kernels run as Python")
def test_the_kernel_cache_derives_once_per_key(tmp_path, monkeypatch):
    import sympy
    from robotspec.compile.native import cached_scalar
    from robotspec.compile.straightline import Program
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    x = sympy.Symbol("x")
    builds = []

    def build(factor):
        def program():
            builds.append(factor)
            return Program((), {"y": sympy.ImmutableMatrix([[factor * sympy.sin(x)]])}), ["y"], (x,), {}
        return program
    first = cached_scalar("test 2", build(2))
    again = cached_scalar("test 2", build(2))
    other = cached_scalar("test 3", build(3))
    assert builds == [2, 3] and first.native and again.native
    assert again([0.5])[0] == pytest.approx(2 * math.sin(0.5), rel=1e-15)
    assert other([0.5])[0] == pytest.approx(3 * math.sin(0.5), rel=1e-15)
