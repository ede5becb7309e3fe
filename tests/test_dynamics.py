"""Tests of robotspec.dynamics.lagrange, robotspec.algebra.compact and ``robotspec dynamics``.

Every derived result is checked against something the code under test did not
produce: closed forms derived by hand here (belt-driven arm, seed Q8), Spong's
textbook results (two-link arm, five-bar), the textbook formula
D = sum m Jv^T Jv + Jw^T R I R^T Jw computed here with sympy from the
foundation's forward kinematics, and the recursive Newton-Euler reference of
tests/reference.py built from the robots typed in tests/robot_data.py (the
numbers of every shipped spec against Pinocchio are in tests/test_pinocchio.py).
"""

import dataclasses
import json
import os
import sys

import numpy as np
import pytest
import sympy
from typer.testing import CliRunner

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import robot_data  # noqa: E402

from robotspec import equations_of_motion, load_spec, loads_spec  # noqa: E402
from robotspec.cli import app  # noqa: E402
from robotspec.dynamics.checks import couplings, positive_definite, skew_symmetric, symmetric  # noqa: E402
from robotspec.spec.expr import parse_expression  # noqa: E402
from robotspec.kinematics.forward import forward_kinematics  # noqa: E402
from robotspec.render.dynamics import Printer, choose_fourier  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SPECS = os.path.join(ROOT, "specs")


def spec_path(name):
    return os.path.join(SPECS, f"{name}.yaml")


def sym(*names):
    """Real symbols, as the spec loader makes them."""
    return sympy.symbols(names, real=True)


def same(a, b):
    return sympy.simplify(sympy.expand_trig(sympy.sympify(a) - sympy.sympify(b))) == 0


def sympy_D(eom):
    return sympy.Matrix(eom.n, eom.n, lambda k, j: eom.to_sympy(eom.D[k][j]))


# ----------------------------------------------------------------------------
# the seed's belt-driven arm (Q8), derived by hand here


def test_belt_driven_arm_matches_a_hand_derivation():
    """Absolute angles q1, q2; uniform links; V with gravity -g y.

    Hand derivation: r_c1 = l1/2 [c1, s1], r_c2 = l1 [c1, s1] + l2/2 [c2, s2],
    omega_1 = q1', omega_2 = q2' (absolute angles), so
    D = m1 Jv1^T Jv1 + m2 Jv2^T Jv2 + diag(I1, I2).
    """
    q1, q2, l1, l2, m1, m2, I1, I2, g, k = sym("q1", "q2", "l1", "l2", "m1", "m2", "I1", "I2", "g", "k")
    q = sympy.Matrix([q1, q2])
    rc1 = sympy.Matrix([l1 / 2 * sympy.cos(q1), l1 / 2 * sympy.sin(q1)])
    rc2 = sympy.Matrix([l1 * sympy.cos(q1) + l2 / 2 * sympy.cos(q2), l1 * sympy.sin(q1) + l2 / 2 * sympy.sin(q2)])
    J1, J2 = rc1.jacobian(q), rc2.jacobian(q)
    hand_D = m1 * J1.T * J1 + m2 * J2.T * J2 + sympy.diag(I1, I2)
    hand_V = g * (m1 * rc1[1] + m2 * rc2[1])
    tip = sympy.Matrix([l1 * sympy.cos(q1) + l2 * sympy.cos(q2), l1 * sympy.sin(q1) + l2 * sympy.sin(q2)])
    hand_spring = k * tip.jacobian(q).T * tip

    # the issue's closed forms are the hand derivation's
    assert same(hand_D[0, 1], m2 * l1 * (l2 / 2) * sympy.cos(q2 - q1))
    assert same(sympy.diff(hand_V, q1), (m1 / 2 + m2) * g * l1 * sympy.cos(q1))

    eom = equations_of_motion(load_spec(spec_path("belt-2r")))
    D = sympy_D(eom)
    assert all(same(D[r, c], hand_D[r, c]) for r in range(2) for c in range(2))
    assert same(eom.to_sympy(eom.D[0][1]), m2 * l1 * (l2 / 2) * sympy.cos(q2 - q1))
    c221 = eom.to_sympy(eom.c(1, 1, 0))
    c112 = eom.to_sympy(eom.c(0, 0, 1))
    assert same(c221, -m2 * l1 * (l2 / 2) * sympy.sin(q2 - q1))
    assert same(c112, -c221)
    for i, j, kk in [(0, 0, 0), (0, 1, 0), (0, 1, 1), (1, 1, 1)]:
        assert eom.c(i, j, kk) == 0
    assert same(eom.to_sympy(eom.gravity[0]), (m1 / 2 + m2) * g * l1 * sympy.cos(q1))
    assert same(eom.to_sympy(eom.gravity[1]), m2 * g * (l2 / 2) * sympy.cos(q2))
    spring = eom.terms["spring:tip_spring"]
    assert all(same(eom.to_sympy(spring[r]), hand_spring[r]) for r in range(2))
    assert same(eom.to_sympy(spring[0]), k * l1 * l2 * sympy.sin(q2 - q1))


