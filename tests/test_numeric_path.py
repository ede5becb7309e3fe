"""The numeric route (robotspec.compile.pointwise) against the exact derivation substituted, and long chains.

Every shipped spec whose values are all known: fk frames, the geometric Jacobian at the
end effector, at link origins and at a spherical wrist's centre, and D, the Christoffel
symbols, g and tau, each agree with the exact route evaluated at the same point (sympy /
symengine substitution, no shared numeric code) to 1e-9. The 60-link chain of
tests/chains.py is checked against tests/reference.py built from the chain's own numbers
(chain_row), not from robotspec's loader, and runs through every command.
"""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
import sympy

import reference as ref
from chains import chain_row, chain_yaml, configuration
from conftest import SPECS
from robotspec.compile.pointwise import chain_kernel, chain_state, forward_kinematics_at, known_values, point_jacobian_at
from robotspec.dynamics.numeric import numeric_dynamics, numeric_dynamics_supported
from robotspec.dynamics.lagrange import equations_of_motion
from robotspec.dynamics.checks import configuration_values, evaluate
from robotspec.kinematics.forward import forward_kinematics
from robotspec.singular.jacobian import numeric_point_jacobian, point_jacobian
from robotspec.spec.loader import load_spec, loads_spec

RNG = np.random.default_rng(11)
NUMERIC_SPECS = [path for path in sorted(SPECS.glob("*.yaml"))
                 if known_values(load_spec(path), load_spec(path).parameter_values(), None, dynamics=True) is not None]


def exact_at(matrix, at) -> np.ndarray:
    return np.array(sympy.Matrix(matrix).xreplace(at).evalf(30), dtype=float)


def random_configuration(spec):
    return {q: sympy.Float(x, 17) for q, x in zip(spec.coordinates, RNG.uniform(-1.2, 1.2, spec.n))}


def test_the_shipped_numeric_specs_are_found():
    names = {path.stem for path in NUMERIC_SPECS}
    assert {"puma560", "panda", "stanford", "ur5"} <= names