# ----------------------------------------------------------------------------
# Spong's closed forms


def test_relative_angle_two_link_arm_matches_spong():
    q1, q2, l1, lc1, lc2, m1, m2, I1, I2, g = sym("q1", "q2", "l1", "lc1", "lc2", "m1", "m2", "I1", "I2", "g")
    eom = equations_of_motion(load_spec(spec_path("planar-2r")))
    c2 = sympy.cos(q2)
    d11 = m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2) + I1 + I2
    d12 = m2 * (lc2**2 + l1 * lc2 * c2) + I2
    d22 = m2 * lc2**2 + I2
    D = sympy_D(eom)
    assert same(D[0, 0], d11) and same(D[0, 1], d12) and same(D[1, 0], d12) and same(D[1, 1], d22)
    h = -m2 * l1 * lc2 * sympy.sin(q2)
    for (i, j, k), expected in {(0, 0, 0): 0, (0, 1, 0): h, (1, 0, 0): h, (1, 1, 0): h,
                                (0, 0, 1): -h, (0, 1, 1): 0, (1, 1, 1): 0}.items():
        assert same(eom.to_sympy(eom.c(i, j, k)), expected)
    phi1 = (m1 * lc1 + m2 * l1) * g * sympy.cos(q1) + m2 * lc2 * g * sympy.cos(q1 + q2)
    phi2 = m2 * lc2 * g * sympy.cos(q1 + q2)
    assert same(eom.to_sympy(eom.gravity[0]), phi1) and same(eom.to_sympy(eom.gravity[1]), phi2)


def test_five_bar_decouples_exactly_under_the_parallelogram_condition():
    q1, q2 = sym("q1", "q2")
    l1, l2, lc1, lc2, lc3, lc4, m1, m2, m3, m4, I1, I2, I3, I4 = sym(
        "l1", "l2", "lc1", "lc2", "lc3", "lc4", "m1", "m2", "m3", "m4", "I1", "I2", "I3", "I4")
    spec = load_spec(spec_path("five-bar"))
    eom = equations_of_motion(spec)
    D = sympy_D(eom)
    assert same(D[0, 0], m1 * lc1**2 + m3 * lc3**2 + m4 * l1**2 + I1 + I3)
    assert same(D[0, 1], (m3 * l2 * lc3 - m4 * l1 * lc4) * sympy.cos(q2 - q1))
    assert same(D[1, 1], m2 * lc2**2 + m3 * l2**2 + m4 * lc4**2 + I2 + I4)
    (coupling,) = couplings(eom)
    assert not coupling.vanishes and coupling.possible and len(coupling.conditions) == 1
    lhs, rhs = (eom.to_sympy(x) for x in coupling.conditions[0])
    ratio = sympy.simplify((lhs - rhs) / (m3 * l2 * lc3 - m4 * l1 * lc4))
    assert ratio.is_number and ratio != 0
    decoupled = equations_of_motion(spec, {spec.symbol("m4"): m3 * l2 * lc3 / (l1 * lc4)})
    assert decoupled.D[0][1] == 0 and not decoupled.christoffel
    assert couplings(decoupled)[0].vanishes


def test_coupling_conditions_of_spongs_arm_and_of_a_numeric_arm():
    eom = equations_of_motion(load_spec(spec_path("planar-2r")))
    (coupling,) = couplings(eom)
    l1, lc2, m2, I2 = sym("l1", "lc2", "m2", "I2")
    found = {sympy.expand(eom.to_sympy(lhs) - eom.to_sympy(rhs)) for lhs, rhs in coupling.conditions}
    assert found == {l1 * lc2 * m2, I2 + lc2**2 * m2} or found == {-l1 * lc2 * m2, I2 + lc2**2 * m2}
    puma = equations_of_motion(load_spec(spec_path("puma560")), load_spec(spec_path("puma560")).parameter_values())
    assert not couplings(puma)[0].possible  # D12 of the numeric PUMA has nonzero numeric coefficients


# ----------------------------------------------------------------------------
# the textbook formula, independently, for generalized coordinates in every DH entry


MOVING_ENTRIES = """
robotspec: 1
name: moving-entries
convention: {convention}
coordinates: [q1, q2]
parameters: {{l1: 0.7, l2: 0.4, m1: 1.3, m2: 0.9, c: 0.15, I1: 0.08, I2: 0.05, J2: 0.01, g: 9.81}}
gravity: [0, -g, 0]
links:
  - joint: revolute
    theta: q1
    a: l1
    alpha: pi/3
    mass: m1
    com: [c, 0, l1/4]
    inertia: {{ixx: I1, izz: I2, ixy: J2}}
  - joint: prismatic
    theta: q1/2 + q2
    d: q2 - q1
    a: l2 + q2
    alpha: q1 - q2
    mass: m2
    com: [0, c, -l2/3]
    inertia: {{iyy: I2, izz: I1, iyz: J2}}
"""


def test_contradictory_coupling_conditions_are_not_possible():
    """Issue 18: D_kj's conditions listed as possible though they contradict one another. Typed:
    planar 3R, point masses at the link ends (l = 1, 0.8, 0.5; m1 = 2, m2 = 1.5, m3 symbolic), so
    D12 = m2 (l2^2 + l1 l2 c2) + m3 (l2^2 + l3^2 + 2 l2 l3 c3 + l1 l2 c2 + l1 l3 c23): its constant
    0.96 + 0.89 m3 and its c3 coefficient 0.8 m3 cannot both vanish; D13 = m3 (l3^2 + l2 l3 c3 +
    l1 l3 c23) and D23 = m3 (l3^2 + l2 l3 c3) vanish at m3 = 0."""
    row = "{joint: revolute, theta: q%d, a: %s, mass: %s, com: [0, 0, 0], inertia: {ixx: 0, iyy: 0, izz: 0}}"
    text = ("robotspec: 1\nname: p3\nconvention: standard\nparameters: {m3: null}\nlinks:\n" +
            "".join("  - " + row % (i, a, m) + "\n" for i, a, m in ((1, 1, 2), (2, 0.8, 1.5), (3, 0.5, "m3"))))
    spec = loads_spec(text, "p3.yaml")
    eom = equations_of_motion(spec)
    found = {(c.k + 1, c.j + 1): c for c in couplings(eom)}
    assert not found[1, 2].possible and found[1, 2].contradictory
    assert found[1, 3].possible and found[2, 3].possible
    m3, (_, q2, q3) = spec.symbol("m3"), spec.coordinates
    expected = 1.5 * (0.64 + 0.8 * sympy.cos(q2)) + m3 * (0.89 + 0.8 * sympy.cos(q3) + 0.8 * sympy.cos(q2)
                                                          + 0.5 * sympy.cos(q2 + q3))
    point = {q2: 0.4, q3: -1.1, m3: 0.7}
    assert float(eom.to_sympy(eom.D[0][1]).subs(point)) == pytest.approx(float(expected.subs(point)), abs=1e-12)
    from robotspec.render.dynamics import coupling_text
    assert "contradict one another" in coupling_text(found[1, 2], str)


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_every_moving_dh_entry_matches_the_textbook_formula(convention):
    """theta, d, a and alpha all depending on the coordinates: D against sum m Jv^T Jv + Jw^T R I R^T Jw.

    Jv = d r_c / dq of the COM from the foundation's forward kinematics; Jw from
    S(omega) = Rdot R^T; V = -sum m g . r_c. Compared at random configurations.
    """
    spec = loads_spec(MOVING_ENTRIES.format(convention=convention))
    values = spec.parameter_values()
    fk = forward_kinematics(spec, values)
    q = sympy.Matrix(spec.coordinates)
    D = sympy.zeros(2, 2)
    V = 0
    gravity = sympy.Matrix(spec.gravity).subs(values)
    for link, frame in zip(spec.links, fk.frames):
        R, o = frame[:3, :3], frame[:3, 3]
        rc = o + R * sympy.Matrix(link.com).subs(values)
        Jv = rc.jacobian(q)
        Jw = sympy.zeros(3, 2)
        for k in range(2):
            S = sympy.diff(R, q[k]) * R.T
            Jw[:, k] = sympy.Matrix([S[2, 1], S[0, 2], S[1, 0]])
        D += link.mass.subs(values) * Jv.T * Jv + Jw.T * R * link.inertia.subs(values) * R.T * Jw
        V -= link.mass.subs(values) * (gravity.T * rc)[0]
    textbook = sympy.lambdify(list(q), [D, sympy.Matrix([V]).jacobian(q)], "numpy")
    eom = equations_of_motion(spec, values)
    derived = sympy.lambdify(list(q), [sympy_D(eom), sympy.Matrix([eom.to_sympy(x) for x in eom.gravity]).T],
                             "numpy")
    rng = np.random.default_rng(4)
    for _ in range(4):
        point = rng.uniform(-2, 2, 2)
        (D_textbook, g_textbook), (D_derived, g_derived) = textbook(*point), derived(*point)
        assert np.allclose(np.array(D_textbook, dtype=float), np.array(D_derived, dtype=float), atol=1e-12)
        assert np.allclose(np.array(g_textbook, dtype=float), np.array(g_derived, dtype=float), atol=1e-12)