@pytest.mark.parametrize("path", NUMERIC_SPECS, ids=lambda p: p.stem)
def test_frames_and_jacobians_agree_with_the_exact_route(path):
    spec = load_spec(path)
    values = spec.parameter_values()
    fk = forward_kinematics(spec, values)
    at = random_configuration(spec)
    numeric = forward_kinematics_at(spec, values, at)
    for exact, number in zip((*fk.frames, *fk.transforms, fk.end_effector),
                             (*numeric.frames, *numeric.transforms, numeric.end_effector)):
        np.testing.assert_allclose(np.array(number, dtype=float), exact_at(exact, at), atol=1e-9)
    for point in ["end_effector", spec.links[len(spec.links) // 2].name]:
        exact = point_jacobian(spec, point, values, at)
        number = numeric_point_jacobian(spec, point, values, at)
        np.testing.assert_allclose(np.array(number.matrix, dtype=float), exact_at(exact.matrix, {}), atol=1e-9)
        np.testing.assert_allclose(np.array(number.position, dtype=float), exact_at(exact.position, {}), atol=1e-9)


@pytest.mark.parametrize("path", [p for p in NUMERIC_SPECS if numeric_dynamics_supported(load_spec(p)) is None],
                         ids=lambda p: p.stem)
def test_dynamics_agree_with_the_euler_lagrange_route(path):
    spec = load_spec(path)
    values = spec.parameter_values()
    eom = equations_of_motion(spec, values)
    n = spec.n
    at = random_configuration(spec)
    qd = dict(zip(spec.coordinates, RNG.uniform(-1, 1, n)))
    qdd = dict(zip(spec.coordinates, RNG.uniform(-1, 1, n)))
    result = numeric_dynamics(spec, values, at, qd, qdd)
    point = configuration_values(eom, at)
    number = lambda expr: float(evaluate(expr, point))  # noqa: E731
    np.testing.assert_allclose(result.D, [[number(x) for x in row] for row in eom.D], atol=1e-9)
    np.testing.assert_allclose(result.gravity, [number(x) for x in eom.gravity], atol=1e-9)
    christoffel = np.zeros((n, n, n))
    for (i, j, k), value in eom.christoffel.items():
        christoffel[i, j, k] = christoffel[j, i, k] = number(value)
    np.testing.assert_allclose(result.christoffel, christoffel, atol=1e-9)
    rates, accelerations = np.array(list(qd.values())), np.array(list(qdd.values()))
    extra = sum((np.array([number(x) for x in vector]) for vector in eom.terms.values()), np.zeros(n))
    damping = result.terms.get("damping", np.zeros(n))
    expected = result.D @ accelerations + christoffel.transpose(2, 0, 1) @ rates @ rates + result.gravity + damping
    np.testing.assert_allclose(result.tau, expected, atol=1e-9)
    if "damping" in eom.terms:
        velocity = {sympy.Symbol(f"{q.name}_dot"): v for q, v in qd.items()}
        exact_damping = [float(evaluate(x, {**point, **velocity})) for x in eom.terms["damping"]]
        np.testing.assert_allclose(damping, exact_damping, atol=1e-9)
    else:
        assert not extra.any()


def test_jacobian_partials_handle_coupled_twists_and_offsets():
    """a and alpha moving with the coordinates (coupled.yaml): J from the link transforms' partials."""
    path = SPECS.parent / "tests" / "data" / "coupled.yaml"
    spec = load_spec(path)
    values = {p.symbol: sympy.Rational(3, 4) + sympy.Rational(p.symbol.name.__hash__() % 5, 10)
              for p in spec.parameters}
    values = {**values, **spec.parameter_values()}
    at = random_configuration(spec)
    exact = point_jacobian(spec, "end_effector", values, at)
    number = numeric_point_jacobian(spec, "end_effector", values, at)
    np.testing.assert_allclose(np.array(number.matrix, dtype=float), exact_at(exact.matrix, {}), atol=1e-9)


def reference_chain(n: int) -> ref.SerialRobot:
    links = []
    for i in range(1, n + 1):
        row = chain_row(i)
        links.append(ref.SerialLink("R", a=row["a"], alpha=row["alpha"], d=row["d"], mass=row["mass"],
                                    com=row["com"], inertia=np.diag(row["inertia"])))
    return ref.SerialRobot(links, gravity=(0, 0, -9.81))


def test_long_chain_against_the_reference_built_from_its_own_numbers():
    n = 30
    spec = loads_spec(chain_yaml(n), f"chain{n}.yaml")
    values = spec.parameter_values()
    robot = reference_chain(n)
    q, qd, qdd = configuration(n, 1), configuration(n, 2), configuration(n, 3)
    chain = chain_kernel(spec, values)
    state = chain_state(chain, q)
    np.testing.assert_allclose(state.end_effector[0], ref.fkine(robot, q), atol=1e-9)
    _, J = point_jacobian_at(chain, state, n, n, [0, 0, 0])
    np.testing.assert_allclose(J[0], ref.jacobian_geometric(robot, q), atol=1e-9)
    result = numeric_dynamics(spec, values, dict(zip(spec.coordinates, q)), dict(zip(spec.coordinates, qd)),
                              dict(zip(spec.coordinates, qdd)))
    np.testing.assert_allclose(result.D, ref.mass_matrix(robot, q), atol=1e-9)
    np.testing.assert_allclose(result.gravity, ref.gravity_vector(robot, q), atol=1e-9)
    np.testing.assert_allclose(result.C @ qd, ref.coriolis_vector(robot, q, qd), atol=1e-9)
    np.testing.assert_allclose(result.tau, ref.rnea(robot, q, qd, qdd), atol=1e-9)
    # Ddot - 2C is skew-symmetric (Spong property 7.5.1): Ddot = sum_i dD/dq_i qd_i from the Christoffel symbols
    c = result.christoffel
    Ddot = np.einsum("ijk,i->kj", c, qd) + np.einsum("ijk,i->kj", c, qd).T
    skew = Ddot - 2 * result.C
    np.testing.assert_allclose(skew + skew.T, 0, atol=1e-9)


def test_sixty_link_chain_commands(cli, tmp_path):
    path = tmp_path / "chain60.yaml"
    path.write_text(chain_yaml(60))
    q = ",".join(str(x) for x in configuration(60))
    robot = reference_chain(60)
    values = [float(x) for x in q.split(",")]
    fk = json.loads(cli("fk", path, "--at", q, "-f", "json").stdout)
    np.testing.assert_allclose(fk["end_effector"]["matrix"], ref.fkine(robot, values), atol=1e-9)
    jac = json.loads(cli("jacobian", path, "--at", q, "--measures", "-f", "json").stdout)
    np.testing.assert_allclose(jac["jacobian"], ref.jacobian_geometric(robot, values), atol=1e-9)
    assert jac["measures"]["task_rows"] == ["vx", "vy", "vz", "wx", "wy", "wz"]
    dyn = cli("dynamics", path, "--at", q, "--qd", q, "--qdd", q, "-f", "json")
    assert dyn.status == 0, dyn.stderr
    np.testing.assert_allclose(json.loads(dyn.stdout)["tau"], ref.rnea(robot, values, values, values), atol=1e-8)
    text = cli("fk", path, "--at", q)
    assert text.status == 0 and "H_0^60" in text.stdout


def test_exact_angles_print_as_decimals_unless_exact(cli):
    path = SPECS / "seed-q6-arm.yaml"
    q = "pi/6,pi/4,-pi/3,pi/5,pi/7,-pi/8"
    text = cli("fk", path, "--at", q).stdout
    assert "sqrt" not in text and "0.866025403784" in text
    assert "sqrt(3)/2" in cli("fk", path, "--at", q, "--exact").stdout
    document = json.loads(cli("fk", path, "--at", q, "-f", "json").stdout)
    assert document["transforms"][0]["matrix"][0][0] == pytest.approx(np.sqrt(3) / 2, rel=1e-12)


def test_dynamics_at_a_configuration_prints_decimals(cli):
    text = cli("dynamics", SPECS / "planar-2r.yaml", "--at", "pi/6,pi/3").stdout
    assert "sqrt" not in text and "0.866025403784*l1*lc2*m2" in text
    assert not re.search(r"(?<![\w.])1\*(?!\*)", text)  # no coefficient 1.0 printed
    puma = cli("dynamics", SPECS / "puma560.yaml", "--at", "0.1,0.2,0.3,0.4,0.5,0.6", "--qd", "1,0,0,0,0,0",
               "--qdd", "0,0,0,0,0,0")
    assert puma.status == 0 and "numerically" in puma.stdout and "tau1 = " in puma.stdout
    exact = cli("dynamics", SPECS / "planar-2r.yaml", "--at", "pi/6,pi/3", "--exact").stdout
    assert "sqrt(3)" in exact


def test_symbolic_derivations_show_their_stages(cli, monkeypatch):
    monkeypatch.setenv("ROBOTSPEC_PROGRESS", "1")
    result = cli("fk", SPECS / "planar-2r.yaml")
    assert result.status == 0
    assert "fk of planar-2r (2 links, symbolic): multiplying the link transforms ..." in result.stderr
    assert "fk of planar-2r (2 links, symbolic): done after" in result.stderr
    monkeypatch.setenv("ROBOTSPEC_PROGRESS", "0")
    assert cli("fk", SPECS / "planar-2r.yaml").stderr == ""


def test_numeric_route_documents_match_their_schemas(cli, tmp_path):
    from test_schema import check
    path = tmp_path / "chain12.yaml"
    path.write_text(chain_yaml(12))
    q = ",".join(str(x) for x in configuration(12))
    for command, options in (("fk", []), ("jacobian", ["--measures"]), ("dynamics", ["--qd", q, "--qdd", q]),
                             ("dynamics", [])):
        result = cli(command, path, "--at", q, *options, "-f", "json")
        assert result.status == 0, result.stderr
        check(command, json.loads(result.stdout), f"{command} {' '.join(options[:1])}")
    document = json.loads(cli("dynamics", SPECS / "puma560.yaml", "--at", "0.1,0.2,0.3,0.4,0.5,0.6", "-f", "json").stdout)
    assert document["potential"] is None and document["form"].startswith("numbers:")
    assert isinstance(document["tau"][0], str) and "q1_ddot" in document["tau"][0]


def test_numeric_dynamics_of_general_joints_with_a_parameter_in_an_origin(cli, tmp_path):
    """A general joint's origin holding a parameter given by --set: the joint frames keep a fixed
    transform, which the numeric route evaluates too (it used to fail with a traceback)."""
    spec = tmp_path / "sym.yaml"
    spec.write_text("robotspec: 1\nname: sym-general\nparameters: {l1: null, m1: null, m2: 2.0}\nlinks:\n"
                    "  - {name: a, joint: revolute, origin: {xyz: [0, 0, l1]}, axis: [0, 1, 0], mass: m1, "
                    "com: [l1/2, 0, 0]}\n"
                    "  - {name: b, joint: revolute, origin: {xyz: [l1, 0.1, 0], rpy: [pi/2, 0, 0]}, axis: [0, 0, 1], "
                    "mass: m2, com: [0.2, 0, 0]}\n")
    args = ("dynamics", spec, "--at", "0.3,0.2", "--qd", "0.1,0.2", "--qdd", "0.3,0.4", "--set", "l1=0.5",
            "--set", "m1=1", "--format", "json")
    numeric, exact = cli(*args), cli(*args, "--exact")
    assert numeric.status == 0 and exact.status == 0, numeric.stderr
    tau = [json.loads(r.stdout)["tau"] for r in (numeric, exact)]
    assert np.allclose(np.array(tau[0], dtype=float), np.array(tau[1], dtype=float), atol=1e-10)


def test_numeric_dynamics_carries_joint_friction(cli, tmp_path):
    """Joint friction on the numeric route (it used to send a spec with friction to the symbolic one,
    which stops at its budget on a large tree: talos): the friction term is fv v + fc sign(v) + f0 or
    fc tanh(v / smooth) of each joint's rate, typed here, and tau is the exact route's."""
    spec = tmp_path / "friction.yaml"
    spec.write_text("robotspec: 1\nname: friction-2r\nlinks:\n"
                    "  - {name: a, joint: revolute, axis: [0, 0, 1], mass: 1.5, com: [0.2, 0, 0], "
                    "inertia: {izz: 0.02}, friction: {viscous: 0.3, coulomb: 0.7, offset: 0.05}}\n"
                    "  - {name: b, joint: revolute, origin: {xyz: [0.4, 0, 0], rpy: [pi/2, 0, 0]}, axis: [0, 0, 1],"
                    " mass: 0.8, com: [0.1, 0, 0], inertia: {ixx: 0.01, iyy: 0.01, izz: 0.01}, damping: 0.2,"
                    " friction: {coulomb: 0.4, smooth: 0.5}}\n")
    qd = (0.6, -0.9)
    args = ("dynamics", spec, "--at", "0.3,0.2", "--qd", ",".join(map(str, qd)), "--qdd", "0.3,0.4",
            "--format", "json")
    numeric, exact = cli(*args), cli(*args, "--exact")
    assert numeric.status == 0 and exact.status == 0, numeric.stderr + exact.stderr
    documents = [json.loads(r.stdout) for r in (numeric, exact)]
    assert documents[0]["form"].startswith("numbers:") and not documents[1]["form"].startswith("numbers:")
    typed = [0.3 * qd[0] + 0.7 * np.sign(qd[0]) + 0.05, 0.4 * np.tanh(qd[1] / 0.5)]
    assert np.allclose(np.array(documents[0]["terms"]["friction"], dtype=float), typed, atol=1e-12)
    assert np.allclose(np.array(documents[0]["terms"]["damping"], dtype=float), [0, 0.2 * qd[1]], atol=1e-12)
    assert np.allclose(*(np.array(d["tau"], dtype=float) for d in documents), atol=1e-10)