# ----------------------------------------------------------------------------
# properties for every spec


SPEC_NAMES = sorted(name[:-5] for name in os.listdir(SPECS) if name.endswith(".yaml"))


@pytest.mark.parametrize("name", SPEC_NAMES)
def test_skew_symmetry_and_symmetry_hold_for_every_spec(name):
    eom = equations_of_motion(load_spec(spec_path(name)))
    assert symmetric(eom)
    assert skew_symmetric(eom)


def test_skew_check_fails_for_wrong_christoffel_symbols():
    eom = equations_of_motion(load_spec(spec_path("planar-2r")))
    wrong = dict(eom.christoffel)
    wrong[0, 1, 0] = 2 * wrong[0, 1, 0]
    assert not skew_symmetric(dataclasses.replace(eom, christoffel=wrong))


def test_positive_definite_at_sampled_configurations():
    assert positive_definite(equations_of_motion(load_spec(spec_path("puma560")))).positive
    sampled = positive_definite(equations_of_motion(load_spec(spec_path("five-bar"))))
    assert sampled.positive and "m3" in sampled.sampled
    massless = positive_definite(equations_of_motion(load_spec(spec_path("cartesian-ppp"))))
    assert massless.minimum == 0 and not massless.positive


# ----------------------------------------------------------------------------
# springs, damping, motors


PENDULUM = """
robotspec: 1
name: pendulum
convention: standard
parameters: {l: null, lc: null, m: null, I: null, k: null, rest: null, b: null, Jm: null, r: null, g: null}
gravity: [0, -g, 0]
links:
  - joint: revolute
    theta: q1 + pi/2
    a: l
    mass: m
    com: [lc - l, 0, 0]
    inertia: {izz: I}
    spring: {k: k, rest: rest}
    damping: b
    motor: {inertia: Jm, gear_ratio: r}
"""


def test_joint_spring_damping_and_motor_terms():
    """A pendulum hanging from theta = q1 + pi/2: D = m lc^2 + I + r^2 Jm, g = m g lc cos(q1 + pi/2),
    spring k (q1 - rest) (the deflection from the value at q = 0), damping b q1'."""
    q1, lc, m, I, k, rest, b, Jm, r, g = sym("q1", "lc", "m", "I", "k", "rest", "b", "Jm", "r", "g")
    eom = equations_of_motion(loads_spec(PENDULUM))
    assert same(eom.to_sympy(eom.D[0][0]), m * lc**2 + I + r**2 * Jm)
    assert same(eom.to_sympy(eom.motor_inertia[0][0]), r**2 * Jm)
    assert same(eom.to_sympy(eom.gravity[0]), -m * g * lc * sympy.sin(q1))
    assert same(eom.to_sympy(eom.terms["joint_springs"][0]), k * (q1 - rest))
    assert same(eom.to_sympy(eom.terms["damping"][0]), b * sympy.Symbol("q1_dot", real=True))
    V = eom.to_sympy(eom.potential)
    assert same(V, m * g * lc * sympy.cos(q1) + k * (q1 - rest) ** 2 / 2)


# ----------------------------------------------------------------------------
# printing


def test_printed_entries_equal_the_derived_ones():
    """The compact text (product and Fourier forms) is the same function as the reduced polynomial.

    Both are evaluated with symengine at random points: the printed text (in the
    barycentric parameters) parsed by symengine's own parser, with the printed
    definitions' values; the polynomial with the definitions expanded and cos_v,
    sin_v replaced by numbers.
    """
    import symengine as se

    spec = load_spec(spec_path("puma560-symbolic"))
    eom = equations_of_motion(spec)
    fourier = choose_fourier(eom)
    assert fourier  # joints 2 and 3 are parallel
    assert {"MX2", "XX6", "YZ3"} <= {str(symbol) for symbol in eom.barycentric}
    rng = np.random.default_rng(3)
    entries = [eom.D[0][0], eom.D[1][2], eom.D[3][5], eom.c(1, 2, 0), eom.gravity[1]]
    for form in ((), fourier):
        printer = Printer(eom, form)
        for entry in entries:
            point = {se.Symbol(p.name): float(rng.uniform(-1, 1)) for p in spec.parameters}
            point |= {se.Symbol(q.name): float(rng.uniform(-3, 3)) for q in spec.coordinates}
            trig = {}
            for angle in eom.algebra.angles:
                value = float(se.sympify(angle.value.name).xreplace(point))
                trig[angle.c], trig[angle.s] = np.cos(value), np.sin(value)
            barycentric = {symbol: float(value.xreplace(point)) for symbol, value in eom.barycentric.items()}
            printed = float(se.sympify(printer(entry)).xreplace(barycentric).xreplace(point))
            derived = float(eom.expanded(entry).xreplace(trig).xreplace(point))
            assert printed == pytest.approx(derived, rel=1e-12, abs=1e-12)


# ----------------------------------------------------------------------------
# the command


runner = CliRunner()


def run(*args):
    return runner.invoke(app, ["dynamics", *args])


def test_json_document_has_the_issue_schema_and_parses_back():
    result = run(spec_path("planar-2r"), "--format", "json")
    assert result.exit_code == 0, result.output
    document = json.loads(result.stdout)
    for key in ("command", "coordinates", "velocities", "accelerations", "D", "C", "g", "christoffel",
                "potential", "terms", "tau"):
        assert key in document
    assert document["command"] == "dynamics"
    assert document["velocities"] == ["q1_dot", "q2_dot"] and document["accelerations"] == ["q1_ddot", "q2_ddot"]
    assert {(c["i"], c["j"], c["k"]) for c in document["christoffel"]} == {(1, 2, 1), (2, 2, 1), (1, 1, 2)}
    spec = load_spec(spec_path("planar-2r"))
    eom = equations_of_motion(spec)
    names = {p.name: p.symbol for p in spec.parameters} | {c.name: c for c in spec.coordinates}
    names |= {f"{c.name}_dot": sympy.Symbol(f"{c.name}_dot", real=True) for c in spec.coordinates}
    names |= {f"{c.name}_ddot": sympy.Symbol(f"{c.name}_ddot", real=True) for c in spec.coordinates}
    assert same(parse_expression(document["D"][0][0], names), eom.to_sympy(eom.D[0][0]))
    for k in range(2):
        assert same(parse_expression(document["tau"][k], names), eom.to_sympy(eom.tau[k]))
        for j in range(2):
            assert same(parse_expression(str(document["C"][k][j]), names), eom.to_sympy(eom.C[k][j]))
    assert run(spec_path("planar-2r"), "--format", "json").stdout == result.stdout


def test_inverse_dynamics_numbers_from_the_command_match_newton_euler():
    q, qd, qdd = [0.1, -0.4, 0.7, 0.2, -1.1, 0.5], [0.3, 0.2, -0.1, 0.6, 0.4, -0.2], [1.0, -0.5, 0.2, 0.3, 0.1, 0.7]
    vector = lambda values: ",".join(str(v) for v in values)  # noqa: E731
    result = run(spec_path("puma560"), "--at", vector(q), "--qd", vector(qd), "--qdd", vector(qdd), "-f", "json")
    assert result.exit_code == 0, result.output
    document = json.loads(result.stdout)
    robot = robot_data.robot("puma560")
    assert np.allclose(np.array(document["D"], dtype=float), robot.M(q), atol=1e-9)
    assert np.allclose(document["g"], robot.g(q), atol=1e-9)
    assert np.allclose(np.array(document["C"], dtype=float) @ qd, robot.cqd(q, qd), atol=1e-9)
    assert np.allclose(np.array(document["tau"]), robot.tau(q, qd, qdd), atol=1e-9)


def test_text_output_names_the_terms_and_abbreviates():
    result = run(spec_path("belt-2r"), "--check")
    assert result.exit_code == 0, result.output
    text = result.stdout
    assert "conjugate to the coordinates" in text and "spring:tip_spring" in text
    assert "c1 = cos(q1)" in text and "Ddot - 2C skew-symmetric: proved" in text
    five = run(spec_path("five-bar")).stdout
    assert "D12: vanishes exactly when l1*lc4*m4 = l2*lc3*m3" in five


@pytest.mark.parametrize("fmt,marker", [("latex", "\\begin{bmatrix}"), ("markdown", "# Equations of motion")])
def test_latex_and_markdown(fmt, marker):
    result = run(spec_path("five-bar"), "--format", fmt)
    assert result.exit_code == 0, result.output
    assert marker in result.stdout and "\\tau_{1}" in result.stdout


def test_option_errors_exit_with_status_2():
    from robotspec.cli import main
    for args in (["--qd", "0,0"], ["--at", "0"], ["--at", "0,0", "--qd", "1"], ["--set", "nope=1"]):
        sys.argv = ["robotspec", "dynamics", spec_path("planar-2r"), *args]
        with pytest.raises(SystemExit) as exit_info:
            main()
        assert exit_info.value.code == 2


def test_configuration_written_with_parameters_gives_numbers():
    """Stanford's `ready` has d3 = 12*inch; holding the arm still, the quill's force is the weight it carries."""
    zero = "0,0,0,0,0,0"
    result = run(spec_path("stanford"), "--at", "ready", "--qd", zero, "--qdd", zero, "-f", "json")
    assert result.exit_code == 0, result.output
    tau = json.loads(result.stdout)["tau"]
    assert tau[2] == pytest.approx((4.25 + 1.08 + 0.630 + 0.51) * 9.81, abs=1e-9)
    assert tau[0] == 0


def test_joint_frames_of_exact_general_joints_stay_exact():
    """An exact URDF-style origin becomes a modified DH step with the same exact numbers (no
    snapping of 1 + 1e-16 to 1), and an origin that needs a non-quarter turn keeps its fixed transform."""
    from robotspec.dynamics.joint_frames import joint_frames
    from robotspec.spec.loader import loads_spec
    spec = loads_spec("robotspec: 1\nname: exact\nlinks:\n"
                      "  - {joint: revolute, origin: {xyz: [0, 0, 1/3]}, axis: [0, 0, 1]}\n"
                      "  - {joint: revolute, origin: {xyz: [1/2, -(1 + 1/10**16), 0], rpy: [pi/2, 0, 0]}, axis: [0, 0, 1]}\n"
                      "  - {joint: revolute, origin: {xyz: [1, 1, 0]}, axis: [0, 0, 1]}\n")
    frames = joint_frames(spec)
    assert all(not sympy.sympify(x).has(sympy.Float) for f in frames for x in (f.alpha, f.a, f.theta, f.d))
    assert frames[0].d == sympy.Rational(1, 3)
    assert frames[1].alpha == sympy.pi / 2 and frames[1].d == 1 + sympy.Rational(1, 10**16)
    assert frames[2].fixed is not None          # x toward (1, 1) would be a turn of pi/4 (not exact here): kept


def test_a_coefficient_of_constant_angles_is_a_number():
    """Issue 18: moving-origin's D23 was said to vanish when '1 + 0.0025*cos(0.3) = 0 and ...
    sin(0.3) = 0': cos(0.3) and sin(0.3) are numbers, so such a coefficient is a nonzero number."""
    spec = load_spec(os.path.join(os.path.dirname(__file__), "data", "moving-origin.yaml"))
    found = {(c.k + 1, c.j + 1): c for c in couplings(equations_of_motion(spec))}
    assert not found[2, 3].possible and not found[2, 3].contradictory
